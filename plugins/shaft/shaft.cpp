// machine.map: an electric machine on a shaft (parallel and power-split powertrains,
// plugins/components) from an efficiency map over speed x |torque| (both quadrants; or over signed
// speed and torque, map_torque: signed) and a maximum-torque curve (linear in speed, held at the
// table ends; read at the signed speed when the table covers negative speeds), optionally a
// generating limit of its own (generating_torque_column):
//   P_el = T w / eta when motoring (T w >= 0), T w eta when generating; at w = 0 or T = 0 no
//   power flows (MODEL.md: eta = 1 there); outside the map or beyond the torque curve the point is
//   infeasible. The map's speeds are the machine's speed range (min_speed_rad_s / max_speed_rad_s).
// The figures and rules of the shipped parallel example: data/components/parallel_hev_example/MODEL.md.
// The engine of this library is in engine_curves.cpp.
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>

#include "shaft_tables.hpp"

namespace {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;
using hevsim_shaft::kRpmPerRadS;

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
    w_ = hevsim_shaft::speed_axis(t, p.speed_column, p.speed_unit);
    tmax_ = hevsim_shaft::column(t, p.torque_column, "torque_column");
    tgen_ = p.generating_torque_column.empty()
                ? tmax_
                : hevsim_shaft::column(t, p.generating_torque_column, "generating_torque_column");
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
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["efficiency_map_clamps"] = static_cast<unsigned long>(map_->clamp_count());
    return j;
  }

 private:
  Params p_;
  hevsim::Owned<hevsim::Map> map_;
  std::vector<double> w_, tmax_, tgen_;
  double w_map_min_ = 0, w_map_max_ = 0, t_map_max_ = 0, t_map_min_ = 0;
  bool signed_speed_ = false;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Machine, MapMachine, "machine.map",
              "Electric machine on a shaft from an efficiency map over speed x |torque| and a torque-limit curve")
