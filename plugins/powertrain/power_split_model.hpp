#pragma once
// The input power-split's physics for one interval (plugin-internal; powertrain.power_split):
// data/components/power_split_prius_example/MODEL.md, sections "Architecture", "Vehicle" and
// "Machines". One planetary gear set: engine on the carrier, MG1 on the sun, MG2 on the ring,
// the ring on the wheels through the final drive i_f (no loss in it). With R, S the ring and sun
// teeth, k_r = R / (R + S) and k_s = S / (R + S):
//   wheels  w_w = v / r_w;  T_w = F r_w + T_axle (T_axle while the wheels turn, opposing motion)
//   braking (T_w < 0): the friction brakes take f(v) T_w (ADVISOR's friction share by speed, linear
//           in mph), the ring the rest; friction also takes what MG2 cannot absorb within its limit
//   ring    w_r = w_mg2 = i_f w_w;  T_r = (T_w - T_fric) / i_f
//   speeds  (R + S) w_e = R w_r + S w_mg1  ->  w_mg1 = ((R + S) w_e - R w_r) / S
//   torques T_mg1 = -k_s T_e (the reaction on the sun);  T_mg2 = T_r - k_r T_e
//   power   T_e w_e + T_mg1 w_mg1 = k_r T_e w_r (what MG1 does not take reaches the ring)
//   machines P = T w / eta when T w >= 0, T w eta otherwise (the machine components)
// Engine off: w_e = 0, MG1 spins at -R / S w_r with no torque. Fuel cut: the engine turned at w_e
// with its closed-throttle torque T_e = -T_drag(w_e), burning nothing.
#include <algorithm>
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/table.hpp>
#include <limits>
#include <vector>

namespace hevsim_powertrain {

/// The fixed geometry of the gear set, the final drive and the wheels.
struct SplitGeometry {
  double ring_teeth = 78, sun_teeth = 30, final_drive = 3.93, wheel_radius_m = 0.287, axle_loss_nm = 0;
  std::vector<double> brake_speed_mph, brake_friction_share;  ///< friction share of braking by speed
  double kr() const { return ring_teeth / (ring_teeth + sun_teeth); }
  double ks() const { return sun_teeth / (ring_teeth + sun_teeth); }
};

/// The wheel side of one interval: what the ring must give.
struct SplitLoad {
  double v = 0, w_wheel = 0, w_ring = 0;
  double t_axle = 0;   ///< axle loss torque at the wheels (while they turn)
  double t_wheel = 0;  ///< torque needed at the wheels, F r_w + T_axle
  double t_fric = 0;   ///< the friction brakes' share (<= 0) while braking
  double t_ring = 0;   ///< (T_w - T_fric) / i_f
  double demand_kw = 0;
  bool braking = false;
};

inline SplitLoad split_load(const SplitGeometry& g, double v, double force_n) {
  SplitLoad L;
  L.v = v;
  L.w_wheel = v / g.wheel_radius_m;
  L.w_ring = L.w_wheel * g.final_drive;
  L.t_axle = v > 0 ? g.axle_loss_nm : 0.0;
  L.t_wheel = force_n * g.wheel_radius_m + L.t_axle;
  L.demand_kw = force_n * v / 1000.0;
  L.braking = L.t_wheel < 0;
  if (L.braking) L.t_fric = hevsim::interp1(g.brake_speed_mph, g.brake_friction_share, v / 0.44704) * L.t_wheel;
  L.t_ring = (L.t_wheel - L.t_fric) / g.final_drive;
  return L;
}

/// An engine operating point: off, fuelled at (w, T >= 0), or motored with fuel cut.
struct EnginePoint {
  double w = 0, t = 0;
  bool on = false, fuel_cut = false;
};

/// The parts whose limits decide feasibility.
struct SplitParts {
  const hevsim::Engine* engine = nullptr;
  const hevsim::Machine* mg1 = nullptr;
  const hevsim::Machine* mg2 = nullptr;
  SplitGeometry g;
};

/// Every torque, speed and power at one point of one interval.
struct SplitState {
  EnginePoint e;
  double w_mg1 = 0, t_mg1 = 0, w_mg2 = 0, t_mg2 = 0;
  double t_fric_extra = 0;  ///< ring torque MG2 leaves to the friction brakes while braking (<= 0)
  double t_miss = 0;        ///< ring torque not delivered (>= 0; the run only)
  double fuel_kw = 0, p_mg1 = 0, p_mg2 = 0;
  bool feasible = true;
  const char* why = "";  ///< the first limit a point violates
};

/// The generating or motoring torque limit of a machine at (w, sign of T), N m.
inline double torque_limit(const hevsim::Machine& m, double w, double t) {
  return t * w < 0 ? m.max_generating_torque_nm(w) : m.max_torque_nm(w);
}

/// MG2's torque when it gives `t_mg2` toward the ring's need `need` (= T_r - k_r T_e): while
/// braking what it cannot absorb goes to the friction brakes.
inline void set_mg2(const SplitLoad& L, double need, double t_mg2, SplitState& s) {
  s.t_mg2 = t_mg2;
  s.t_fric_extra = L.braking ? std::min(0.0, need - t_mg2) : 0.0;
  s.t_miss = std::max(0.0, need - t_mg2 - s.t_fric_extra);
}

/// The point's torques, speeds and powers with the planning rules: infeasible at any limit of the
/// engine, MG1 or MG2 (MG2 beyond its generating limit only while braking goes to the friction
/// brakes). Exact: no clamping of a feasible point.
inline SplitState solve_point(const SplitParts& P, const SplitLoad& L, EnginePoint e) {
  SplitState s;
  const SplitGeometry& g = P.g;
  if (e.on && e.fuel_cut) e.t = -P.engine->drag_torque_nm(e.w);
  if (!e.on) e.w = e.t = 0;
  s.e = e;
  auto fail = [&](const char* why) {
    s.feasible = false;
    s.why = why;
    return s;
  };
  if (e.on) {
    if (!(e.w > 0 && e.w <= P.engine->max_speed_rad_s() * (1 + 1e-12))) return fail("engine speed");
    if (!e.fuel_cut && !P.engine->fuel_kw(e.w, e.t, s.fuel_kw)) return fail("engine speed or torque");
  }
  s.w_mg2 = L.w_ring;
  s.w_mg1 = ((g.ring_teeth + g.sun_teeth) * e.w - g.ring_teeth * L.w_ring) / g.sun_teeth;
  s.t_mg1 = -g.ks() * e.t;
  const double need = L.t_ring - g.kr() * e.t;
  const double gen = P.mg2->max_generating_torque_nm(s.w_mg2);
  double t2 = need;
  if (need < 0 && s.w_mg2 > 0 && -need > gen * (1 + 1e-12)) {
    if (!L.braking) return fail("MG2 generating torque");
    t2 = -gen;
  }
  set_mg2(L, need, t2, s);
  if (s.w_mg1 < P.mg1->min_speed_rad_s() || s.w_mg1 > P.mg1->max_speed_rad_s()) return fail("MG1 speed");
  if (s.w_mg2 < P.mg2->min_speed_rad_s() || s.w_mg2 > P.mg2->max_speed_rad_s()) return fail("MG2 speed");
  if (!P.mg1->electrical_kw(s.w_mg1, s.t_mg1, s.p_mg1)) return fail("MG1 speed or torque");
  if (!P.mg2->electrical_kw(s.w_mg2, s.t_mg2, s.p_mg2)) return fail("MG2 speed or torque");
  return s;
}

}  // namespace hevsim_powertrain
