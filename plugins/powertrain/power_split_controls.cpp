// powertrain.power_split's parameters (declared once) and control space; see power_split_controls.hpp.
#include "power_split_controls.hpp"

namespace hevsim_powertrain {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;

hevsim::Spec<OperatingLineParams> operating_line_spec() {
  hevsim::Spec<OperatingLineParams> s;
  s.path("file", &OperatingLineParams::file,
         "CSV of the line's points: engine power [W], speed [rad/s], torque [N m].");
  s.string("power_column", &OperatingLineParams::power_column, "Power column [W].").def("power_w");
  s.string("speed_column", &OperatingLineParams::speed_column, "Speed column [rad/s].").def("speed_rad_s");
  s.string("torque_column", &OperatingLineParams::torque_column, "Torque column [N m].").def("torque_nm");
  s.integer("power_levels", &OperatingLineParams::power_levels, "",
            "Candidates on the line: 0 = the line's own points; N = N powers evenly spaced from its first to its last.")
      .def(0)
      .ge(0)
      .le(1000)
      .reason("MODEL.md lists five points (7, 10, 15, 20, 40 kW); finer levels are a choice of the study.");
  return s;
}

namespace {
void declare_geometry(hevsim::Spec<PowerSplitParams>& s) {
  using P = PowerSplitParams;
  s.integer("ring_teeth", &P::ring_teeth, "", "Ring gear teeth N_r.").def(78).ge(1).le(1000).reason("MODEL.md: 78.");
  s.integer("sun_teeth", &P::sun_teeth, "", "Sun gear teeth N_s.").def(30).ge(1).le(1000).reason("MODEL.md: 30.");
  s.number("final_drive_ratio", &P::final_drive_ratio, "", "Ring : wheel ratio (no loss in it).")
      .def(3.93)
      .gt(0)
      .le(50)
      .reason("MODEL.md: 3.93 (ADVISOR TX_PRIUS_CVT_JPN).");
  s.number("wheel_radius_m", &P::wheel_radius_m, "m", "Wheel radius r_w.")
      .def(0.287)
      .gt(0)
      .le(2)
      .reason("MODEL.md: 0.287 m (ADVISOR WH_PRIUS_JPN).");
  s.number("axle_loss_torque_nm", &P::axle_loss_torque_nm, "N m",
           "Axle loss torque at the wheels while they turn, opposing the motion.")
      .def(7.072)
      .ge(0)
      .le(1000)
      .reason("MODEL.md: ADVISOR's wh_axle_loss_trq 1.6 + 8.0 * m / 2000 N m at m = 1368 kg.");
  s.numbers("friction_brake_speeds_mph", &P::friction_brake_speeds_mph, "mph",
            "Vehicle speeds of the friction brakes' share of braking (increasing; held beyond the ends).")
      .def(std::vector<double>{0, 10, 60})
      .ge(0)
      .min_items(2)
      .reason("MODEL.md: ADVISOR wh_fa_fric_brake_frac at 0, 10 and 60 mph (linear in mph between).");
  s.numbers("friction_brake_shares", &P::friction_brake_shares, "",
            "Share of the braking torque the friction brakes take at each of those speeds (MG2 the rest).")
      .def(std::vector<double>{0.8, 0.4, 0.1})
      .ge(0)
      .le(1)
      .min_items(2)
      .reason("MODEL.md: 0.8 at 0 mph, 0.4 at 10 mph, 0.1 at 60 mph and above.");
}

void declare_grid(hevsim::Spec<PowerSplitParams>& s) {
  using P = PowerSplitParams;
  s.choice("control_space", &P::control_space, {"grid", "operating_line"},
           "grid: engine off or on at a (speed, torque) grid point (two variables, joint points); operating_line: "
           "engine off or on at a power of the operating line (one variable).")
      .def("grid")
      .reason("MODEL.md's optimisation problem: off, or a (speed, torque) pair from a grid inside the limits.");
  s.integer("speed_points", &P::speed_points, "", "Engine speeds of the grid.")
      .def(12)
      .ge(1)
      .le(64)
      .reason("MODEL.md: every 250 rpm from 1200 rpm: 1200 .. 3950 rpm.");
  s.number("speed_first_rpm", &P::speed_first_rpm, "rpm", "The grid's lowest engine speed.")
      .def(1200.0)
      .gt(0)
      .le(20000)
      .reason("MODEL.md: the engine runs from 1200 rpm.");
  s.number("speed_step_rpm", &P::speed_step_rpm, "rpm", "Spacing of the grid's engine speeds.")
      .def(250.0)
      .gt(0)
      .le(20000)
      .reason("MODEL.md: every 250 rpm.");
  s.integer("torque_points", &P::torque_points, "", "Engine torques of the grid.")
      .def(20)
      .ge(1)
      .le(64)
      .reason("MODEL.md: every 5 N m: 5 .. 100 N m.");
  s.number("torque_first_nm", &P::torque_first_nm, "N m", "The grid's lowest engine torque.")
      .def(5.0)
      .ge(0)
      .le(10000)
      .reason("MODEL.md: torques every 5 N m.");
  s.number("torque_step_nm", &P::torque_step_nm, "N m", "Spacing of the grid's engine torques.")
      .def(5.0)
      .gt(0)
      .le(10000)
      .reason("MODEL.md: every 5 N m.");
  s.boolean("fuel_cut_points", &P::fuel_cut_points,
            "Also offer the engine turned without fuel at each grid speed (at its closed-throttle torque).")
      .def(false)
      .reason(
          "Not among MODEL.md's grid points. Turned unfuelled at 1200 rpm the engine absorbs 40 N m (5 kW), more "
          "battery energy than 5 N m of fuel costs; the DP chose no such point on UDDS, HWFET or JN1015 "
          "(docs/architectures.md). A strategy may still command it (a negative torque).");
}
}  // namespace

hevsim::Spec<PowerSplitParams> power_split_spec() {
  using P = PowerSplitParams;
  hevsim::Spec<P> s;
  s.section("engine", &P::engine, "engine", "Engine on the carrier (e.g. engine.fuel_map).");
  s.section("mg1", &P::mg1, "machine", "MG1 on the sun gear (e.g. machine.map with signed speeds).");
  s.section("mg2", &P::mg2, "machine", "MG2 on the ring gear, the traction motor (e.g. machine.map).");
  declare_geometry(s);
  declare_grid(s);
  s.group("operating_line", &P::operating_line, operating_line_spec(),
          "The engine's operating line (power -> speed, torque), for control_space operating_line.");
  s.rule([](const P& p, hevsim::SpecChecker& out) {
    if (p.friction_brake_speeds_mph.size() != p.friction_brake_shares.size())
      out.error("friction_brake_shares", "needs one share per speed in friction_brake_speeds_mph (got " +
                                             std::to_string(p.friction_brake_shares.size()) + " for " +
                                             std::to_string(p.friction_brake_speeds_mph.size()) + ")");
    else if (!hevsim::strictly_increasing(p.friction_brake_speeds_mph))
      out.error("friction_brake_speeds_mph", "speeds must be strictly increasing");
    if (p.control_space == "operating_line" && !p.operating_line)
      out.error("operating_line", "control_space operating_line needs an operating_line section (got none)");
  });
  return s;
}

PowerSplitControls::PowerSplitControls(const PowerSplitParams& p, const hevsim::Engine& engine) {
  line_ = p.control_space == "operating_line";
  if (line_) {
    const OperatingLineParams& lp = *p.operating_line;
    const hevsim::CsvTable t = hevsim::read_csv_table(lp.file, Mark{lp.file, 0, 0}, "operating_line.file");
    auto col = [&](const std::string& name, const char* key) {
      const int i = t.index(name);
      if (i < 0) throw ConfigError(Mark{t.file, 1, 1}, key, t.no_column(name));
      return t.columns[static_cast<std::size_t>(i)];
    };
    line_p_ = col(lp.power_column, "operating_line.power_column");
    for (double& x : line_p_) x /= 1000.0;
    line_w_ = col(lp.speed_column, "operating_line.speed_column");
    line_t_ = col(lp.torque_column, "operating_line.torque_column");
    if (line_p_.size() < 2 || !hevsim::strictly_increasing(line_p_) || !(line_p_.front() > 0))
      throw ConfigError(
          Mark{t.file, 1, 1}, "operating_line.power_column",
          "needs at least two strictly increasing powers above 0 (got " + std::to_string(line_p_.size()) + " rows)");
    hevsim::ControlVariable v;
    v.name = "engine_power_cmd_kw";
    v.unit = "kW";
    v.min = p.fuel_cut_points ? -1.0 : 0.0;
    v.max = line_p_.back();
    if (p.fuel_cut_points) v.candidates.push_back(-1.0);
    v.candidates.push_back(0.0);
    if (lp.power_levels == 0) v.candidates.insert(v.candidates.end(), line_p_.begin(), line_p_.end());
    for (int i = 0; i < lp.power_levels; ++i)
      v.candidates.push_back(lp.power_levels == 1
                                 ? line_p_.front()
                                 : line_p_.front() + (line_p_.back() - line_p_.front()) * i / (lp.power_levels - 1));
    v.help = "Engine power on the operating line (0: off; -1: turned without fuel at the line's lowest speed).";
    vars_.push_back(v);
    return;
  }
  hevsim::ControlVariable w, t;
  w.name = "engine_speed_cmd_rad_s";
  w.unit = "rad/s";
  w.min = 0;
  w.max = engine.max_speed_rad_s();
  w.help = "Engine speed (0: off).";
  t.name = "engine_torque_cmd_nm";
  t.unit = "N m";
  t.min = -engine.drag_torque_nm(engine.idle_speed_rad_s());
  for (int i = 0; i <= 64; ++i)  // the highest full-throttle torque over the running speeds
    t.max = std::max(t.max, engine.max_torque_nm(engine.idle_speed_rad_s() +
                                                 (engine.max_speed_rad_s() - engine.idle_speed_rad_s()) * i / 64.0));
  t.help = "Engine brake torque (< 0: turned without fuel, at the closed-throttle torque).";
  w.candidates.push_back(0.0);
  for (int i = 0; i < p.speed_points; ++i)
    w.candidates.push_back((p.speed_first_rpm + i * p.speed_step_rpm) * kRadSPerRpm);
  if (p.fuel_cut_points) t.candidates.push_back(t.min);
  for (int j = 0; j < p.torque_points; ++j) t.candidates.push_back(p.torque_first_nm + j * p.torque_step_nm);
  vars_ = {w, t};
  hevsim::Control off;
  points_.push_back(off);
  for (std::size_t i = 1; i < w.candidates.size(); ++i) {
    for (double tq : t.candidates) {
      hevsim::Control c;
      c.value[0] = w.candidates[i];
      c.value[1] = tq < 0 ? -engine.drag_torque_nm(w.candidates[i]) : tq;
      points_.push_back(c);
    }
  }
}

}  // namespace hevsim_powertrain
