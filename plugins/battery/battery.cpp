// battery.rint and battery.thevenin: equivalent-circuit battery packs for the reference study's
// eq. (7)-(8).
//
// Sign convention. hevsim counts battery power and current + for DISCHARGE. The paper's eq. (7)
// P_batt = (R_in I^2 + V_oc I) / 1000 and eq. (8) SOC = int(V_oc I) / (3.6e6 C_batt) * 100 %
// count + for CHARGE. With I = -I_paper and P = -P_paper they read, in hevsim terms,
//   P [kW] = (V_oc I - R I^2) / 1000                       (7')
//   dSOC [%] = -V_oc I dt / (3.6e6 C_batt[kWh]) * 100       (8')
// Eq. (8') is integrated by explicit Euler from the state at the start of the step.
// Pack scaling (battery_pack_config_options.yaml): V_oc = Ns ocv(SOC), R = Ns/Np R_cell(SOC, T).
//
// Current from terminal power: the root of R I^2 - V_oc I + 1000 P = 0 nearest zero,
//   I = (V_oc - sqrt(V_oc^2 - 4 R P')) / (2 R) = 2 P' / (V_oc + sqrt(V_oc^2 - 4 R P')),  P' = 1000 P;
// the second form is used (no cancellation; R = 0 gives I = P'/V_oc). It also covers charging
// (P < 0 gives I < 0). The discharge resistance table is used for P >= 0, the charge table else.
//
// battery.thevenin adds one RC pair (R1, C1 per cell; tau = R1 C1): the terminal voltage is
// V = V_oc - V1 - R0 I. The step solves (7') with V_oc - V1 (V1 at the step start) in place of
// V_oc, then advances V1 exactly for constant I: V1' = V1 e^{-dt/tau} + R1 I (1 - e^{-dt/tau}).
// R1 = 0 keeps V1 = 0, so it reduces to battery.rint exactly.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <limits>
#include <sstream>
#include <string>
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HEVSIM_BATTERY_AVX512 1  // predict_many()'s hand-written AVX-512 loops (namespace avx512)
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 warns inside its own AVX-512 intrinsics (the _mm*_undefined_* source operand).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#endif

namespace {

/// A start SOC a procedure asks for must lie within the battery's physical range.
void check_start(double soc_pct, double lo, double hi) {
  if (!(soc_pct >= lo && soc_pct <= hi))
    throw hevsim::RuntimeError("a run was to start at " + hevsim::format_number(soc_pct) +
                               " % SOC, outside the battery's " + hevsim::format_number(lo) + " .. " +
                               hevsim::format_number(hi) + " %");
}

using hevsim::ConfigError;
using hevsim::Mark;

using hevsim::format_number;

// Cell OCV(SOC) and R(SOC) at a fixed temperature, from the CSV files.
struct CellTables {
  std::vector<double> soc, ocv;             // SOC fraction, V
  std::vector<double> r_soc, r_chg, r_dis;  // SOC fraction, ohm (already at temperature)
};

std::vector<double> column_at_temperature(const hevsim::Grid2D& g, double temp_c, const std::string& key) {
  if (g.cols.size() < 1 || g.rows.size() < 2)
    throw ConfigError(Mark{g.file, 1, 1}, key,
                      "a resistance table needs at least two SOC rows and one temperature column (got " +
                          std::to_string(g.rows.size()) + " x " + std::to_string(g.cols.size()) + ")");
  if (temp_c < g.cols.front() || temp_c > g.cols.back())
    throw ConfigError(Mark{g.file, 1, 1}, key,
                      "temperature_c lies outside the table's " + format_number(g.cols.front()) + " .. " +
                          format_number(g.cols.back()) + " degC (got " + format_number(temp_c) + ")");
  std::vector<double> out(g.rows.size());
  for (std::size_t r = 0; r < g.rows.size(); ++r) {
    if (g.cols.size() == 1) {
      out[r] = g.at(r, 0);
    } else {
      const std::size_t c = hevsim::find_interval(g.cols, temp_c);
      const double w = (temp_c - g.cols[c]) / (g.cols[c + 1] - g.cols[c]);
      out[r] = g.at(r, c) + w * (g.at(r, c + 1) - g.at(r, c));
    }
    if (!(out[r] > 0))
      throw ConfigError(Mark{g.file, static_cast<int>(r) + 2, 1}, key,
                        "cell resistance must be > 0 ohm (got " + format_number(out[r]) + ")");
  }
  for (double s : g.rows)
    if (s < 0 || s > 1)
      throw ConfigError(Mark{g.file, 2, 1}, key, "SOC axis must lie in 0..1 (fraction) (got " + format_number(s) + ")");
  return out;
}

CellTables load_tables(const std::string& ocv_file, const std::string& chg_file, const std::string& dis_file,
                       double temp_c, const std::string& section) {
  CellTables t;
  const std::string ocv_key = section + ".ocv_file";
  const hevsim::CsvTable o = hevsim::read_csv_table(ocv_file, Mark{ocv_file, 0, 0}, ocv_key);
  if (o.header.size() < 2 || o.rows() < 2)
    throw ConfigError(Mark{ocv_file, 1, 1}, ocv_key,
                      "an OCV table needs two columns (SOC fraction, volts) and at least two rows (got " +
                          std::to_string(o.header.size()) + " columns, " + std::to_string(o.rows()) + " rows)");
  t.soc = o.columns[0];
  t.ocv = o.columns[1];
  for (std::size_t r = 0; r < o.rows(); ++r) {
    if (t.soc[r] < 0 || t.soc[r] > 1)
      throw ConfigError(Mark{ocv_file, o.lines[r], 1}, ocv_key,
                        "SOC must be a fraction in 0..1 (got " + format_number(t.soc[r]) + ")");
    if (r > 0 && !(t.soc[r] > t.soc[r - 1]))
      throw ConfigError(Mark{ocv_file, o.lines[r], 1}, ocv_key,
                        "SOC must be strictly increasing (got " + format_number(t.soc[r]) + ")");
    if (!(t.ocv[r] > 0))
      throw ConfigError(Mark{ocv_file, o.lines[r], 2}, ocv_key,
                        "OCV must be > 0 V (got " + format_number(t.ocv[r]) + ")");
  }
  const hevsim::Grid2D gc = hevsim::read_grid_csv(chg_file, Mark{chg_file, 0, 0}, section + ".rint_charge_file");
  const hevsim::Grid2D gd = hevsim::read_grid_csv(dis_file, Mark{dis_file, 0, 0}, section + ".rint_discharge_file");
  t.r_chg = column_at_temperature(gc, temp_c, section + ".rint_charge_file");
  t.r_dis = column_at_temperature(gd, temp_c, section + ".rint_discharge_file");
  if (gc.rows != gd.rows)
    throw ConfigError(Mark{chg_file, 1, 1}, section + ".rint_charge_file",
                      "charge and discharge tables must share the SOC axis (got " + std::to_string(gc.rows.size()) +
                          " and " + std::to_string(gd.rows.size()) + " rows)");
  t.r_soc = gc.rows;
  return t;
}

// Common pack parameters of both variants.
struct PackParams {
  std::string ocv_file, rint_charge_file, rint_discharge_file;
  double temperature_c = 25;
  int cells_series = 0, cells_parallel = 0;
  double cell_capacity_ah = 0, cell_nominal_v = 0, capacity_kwh = 0, initial_soc_pct = 0;
  double max_discharge_current_a = 0, max_charge_current_a = 0;
  double cell_v_min = 0, cell_v_max = 0, soc_min_pct = 0, soc_max_pct = 0;
};

template <class P>
void declare_pack(hevsim::Spec<P>& s) {
  s.path("ocv_file", &P::ocv_file,
         "Cell OCV table: CSV soc_fraction,ocv_V (e.g. data/components/battery_lfp_sony_us26650_ocv.csv).");
  s.path("rint_charge_file", &P::rint_charge_file,
         "Cell charge resistance grid CSV, soc_fraction\\temperature_degC, ohm.");
  s.path("rint_discharge_file", &P::rint_discharge_file,
         "Cell discharge resistance grid CSV, soc_fraction\\temperature_degC, ohm.");
  s.number("temperature_c", &P::temperature_c, "degC",
           "Cell temperature: picks the resistance column (linear interpolation between columns).")
      .def(25.0)
      .ge(-40)
      .le(80)
      .reason(
          "The paper gives no temperature and the model has no thermal state; 25 degC is the tables' reference "
          "column.");
  s.integer("cells_series", static_cast<int P::*>(&P::cells_series), "", "Cells in series Ns (pack OCV = Ns ocv).")
      .ge(1)
      .le(1000);
  s.integer("cells_parallel", static_cast<int P::*>(&P::cells_parallel), "",
            "Cells in parallel Np (pack R = Ns/Np R_cell).")
      .ge(1)
      .le(1000);
  s.number("cell_capacity_ah", &P::cell_capacity_ah, "Ah",
           "Cell capacity (used only to derive capacity_kwh when that is 0).")
      .gt(0)
      .le(10000);
  s.number("cell_nominal_v", &P::cell_nominal_v, "V",
           "Cell nominal voltage (used only to derive capacity_kwh when that is 0).")
      .def(3.2)
      .gt(0)
      .le(10)
      .reason("Sony US26650FTC1 nominal 3.2 V (data/components/PROVENANCE.md section 4).");
  s.number("capacity_kwh", &P::capacity_kwh, "kWh", "Pack capacity C_batt of eq. (8); 0 = Ns Np Q_cell V_nom / 1000.")
      .def(0.0)
      .ge(0)
      .le(10000)
      .reason("0 derives the nominal energy from the cell layout; a scenario may set the paper's 18.9 kWh instead.");
  s.number("initial_soc_pct", &P::initial_soc_pct, "%", "SOC at the start of the run (and after reset()).")
      .ge(0)
      .le(100);
  s.number("max_discharge_current_a", &P::max_discharge_current_a, "A", "Pack discharge current limit (> 0).")
      .gt(0)
      .le(1e5);
  s.number("max_charge_current_a", &P::max_charge_current_a, "A", "Pack charge current limit (magnitude, > 0).")
      .gt(0)
      .le(1e5);
  s.number("cell_v_min", &P::cell_v_min, "V", "Lowest cell terminal voltage while discharging.")
      .def(2.0)
      .gt(0)
      .le(10)
      .reason("Sony US26650FTC1 range 2.0-3.6 V (data/components/PROVENANCE.md section 4).");
  s.number("cell_v_max", &P::cell_v_max, "V", "Highest cell terminal voltage while charging.")
      .def(3.6)
      .gt(0)
      .le(10)
      .reason("Sony US26650FTC1 range 2.0-3.6 V (data/components/PROVENANCE.md section 4).");
  s.number("soc_min_pct", &P::soc_min_pct, "%", "Physical SOC floor: no discharge below it.")
      .def(0.0)
      .ge(0)
      .le(100)
      .reason("The tables span 0-100 %; the strategy's window (12-17 %) is kept by the strategy, not here.");
  s.number("soc_max_pct", &P::soc_max_pct, "%", "Physical SOC ceiling: no charge above it.")
      .def(100.0)
      .ge(0)
      .le(100)
      .reason("The tables span 0-100 %.");
  s.rule([](const P& p, hevsim::SpecChecker& out) {
    if (!(p.cell_v_min < p.cell_v_max))
      out.error("cell_v_min", "must be below cell_v_max = " + format_number(p.cell_v_max) + " (got " +
                                  format_number(p.cell_v_min) + ")");
    if (!(p.soc_min_pct < p.soc_max_pct))
      out.error("soc_min_pct", "must be below soc_max_pct = " + format_number(p.soc_max_pct) + " (got " +
                                   format_number(p.soc_min_pct) + ")");
    else if (p.initial_soc_pct < p.soc_min_pct || p.initial_soc_pct > p.soc_max_pct)
      out.error("initial_soc_pct", "must lie within soc_min_pct .. soc_max_pct = " + format_number(p.soc_min_pct) +
                                       " .. " + format_number(p.soc_max_pct) + " (got " +
                                       format_number(p.initial_soc_pct) + ")");
  });
}

// Entries of the dense OCV and resistance tables (a 0.01 % SOC grid, see build_dense()).
constexpr std::size_t kDenseTables = 10001;

// What one step (or prediction) does from a given state.
struct Solved {
  double current_a = 0, power_kw = 0, unmet_kw = 0, voc_v = 0, voltage_v = 0, loss_kw = 0, soc_next = 0, v1_next = 0,
         r_ohm = 0;
};

class EquivalentCircuit : public hevsim::Battery {
 public:
  EquivalentCircuit(const PackParams& p, double r1_cell, double tau_s, double dt, const std::string& section)
      : p_(p), dt_(dt), tau_(tau_s) {
    t_ = load_tables(p.ocv_file, p.rint_charge_file, p.rint_discharge_file, p.temperature_c, section);
    build_dense();
    ns_ = p.cells_series;
    scale_r_ = static_cast<double>(p.cells_series) / static_cast<double>(p.cells_parallel);
    r1_ = r1_cell * scale_r_;
    cap_kwh_ = p.capacity_kwh > 0 ? p.capacity_kwh
                                  : p.cells_series * p.cells_parallel * p.cell_capacity_ah * p.cell_nominal_v / 1000.0;
    if (!(cap_kwh_ > 0))
      throw ConfigError(Mark{}, section + ".capacity_kwh",
                        "pack capacity must be > 0 kWh (got " + format_number(cap_kwh_) + ")");
    const double voc_lo = ocv_cell(t_.soc.front()), voc_hi = ocv_cell(t_.soc.back());
    if (p.cell_v_max <= voc_lo || p.cell_v_min >= voc_hi)
      throw ConfigError(Mark{}, section + ".cell_v_min",
                        "cell voltage limits leave no usable OCV range (" + p.ocv_file + ": " + format_number(voc_lo) +
                            " .. " + format_number(voc_hi) + " V, got " + format_number(p.cell_v_min) + " .. " +
                            format_number(p.cell_v_max) + ")");
    reset();
  }

