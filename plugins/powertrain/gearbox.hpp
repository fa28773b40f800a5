#pragma once
// A multi-speed gearbox shared by powertrain.parallel and powertrain.conventional (plugin-internal).
//   wheel:  w_v = v / r_w, T_v = r_w F
//   shaft:  w = i(g) w_v;  T_g = T_v / i / eta_g when T_v > 0, T_v / i * eta_g otherwise
//   the shaft's acceleration (for the rotating inertias): i(g) a / r_w
// The ratios include the final drive. The gear of an interval comes from the cycle (a prescribed
// gear column), from a shift schedule on shaft speed, or from the strategy (a control variable).
// The schedule, per interval with the wheel speed w_v = v / r_w, starting from the previous gear g:
//   up   while g < top and i(g + 1) w_v > upshift_shaft_speed_rad_s   (the NEXT gear's shaft speed)
//   down while g > 1 and i(g) w_v < downshift_shaft_speed_rad_s        (the PRESENT gear's shaft speed)
//   g = 1 at standstill. Shifting up only while the next gear still turns above the upshift speed
//   means an upshift never lands below it, so down < up is all the hysteresis it needs.
#include <algorithm>
#include <cmath>
#include <hevsim/plugin.hpp>
#include <string>
#include <vector>

namespace hevsim_powertrain {

struct GearboxParams {
  std::vector<double> gear_ratios;
  double gear_efficiency = 0.95, wheel_radius_m = 0.3, upshift_shaft_speed_rad_s = 0, downshift_shaft_speed_rad_s = 0;
  std::string gear_source;
};

template <class P>
void declare_gearbox(hevsim::Spec<P>& s, const char* default_source, const char* source_reason) {
  s.numbers("gear_ratios", &P::gear_ratios, "", "Overall ratio of each gear, final drive included (gear 1 first).")
      .def(std::vector<double>{17, 9.6, 6.3, 4.6, 3.7, 3.5})
      .gt(0)
      .min_items(1)
      .reason("parallel_hev_example/MODEL.md: 17, 9.6, 6.3, 4.6, 3.7, 3.5.");
  s.number("gear_efficiency", &P::gear_efficiency, "", "Gearbox efficiency, both directions.")
      .def(0.95)
      .gt(0)
      .le(1)
      .reason("MODEL.md: 0.95.");
  s.number("wheel_radius_m", &P::wheel_radius_m, "m", "Wheel radius.").def(0.3).gt(0).le(2).reason("MODEL.md: 0.3 m.");
  s.choice("gear_source", &P::gear_source, {"cycle", "schedule", "control"},
           "cycle: the cycle's prescribed gear; schedule: shift on shaft speed; control: the strategy chooses (a "
           "control variable).")
      .def(default_source)
      .reason(source_reason);
  s.number("upshift_shaft_speed_rad_s", &P::upshift_shaft_speed_rad_s, "rad/s",
           "Schedule: shift up while the NEXT gear would still turn the shaft faster than this.")
      .def(300.0)
      .gt(0)
      .le(5000)
      .reason("A shift point near the example engine's best efficiency (MODEL.md's table peaks at 224-392 rad/s).");
  s.number("downshift_shaft_speed_rad_s", &P::downshift_shaft_speed_rad_s, "rad/s",
           "Schedule: shift down while the PRESENT gear turns the shaft slower than this.")
      .def(150.0)
      .ge(0)
      .le(5000)
      .reason("Above the example engine's 100 rad/s idle speed, with hysteresis to the upshift speed.");
  s.rule([](const P& p, hevsim::SpecChecker& out) {
    if (!(p.downshift_shaft_speed_rad_s < p.upshift_shaft_speed_rad_s))
      out.error("downshift_shaft_speed_rad_s",
                "must be below upshift_shaft_speed_rad_s = " + hevsim::format_number(p.upshift_shaft_speed_rad_s) +
                    " (got " + hevsim::format_number(p.downshift_shaft_speed_rad_s) + ")");
  });
}

/// The gear as a control variable (gear_source: control): 1 .. the number of gears.
inline hevsim::ControlVariable gear_control(const GearboxParams& g) {
  hevsim::ControlVariable c;
  c.name = "gear";
  c.unit = "gear";
  c.integer = true;
  c.min = 1;
  c.max = static_cast<double>(g.gear_ratios.size());
  for (std::size_t i = 1; i <= g.gear_ratios.size(); ++i) c.candidates.push_back(static_cast<double>(i));
  c.help = "Gear (1 first).";
  return c;
}

/// The plant check of gear_source cycle (hevsim validate, before anything runs): the trip must
/// carry a gear channel, and each gear in it must be one of the gearbox's, reported at the
/// cycle's row that prescribes it (a change of gear once, at most 10).
inline void check_gears(const GearboxParams& g, const hevsim::Plan& plan, hevsim::PlantReport& report) {
  if (g.gear_source != "cycle" || !plan.demand) return;
  const hevsim::Channel* gears = plan.demand->channel("gear");
  if (!gears) {
    report.error("gear_source",
                 "gear_source cycle, but the cycle prescribes no gears (a cycle.csv with gear_column, or a cycle "
                 "channel named gear)");
    return;
  }
  const int top = static_cast<int>(g.gear_ratios.size());
  std::size_t shown = 0;
  for (std::size_t k = 0; k < gears->values.size() && shown < 10; ++k) {
    const double x = gears->values[k];
    if ((x >= 1 && x <= top && x == std::floor(x)) || (k > 0 && x == gears->values[k - 1])) continue;
    const std::string t = k < plan.time_s.size() ? " at t = " + hevsim::format_number(plan.time_s[k]) + " s" : "";
    report.error_at(k, "gear_ratios",
                    "the cycle prescribes gear " + hevsim::format_number(x) + t + "; the gearbox has " +
                        std::to_string(top) + (top == 1 ? " gear" : " gears"));
    ++shown;
  }
}

/// Per interval: the gear the cycle or the schedule gives (0 where the strategy chooses).
inline std::vector<int> plan_gears(const GearboxParams& g, const hevsim::Demand& d, const std::string& who) {
  const std::size_t n = d.speed_mps.size();
  const int top = static_cast<int>(g.gear_ratios.size());
  std::vector<int> out(n, 0);
  if (g.gear_source == "control") return out;
  if (g.gear_source == "cycle") {
    const hevsim::Channel* gears = d.channel("gear");
    if (!gears || gears->values.size() != n)
      throw hevsim::RuntimeError(who +
                                 ": gear_source cycle, but the cycle prescribes no gears (cycle.csv gear_column)");
    for (std::size_t k = 0; k < n; ++k) {
      const double g = gears->values[k];
      if (!(g >= 1 && g <= top && g == std::floor(g)))
        throw hevsim::RuntimeError(who + ": the cycle prescribes gear " + hevsim::format_number(g) + " at interval " +
                                   std::to_string(k) + "; the gearbox has " + std::to_string(top));
      out[k] = static_cast<int>(g);
    }
    return out;
  }
  int gear = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double wv = d.speed_mps[k] / g.wheel_radius_m;
    while (gear < top && wv * g.gear_ratios[static_cast<std::size_t>(gear)] > g.upshift_shaft_speed_rad_s) ++gear;
    while (gear > 1 && wv * g.gear_ratios[static_cast<std::size_t>(gear - 1)] < g.downshift_shaft_speed_rad_s) --gear;
    if (wv == 0.0) gear = 1;
    out[k] = gear;
  }
  return out;
}

