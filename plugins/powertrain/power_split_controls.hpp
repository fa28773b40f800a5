#pragma once
// powertrain.power_split's parameters and control space (plugin-internal): the engine-point grid
// (MODEL.md, "The optimisation problem": engine off, or on at a (speed, torque) point; speeds
// every 250 rpm from 1200 rpm x torques every 5 N m) offered as joint points, or the 1-D
// operating line (engine power; speed and torque linear in power between the line's points).
#include <algorithm>
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <optional>
#include <vector>

#include "power_split_model.hpp"

namespace hevsim_powertrain {

constexpr double kRadSPerRpm = M_PI / 30.0;

struct OperatingLineParams {
  std::string file, power_column, speed_column, torque_column;
  int power_levels = 0;
};

struct PowerSplitParams {
  hevsim::Value engine, mg1, mg2;
  int ring_teeth = 78, sun_teeth = 30;
  double final_drive_ratio = 3.93, wheel_radius_m = 0.287, axle_loss_torque_nm = 0;
  std::vector<double> friction_brake_speeds_mph, friction_brake_shares;
  std::string control_space;
  int speed_points = 12, torque_points = 20;
  double speed_first_rpm = 1200, speed_step_rpm = 250, torque_first_nm = 5, torque_step_nm = 5;
  bool fuel_cut_points = true;
  std::optional<OperatingLineParams> operating_line;
};

hevsim::Spec<OperatingLineParams> operating_line_spec();
hevsim::Spec<PowerSplitParams> power_split_spec();

/// The control variables, the joint points and the engine point a control means.
class PowerSplitControls {
 public:
  PowerSplitControls() = default;
  PowerSplitControls(const PowerSplitParams& p, const hevsim::Engine& engine);
  std::vector<hevsim::ControlVariable> variables() const { return vars_; }
  /// The grid's joint points; empty for the operating line (its candidates are the product).
  std::vector<hevsim::Control> points() const { return points_; }
  /// What control `c` asks of the engine (an unusable command gives an infeasible point).
  EnginePoint engine_point(const hevsim::Control& c) const {
    EnginePoint e;
    if (!line_) {
      e.w = c.value[0];
      e.t = c.value[1];
    } else if (c.value[0] < 0) {
      e.w = line_w_.front();
    } else if (c.value[0] > 0) {
      // Outside the line's powers: no speed (infeasible).
      const double p = c.value[0];
      const bool in = p >= line_p_.front() * (1 - 1e-12) && p <= line_p_.back() * (1 + 1e-12);
      e.w = in ? hevsim::interp1(line_p_, line_w_, p) : std::nan("");
      e.t = in ? hevsim::interp1(line_p_, line_t_, p) : 0.0;
    }
    e.on = line_ ? c.value[0] != 0.0 : c.value[0] > 0;
    e.fuel_cut = e.on && (line_ ? c.value[0] < 0 : e.t < 0);
    return e;
  }

 private:
  bool line_ = false;
  std::vector<double> line_p_, line_w_, line_t_;  // kW, rad/s, N m
  std::vector<hevsim::ControlVariable> vars_;
  std::vector<hevsim::Control> points_;
};

}  // namespace hevsim_powertrain