  void reset() override {
    soc_ = p_.initial_soc_pct;
    v1_ = 0;
  }
  void reset_to(double soc_pct) override {
    check_start(soc_pct, p_.soc_min_pct, p_.soc_max_pct);
    soc_ = soc_pct;
    v1_ = 0;  // at rest
  }
  double soc_pct() const override { return soc_; }
  double capacity_kwh() const override { return cap_kwh_; }
  double max_discharge_kw() const override {
    const Solved s = solve(soc_, v1_, std::numeric_limits<double>::max() / 1e6, dt_);
    return std::max(0.0, s.power_kw);
  }
  double max_charge_kw() const override {
    const Solved s = solve(soc_, v1_, -std::numeric_limits<double>::max() / 1e6, dt_);
    return std::max(0.0, -s.power_kw);
  }
  hevsim::BatteryStep step(double power_kw, double dt_s) override {
    const Solved s = solve(soc_, v1_, power_kw, dt_s);
    soc_ = s.soc_next;
    v1_ = s.v1_next;
    hevsim::BatteryStep b;
    b.power_kw = s.power_kw;
    b.current_a = s.current_a;
    b.voc_v = s.voc_v;
    b.voltage_v = s.voltage_v;
    b.loss_kw = s.loss_kw;
    b.soc_pct = soc_;
    b.unmet_kw = s.unmet_kw;
    return b;
  }
  double voc_v() const override { return ns_ * ocv_cell(std::clamp(soc_ / 100.0, 0.0, 1.0)); }
  hevsim::BatteryStep predict_step(double soc_pct, double power_kw, double dt_s) const override {
    // Why v1 = 0: a prediction is stateless; it sees the battery at rest at soc_pct.
    const Solved s = solve(soc_pct, 0.0, power_kw, dt_s);
    hevsim::BatteryStep b;
    b.power_kw = s.power_kw;
    b.current_a = s.current_a;
    b.voc_v = s.voc_v;
    b.voltage_v = s.voltage_v;
    b.loss_kw = s.loss_kw;
    b.soc_pct = s.soc_next;
    b.unmet_kw = s.unmet_kw;
    return b;
  }
  bool predict(double soc_pct, double power_kw, double dt_s, double& soc_next) const override {
    // Why v1 = 0: a prediction is stateless; it sees the battery at rest at soc_pct.
    const Solved s = solve(soc_pct, 0.0, power_kw, dt_s);
    soc_next = s.soc_next;
    return std::fabs(s.unmet_kw) <= 1e-9 * std::max(1.0, std::fabs(power_kw));
  }

  void predict_many(const double* soc, std::size_t n, double power_kw, double dt_s, double* out) const override;

  std::unique_ptr<hevsim::BatteryStepTable> prepare_states(const double* soc, std::size_t n) const override;

