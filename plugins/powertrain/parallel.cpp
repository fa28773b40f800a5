// powertrain.parallel: a pre-transmission parallel hybrid (data/components/parallel_hev_example/
// MODEL.md states the physics): engine and electric machine on one shaft ahead of a multi-speed
// gearbox (gearbox.hpp); a clutch decouples the engine for pure electric driving.
// Per interval (speed v, acceleration a, wheel force F, gear g):
//   shaft   w = i(g) v / r_w, dw = i(g) a / r_w, T_g from the gearbox
//   T = T_g + J_m dw + (T_e0(w) + J_e dw  unless u = 1: engine decoupled)
//   split   T_m = u T; T_e = (1 - u) T when T > 0; when T <= 0 the part (1 - u) T goes to the
//           friction brakes and the engine gives no torque. u < 0 charges the battery with the engine.
//   fuel    engine(w, T_e) times its warm-up factor in the run (planners see the warm engine);
//           battery P_m = machine(w, T_m) + other bus loads.
//   infeasible (planning): T_e above the engine's maximum, T_e > 0 below idle speed, T_m > 0 while
//           T < 0, T_m outside the machine's map or limits; at w = 0 nothing turns.
// Control: `torque_split` u in [-1, 1] (candidates: split_levels evenly spaced), and `gear` when
// gear_source is control. The run keeps within the bus's limits and the parts' limits: the
// machine gives what it can, the engine (when coupled, above idle, within its maximum) the rest,
// what neither can is trace miss; charging beyond the battery's limit is taken back (less regen:
// more friction braking; less engine charging).
// Losses: machine, engine, gear, engine_drag (T_e0 w while coupled), inertia (the rotating parts'
// kinetic energy J w dw, either sign). Balance per interval, exact:
//   fuel + P_batt = wheel + losses + P_other,  wheel = delivered wheel power + friction braking
#include <algorithm>
#include <cmath>
#include <hevsim/checks.hpp>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>

#include "gearbox.hpp"

namespace {

using hevsim_powertrain::GearboxParams;

class ParallelPowertrain final : public hevsim::Powertrain {
 public:
  struct Params : GearboxParams {
    hevsim::Value engine, machine;
    int split_levels = 21;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("engine", &Params::engine, "engine", "Combustion engine on the shaft (e.g. engine.curves).");
    s.section("machine", &Params::machine, "machine",
              "Electric machine on the shaft, always coupled (e.g. machine.map).");
    hevsim_powertrain::declare_gearbox(s, "cycle",
                                       "The DP literature's example (JN1015) prescribes the gear per sample.");
    s.integer("split_levels", &Params::split_levels, "",
              "Candidates of the torque split offered to strategies: evenly spaced over -1 .. 1.")
        .def(21)
        .ge(2)
        .le(251)
        .reason("MODEL.md: e.g. 21, 41 or 81 levels; a DP's control_levels may ask for others.");
    return s;
  }

  ParallelPowertrain(const Params& p, hevsim::Context& ctx) : p_(p), dt_(ctx.time_step_s()) {
    engine_ = ctx.create<hevsim::Engine>(p.engine);
    engine_type_ = p.engine.find("type")->text();
    machine_ = ctx.create<hevsim::Machine>(p.machine);
    machine_type_ = p.machine.find("type")->text();
  }

