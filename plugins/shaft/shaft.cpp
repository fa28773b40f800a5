// Shaft-level components for parallel and conventional powertrains (plugins/components):
//
// engine.curves: a combustion engine from speed curves (a CSV: speed, maximum torque, drag torque
// and, for fuel_model efficiency_curve, efficiency) or a BSFC map over speed x torque.
//   fuel power  P_f = T w / eta(w)                        (efficiency_curve; eta linear in speed, extrapolated)
//               P_f = BSFC(n, T) [g/kWh] * T w * LHV / 3.6e6   (bsfc_map; n in the map's speed unit)
//   maximum torque linear in speed (extrapolated beyond the table), drag torque linear in speed
//   (held at the table ends); no brake torque below idle speed; no fuel for T <= 0 (fuel cut).
// machine.map: an electric machine from an efficiency map over speed x |torque| (both quadrants;
// or over signed speed and torque, map_torque: signed) and a maximum-torque curve (linear in
// speed, held at the table ends; read at the signed speed when the table covers negative speeds),
// optionally a generating limit of its own (generating_torque_column):
//   P_el = T w / eta when motoring (T w >= 0), T w eta when generating; at w = 0 or T = 0 no
//   power flows (MODEL.md: eta = 1 there); outside the map or beyond the torque curve the point is
//   infeasible. The map's speeds are the machine's speed range (min_speed_rad_s / max_speed_rad_s).
// The figures and rules of the shipped parallel example: data/components/parallel_hev_example/MODEL.md.
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>