  /// The whole step from (soc, v1): current, limits, SOC per (8'), V1 update.
  Solved solve(double soc, double v1, double power_kw, double dt) const {
    Solved s;
    if (!std::isfinite(power_kw)) power_kw = 0;  // Why: never propagate NaN into the state.
    const double frac = std::clamp(soc / 100.0, 0.0, 1.0);
    const double voc = ns_ * ocv_cell(frac);
    const bool discharge = power_kw >= 0;
    const double r = scale_r_ * r_cell(frac, discharge);
    const double e = voc - v1;  // effective source voltage for this step
    const double pw = power_kw * 1000.0;
    double i = 0;
    const double disc = e * e - 4.0 * r * pw;
    if (disc >= 0 && e + std::sqrt(disc) > 0)
      i = 2.0 * pw / (e + std::sqrt(disc));
    else
      i = e > 0 ? e / (2.0 * r) : 0.0;  // beyond the peak-power point: the current of peak power
    // Limits: current, terminal voltage, SOC window over this step.
    const double as_per_pct = 3.6e6 * cap_kwh_ / 100.0;  // J per % SOC
    if (discharge) {
      double imax = p_.max_discharge_current_a;
      imax = std::min(imax, std::max(0.0, (e - ns_ * p_.cell_v_min) / r));
      imax = std::min(imax, e > 0 ? e / (2.0 * r) : 0.0);
      const double room = std::max(0.0, soc - p_.soc_min_pct) * as_per_pct;  // J
      if (voc > 0 && dt > 0) imax = std::min(imax, room / (voc * dt));
      i = std::min(i, imax);
    } else {
      double imax = p_.max_charge_current_a;
      imax = std::min(imax, std::max(0.0, (ns_ * p_.cell_v_max - e) / r));
      const double room = std::max(0.0, p_.soc_max_pct - soc) * as_per_pct;
      if (voc > 0 && dt > 0) imax = std::min(imax, room / (voc * dt));
      i = std::max(i, -imax);
    }
    s.current_a = i;
    s.voc_v = voc;
    s.r_ohm = r;
    s.voltage_v = e - r * i;
    s.power_kw = (e * i - r * i * i) / 1000.0;
    s.unmet_kw = power_kw - s.power_kw;
    if (std::fabs(s.unmet_kw) < 1e-12 * std::max(1.0, std::fabs(power_kw))) s.unmet_kw = 0;
    // Why Voc I - P: the chemical power leaving the cells minus what reaches the terminals
    // (R0 I^2 for rint; for thevenin it includes the RC pair's V1 I).
    s.loss_kw = (voc * i) / 1000.0 - s.power_kw;
    s.soc_next = soc - voc * i * dt / as_per_pct;
    s.soc_next = std::clamp(s.soc_next, std::min(soc, p_.soc_min_pct), std::max(soc, p_.soc_max_pct));
    if (r1_ > 0 && tau_ > 0) {
      const double a = std::exp(-dt / tau_);
      s.v1_next = v1 * a + r1_ * i * (1.0 - a);
    } else {
      s.v1_next = 0;
    }
    return s;
  }

 private:
  // Why dense tables: when every table knot lies on a 0.01 % SOC grid (the shipped tables do),
  // linear interpolation on that uniform grid gives the same piecewise-linear curve with an O(1)
  // look-up instead of a search; the optimisers call this hundreds of millions of times.
  static constexpr std::size_t kDense = kDenseTables;
  static bool on_dense_grid(const std::vector<double>& knots) {
    for (double k : knots)
      if (std::fabs(k * (kDense - 1) - std::round(k * (kDense - 1))) > 1e-6) return false;
    return true;
  }
  void build_dense() {
    dense_ = on_dense_grid(t_.soc) && on_dense_grid(t_.r_soc);
    if (!dense_) return;
    ocv_d_.resize(kDense);
    rd_d_.resize(kDense);
    rc_d_.resize(kDense);
    for (std::size_t i = 0; i < kDense; ++i) {
      const double f = static_cast<double>(i) / (kDense - 1);
      ocv_d_[i] = hevsim::interp1(t_.soc, t_.ocv, f);
      rd_d_[i] = hevsim::interp1(t_.r_soc, t_.r_dis, f);
      rc_d_[i] = hevsim::interp1(t_.r_soc, t_.r_chg, f);
    }
  }
  static double dense_at(const std::vector<double>& t, double frac) {
    const double s = frac * (kDense - 1);
    std::size_t i = static_cast<std::size_t>(s);
    if (i > kDense - 2) i = kDense - 2;
    const double w = s - static_cast<double>(i);
    return t[i] + w * (t[i + 1] - t[i]);
  }
  double ocv_cell(double frac) const { return dense_ ? dense_at(ocv_d_, frac) : hevsim::interp1(t_.soc, t_.ocv, frac); }
  double r_cell(double frac, bool discharge) const {
    if (dense_) return dense_at(discharge ? rd_d_ : rc_d_, frac);
    return hevsim::interp1(t_.r_soc, discharge ? t_.r_dis : t_.r_chg, frac);
  }
  bool dense_ = false;
  // predict_many() in the hand-written AVX-512 loops: on CPUs that have it, unless
  // HEVSIM_BATTERY_KERNEL=generic asks for the compiler's (comparisons, tests).
  bool avx512_ = [] {
#ifdef HEVSIM_BATTERY_AVX512
    const char* k = std::getenv("HEVSIM_BATTERY_KERNEL");
    if (k && std::string(k) == "generic") return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2");
#else
    return false;
#endif
  }();
  std::vector<double> ocv_d_, rd_d_, rc_d_;
  PackParams p_;
  CellTables t_;
  double dt_, tau_, r1_ = 0, ns_ = 1, scale_r_ = 1, cap_kwh_ = 0;
  double soc_ = 0, v1_ = 0;
};

// The same step as EquivalentCircuit::solve() from rest (v1 = 0), with everything that does not
// depend on the power computed once per state. The loops are branch-free (each ?: below is the
// std::min/std::max of solve(), operand order kept, so NaN propagates the same way) and the file
// is compiled with -fno-math-errno, so the square root vectorises; -ffp-contract=off keeps every
// variant the same IEEE operations (no fused multiply-add), so results do not depend on the CPU.
// Why target_clones: the loop is also compiled for AVX2 and AVX-512 and picked at load time on
// machines that have them (four or eight square roots at a time instead of two).
// The clamp to [min(soc, soc_min), max(soc, soc_max)]: in discharge the current is >= 0, so the
// result never exceeds soc and only the lower bound can act; in charge only the upper one.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define HEVSIM_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define HEVSIM_CLONES
#endif
HEVSIM_CLONES void step_discharge(std::size_t n, double pw, double dt, double soc_min, const double* __restrict soc,
                                  const double* __restrict voc, const double* __restrict r4,
                                  const double* __restrict imax, const double* __restrict room,
                                  const double* __restrict k, double* __restrict out) {
  const double two_pw = 2.0 * pw, inv_dt = 1.0 / dt;
  for (std::size_t i = 0; i < n; ++i) {
    double disc = voc[i] * voc[i] - r4[i] * pw;
    disc = 0.0 < disc ? disc : 0.0;
    double cur = two_pw / (voc[i] + std::sqrt(disc));  // beyond peak power the limit below gives voc/2R
    const double rl = room[i] * inv_dt;
    const double lim = rl < imax[i] ? rl : imax[i];
    cur = lim < cur ? lim : cur;
    const double o = soc[i] - k[i] * cur * dt;
    const double lo = soc_min < soc[i] ? soc_min : soc[i];
    out[i] = o < lo ? lo : o;
  }
}
HEVSIM_CLONES void step_charge(std::size_t n, double pw, double dt, double soc_max, const double* __restrict soc,
                               const double* __restrict voc, const double* __restrict r4, const double* __restrict imax,
                               const double* __restrict room, const double* __restrict k, double* __restrict out) {
  const double two_pw = 2.0 * pw, inv_dt = 1.0 / dt;
  for (std::size_t i = 0; i < n; ++i) {
    const double disc = voc[i] * voc[i] - r4[i] * pw;
    double cur = two_pw / (voc[i] + std::sqrt(disc));
    const double rl = room[i] * inv_dt;
    const double lim = -(rl < imax[i] ? rl : imax[i]);
    cur = cur < lim ? lim : cur;
    const double o = soc[i] - k[i] * cur * dt;
    const double hi = soc[i] < soc_max ? soc_max : soc[i];
    out[i] = hi < o ? hi : o;
  }
}

class PreparedStates final : public hevsim::BatteryStepTable {
 public:
  struct State {
    double soc, voc, rd, rc, imax_d, imax_c, room_d, room_c, k;
  };
  // Why arrays of fields, and only these: the loops vectorise, and for a 10,001-state DP grid the
  // arrays a step reads (6 x 80 kB) stay in the core's cache together with the DP's own.
  PreparedStates(const std::vector<State>& s, double soc_min, double soc_max)
      : n_(s.size()), soc_min_(soc_min), soc_max_(soc_max) {
    for (auto* v : {&soc_, &voc_, &r4d_, &r4c_, &imax_d_, &imax_c_, &room_d_, &room_c_, &k_}) v->resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      soc_[i] = s[i].soc;
      voc_[i] = s[i].voc;
      r4d_[i] = 4.0 * s[i].rd;
      r4c_[i] = 4.0 * s[i].rc;
      imax_d_[i] = s[i].imax_d;
      imax_c_[i] = s[i].imax_c;
      room_d_[i] = s[i].room_d;
      room_c_[i] = s[i].room_c;
      k_[i] = s[i].k;
    }
  }
  std::size_t size() const override { return n_; }
  void step(double power_kw, double dt, std::size_t first, std::size_t count, double* out) const override {
    if (count == 0) return;
    if (!std::isfinite(power_kw)) power_kw = 0;
    const double pw = power_kw * 1000.0;
    const std::size_t f = first;
    if (pw >= 0)
      step_discharge(count, pw, dt, soc_min_, &soc_[f], &voc_[f], &r4d_[f], &imax_d_[f], &room_d_[f], &k_[f], out);
    else
      step_charge(count, pw, dt, soc_max_, &soc_[f], &voc_[f], &r4c_[f], &imax_c_[f], &room_c_[f], &k_[f], out);
  }

