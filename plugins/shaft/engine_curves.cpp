// engine.curves: a combustion engine from speed curves (a CSV: speed, maximum torque, drag torque
// and, for fuel_model efficiency_curve, efficiency) and one of three fuel models:
//   efficiency_curve  P_f = T w / eta(w)                      (eta linear in speed, extrapolated;
//                                                              data/components/parallel_hev_example/MODEL.md)
//   bsfc_map          P_f = BSFC(n, T) [g/kWh] * T w * LHV / 3.6e6   (n in the map's speed unit; ADVISOR's form)
//   power_fraction    P_f = P / (eta_c(P / P_rated) * k),  P = T w,  k = eta_peak / max(eta_c)
//                     (FASTSim's fuel converter: efficiency over output power as a fraction of the
//                     rated power, linear between the curve's points and held beyond them, scaled so
//                     its best point is the peak efficiency: fastsim-2 vehicle.py fc_peak_eff_override,
//                     the curves in python/fastsim/parameters.py, data/components/PROVENANCE.md)
// Maximum torque is linear in speed (extrapolated beyond the table), drag torque linear in speed
// (held at the table ends); no brake torque below idle speed; no fuel for T <= 0 (fuel cut). The
// idle fuel is a floor the powertrain applies at idle speed (`idle_fuel_kw`).
// With a `thermal` section the engine keeps a coolant temperature (engine_thermal.hpp, FASTSim's
// thermal model) and burns fuel_kw() / e(T) while cold; without it the engine is always warm.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <optional>

#include "engine_thermal.hpp"
#include "shaft_tables.hpp"