namespace {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;

constexpr double kRpmPerRadS = 30.0 / M_PI;

/// Piecewise-linear through (x, y); beyond the ends extrapolated along the end segments, or held.
double linear(const std::vector<double>& x, const std::vector<double>& y, double xq, bool extrapolate) {
  if (!extrapolate) return hevsim::interp1(x, y, xq);
  const std::size_t i = hevsim::find_interval(x, xq);
  return y[i] + (xq - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
}

/// A column of a curves table by name, with an error naming the columns there are.
const std::vector<double>& column(const hevsim::CsvTable& t, const std::string& name, const std::string& key) {
  const int i = t.index(name);
  if (i < 0) {
    std::string have;
    for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + h;
    throw ConfigError(Mark{t.file, 1, 1}, key, "no column '" + name + "' in the header (got " + have + ")");
  }
  return t.columns[static_cast<std::size_t>(i)];
}

/// Speeds strictly increasing, at least two rows.
void check_axis(const hevsim::CsvTable& t, const std::vector<double>& s, const std::string& key) {
  if (s.size() < 2)
    throw ConfigError(Mark{t.file, 1, 1}, key, "needs at least two rows (got " + std::to_string(s.size()) + ")");
  for (std::size_t r = 1; r < s.size(); ++r)
    if (!(s[r] > s[r - 1]))
      throw ConfigError(
          Mark{t.file, t.lines[r], 1}, key,
          "speeds must be strictly increasing (got " + format_number(s[r]) + " after " + format_number(s[r - 1]) + ")");
}

/// The speed column of a curves file in rad/s (speed_unit rad_s or rpm), checked as an axis.
std::vector<double> speed_axis(const hevsim::CsvTable& t, const std::string& name, const std::string& unit) {
  std::vector<double> w = column(t, name, "speed_column");
  const double to_rad = unit == "rpm" ? 1.0 / kRpmPerRadS : 1.0;
  for (double& x : w) x *= to_rad;
  check_axis(t, w, "speed_column");
  return w;
}

class CurvesEngine final : public hevsim::Engine {
 public:
  struct Params {
    std::string file, speed_column, speed_unit, max_torque_column, drag_torque_column, efficiency_column, fuel_model;
    hevsim::Value bsfc_map;
    double idle_speed_rad_s, max_speed_rad_s, inertia_kg_m2, fuel_lhv_mj_per_kg, idle_fuel_kw;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("file", &Params::file,
           "Engine curves CSV: speed, maximum torque [N m], drag torque [N m] (and efficiency).");
    s.string("speed_column", &Params::speed_column, "Speed column of the curves file.").def("speed_rad_s");
    s.choice("speed_unit", &Params::speed_unit, {"rad_s", "rpm"},
             "Unit of the speed column (and of a BSFC map's speed axis).")
        .def("rad_s");
    s.string("max_torque_column", &Params::max_torque_column, "Maximum brake torque column [N m].")
        .def("max_torque_nm");
    s.string("drag_torque_column", &Params::drag_torque_column, "Drag (motoring, fuel cut) torque column [N m], >= 0.")
        .def("drag_torque_nm");
    s.choice("fuel_model", &Params::fuel_model, {"efficiency_curve", "bsfc_map"},
             "efficiency_curve: efficiency over speed from the curves file; bsfc_map: BSFC over speed x torque.")
        .def("efficiency_curve")
        .reason(
            "The DP literature's example engine (parallel_hev_example/MODEL.md) gives its efficiency along one line.");
    s.string("efficiency_column", &Params::efficiency_column, "Efficiency column (fuel_model efficiency_curve).")
        .def("efficiency");
    s.section("bsfc_map", &Params::bsfc_map, "map", "BSFC [g/kWh] over speed x brake torque (fuel_model bsfc_map).")
        .def_empty();
    s.number("idle_speed_rad_s", &Params::idle_speed_rad_s, "rad/s", "Idle speed: no brake torque below it.")
        .def(100.0)
        .ge(0)
        .le(2000)
        .reason("parallel_hev_example/MODEL.md: engine torque is infeasible while w < 100 rad/s.");
    s.number("max_speed_rad_s", &Params::max_speed_rad_s, "rad/s",
             "Highest engine speed (0: no limit; the curves extrapolate).")
        .def(0.0)
        .ge(0)
        .le(5000)
        .reason("MODEL.md extrapolates the curves beyond the table instead of limiting the speed.");
    s.number("inertia_kg_m2", &Params::inertia_kg_m2, "kg m^2", "Rotating inertia (acts on the shaft when coupled).")
        .def(0.14)
        .ge(0)
        .le(100)
        .reason("MODEL.md: engine inertia 0.14 kg m^2.");
    s.number("fuel_lhv_mj_per_kg", &Params::fuel_lhv_mj_per_kg, "MJ/kg", "Fuel lower heating value (= kJ/g).")
        .def(42.5)
        .gt(0)
        .le(150)
        .reason("MODEL.md: 42.5 MJ/kg.");
    s.number("idle_fuel_kw", &Params::idle_fuel_kw, "kW",
             "Fuel power while idling without load; -1 = the fuel to turn the drag torque at idle speed.")
        .def(-1.0)
        .ge(-1)
        .le(1000)
        .reason(
            "The curves give the drag at idle speed; burning the fuel for it is the idle of an efficiency-curve "
            "engine.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (p.fuel_model == "bsfc_map" && p.bsfc_map.is_null())
        out.error("bsfc_map", "fuel_model bsfc_map needs a bsfc_map section (got none)");
    });
    return s;
  }

  CurvesEngine(const Params& p, hevsim::Context& ctx) : p_(p) {
    const hevsim::CsvTable t = hevsim::read_csv_table(p.file, Mark{p.file, 0, 0}, "file");
    w_ = speed_axis(t, p.speed_column, p.speed_unit);
    tmax_ = column(t, p.max_torque_column, "max_torque_column");
    drag_ = column(t, p.drag_torque_column, "drag_torque_column");
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (!(tmax_[r] >= 0))
        throw ConfigError(Mark{p.file, t.lines[r], 1}, "max_torque_column",
                          "maximum torque must be >= 0 (got " + format_number(tmax_[r]) + ")");
      if (!(drag_[r] >= 0))
        throw ConfigError(Mark{p.file, t.lines[r], 1}, "drag_torque_column",
                          "drag torque must be >= 0 (got " + format_number(drag_[r]) + ")");
    }
    if (p.fuel_model == "efficiency_curve") {
      eta_ = column(t, p.efficiency_column, "efficiency_column");
      for (std::size_t r = 0; r < t.rows(); ++r)
        if (!(eta_[r] > 0 && eta_[r] <= 1))
          throw ConfigError(Mark{p.file, t.lines[r], 1}, "efficiency_column",
                            "efficiency must lie in (0, 1] (got " + format_number(eta_[r]) + ")");
    } else {
      map_ = ctx.create<hevsim::Map>(p.bsfc_map);
      if (map_->quantity() != "bsfc_g_per_kwh")
        throw ConfigError(p.bsfc_map.mark(), "bsfc_map.quantity",
                          "the engine map must hold BSFC (got " + map_->quantity() + ")");
    }
    idle_fuel_ = p.idle_fuel_kw >= 0 ? p.idle_fuel_kw : -1.0;
    if (idle_fuel_ < 0) {
      double f = 0;
      const double wi = p.idle_speed_rad_s;
      idle_fuel_ = wi > 0 && fuel(wi, drag_torque_nm(wi), f) ? f : 0.0;
    }
  }