  void step(double power_kw, double dt, std::size_t first, std::size_t count, double* out,
            double* unmet) const override {
    step(power_kw, dt, first, count, out);
    // The power beyond the limits, as solve() reports it (the current limited as above).
    if (!std::isfinite(power_kw)) power_kw = 0;
    const double pw = power_kw * 1000.0, inv_dt = 1.0 / dt;
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t i = first + j;
      const bool dis = pw >= 0;
      const double r4 = dis ? r4d_[i] : r4c_[i];
      double disc = voc_[i] * voc_[i] - r4 * pw;
      disc = disc > 0 ? disc : 0.0;
      double cur = 2.0 * pw / (voc_[i] + std::sqrt(disc));
      const double rl = (dis ? room_d_[i] : room_c_[i]) * inv_dt;
      const double lim = std::min(rl, dis ? imax_d_[i] : imax_c_[i]);
      cur = dis ? std::min(lim, cur) : std::max(-lim, cur);
      const double delivered = (voc_[i] * cur - 0.25 * r4 * cur * cur) / 1000.0;
      double u = power_kw - delivered;
      if (std::fabs(u) < 1e-12 * std::max(1.0, std::fabs(power_kw)) || !(soc_[i] == soc_[i])) u = 0;
      unmet[j] = u;
    }
  }

 private:
  std::size_t n_;
  double soc_min_, soc_max_;
  std::vector<double> soc_, voc_, r4d_, r4c_, imax_d_, imax_c_, room_d_, room_c_, k_;
};

std::unique_ptr<hevsim::BatteryStepTable> EquivalentCircuit::prepare_states(const double* soc, std::size_t n) const {
  std::vector<PreparedStates::State> v(n);
  const double as_per_pct = 3.6e6 * cap_kwh_ / 100.0;
  for (std::size_t i = 0; i < n; ++i) {
    PreparedStates::State& x = v[i];
    const double frac = soc[i] == soc[i] ? std::clamp(soc[i] / 100.0, 0.0, 1.0) : 0.0;  // NaN: any finite table entry
    x.soc = soc[i];
    x.voc = ns_ * ocv_cell(frac);
    x.rd = scale_r_ * r_cell(frac, true);
    x.rc = scale_r_ * r_cell(frac, false);
    x.imax_d = std::min(
        {p_.max_discharge_current_a, std::max(0.0, (x.voc - ns_ * p_.cell_v_min) / x.rd), x.voc / (2.0 * x.rd)});
    x.imax_c = std::min(p_.max_charge_current_a, std::max(0.0, (ns_ * p_.cell_v_max - x.voc) / x.rc));
    x.room_d = std::max(0.0, soc[i] - p_.soc_min_pct) * as_per_pct / x.voc;
    x.room_c = std::max(0.0, p_.soc_max_pct - soc[i]) * as_per_pct / x.voc;
    x.k = x.voc / as_per_pct;  // a NaN state stays NaN through the step
  }
  return std::make_unique<PreparedStates>(v, p_.soc_min_pct, p_.soc_max_pct);
}

// predict_many() on the dense tables: solve() from rest (v1 = 0) for many states at once, the same
// IEEE operations in the same order (each ?: below is the std::min, std::max or std::clamp of
// solve(), operand order kept; each branch of solve() is computed and selected), so the results
// equal predict() bit for bit on every CPU (tested) while the loop runs as AVX2 / AVX-512 code
// with gathers from the dense tables. Why: the DP's multi-step stages step off-grid states, where
// no prepared table applies (issue 15: 19 ns per state and step through solve()).
struct ManyArgs {
  const double *ocv, *r;  // dense tables (kDense entries): OCV and the resistance for this sign of power
  double ns, scale_r, pw, dt, as_per_pct, i_rated, v_lim, soc_lim, soc_min, soc_max;  // *_lim: this sign of power's
};
// The OCV and the resistance at x from the dense tables (linear between entries), as solve() has
// them. Inlined into each clone's loop, which it must not stop from vectorising.
__attribute__((always_inline)) inline void look_up(const ManyArgs& a, double x, double& voc, double& r) {
  double f = x / 100.0;
  f = f < 0.0 ? 0.0 : (1.0 < f ? 1.0 : f);
  f = f == f ? f : 0.0;  // NaN: any finite entry; the caller replaces the result
  const double sd = f * static_cast<double>(kDenseTables - 1);
  std::int32_t i = static_cast<std::int32_t>(sd);
  i = i > static_cast<std::int32_t>(kDenseTables - 2) ? static_cast<std::int32_t>(kDenseTables - 2) : i;
  const double w = sd - static_cast<double>(i);
  voc = a.ns * (a.ocv[i] + w * (a.ocv[i + 1] - a.ocv[i]));
  r = a.scale_r * (a.r[i] + w * (a.r[i + 1] - a.r[i]));
}
HEVSIM_CLONES void predict_discharge(const ManyArgs& a, std::size_t n, const double* __restrict soc,
                                     double* __restrict out) {
  const double pw = a.pw, dt = a.dt;
  for (std::size_t j = 0; j < n; ++j) {
    const double x = soc[j];
    double voc, r;
    look_up(a, x, voc, r);
    const double e = voc - 0.0;
    const double disc = e * e - 4.0 * r * pw;
    const double sq = std::sqrt(disc >= 0 ? disc : 0.0), den = e + sq;
    const double q = 2.0 * pw / den, half = e / (2.0 * r);  // both computed, one selected: no branch
    const double peak = e > 0 ? half : 0.0;
    double cur = ((disc >= 0) & (den > 0)) ? q : peak;
    double imax = a.i_rated;
    double t = (e - a.v_lim) / r;
    t = 0.0 < t ? t : 0.0;
    imax = t < imax ? t : imax;
    imax = peak < imax ? peak : imax;
    double room = x - a.soc_lim;
    room = (0.0 < room ? room : 0.0) * a.as_per_pct;
    const double rl = room / (voc * dt);
    imax = ((voc > 0) & (rl < imax)) ? rl : imax;
    cur = imax < cur ? imax : cur;
    const double o = x - voc * cur * dt / a.as_per_pct;
    const double lo = a.soc_lim < x ? a.soc_lim : x, hi = x < a.soc_max ? a.soc_max : x;
    const double c = o < lo ? lo : (hi < o ? hi : o);
    out[j] = x == x ? c : x;
  }
}
HEVSIM_CLONES void predict_charge(const ManyArgs& a, std::size_t n, const double* __restrict soc,
                                  double* __restrict out) {
  const double pw = a.pw, dt = a.dt;
  for (std::size_t j = 0; j < n; ++j) {
    const double x = soc[j];
    double voc, r;
    look_up(a, x, voc, r);
    const double e = voc - 0.0;
    const double disc = e * e - 4.0 * r * pw;
    // Charging (pw < 0) with e > 0 and r > 0 (OCV and resistance are checked > 0 on loading)
    // gives disc > e^2 and den > 0, so solve()'s peak-power branch never applies: the same result
    // without its division.
    const double sq = std::sqrt(disc >= 0 ? disc : 0.0), den = e + sq;
    double cur = 2.0 * pw / den;
    double imax = a.i_rated;
    double t = (a.v_lim - e) / r;
    t = 0.0 < t ? t : 0.0;
    imax = t < imax ? t : imax;
    double room = a.soc_lim - x;
    room = (0.0 < room ? room : 0.0) * a.as_per_pct;
    const double rl = room / (voc * dt);
    imax = ((voc > 0) & (rl < imax)) ? rl : imax;
    const double neg = -imax;
    cur = cur < neg ? neg : cur;
    const double o = x - voc * cur * dt / a.as_per_pct;
    const double lo = a.soc_min < x ? a.soc_min : x, hi = x < a.soc_lim ? a.soc_lim : x;
    const double c = o < lo ? lo : (hi < o ? hi : o);
    out[j] = x == x ? c : x;
  }
}