  std::vector<hevsim::ControlVariable> control_space() const override {
    hevsim::ControlVariable u;
    u.name = "torque_split";
    u.min = -1;
    u.max = 1;
    for (int i = 0; i < p_.split_levels; ++i) u.candidates.push_back(-1.0 + 2.0 * i / (p_.split_levels - 1));
    u.help =
        "Share of the shaft torque the machine gives (1: electric, engine decoupled; 0: engine only; < 0: the engine "
        "charges).";
    std::vector<hevsim::ControlVariable> out{u};
    if (p_.gear_source == "control") out.push_back(hevsim_powertrain::gear_control(p_));
    return out;
  }
  hevsim::Control default_control() const override {
    hevsim::Control c;
    c.value[0] = 0.0;  // engine only
    c.value[1] = 1.0;
    return c;
  }
  std::vector<std::string> loss_names() const override {
    return {"machine", "engine", "gear", "engine_drag", "inertia"};
  }
  std::vector<std::string> channel_names() const override {
    return {"gear",
            "shaft_speed_rad_s",
            "shaft_torque_nm",
            "engine_torque_nm",
            "machine_torque_nm",
            "machine_elec_kw",
            "torque_split_applied"};
  }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    hevsim_powertrain::check_gears(p_, plan, report);
  }
  void begin(const hevsim::PowertrainRun& run) override {
    run_ = run;
    gears_ = hevsim_powertrain::plan_gears(p_, *run.demand, "powertrain.parallel");
  }
  void reset() override {
    fuel_kj_ = 0;
    engine_->reset();
  }
  std::size_t mode() const override { return 0; }

  void evaluate(std::size_t k, std::size_t, const hevsim::Control& c, hevsim::Flows& out) const override {
    const hevsim::Demand& d = *run_.demand;
    planned(split_at(d.at, gears_[k], d.speed_mps[k], d.accel_mps2[k], d.wheel_force_n[k], c), out);
  }
  /// The gear as the run takes it: gear_source cycle, the point's channel `gear`; control, the
  /// strategy's; schedule, the schedule's without a history (point_gear).
  void evaluate_at(const hevsim::OperatingPoint& p, std::size_t, const hevsim::Control& c,
                   hevsim::Flows& out) const override {
    int gear = 0;
    if (p_.gear_source == "cycle") {
      const double* g = p.channel("gear");
      if (!g) throw hevsim::RuntimeError("powertrain.parallel: gear_source cycle, but the operating point has no gear");
      gear = *g >= 1 && *g <= static_cast<double>(p_.gear_ratios.size()) && *g == std::floor(*g) ? static_cast<int>(*g)
                                                                                                 : -1;
    } else if (p_.gear_source == "schedule") {
      gear = hevsim_powertrain::point_gear(p_, p.speed_mps);
    }
    planned(split_at(p.at, gear, p.speed_mps, p.accel_mps2, p.wheel_force_n, c), out);
  }

  void step(std::size_t k, const hevsim::Control& c, hevsim::Bus& bus, hevsim::Flows& out) override {
    const double t = run_.trace->time_s[k];
    const hevsim::Demand& d = *run_.demand;
    Split s = split_at(d.at, gears_[k], d.speed_mps[k], d.accel_mps2[k], d.wheel_force_n[k], c);
    // Whether the engine will deliver power in this interval decides the OBD scheduler's draw.
    const double other = bus.other_loads_kw(s.te > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::off);
    hevsim::guarded(machine_type_, "electrical_kw()", k, t,
                    [&] { hevsim::guarded(engine_type_, "fuel_kw()", k, t, [&] { enforce(s, bus, other); }); });
    // The run's warm-up: the warm engine's fuel times the factor at the present temperature (the
    // extra fuel is engine loss, added in finish()); then the temperature advances.
    s.fuel_kw *= engine_->warmup_fuel_factor();
    finish(s, &bus, out);
    engine_->advance(dt_, s.fuel_kw, s.te * s.load.w / 1000.0);
    hevsim::check_finite(out.battery_kw, machine_type_, k, t, "electrical power");
    hevsim::check_finite(out.fuel_kw, engine_type_, k, t, "fuel power");
    out.battery_kw += other;
    out.other_loads_kw = other;
    fuel_kj_ += out.fuel_kw * dt_;
  }