  double max_torque_nm(double w) const override { return std::max(0.0, linear(w_, tmax_, w, true)); }
  double drag_torque_nm(double w) const override { return std::max(0.0, linear(w_, drag_, w, false)); }
  double idle_speed_rad_s() const override { return p_.idle_speed_rad_s; }
  double max_speed_rad_s() const override { return p_.max_speed_rad_s > 0 ? p_.max_speed_rad_s : 1e9; }
  double inertia_kg_m2() const override { return p_.inertia_kg_m2; }
  double idle_fuel_kw() const override { return idle_fuel_; }
  double fuel_lhv_mj_per_kg() const override { return p_.fuel_lhv_mj_per_kg; }
  bool fuel_kw(double w, double torque, double& out) const override {
    out = 0;
    if (!(torque > 0)) return torque == torque;  // fuel cut (NaN: infeasible)
    if (w < p_.idle_speed_rad_s || w > max_speed_rad_s() || torque > max_torque_nm(w) * (1 + 1e-12)) return false;
    return fuel(w, torque, out);
  }

 private:
  bool fuel(double w, double torque, double& out) const {
    const double mech_kw = torque * w / 1000.0;
    if (map_) {
      const double n = p_.speed_unit == "rpm" ? w * kRpmPerRadS : w;
      const double bsfc = map_->at(n, torque);
      if (!(bsfc > 0)) return false;
      out = bsfc * mech_kw * p_.fuel_lhv_mj_per_kg / 3600.0;
      return true;
    }
    const double eta = linear(w_, eta_, w, true);
    if (!(eta > 0)) return false;
    out = mech_kw / eta;
    return true;
  }

  Params p_;
  std::vector<double> w_, tmax_, drag_, eta_;
  hevsim::Owned<hevsim::Map> map_;
  double idle_fuel_ = 0;
};

class MapMachine final : public hevsim::Machine {
 public:
  struct Params {
    hevsim::Value efficiency_map;
    std::string torque_limits_file, speed_column, torque_column, generating_torque_column, speed_unit, map_torque;
    double inertia_kg_m2;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("efficiency_map", &Params::efficiency_map, "map",
              "Efficiency over machine speed (speed_unit) x |torque| [N m], both quadrants.");
    s.path("torque_limits_file", &Params::torque_limits_file, "CSV of speed and maximum |torque| [N m].");
    s.string("speed_column", &Params::speed_column, "Speed column of the torque-limits file.").def("speed_rad_s");
    s.string("torque_column", &Params::torque_column, "Maximum torque column [N m].").def("max_torque_nm");
    s.string("generating_torque_column", &Params::generating_torque_column,
             "Generating torque limit column [N m] (its magnitude is used); \"\" = torque_column in both quadrants.")
        .def("")
        .reason("parallel_hev_example/MODEL.md gives one limit for both quadrants.");
    s.choice("speed_unit", &Params::speed_unit, {"rad_s", "rpm"},
             "Unit of the map's speed axis and the limits' speed column.")
        .def("rad_s");
    s.choice("map_torque", &Params::map_torque, {"magnitude", "signed"},
             "The efficiency map's torque axis: |torque| (both quadrants read the same column) or signed torque "
             "(generating quadrant tabulated, with signed speeds where the map has them).")
        .def("magnitude")
        .reason("parallel_hev_example/MODEL.md tabulates |torque|; ADVISOR's Prius maps are signed.");
    s.number("inertia_kg_m2", &Params::inertia_kg_m2, "kg m^2", "Rotor inertia (always on the shaft).")
        .def(0.03)
        .ge(0)
        .le(100)
        .reason("MODEL.md: motor inertia 0.03 kg m^2.");
    return s;
  }