// The same two loops written out for AVX-512, for one reason: the table look-up. Neighbouring
// states of a DP tile fall in the same or the next cell of the dense tables (ten states per cell
// at a 0.001 % grid), so eight states' entries come from one load of eight consecutive entries and
// a permute, instead of the 32 scalar loads GCC 12 emits for the loop above (issue 15); other
// inputs take a gather. Every arithmetic operation is the loop's own, in its order, so the result
// is the same bit for bit (tested against predict(), with the compiler's loops forced by
// HEVSIM_BATTERY_KERNEL=generic).
#ifdef HEVSIM_BATTERY_AVX512
namespace avx512 {
#define HEVSIM_AVX512_FN __attribute__((target("avx512f,avx2"), always_inline)) inline
using V = __m512d;
using M = __mmask8;
HEVSIM_AVX512_FN V set(double x) { return _mm512_set1_pd(x); }
HEVSIM_AVX512_FN V sel(M m, V yes, V no) { return _mm512_mask_blend_pd(m, no, yes); }  // m ? yes : no
HEVSIM_AVX512_FN M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
HEVSIM_AVX512_FN M ge(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
HEVSIM_AVX512_FN M eq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
// t[i] and t[i + 1] for the eight lanes of i.
HEVSIM_AVX512_FN void pair(const double* t, __m256i i, std::int32_t i0, bool near, V& lo, V& hi) {
  if (near) {
    const __m512i d = _mm512_cvtepi32_epi64(_mm256_sub_epi32(i, _mm256_set1_epi32(i0)));
    const V row = _mm512_loadu_pd(t + i0);
    lo = _mm512_permutexvar_pd(d, row);
    hi = _mm512_permutexvar_pd(_mm512_add_epi64(d, _mm512_set1_epi64(1)), row);
  } else {
    lo = _mm512_i32gather_pd(i, t, 8);
    hi = _mm512_i32gather_pd(i, t + 1, 8);
  }
}
// look_up() for eight states.
HEVSIM_AVX512_FN void look_up8(const ManyArgs& a, V x, V& voc, V& r) {
  const V zero = _mm512_setzero_pd(), one = set(1.0);
  V f = _mm512_div_pd(x, set(100.0));
  f = sel(lt(f, zero), zero, sel(lt(one, f), one, f));
  f = _mm512_maskz_mov_pd(eq(f, f), f);
  const V sd = _mm512_mul_pd(f, set(static_cast<double>(kDenseTables - 1)));
  __m256i i = _mm512_cvttpd_epi32(sd);
  i = _mm256_min_epi32(i, _mm256_set1_epi32(static_cast<std::int32_t>(kDenseTables - 2)));
  const V w = _mm512_sub_pd(sd, _mm512_cvtepi32_pd(i));
  // Near: every lane's cell within i0 .. i0 + 6 of lane 0's, and i0 + 7 still in the table.
  const std::int32_t i0 = _mm_cvtsi128_si32(_mm256_castsi256_si128(i));
  const __m256i d = _mm256_sub_epi32(i, _mm256_set1_epi32(i0));
  const bool near = i0 <= static_cast<std::int32_t>(kDenseTables - 8) &&
                    _mm256_movemask_epi8(_mm256_cmpeq_epi32(_mm256_min_epu32(d, _mm256_set1_epi32(6)), d)) == -1;
  V o0, o1, r0, r1;
  pair(a.ocv, i, i0, near, o0, o1);
  pair(a.r, i, i0, near, r0, r1);
  voc = _mm512_mul_pd(set(a.ns), _mm512_add_pd(o0, _mm512_mul_pd(w, _mm512_sub_pd(o1, o0))));
  r = _mm512_mul_pd(set(a.scale_r), _mm512_add_pd(r0, _mm512_mul_pd(w, _mm512_sub_pd(r1, r0))));
}
// Why two passes over blocks of states (the look-up, then the rest): in one pass each iteration
// chains a division, the look-up, a square root and up to four more divisions, and perf put the
// time on the instructions waiting for them; split, the look-up's loads run ahead (measured in
// bench_dp battery, tile 0.001 % apart: 2.5 -> 2.1 ns per state and step).
constexpr std::size_t kBlock = 256;
// The last states (fewer than eight) through the compiler's loop, which takes separate arrays.
inline void tail(void (*f)(const ManyArgs&, std::size_t, const double* __restrict, double* __restrict),
                 const ManyArgs& a, std::size_t n, const double* soc, double* out) {
  double in[8], res[8];
  std::copy(soc, soc + n, in);
  f(a, n, in, res);
  std::copy(res, res + n, out);
}
__attribute__((target("avx512f,avx2"))) void look_up_block(const ManyArgs& a, std::size_t c, const double* soc,
                                                           double* voc_b, double* r_b) {
  for (std::size_t k = 0; k < c; k += 8) {
    V voc, r;
    look_up8(a, _mm512_loadu_pd(soc + k), voc, r);
    _mm512_store_pd(voc_b + k, voc);
    _mm512_store_pd(r_b + k, r);
  }
}
// The SOC after the step from x (voc, r at x) with current cur, clamped as solve() clamps it to
// [min(x, lo), max(x, hi)]; a NaN state stays NaN.
struct Common {
  V zero, pw, dt, aspp, i_rated, v_lim, soc_lim, two_pw, four, i_margin;
  explicit HEVSIM_AVX512_FN Common(const ManyArgs& a)
      : zero(_mm512_setzero_pd()),
        pw(set(a.pw)),
        dt(set(a.dt)),
        aspp(set(a.as_per_pct)),
        i_rated(set(a.i_rated)),
        v_lim(set(a.v_lim)),
        soc_lim(set(a.soc_lim)),
        two_pw(set(2.0 * a.pw)),
        four(set(4.0)),
        i_margin(set(a.i_rated * (1.0 + 1e-9))) {}
  HEVSIM_AVX512_FN V disc(V e, V r) const {
    return _mm512_sub_pd(_mm512_mul_pd(e, e), _mm512_mul_pd(_mm512_mul_pd(four, r), pw));
  }
  HEVSIM_AVX512_FN V room(V from, V to) const {  // max(0, to - from) x as_per_pct
    const V d = _mm512_sub_pd(to, from);
    return _mm512_mul_pd(sel(lt(zero, d), d, zero), aspp);
  }
  HEVSIM_AVX512_FN V finish(V x, V voc, V cur, V lo, V hi) const {
    const V o = _mm512_sub_pd(x, _mm512_div_pd(_mm512_mul_pd(_mm512_mul_pd(voc, cur), dt), aspp));
    const V l = sel(lt(lo, x), lo, x), h = sel(lt(x, hi), hi, x);
    return sel(eq(x, x), sel(lt(o, l), l, sel(lt(h, o), h, o)), x);
  }
};
struct Discharge : Common {
  V two, soc_max;
  explicit HEVSIM_AVX512_FN Discharge(const ManyArgs& a) : Common(a), two(set(2.0)), soc_max(set(a.soc_max)) {}
  HEVSIM_AVX512_FN V operator()(V x, V voc, V r) const {
    const V e = voc;  // voc - 0.0: the same bits
    const V disc = Common::disc(e, r);
    const M dok = ge(disc, zero);
    const V sq = _mm512_sqrt_pd(_mm512_maskz_mov_pd(dok, disc)), den = _mm512_add_pd(e, sq);
    const V q = _mm512_div_pd(two_pw, den);
    const V room = Common::room(soc_lim, x);
    const V two_r = _mm512_mul_pd(two, r), e_lim = _mm512_sub_pd(e, v_lim), vdt = _mm512_mul_pd(voc, dt);
    // Where the rated current is certainly the lowest limit (the voltage-limit current, the peak-
    // power current and the SOC-room current each above it, by products with a margin of 1e-9
    // that no rounding can cross) and the root is regular, imax is i_rated and the three
    // divisions would not be selected: skipped, for all eight lanes or none.
    const M plain =
        static_cast<M>(dok & lt(zero, den) & lt(_mm512_mul_pd(i_margin, r), e_lim) &
                       lt(_mm512_mul_pd(i_margin, two_r), e) & lt(zero, voc) & lt(_mm512_mul_pd(i_margin, vdt), room));
    V cur;
    if (plain == 0xFF) {
      cur = sel(lt(i_rated, q), i_rated, q);
    } else {
      const V peak = _mm512_maskz_mov_pd(lt(zero, e), _mm512_div_pd(e, two_r));
      cur = sel(static_cast<M>(dok & lt(zero, den)), q, peak);
      V t = _mm512_div_pd(e_lim, r);
      t = sel(lt(zero, t), t, zero);
      V imax = sel(lt(t, i_rated), t, i_rated);
      imax = sel(lt(peak, imax), peak, imax);
      const V rl = _mm512_div_pd(room, vdt);
      imax = sel(static_cast<M>(lt(zero, voc) & lt(rl, imax)), rl, imax);
      cur = sel(lt(imax, cur), imax, cur);
    }
    return finish(x, voc, cur, soc_lim, soc_max);
  }
};
struct Charge : Common {
  V soc_min;
  explicit HEVSIM_AVX512_FN Charge(const ManyArgs& a) : Common(a), soc_min(set(a.soc_min)) {}
  HEVSIM_AVX512_FN V operator()(V x, V voc, V r) const {
    const V e = voc;
    const V disc = Common::disc(e, r);
    const V sq = _mm512_sqrt_pd(_mm512_maskz_mov_pd(ge(disc, zero), disc)), den = _mm512_add_pd(e, sq);
    V cur = _mm512_div_pd(two_pw, den);
    const V room = Common::room(x, soc_lim);
    const V lim_e = _mm512_sub_pd(v_lim, e), vdt = _mm512_mul_pd(voc, dt);
    // As in discharge: the voltage-limit and SOC-room currents certainly above the rated one.
    const M plain =
        static_cast<M>(lt(_mm512_mul_pd(i_margin, r), lim_e) & lt(zero, voc) & lt(_mm512_mul_pd(i_margin, vdt), room));
    V imax = i_rated;
    if (plain != 0xFF) {
      V t = _mm512_div_pd(lim_e, r);
      t = sel(lt(zero, t), t, zero);
      imax = sel(lt(t, i_rated), t, i_rated);
      const V rl = _mm512_div_pd(room, vdt);
      imax = sel(static_cast<M>(lt(zero, voc) & lt(rl, imax)), rl, imax);
    }
    const V neg =
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(imax), _mm512_set1_epi64(INT64_MIN)));  // -imax
    cur = sel(lt(cur, neg), neg, cur);
    return finish(x, voc, cur, soc_min, soc_lim);
  }
};
// In place (out == soc) or between separate arrays: each block's states are read before any of
// its results is written.
template <class Step>
__attribute__((target("avx512f,avx2"))) void in_blocks(const ManyArgs& a, std::size_t n, const double* soc, double* out,
                                                       void (*scalar)(const ManyArgs&, std::size_t,
                                                                      const double* __restrict, double* __restrict)) {
  const Step step(a);
  alignas(64) double voc_b[kBlock], r_b[kBlock];
  std::size_t j = 0;
  for (std::size_t c; (c = std::min(kBlock, (n - j) / 8 * 8)) > 0; j += c) {
    look_up_block(a, c, soc + j, voc_b, r_b);
    for (std::size_t k = 0; k < c; k += 8)
      _mm512_storeu_pd(out + j + k,
                       step(_mm512_loadu_pd(soc + j + k), _mm512_load_pd(voc_b + k), _mm512_load_pd(r_b + k)));
  }
  if (j < n) tail(scalar, a, n - j, soc + j, out + j);
}
void predict_discharge(const ManyArgs& a, std::size_t n, const double* soc, double* out) {
  in_blocks<Discharge>(a, n, soc, out, ::predict_discharge);
}
void predict_charge(const ManyArgs& a, std::size_t n, const double* soc, double* out) {
  in_blocks<Charge>(a, n, soc, out, ::predict_charge);
}
#undef HEVSIM_AVX512_FN
}  // namespace avx512
#endif

