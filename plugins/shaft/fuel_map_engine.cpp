// engine.fuel_map: a combustion engine from a fuel mass-flow map over speed x brake torque and a
// torque-limits table (data/components/power_split_prius_example/MODEL.md, "Engine"):
//   fuel power  P_f = mdot(w, T) [g/s] * LHV [kJ/g]       (bilinear in w and T within the map)
//   below the map's first torque T_0 the flow is linear in T toward 0 N m, along the first cell
//   (below_first_torque: linear); T <= 0 burns nothing (fuel cut: the engine is motored at its
//   closed-throttle torque, drag_torque_nm)
//   running: min_speed_rad_s <= w <= max_speed_rad_s and 0 <= T <= T_max(w) (the wide-open-throttle
//   curve, linear in speed between the table's rows); any other fuelled point is infeasible.
// The map's entries above T_max are never operating points: they are read only where bilinear
// interpolation between the last torque column below T_max and the next one needs them.
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>

namespace {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;

class FuelMapEngine final : public hevsim::Engine {
 public:
  struct Params {
    std::string fuel_map_file, torque_limits_file, speed_column, max_torque_column, closed_throttle_torque_column,
        below_first_torque;
    double min_speed_rad_s, max_speed_rad_s, inertia_kg_m2, fuel_lhv_mj_per_kg;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path(
        "fuel_map_file", &Params::fuel_map_file,
        "Matrix CSV `speed_rad_s\\torque_nm` of fuel mass flow [g/s] over engine speed [rad/s] x brake torque [N m].");
    s.path("torque_limits_file", &Params::torque_limits_file,
           "CSV of engine speed [rad/s], wide-open-throttle torque and closed-throttle torque [N m].");
    s.string("speed_column", &Params::speed_column, "Speed column of the limits file [rad/s].").def("speed_rad_s");
    s.string("max_torque_column", &Params::max_torque_column, "Wide-open-throttle torque column [N m].")
        .def("max_torque_nm");
    s.string("closed_throttle_torque_column", &Params::closed_throttle_torque_column,
             "Closed-throttle (motored, fuel cut) torque column [N m]; its magnitude is the drag.")
        .def("closed_throttle_torque_nm");
    s.choice("below_first_torque", &Params::below_first_torque, {"linear", "infeasible"},
             "Fuel below the map's first torque: linear along the map's first cell toward 0 N m, or infeasible.")
        .def("linear")
        .reason("power_split_prius_example/MODEL.md: below 8.5 N m the fuel flow is linear toward 0 N m.");
    s.number("min_speed_rad_s", &Params::min_speed_rad_s, "rad/s", "Lowest running speed: no brake torque below it.")
        .def(125.66370614359172)
        .ge(0)
        .le(2000)
        .reason("MODEL.md: running 1200-4000 rpm (ADVISOR vc_idle_spd 1200 rpm).");
    s.number("max_speed_rad_s", &Params::max_speed_rad_s, "rad/s", "Highest running speed.")
        .def(418.87902047863906)
        .gt(0)
        .le(5000)
        .reason("MODEL.md: 4000 rpm (ADVISOR cs_max_fc_spd).");
    s.number("inertia_kg_m2", &Params::inertia_kg_m2, "kg m^2", "Rotating inertia.")
        .def(0.0)
        .ge(0)
        .le(100)
        .reason("MODEL.md is quasi-static: the gear set's and machines' inertias are left out.");
    s.number("fuel_lhv_mj_per_kg", &Params::fuel_lhv_mj_per_kg, "MJ/kg", "Fuel lower heating value (= kJ/g).")
        .def(42.6)
        .gt(0)
        .le(150)
        .reason("MODEL.md: 42.6 MJ/kg (ADVISOR fc_fuel_lhv).");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.min_speed_rad_s < p.max_speed_rad_s))
        out.error("min_speed_rad_s", "must be below max_speed_rad_s = " + format_number(p.max_speed_rad_s) + " (got " +
                                         format_number(p.min_speed_rad_s) + ")");
    });
    return s;
  }

  FuelMapEngine(const Params& p, hevsim::Context&) : p_(p) {
    map_ = hevsim::read_grid_csv(p.fuel_map_file, Mark{p.fuel_map_file, 0, 0}, "fuel_map_file");
    for (std::size_t i = 0; i < map_.values.size(); ++i)
      if (!(map_.values[i] >= 0))
        throw ConfigError(Mark{p.fuel_map_file, 0, 0}, "fuel_map_file",
                          "fuel flow must be >= 0 g/s (got " + format_number(map_.values[i]) + ")");
    if (map_.rows.size() < 2 || map_.cols.size() < 2)
      throw ConfigError(Mark{p.fuel_map_file, 1, 1}, "fuel_map_file", "needs at least two speeds and two torques");
    const hevsim::CsvTable t =
        hevsim::read_csv_table(p.torque_limits_file, Mark{p.torque_limits_file, 0, 0}, "torque_limits_file");
    w_ = column(t, p.speed_column, "speed_column");
    tmax_ = column(t, p.max_torque_column, "max_torque_column");
    drag_ = column(t, p.closed_throttle_torque_column, "closed_throttle_torque_column");
    if (w_.size() < 2 || !hevsim::strictly_increasing(w_))
      throw ConfigError(Mark{p.torque_limits_file, 1, 1}, "speed_column",
                        "needs at least two strictly increasing speeds");
    for (double& d : drag_) d = std::fabs(d);  // Why: ADVISOR writes the closed-throttle torque negative
    check_cover(t);
  }

  double max_torque_nm(double w) const override { return std::max(0.0, hevsim::interp1(w_, tmax_, w)); }
  double drag_torque_nm(double w) const override { return hevsim::interp1(w_, drag_, w); }
  double idle_speed_rad_s() const override { return p_.min_speed_rad_s; }
  double max_speed_rad_s() const override { return p_.max_speed_rad_s; }
  double inertia_kg_m2() const override { return p_.inertia_kg_m2; }
  double fuel_lhv_mj_per_kg() const override { return p_.fuel_lhv_mj_per_kg; }
  double idle_fuel_kw() const override {
    double f = 0;
    return fuel_kw(p_.min_speed_rad_s, 0.0, f) ? f : 0.0;
  }
  bool fuel_kw(double w, double torque, double& out) const override {
    out = 0;
    if (!(torque == torque) || !(w == w)) return false;
    if (torque < 0) return true;  // fuel cut: motored at the closed-throttle torque
    if (w < p_.min_speed_rad_s || w > p_.max_speed_rad_s || torque > max_torque_nm(w) * (1 + 1e-12)) return false;
    if (torque < map_.cols.front() && p_.below_first_torque == "infeasible") return false;
    out = flow_g_per_s(w, torque) * p_.fuel_lhv_mj_per_kg;
    return out >= 0;
  }

 private:
  static const std::vector<double>& column(const hevsim::CsvTable& t, const std::string& name, const char* key) {
    const int i = t.index(name);
    if (i < 0) throw ConfigError(Mark{t.file, 1, 1}, key, t.no_column(name));
    return t.columns[static_cast<std::size_t>(i)];
  }

  /// The map must hold every running point: speeds min..max, torques up to the highest T_max there.
  void check_cover(const hevsim::CsvTable& t) const {
    const double lo = map_.rows.front(), hi = map_.rows.back();
    if (p_.min_speed_rad_s < lo || p_.max_speed_rad_s > hi)
      throw ConfigError(Mark{p_.fuel_map_file, 1, 1}, "fuel_map_file",
                        "the map's speeds " + format_number(lo) + " .. " + format_number(hi) +
                            " rad/s do not cover the running range " + format_number(p_.min_speed_rad_s) + " .. " +
                            format_number(p_.max_speed_rad_s) + " rad/s");
    for (std::size_t r = 0; r < w_.size(); ++r)
      if (w_[r] >= p_.min_speed_rad_s && w_[r] <= p_.max_speed_rad_s && tmax_[r] > map_.cols.back())
        throw ConfigError(Mark{p_.torque_limits_file, t.lines[r], 1}, "max_torque_column",
                          "full-throttle torque " + format_number(tmax_[r]) + " N m lies above the map's last torque " +
                              format_number(map_.cols.back()) + " N m");
  }

  /// Bilinear in (w, T); below the first torque column the first cell's line continues (the
  /// weight goes negative), which is MODEL.md's linear flow toward 0 N m.
  double flow_g_per_s(double w, double torque) const {
    const std::size_t i = hevsim::find_interval(map_.rows, w), j = hevsim::find_interval(map_.cols, torque);
    const double a = (w - map_.rows[i]) / (map_.rows[i + 1] - map_.rows[i]);
    const double b = (torque - map_.cols[j]) / (map_.cols[j + 1] - map_.cols[j]);
    const double lo = (1 - a) * map_.at(i, j) + a * map_.at(i + 1, j);
    const double up = (1 - a) * map_.at(i, j + 1) + a * map_.at(i + 1, j + 1);
    return (1 - b) * lo + b * up;
  }

  Params p_;
  hevsim::Grid2D map_;
  std::vector<double> w_, tmax_, drag_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Engine, FuelMapEngine, "engine.fuel_map",
              "Combustion engine from a fuel mass-flow map over speed x torque and full/closed-throttle torque curves")