  MapMachine(const Params& p, hevsim::Context& ctx) : p_(p) {
    map_ = ctx.create<hevsim::Map>(p.efficiency_map);
    if (map_->quantity() != "efficiency")
      throw ConfigError(p.efficiency_map.mark(), "efficiency_map.quantity",
                        "the machine needs an efficiency map (got " + map_->quantity() + ")");
    const hevsim::CsvTable t =
        hevsim::read_csv_table(p.torque_limits_file, Mark{p.torque_limits_file, 0, 0}, "torque_limits_file");
    w_ = speed_axis(t, p.speed_column, p.speed_unit);
    tmax_ = column(t, p.torque_column, "torque_column");
    tgen_ =
        p.generating_torque_column.empty() ? tmax_ : column(t, p.generating_torque_column, "generating_torque_column");
    for (double& x : tgen_) x = std::fabs(x);  // Why: ADVISOR writes the generating limit negative
    for (std::size_t r = 0; r < t.rows(); ++r)
      if (!(tmax_[r] >= 0))
        throw ConfigError(Mark{p.torque_limits_file, t.lines[r], 1}, "torque_column",
                          "maximum torque must be >= 0 (got " + format_number(tmax_[r]) + ")");
    signed_speed_ = w_.front() < 0;
    const auto xa = map_->x_axis(), ya = map_->y_axis();
    w_map_max_ = xa.max / (p.speed_unit == "rpm" ? kRpmPerRadS : 1.0);
    w_map_min_ = xa.min / (p.speed_unit == "rpm" ? kRpmPerRadS : 1.0);
    t_map_max_ = ya.max;
    t_map_min_ = p.map_torque == "signed" ? ya.min : -ya.max;
    if (p.map_torque == "signed" && !(ya.min < 0))
      throw ConfigError(p.efficiency_map.mark(), "map_torque",
                        "signed needs a map with negative torques (got " + format_number(ya.min) + " .. " +
                            format_number(ya.max) + ")");
  }

  double max_torque_nm(double w) const override { return hevsim::interp1(w_, tmax_, signed_speed_ ? w : std::fabs(w)); }
  double max_generating_torque_nm(double w) const override {
    return hevsim::interp1(w_, tgen_, signed_speed_ ? w : std::fabs(w));
  }
  double inertia_kg_m2() const override { return p_.inertia_kg_m2; }
  double min_speed_rad_s() const override { return w_map_min_; }
  double max_speed_rad_s() const override { return w_map_max_; }
  bool electrical_kw(double w, double torque, double& out) const override {
    out = 0;
    const double ta = std::fabs(torque);
    const bool generating = torque * w < 0;
    if (!(ta <= (generating ? max_generating_torque_nm(w) : max_torque_nm(w)) * (1 + 1e-12))) return false;
    if (w == 0.0 || torque == 0.0) return true;  // no power flows
    const bool signed_map = p_.map_torque == "signed";
    const double tq = signed_map ? torque : ta;
    if (w < w_map_min_ || w > w_map_max_ || tq > t_map_max_ || tq < t_map_min_) return false;
    const double n = p_.speed_unit == "rpm" ? w * kRpmPerRadS : w;
    const double eta = map_->at(n, tq);
    if (!(eta > 0)) return false;
    const double mech = torque * w / 1000.0;
    out = mech >= 0 ? mech / eta : mech * eta;  // motoring (T w >= 0) in either direction of rotation
    return true;
  }

 private:
  Params p_;
  hevsim::Owned<hevsim::Map> map_;
  std::vector<double> w_, tmax_, tgen_;
  double w_map_min_ = 0, w_map_max_ = 0, t_map_max_ = 0, t_map_min_ = 0;
  bool signed_speed_ = false;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Engine, CurvesEngine, "engine.curves",
              "Combustion engine from speed curves (max and drag torque) with an efficiency curve or a BSFC map")
HEVSIM_PLUGIN(hevsim::Machine, MapMachine, "machine.map",
              "Electric machine on a shaft from an efficiency map over speed x |torque| and a torque-limit curve")