void EquivalentCircuit::predict_many(const double* soc, std::size_t n, double power_kw, double dt_s,
                                     double* out) const {
  if (!dense_ || !(dt_s > 0)) {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = soc[i] == soc[i] ? solve(soc[i], 0.0, power_kw, dt_s).soc_next : soc[i];
    return;
  }
  if (!std::isfinite(power_kw)) power_kw = 0;  // as solve()
  const bool discharge = power_kw >= 0;
  ManyArgs a;
  a.ocv = ocv_d_.data();
  a.r = discharge ? rd_d_.data() : rc_d_.data();
  a.ns = ns_;
  a.scale_r = scale_r_;
  a.pw = power_kw * 1000.0;
  a.dt = dt_s;
  a.as_per_pct = 3.6e6 * cap_kwh_ / 100.0;
  a.i_rated = discharge ? p_.max_discharge_current_a : p_.max_charge_current_a;
  a.v_lim = ns_ * (discharge ? p_.cell_v_min : p_.cell_v_max);
  a.soc_lim = discharge ? p_.soc_min_pct : p_.soc_max_pct;
  a.soc_min = p_.soc_min_pct;
  a.soc_max = p_.soc_max_pct;
  const bool overlap = out < soc + n && soc < out + n;
#ifdef HEVSIM_BATTERY_AVX512
  if (avx512_ && (out == soc || !overlap))
    return (discharge ? avx512::predict_discharge : avx512::predict_charge)(a, n, soc, out);
#endif
  auto run = discharge ? predict_discharge : predict_charge;
  // Why the buffer: the DP steps its states in place (soc == out); the compiler's loop is written
  // for separate arrays (__restrict) so that it vectorises without run-time overlap checks.
  if (!overlap) return run(a, n, soc, out);
  double buf[256];
  for (std::size_t f = 0; f < n; f += 256) {
    const std::size_t c = std::min<std::size_t>(256, n - f);
    run(a, c, soc + f, buf);
    std::copy(buf, buf + c, out + f);
  }
}

class RintBattery final : public EquivalentCircuit {
 public:
  struct Params : PackParams {};
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    declare_pack(s);
    return s;
  }
  RintBattery(const Params& p, hevsim::Context& ctx) : EquivalentCircuit(p, 0.0, 0.0, ctx.time_step_s(), "battery") {}
};

class TheveninBattery final : public EquivalentCircuit {
 public:
  struct Params : PackParams {
    double r1_ohm = 0, c1_f = 0, tau_s = 0;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    declare_pack(s);
    s.number("r1_ohm", &Params::r1_ohm, "ohm",
             "Cell RC-pair resistance R1 (pack: Ns/Np R1); 0 reduces to battery.rint.")
        .ge(0)
        .le(10);
    s.number("c1_f", &Params::c1_f, "F", "Cell RC-pair capacitance C1 (pack: Np/Ns C1); give c1_f or tau_s.")
        .def(0.0)
        .ge(0)
        .le(1e7)
        .reason("0 = not given: tau_s is used instead.");
    s.number("tau_s", &Params::tau_s, "s", "RC time constant R1 C1 (the same for cell and pack); give c1_f or tau_s.")
        .def(0.0)
        .ge(0)
        .le(1e6)
        .reason("0 = not given: c1_f is used instead.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (p.r1_ohm > 0 && (p.c1_f > 0) == (p.tau_s > 0))
        out.error("tau_s", "give exactly one of c1_f and tau_s (> 0) when r1_ohm > 0 (got c1_f " +
                               format_number(p.c1_f) + ", tau_s " + format_number(p.tau_s) + ")");
    });
    return s;
  }
  TheveninBattery(const Params& p, hevsim::Context& ctx)
      : EquivalentCircuit(p, p.r1_ohm, p.tau_s > 0 ? p.tau_s : p.r1_ohm * p.c1_f, ctx.time_step_s(), "battery") {}
};