  double fuel_lhv_mj_per_kg() const override { return engine_->fuel_lhv_mj_per_kg(); }
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["engine_type"] = engine_type_;
    j["machine_type"] = machine_type_;
    j["gear_source"] = p_.gear_source;
    j["fuel_lhv_mj_per_kg"] = engine_->fuel_lhv_mj_per_kg();
    j["fuel_g"] = fuel_kj_ / engine_->fuel_lhv_mj_per_kg();
    j["engine"] = engine_->summary();
    j["machine"] = machine_->summary();
    return j;
  }

 private:
  /// One interval's shaft torques under a split, before (planning) or after (run) the limits.
  struct Split {
    hevsim_powertrain::ShaftLoad load;
    int gear = 1;
    double u = 0, t = 0, tm = 0, te = 0, brake = 0, miss = 0, drag = 0, inertia = 0, fuel_kw = 0, elec_kw = 0;
    bool coupled = false, turning = false, feasible = true;
  };

  /// One interval's split in `gear` (0: the strategy's, c.value[1]; -1: none is admissible).
  Split split_at(hevsim::LoadPoint at, int gear, double v, double a, double force_n, const hevsim::Control& c) const {
    Split s;
    s.u = std::clamp(c.value[0], -1.0, 1.0);
    s.gear = gear != 0 ? gear : static_cast<int>(std::lround(c.value[1]));
    if (s.gear < 1 || s.gear > static_cast<int>(p_.gear_ratios.size())) {
      s.feasible = false;
      s.gear = 1;
      return s;
    }
    if (at != hevsim::LoadPoint::wheel)
      throw hevsim::RuntimeError("powertrain.parallel needs the load at the wheels (got a measured electrical load)");
    s.load = hevsim_powertrain::shaft_load(p_, s.gear, v, a, force_n);
    s.turning = s.load.w > 0;
    if (!s.turning) return s;  // at standstill nothing turns: no fuel, no machine power
    s.coupled = s.u < 1.0;
    const double w = s.load.w;
    s.inertia = machine_->inertia_kg_m2() * s.load.dw + (s.coupled ? engine_->inertia_kg_m2() * s.load.dw : 0.0);
    s.drag = s.coupled ? engine_->drag_torque_nm(w) : 0.0;
    s.t = s.load.tg + s.inertia + s.drag;
    s.tm = s.u * s.t;
    if (s.t > 0)
      s.te = (1 - s.u) * s.t;
    else
      s.brake = (1 - s.u) * s.t;
    // Feasibility as MODEL.md states it.
    if (s.te > 0 && (w < engine_->idle_speed_rad_s() || s.te > engine_->max_torque_nm(w) * (1 + 1e-12) ||
                     w > engine_->max_speed_rad_s()))
      s.feasible = false;
    if (s.tm > 0 && s.t < 0) s.feasible = false;
    if (s.feasible && !machine_->electrical_kw(w, s.tm, s.elec_kw)) s.feasible = false;
    if (s.feasible && !engine_->fuel_kw(w, s.te, s.fuel_kw)) s.feasible = false;
    return s;
  }

  /// evaluate(): a split before the limits, as flows (the accessories on the bus).
  void planned(Split s, hevsim::Flows& out) const {
    out = hevsim::Flows{};
    if (!s.feasible) {
      out.feasible = false;
      return;
    }
    finish(s, nullptr, out);
    out.battery_kw += run_.accessory_kw;
    out.other_loads_kw = run_.accessory_kw;
  }

  /// The run: keeps the split within the parts' and the bus's limits.
  void enforce(Split& s, hevsim::Bus& bus, double other) const {
    if (!s.turning) return;
    const double w = s.load.w;
    auto elec = [&](double tm) {
      double e = 0;
      return machine_->electrical_kw(w, tm, e) ? e : std::nan("");
    };
    // The machine within its torque limit and map (outside the map it gives nothing).
    const double tmax = machine_->max_torque_nm(w);
    if (s.tm > 0 && s.t < 0) s.tm = 0;
    s.tm = std::clamp(s.tm, -tmax, tmax);
    if (std::isnan(elec(s.tm))) s.tm = 0;
    // The bus: motoring within what the battery can deliver, charging within what it can take.
    const double p = elec(s.tm) + other;
    if (s.tm > 0 && p > bus.max_discharge_kw())
      s.tm = torque_for(w, s.tm, std::max(0.0, bus.max_discharge_kw() - other), elec);
    else if (s.tm < 0 && p < -bus.max_charge_kw())
      s.tm = torque_for(w, s.tm, -(bus.max_charge_kw() + other), elec);
    s.elec_kw = elec(s.tm);
    // The engine takes the rest when it can; the brakes whatever is left of braking.
    if (s.t > 0) {
      double te = s.t - s.tm;
      const bool able = s.coupled && w >= engine_->idle_speed_rad_s() && w <= engine_->max_speed_rad_s();
      const double te_max = able ? engine_->max_torque_nm(w) : 0.0;
      if (te > te_max) {
        s.miss = te - te_max;
        te = te_max;
      }
      s.te = std::max(0.0, te);
      s.brake = 0;
    } else {
      s.te = 0;
      s.brake = s.t - s.tm;
    }
    if (!engine_->fuel_kw(w, s.te, s.fuel_kw)) s.fuel_kw = 0, s.miss += s.te, s.te = 0;
  }

  /// The torque between 0 and `from` whose electrical power is `target` (bisection: the power is
  /// monotonic in torque).
  template <class F>
  static double torque_for(double w, double from, double target, F&& elec) {
    (void)w;
    double lo = 0, hi = from;  // elec(lo) is on the safe side of target, elec(hi) beyond it
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double e = elec(mid);
      const bool beyond = from > 0 ? !(e <= target) : !(e >= target);
      (beyond ? hi : lo) = mid;
    }
    return lo;
  }

  /// Flows from a split (losses and the delivered wheel power).
  void finish(const Split& s, const hevsim::Bus*, hevsim::Flows& out) const {
    const double w = s.load.w;
    out.channel[0] = s.gear;
    out.channel[1] = w;
    out.channel[2] = s.t;
    out.channel[3] = s.te;
    out.channel[4] = s.tm;
    out.channel[5] = s.elec_kw;
    out.channel[6] = s.t != 0 ? s.tm / s.t : s.u;
    if (!s.turning) return;
    // The gearbox gets what engine and machine give beyond the inertia and drag, minus the miss.
    const double tg = s.load.tg - s.miss;
    double wheel = 0, gear_loss = 0;
    hevsim_powertrain::gear_out(p_, tg, w, wheel, gear_loss);
    const double friction = -s.brake * w / 1000.0;
    out.fuel_kw = s.fuel_kw;
    out.battery_kw = s.elec_kw;
    out.wheel_kw = wheel + friction;
    out.friction_brake_kw = friction;
    out.trace_miss_kw = std::max(0.0, s.load.wheel_kw - wheel);
    out.loss_kw[0] = s.elec_kw - s.tm * w / 1000.0;
    out.loss_kw[1] = s.fuel_kw - s.te * w / 1000.0;
    out.loss_kw[2] = gear_loss;
    out.loss_kw[3] = s.drag * w / 1000.0;
    out.loss_kw[4] = s.inertia * w / 1000.0;
    out.engine = s.te > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::off;
  }

  Params p_;
  double dt_;
  hevsim::Owned<hevsim::Engine> engine_;
  hevsim::Owned<hevsim::Machine> machine_;
  std::string engine_type_, machine_type_;
  hevsim::PowertrainRun run_;
  std::vector<int> gears_;
  double fuel_kj_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(
    hevsim::Powertrain, ParallelPowertrain, "powertrain.parallel",
    "Pre-transmission parallel hybrid: engine (with clutch) and machine on one shaft before a multi-speed gearbox")