namespace {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;
using hevsim_shaft::column;
using hevsim_shaft::kRpmPerRadS;
using hevsim_shaft::linear;

/// FASTSim's efficiency-over-power-fraction curve and what scales it.
struct PowerFraction {
  std::string file, fraction_column, efficiency_column;
  double peak_efficiency = 0, rated_power_kw = 0;
};

hevsim::Spec<PowerFraction> power_fraction_spec() {
  hevsim::Spec<PowerFraction> s;
  s.path("file", &PowerFraction::file,
         "CSV of efficiency over output power / rated power (e.g. "
         "data/components/fastsim_default_si_eff_vs_power_fraction.csv).");
  s.string("fraction_column", &PowerFraction::fraction_column, "Power-fraction column (0 .. 1).")
      .def("fc_pwr_out_frac");
  s.string("efficiency_column", &PowerFraction::efficiency_column,
           "Efficiency column (\"\": the file's only column besides the fraction).")
      .def("");
  s.number("peak_efficiency", &PowerFraction::peak_efficiency, "",
           "Best brake efficiency: the curve is scaled so its highest point is this (0: the curve as given).")
      .def(0.0)
      .ge(0)
      .le(1)
      .reason("FASTSim's fc_peak_eff_override: a vehicle's published peak efficiency rescales the default curve.");
  s.number("rated_power_kw", &PowerFraction::rated_power_kw, "kW",
           "Rated power the fraction refers to (0: the peak of the full-load curve over the curves file's speeds).")
      .def(0.0)
      .ge(0)
      .le(5000)
      .reason("FASTSim's fc_max_kw; by default the full-load curve's own peak.");
  return s;
}

class CurvesEngine final : public hevsim::Engine {
 public:
  struct Params {
    std::string file, speed_column, speed_unit, max_torque_column, drag_torque_column, efficiency_column, fuel_model;
    hevsim::Value bsfc_map;
    std::optional<PowerFraction> power_fraction;
    std::optional<hevsim_shaft::ThermalParams> thermal;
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
    s.choice("fuel_model", &Params::fuel_model, {"efficiency_curve", "bsfc_map", "power_fraction"},
             "efficiency_curve: efficiency over speed from the curves file; bsfc_map: BSFC over speed x torque; "
             "power_fraction: efficiency over output power / rated power (FASTSim's form, `power_fraction`).")
        .def("efficiency_curve")
        .reason(
            "The DP literature's example engine (parallel_hev_example/MODEL.md) gives its efficiency along one line.");
    s.string("efficiency_column", &Params::efficiency_column, "Efficiency column (fuel_model efficiency_curve).")
        .def("efficiency");
    s.section("bsfc_map", &Params::bsfc_map, "map", "BSFC [g/kWh] over speed x brake torque (fuel_model bsfc_map).")
        .def_empty();
    s.group("power_fraction", &Params::power_fraction, power_fraction_spec(),
            "Efficiency over power fraction (fuel_model power_fraction).");
    s.group("thermal", &Params::thermal, hevsim_shaft::thermal_spec(),
            "Warm-up model: coolant temperature and the fuel penalty until warm (none: always warm).");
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
             "Least fuel power at idle speed (a floor, FASTSim-3's pwr_idle_fuel); -1 = the fuel to turn the drag "
             "torque at idle speed.")
        .def(-1.0)
        .ge(-1)
        .le(1000)
        .reason(
            "The curves give the drag at idle speed; burning the fuel for it is the idle of an efficiency-curve "
            "engine.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (p.fuel_model == "bsfc_map" && p.bsfc_map.is_null())
        out.error("bsfc_map", "fuel_model bsfc_map needs a bsfc_map section (got none)");
      if (p.fuel_model == "power_fraction" && !p.power_fraction)
        out.error("power_fraction", "fuel_model power_fraction needs a power_fraction section (got none)");
    });
    return s;
  }

  CurvesEngine(const Params& p, hevsim::Context& ctx) : p_(p) {
    const hevsim::CsvTable t = hevsim::read_csv_table(p.file, Mark{p.file, 0, 0}, "file");
    w_ = hevsim_shaft::speed_axis(t, p.speed_column, p.speed_unit);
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
    } else if (p.fuel_model == "bsfc_map") {
      map_ = ctx.create<hevsim::Map>(p.bsfc_map);
      if (map_->quantity() != "bsfc_g_per_kwh")
        throw ConfigError(p.bsfc_map.mark(), "bsfc_map.quantity",
                          "the engine map must hold BSFC (got " + map_->quantity() + ")");
    } else {
      read_power_fraction(*p.power_fraction);
    }
    if (p.thermal) thermal_.emplace(*p.thermal);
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

  void reset() override {
    if (thermal_) thermal_->reset();
  }
  double warmup_fuel_factor() const override { return thermal_ ? 1.0 / thermal_->efficiency_factor() : 1.0; }
  void advance(double dt_s, double fuel_kw, double brake_kw) override {
    if (thermal_) thermal_->advance(dt_s, fuel_kw, brake_kw);
  }
  double coolant_temp_c() const override {
    return thermal_ ? thermal_->temp_c() : std::numeric_limits<double>::quiet_NaN();
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["fuel_model"] = p_.fuel_model;
    if (map_) j["bsfc_map_clamps"] = static_cast<unsigned long>(map_->clamp_count());
    if (!pf_frac_.empty()) {
      j["peak_efficiency"] = pf_scale_ * *std::max_element(pf_eta_.begin(), pf_eta_.end());
      j["rated_power_kw"] = rated_kw_;
      // Why counted: power beyond the curve's last fraction holds its last efficiency (an extrapolation).
      j["power_fraction_clamps"] = static_cast<unsigned long>(pf_clamps_.load());
    }
    j["idle_fuel_kw"] = idle_fuel_;
    if (thermal_) j["coolant_temp_final_c"] = thermal_->temp_c();
    return j;
  }

 private:
  void read_power_fraction(const PowerFraction& pf) {
    const hevsim::CsvTable t = hevsim::read_csv_table(pf.file, Mark{pf.file, 0, 0}, "power_fraction.file");
    pf_frac_ = column(t, pf.fraction_column, "power_fraction.fraction_column");
    std::string eff_col = pf.efficiency_column;
    if (eff_col.empty()) {
      if (t.header.size() != 2)
        throw ConfigError(Mark{pf.file, 1, 1}, "power_fraction.efficiency_column",
                          "the file has " + std::to_string(t.header.size()) + " columns: name the efficiency column");
      eff_col = t.header[0] == pf.fraction_column ? t.header[1] : t.header[0];
    }
    pf_eta_ = column(t, eff_col, "power_fraction.efficiency_column");
    hevsim_shaft::check_axis(t, pf_frac_, "power_fraction.fraction_column", "power fractions");
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (!(pf_frac_[r] >= 0 && pf_frac_[r] <= 1))
        throw ConfigError(Mark{pf.file, t.lines[r], 1}, "power_fraction.fraction_column",
                          "power fractions must lie in [0, 1] (got " + format_number(pf_frac_[r]) + ")");
      if (!(pf_eta_[r] > 0 && pf_eta_[r] <= 1))
        throw ConfigError(Mark{pf.file, t.lines[r], 1}, "power_fraction.efficiency_column",
                          "efficiency must lie in (0, 1] (got " + format_number(pf_eta_[r]) + ")");
    }
    const double top = *std::max_element(pf_eta_.begin(), pf_eta_.end());
    pf_scale_ = pf.peak_efficiency > 0 ? pf.peak_efficiency / top : 1.0;
    rated_kw_ = pf.rated_power_kw;
    if (rated_kw_ <= 0)
      for (std::size_t r = 0; r < w_.size(); ++r) rated_kw_ = std::max(rated_kw_, tmax_[r] * w_[r] / 1000.0);
    if (!(rated_kw_ > 0))
      throw ConfigError(Mark{p_.file, 1, 1}, "power_fraction.rated_power_kw",
                        "the full-load curve gives no power: set rated_power_kw (got 0)");
  }

  bool fuel(double w, double torque, double& out) const {
    const double mech_kw = torque * w / 1000.0;
    if (map_) {
      const double n = p_.speed_unit == "rpm" ? w * kRpmPerRadS : w;
      const double bsfc = map_->at(n, torque);
      if (!(bsfc > 0)) return false;
      out = bsfc * mech_kw * p_.fuel_lhv_mj_per_kg / 3600.0;
      return true;
    }
    if (!pf_frac_.empty()) {
      const double frac = mech_kw / rated_kw_;
      if (frac > pf_frac_.back()) ++pf_clamps_;
      const double eta = pf_scale_ * linear(pf_frac_, pf_eta_, frac, false);
      out = mech_kw / eta;
      return true;
    }
    const double eta = linear(w_, eta_, w, true);
    if (!(eta > 0)) return false;
    out = mech_kw / eta;
    return true;
  }

  Params p_;
  std::vector<double> w_, tmax_, drag_, eta_, pf_frac_, pf_eta_;
  hevsim::Owned<hevsim::Map> map_;
  std::optional<hevsim_shaft::EngineThermal> thermal_;
  double idle_fuel_ = 0, pf_scale_ = 1, rated_kw_ = 0;
  // Why atomic: planners evaluate from several threads; counted like map.csv's clamps.
  mutable std::atomic<std::size_t> pf_clamps_{0};
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Engine, CurvesEngine, "engine.curves",
              "Combustion engine from speed curves (max and drag torque) with an efficiency curve, a BSFC map or "
              "FASTSim's efficiency over power fraction; optional warm-up model")