// battery.table: a pack from pack-level tables over SOC (OCV, discharge and charge resistance),
// charge counted (parallel_hev_example/MODEL.md):
//   I_t = (V - sqrt(V^2 - 4 R P')) / (2 R) = 2 P' / (V + sqrt(V^2 - 4 R P')),  P' = 1000 P (+ discharge)
//   I = c I_t, c = coulombic_efficiency_discharge when P > 0, coulombic_efficiency_charge else
//   SOC(k+1) = SOC(k) - I dt / (3600 Q) * 100 %
// The table may describe one module of modules_series in series (pack V and R = N x the table's).
// Limits: I <= max_discharge_current_a, -I <= max_charge_current_a, P <= V^2 / (4 R) (the peak
// power point), the terminal voltage V - R I_t within min_voltage_v .. max_voltage_v when set
// (I_t <= (V - V_min) / R, -I_t <= (V_max - V) / R), and the SOC window; a request beyond them is delivered up to the
// limit and the rest reported as unmet (planners that treat it as infeasible see it through BatteryStep::unmet_kw).
// Energy: the chemical power is V I; the loss V I - P = R I_t^2 + (c - 1) V I_t (resistive plus
// coulombic), >= 0 in both directions. Tables are linear in SOC, extrapolated beyond their ends.
class TableBattery final : public hevsim::Battery {
 public:
  struct Params {
    std::string file, soc_column, ocv_column, r_discharge_column, r_charge_column;
    double capacity_ah, capacity_kwh, initial_soc_pct, coulombic_efficiency_charge, coulombic_efficiency_discharge,
        max_discharge_current_a, max_charge_current_a, soc_min_pct, soc_max_pct, min_voltage_v, max_voltage_v;
    int modules_series;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("file", &Params::file,
           "Pack table CSV over SOC (fraction 0..1): OCV [V], discharge and charge resistance [ohm].");
    s.string("soc_column", &Params::soc_column, "SOC column (fraction).").def("soc");
    s.string("ocv_column", &Params::ocv_column, "Open-circuit voltage column [V].").def("ocv_v");
    s.string("r_discharge_column", &Params::r_discharge_column, "Discharge resistance column [ohm].")
        .def("r_discharge_ohm");
    s.string("r_charge_column", &Params::r_charge_column, "Charge resistance column [ohm].").def("r_charge_ohm");
    s.integer("modules_series", &Params::modules_series, "",
              "The table is one module of this many in series: the pack's OCV and resistances are N x the table's.")
        .def(1)
        .ge(1)
        .le(1000)
        .reason("parallel_hev_example/MODEL.md tabulates the pack itself (1).");
    s.number("capacity_ah", &Params::capacity_ah, "Ah", "Charge capacity Q.").gt(0).le(1e5);
    s.number("capacity_kwh", &Params::capacity_kwh, "kWh", "Energy capacity for reports; 0 = Q x OCV at 50 % SOC.")
        .def(0.0)
        .ge(0)
        .le(1e4)
        .reason("A charge-counted pack's energy is not a table entry; Q times the mid-SOC OCV is its nominal energy.");
    s.number("initial_soc_pct", &Params::initial_soc_pct, "%", "SOC at the start of the run.").ge(0).le(100);
    s.number("coulombic_efficiency_charge", &Params::coulombic_efficiency_charge, "",
             "Share of the charging current stored.")
        .def(0.9)
        .gt(0)
        .le(1)
        .reason("MODEL.md: c = 0.9 when charging.");
    s.number("coulombic_efficiency_discharge", &Params::coulombic_efficiency_discharge, "",
             "Factor on the discharging current.")
        .def(1.0)
        .ge(1)
        .le(2)
        .reason("MODEL.md: c = 1 when discharging.");
    s.number("max_discharge_current_a", &Params::max_discharge_current_a, "A", "Discharge current limit on I (> 0).")
        .def(100.0)
        .gt(0)
        .le(1e5)
        .reason("MODEL.md: I > 100 A is infeasible.");
    s.number("max_charge_current_a", &Params::max_charge_current_a, "A", "Charge current limit on -I (> 0).")
        .def(125.0)
        .gt(0)
        .le(1e5)
        .reason("MODEL.md: -I > 125 A is infeasible.");
    s.number("min_voltage_v", &Params::min_voltage_v, "V", "Lowest pack terminal voltage while discharging; 0 = none.")
        .def(0.0)
        .ge(0)
        .le(1e5)
        .reason("parallel_hev_example/MODEL.md limits the current and the peak power only.");
    s.number("max_voltage_v", &Params::max_voltage_v, "V", "Highest pack terminal voltage while charging; 0 = none.")
        .def(0.0)
        .ge(0)
        .le(1e5)
        .reason("parallel_hev_example/MODEL.md limits the current only.");
    s.number("soc_min_pct", &Params::soc_min_pct, "%", "Physical SOC floor.")
        .def(0.0)
        .ge(0)
        .le(100)
        .reason("The table's range.");
    s.number("soc_max_pct", &Params::soc_max_pct, "%", "Physical SOC ceiling.")
        .def(100.0)
        .ge(0)
        .le(100)
        .reason("The table's range.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_min_pct < p.soc_max_pct))
        out.error("soc_min_pct", "must be below soc_max_pct = " + format_number(p.soc_max_pct) + " (got " +
                                     format_number(p.soc_min_pct) + ")");
      else if (p.initial_soc_pct < p.soc_min_pct || p.initial_soc_pct > p.soc_max_pct)
        out.error("initial_soc_pct",
                  "must lie within soc_min_pct .. soc_max_pct (got " + format_number(p.initial_soc_pct) + ")");
      if (p.max_voltage_v > 0 && !(p.min_voltage_v < p.max_voltage_v))
        out.error("min_voltage_v", "must be below max_voltage_v = " + format_number(p.max_voltage_v) + " (got " +
                                       format_number(p.min_voltage_v) + ")");
    });
    return s;
  }

  TableBattery(const Params& p, hevsim::Context& ctx) : p_(p), dt_(ctx.time_step_s()) {
    const hevsim::CsvTable t = hevsim::read_csv_table(p.file, Mark{p.file, 0, 0}, "file");
    auto col = [&](const std::string& name, const char* key) -> const std::vector<double>& {
      const int i = t.index(name);
      if (i < 0) throw ConfigError(Mark{p.file, 1, 1}, key, "no column '" + name + "' in the header");
      return t.columns[static_cast<std::size_t>(i)];
    };
    soc_ = col(p.soc_column, "soc_column");
    ocv_ = col(p.ocv_column, "ocv_column");
    rd_ = col(p.r_discharge_column, "r_discharge_column");
    rc_ = col(p.r_charge_column, "r_charge_column");
    if (soc_.size() < 2) throw ConfigError(Mark{p.file, 1, 1}, "file", "needs at least two rows");
    for (std::size_t r = 0; r < soc_.size(); ++r) {
      const Mark m{p.file, t.lines[r], 1};
      if (r > 0 && !(soc_[r] > soc_[r - 1]))
        throw ConfigError(m, "soc_column", "SOC must be strictly increasing (got " + format_number(soc_[r]) + ")");
      if (!(ocv_[r] > 0)) throw ConfigError(m, "ocv_column", "OCV must be > 0 V (got " + format_number(ocv_[r]) + ")");
      if (!(rd_[r] > 0) || !(rc_[r] > 0)) throw ConfigError(m, "r_discharge_column", "resistances must be > 0 ohm");
    }
    const double n = p.modules_series;
    for (auto* col : {&ocv_, &rd_, &rc_})
      for (double& x : *col) x *= n;
    cap_kwh_ = p.capacity_kwh > 0 ? p.capacity_kwh : p.capacity_ah * table(ocv_, 0.5) / 1000.0;
    reset();
  }

  void reset() override { soc_now_ = p_.initial_soc_pct; }
  void reset_to(double soc_pct) override {
    check_start(soc_pct, p_.soc_min_pct, p_.soc_max_pct);
    soc_now_ = soc_pct;
  }
  double soc_pct() const override { return soc_now_; }
  double capacity_kwh() const override { return cap_kwh_; }
  double voc_v() const override { return table(ocv_, soc_now_ / 100.0); }
  double max_discharge_kw() const override { return std::max(0.0, solve(soc_now_, 1e18, dt_).power_kw); }
  double max_charge_kw() const override { return std::max(0.0, -solve(soc_now_, -1e18, dt_).power_kw); }
  hevsim::BatteryStep step(double power_kw, double dt_s) override {
    const hevsim::BatteryStep b = solve(soc_now_, power_kw, dt_s);
    soc_now_ = b.soc_pct;
    return b;
  }
  hevsim::BatteryStep predict_step(double soc_pct, double power_kw, double dt_s) const override {
    return solve(soc_pct, power_kw, dt_s);
  }

  hevsim::BatteryStep solve(double soc, double power_kw, double dt) const {
    hevsim::BatteryStep b;
    if (!std::isfinite(power_kw)) power_kw = 0;
    const double f = soc / 100.0;
    const double v = table(ocv_, f);
    const bool dis = power_kw > 0;
    const double r = table(dis ? rd_ : rc_, f);
    const double c = dis ? p_.coulombic_efficiency_discharge : p_.coulombic_efficiency_charge;
    const double pw = power_kw * 1000.0;
    const double disc = v * v - 4.0 * r * pw;
    double it = disc >= 0 ? 2.0 * pw / (v + std::sqrt(disc)) : v / (2.0 * r);  // beyond peak power: its current
    const double q_as = p_.capacity_ah * 3600.0;                               // A s per 100 % SOC
    if (dis) {
      double imax = std::min(p_.max_discharge_current_a / c, voltage_limit(v, r, true));
      if (dt > 0) imax = std::min(imax, std::max(0.0, soc - p_.soc_min_pct) / 100.0 * q_as / (c * dt));
      it = std::min(it, imax);
    } else {
      double imax = std::min(p_.max_charge_current_a / c, voltage_limit(v, r, false));
      if (dt > 0) imax = std::min(imax, std::max(0.0, p_.soc_max_pct - soc) / 100.0 * q_as / (c * dt));
      it = std::max(it, -imax);
    }
    const double i = c * it;
    b.current_a = it;
    b.voc_v = v;
    b.voltage_v = v - r * it;
    b.power_kw = (v * it - r * it * it) / 1000.0;
    b.unmet_kw = power_kw - b.power_kw;
    if (std::fabs(b.unmet_kw) < 1e-12 * std::max(1.0, std::fabs(power_kw))) b.unmet_kw = 0;
    b.loss_kw = v * i / 1000.0 - b.power_kw;
    // Why the clamp: the SOC room's current, multiplied back, can land a rounding error past the bound.
    b.soc_pct = std::clamp(soc - i * dt / q_as * 100.0, std::min(soc, p_.soc_min_pct), std::max(soc, p_.soc_max_pct));
    return b;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["capacity_ah"] = p_.capacity_ah;
    return j;
  }

  std::unique_ptr<hevsim::BatteryStepTable> prepare_states(const double* soc, std::size_t n) const override;

  /// The largest terminal current magnitude (>= 0) the voltage limit allows at OCV v and
  /// resistance r, discharging or charging; +inf without a limit.
  double voltage_limit(double v, double r, bool discharge) const {
    if (discharge) return p_.min_voltage_v > 0 ? std::max(0.0, (v - p_.min_voltage_v) / r) : kInfinity;
    return p_.max_voltage_v > 0 ? std::max(0.0, (p_.max_voltage_v - v) / r) : kInfinity;
  }
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  /// The table look-ups of one state, for prepared steps.
  void state(double soc, double& v, double& rd, double& rc) const {
    const double f = soc / 100.0;
    v = table(ocv_, f);
    rd = table(rd_, f);
    rc = table(rc_, f);
  }
  const Params& params() const { return p_; }

 private:
  double table(const std::vector<double>& y, double f) const {
    const std::size_t i = hevsim::find_interval(soc_, f);
    return y[i] + (f - soc_[i]) / (soc_[i + 1] - soc_[i]) * (y[i + 1] - y[i]);
  }
  Params p_;
  double dt_;
  std::vector<double> soc_, ocv_, rd_, rc_;
  double cap_kwh_ = 0, soc_now_ = 0;
};