/// The schedule's gear at speed v without a history: the gear it reaches shifting up from
/// standstill (the upshift rule of plan_gears() from gear 1). Why: a point planner has no previous
/// gear; in a run the downshift hysteresis can hold a higher gear after a deceleration.
inline int point_gear(const GearboxParams& g, double v) {
  const int top = static_cast<int>(g.gear_ratios.size());
  const double wv = v / g.wheel_radius_m;
  int gear = 1;
  while (gear < top && wv * g.gear_ratios[static_cast<std::size_t>(gear)] > g.upshift_shaft_speed_rad_s) ++gear;
  return gear;
}

/// The gearbox side of one interval in gear g.
struct ShaftLoad {
  double w = 0;         ///< shaft speed, rad/s
  double dw = 0;        ///< shaft acceleration, rad/s^2
  double tg = 0;        ///< torque the gearbox asks of the shaft, N m
  double wheel_kw = 0;  ///< requested wheel power
};

inline ShaftLoad shaft_load(const GearboxParams& g, int gear, double v, double a, double force_n) {
  ShaftLoad s;
  const double i = g.gear_ratios[static_cast<std::size_t>(gear - 1)];
  const double wv = v / g.wheel_radius_m;
  const double tv = g.wheel_radius_m * force_n;
  s.w = i * wv;
  s.dw = i * a / g.wheel_radius_m;
  s.tg = tv > 0 ? tv / i / g.gear_efficiency : tv / i * g.gear_efficiency;
  s.wheel_kw = tv * wv / 1000.0;
  return s;
}

/// Delivered wheel power and gear loss when the shaft gives the gearbox torque `tg` at w.
inline void gear_out(const GearboxParams& g, double tg, double w, double& wheel_kw, double& loss_kw) {
  const double shaft_kw = tg * w / 1000.0;
  wheel_kw = tg > 0 ? shaft_kw * g.gear_efficiency : shaft_kw / g.gear_efficiency;
  loss_kw = shaft_kw - wheel_kw;
}

}  // namespace hevsim_powertrain