// battery.table's states prepared once: OCV, 4 R and the SOC room per state; each step is solve()
// without the look-ups, equal to it to round-off (products by 1/(c dt) and c dt / Q in place of the
// divisions). Branch-free loops with AVX2 / AVX-512 clones, as the equivalent-circuit table above.
HEVSIM_CLONES void table_step(std::size_t n, double pw, double c_dt_per_q, double inv_dt_c, double sign,
                              const double* __restrict soc, const double* __restrict v, const double* __restrict r4,
                              const double* __restrict room, const double* __restrict ilim, double* __restrict out,
                              double* __restrict delivered_w) {
  const double two_pw = 2.0 * pw;
  for (std::size_t i = 0; i < n; ++i) {
    const double disc = v[i] * v[i] - r4[i] * pw;
    const double root = std::sqrt(disc > 0.0 ? disc : 0.0);
    double it = disc >= 0.0 ? two_pw / (v[i] + root) : v[i] / (0.5 * r4[i]);
    // sign +1 discharge: it <= lim; -1 charge: it >= -lim.
    const double rl = room[i] * inv_dt_c;
    const double lim = rl < ilim[i] ? rl : ilim[i];
    const double lims = sign * lim;
    it = sign > 0 ? (lims < it ? lims : it) : (it < lims ? lims : it);
    out[i] = soc[i] - it * c_dt_per_q;
    delivered_w[i] = v[i] * it - 0.25 * r4[i] * it * it;
  }
}

class TablePrepared final : public hevsim::BatteryStepTable {
 public:
  TablePrepared(const TableBattery& b, const double* soc, std::size_t n)
      : b_(b), soc_(soc, soc + n), v_(n), r4d_(n), r4c_(n), room_d_(n), room_c_(n), ilim_d_(n), ilim_c_(n) {
    const auto& p = b.params();
    const double q_as = p.capacity_ah * 3600.0;
    for (std::size_t i = 0; i < n; ++i) {
      double v = 0, rd = 1, rc = 1;
      if (soc[i] == soc[i]) b.state(soc[i], v, rd, rc);
      v_[i] = v;
      r4d_[i] = 4.0 * rd;
      r4c_[i] = 4.0 * rc;
      room_d_[i] = std::max(0.0, soc[i] - p.soc_min_pct) / 100.0 * q_as;
      room_c_[i] = std::max(0.0, p.soc_max_pct - soc[i]) / 100.0 * q_as;
      // The current limit and the voltage limit of this state, in the terms of solve().
      ilim_d_[i] = std::min(p.max_discharge_current_a / p.coulombic_efficiency_discharge, b.voltage_limit(v, rd, true));
      ilim_c_[i] = std::min(p.max_charge_current_a / p.coulombic_efficiency_charge, b.voltage_limit(v, rc, false));
    }
  }
  std::size_t size() const override { return soc_.size(); }
  void step(double power_kw, double dt, std::size_t first, std::size_t count, double* out) const override {
    run(power_kw, dt, first, count, out, nullptr);
  }
  void step(double power_kw, double dt, std::size_t first, std::size_t count, double* out,
            double* unmet) const override {
    run(power_kw, dt, first, count, out, unmet);
  }

 private:
  void run(double power_kw, double dt, std::size_t first, std::size_t count, double* out, double* unmet) const {
    const auto& p = b_.params();
    if (!std::isfinite(power_kw)) power_kw = 0;
    const bool dis = power_kw > 0;
    const double c = dis ? p.coulombic_efficiency_discharge : p.coulombic_efficiency_charge;
    const double q_as = p.capacity_ah * 3600.0;
    thread_local std::vector<double> delivered;
    delivered.resize(count);
    const std::size_t f = first;
    table_step(count, power_kw * 1000.0, c * dt / q_as * 100.0, dt > 0 ? 1.0 / (c * dt) : 1e300, dis ? 1.0 : -1.0,
               &soc_[f], &v_[f], dis ? &r4d_[f] : &r4c_[f], dis ? &room_d_[f] : &room_c_[f],
               dis ? &ilim_d_[f] : &ilim_c_[f], out, delivered.data());
    if (!unmet) return;
    for (std::size_t j = 0; j < count; ++j) {
      double u = power_kw - delivered[j] / 1000.0;
      if (std::fabs(u) < 1e-12 * std::max(1.0, std::fabs(power_kw)) || !(soc_[f + j] == soc_[f + j])) u = 0;
      unmet[j] = u;
    }
  }
  const TableBattery& b_;
  std::vector<double> soc_, v_, r4d_, r4c_, room_d_, room_c_, ilim_d_, ilim_c_;
};

std::unique_ptr<hevsim::BatteryStepTable> TableBattery::prepare_states(const double* soc, std::size_t n) const {
  return std::make_unique<TablePrepared>(*this, soc, n);
}

}  // namespace

HEVSIM_PLUGIN(hevsim::Battery, RintBattery, "battery.rint",
              "Internal-resistance pack, eq. (7)-(8): OCV(SOC) + R(SOC, T), current/voltage/SOC limits")
HEVSIM_PLUGIN(hevsim::Battery, TheveninBattery, "battery.thevenin",
              "Thevenin pack: eq. (7)-(8) with one RC pair (R1, C1 or tau)")
HEVSIM_PLUGIN(hevsim::Battery, TableBattery, "battery.table",
              "Pack tables over SOC (OCV, charge/discharge resistance), charge counted with coulombic efficiency")
