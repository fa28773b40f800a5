// powertrain.conventional: an engine through a clutch or torque converter and a multi-speed gearbox
// (gearbox.hpp), no HV battery. Per interval (shaft speed w, acceleration dw, gearbox torque T_g):
//   T = T_g + J_e dw + T_acc,  T_acc = (P_other + P_rch) / (eta_alt w_e)   (accessories, OBD and the
//   12 V battery's recharge through the alternator)
//   driving (T_g > 0): the engine gives T at w_e = max(w, w_idle); with a torque converter that is
//   not locked up (vehicle speed below converter_lockup_speed_mps) w_e = max(w / (1 - s), w_idle):
//   the slip T_g (w_e - w) is the clutch loss; above its maximum torque (or its maximum speed) the
//   rest is trace miss. Planners see a gear that misses the trace or over-revs as infeasible.
//   braking or coasting (T_g <= 0): fuel cut, the engine's drag T_e0(w) and the friction brakes
//   take the braking; below idle speed or with the converter unlocked the engine idles declutched.
//   standstill: the engine idles (idle fuel and accessories), or with start_stop it is keyed off and
//   a 12 V battery powers the accessories (see below).
//   fuel: the engine's warm fuel times its warm-up factor (Engine::warmup_fuel_factor), whose
//   temperature advances once per interval of the run; planners (evaluate) see the warm engine.
// Start-stop (an assumption, stated: the 12 V battery's energy is the accessories' energy, its
// losses are a charge efficiency eta_lv): while keyed off, the 12 V battery gives P_other and its
// deficit E grows by P_other dt; while the engine runs the alternator recharges it with
// P_rch = min(lv_recharge_kw, E / (eta_lv dt)) and E falls by eta_lv P_rch dt. The engine stays on
// when the deficit would pass lv_usable_kwh or the coolant is below start_stop_min_coolant_c.
// Control: none, or `gear` with gear_source control. Losses: engine, gear, engine_drag, clutch,
// alternator, inertia (J_e w dw, either sign), lv_battery (power into the 12 V battery: + charging,
// - powering the accessories). Balance per interval, exact:
//   fuel = wheel + losses + P_other,  wheel = delivered wheel power + friction braking.
#include <algorithm>
#include <cmath>
#include <hevsim/checks.hpp>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>

#include "gearbox.hpp"

namespace {

using hevsim_powertrain::GearboxParams;

enum Loss { kEngine, kGear, kDrag, kClutch, kAlternator, kInertia, kLv };
enum Chan { kGearChan, kSpeed, kTorque, kEngineOn, kLvDeficit, kCoolant };

class ConventionalPowertrain final : public hevsim::Powertrain {
 public:
  struct Params : GearboxParams {
    hevsim::Value engine;
    bool start_stop = false, kickdown = false;
    double alternator_efficiency = 0.6, lv_usable_kwh = 0.1, lv_recharge_kw = 0.5, lv_charge_efficiency = 0.9,
           start_stop_min_coolant_c = 40, converter_lockup_speed_mps = 0, converter_slip = 0;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("engine", &Params::engine, "engine", "Combustion engine (e.g. engine.curves).");
    hevsim_powertrain::declare_gearbox(s, "schedule",
                                       "A conventional car shifts by itself; US test cycles prescribe no gears.");
    s.boolean("kickdown", &Params::kickdown,
              "Schedule: shift down further while the engine cannot give the torque in the scheduled gear (within "
              "its maximum speed).")
        .def(false)
        .reason("Off by default: the schedule alone, on shaft speed (MODEL.md's example prescribes its gears).");
    s.boolean("start_stop", &Params::start_stop,
              "Key-off start-stop: the engine is off at standstill, the 12 V battery powers the accessories.")
        .def(false)
        .reason("Off by default: the simplest conventional car idles at standstill.");
    s.number("alternator_efficiency", &Params::alternator_efficiency, "",
             "Mechanical to electrical efficiency for the accessories.")
        .def(0.6)
        .gt(0)
        .le(1)
        .reason("Typical claw-pole alternator efficiency at part load (50-65 %).");
    s.number("lv_usable_kwh", &Params::lv_usable_kwh, "kWh",
             "Start-stop: 12 V battery energy the accessories may take before the engine must run.")
        .def(0.1)
        .gt(0)
        .le(10)
        .reason(
            "A 60 Ah 12 V battery holds 0.72 kWh; start-stop systems use about 15 % of it to keep the "
            "restart safe.");
    s.number("lv_recharge_kw", &Params::lv_recharge_kw, "kW",
             "Start-stop: most electrical power the alternator puts back into the 12 V battery.")
        .def(0.5)
        .gt(0)
        .le(10)
        .reason("About 35 A at 14 V: a typical charge current of a regulated 12 V lead-acid battery.");
    s.number("lv_charge_efficiency", &Params::lv_charge_efficiency, "",
             "Start-stop: share of the recharge power the 12 V battery stores (its round trip).")
        .def(0.9)
        .gt(0)
        .le(1)
        .reason("Lead-acid (AGM) charge efficiency of 85-95 % at partial state of charge.");
    s.number("start_stop_min_coolant_c", &Params::start_stop_min_coolant_c, "degC",
             "Start-stop: the engine is keyed off only when its coolant is at least this warm (engines with a "
             "thermal model).")
        .def(40.0)
        .ge(-100)
        .le(150)
        .reason(
            "Start-stop systems keep a cold engine running (catalyst and cabin heat); 40 degC is an "
            "assumption.");
    s.number("converter_lockup_speed_mps", &Params::converter_lockup_speed_mps, "m/s",
             "Torque converter: below this vehicle speed it is not locked up (it slips; 0: a clutch, no converter).")
        .def(0.0)
        .ge(0)
        .le(60)
        .reason("0 keeps a plain clutch that slips only below idle speed (MODEL.md's example has no converter).");
    s.number("converter_slip", &Params::converter_slip, "",
             "Torque converter: speed slip s while unlocked (the engine turns at w / (1 - s)).")
        .def(0.0)
        .ge(0)
        .lt(1)
        .reason("0: no slip loss; typical converters slip 5-15 % at part load before lock-up.");
    return s;
  }

  ConventionalPowertrain(const Params& p, hevsim::Context& ctx) : p_(p), dt_(ctx.time_step_s()) {
    engine_ = ctx.create<hevsim::Engine>(p.engine);
    engine_type_ = p.engine.find("type")->text();
    thermal_ = !std::isnan(engine_->coolant_temp_c());
  }

  std::vector<hevsim::ControlVariable> control_space() const override {
    if (p_.gear_source != "control") return {};
    return {hevsim_powertrain::gear_control(p_)};
  }
  hevsim::Control default_control() const override {
    hevsim::Control c;
    c.value[0] = 1;
    return c;
  }
  bool needs_battery() const override { return false; }
  std::vector<std::string> loss_names() const override {
    return {"engine", "gear", "engine_drag", "clutch", "alternator", "inertia", "lv_battery"};
  }
  std::vector<std::string> channel_names() const override {
    std::vector<std::string> c{"gear", "engine_speed_rad_s", "engine_torque_nm", "engine_on", "lv_deficit_kj"};
    if (thermal_) c.push_back("coolant_temp_c");
    return c;
  }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (plan.demand && plan.demand->at != hevsim::LoadPoint::wheel)
      report.error("",
                   "powertrain.conventional needs the load at the wheels (the vehicle gives a measured "
                   "electrical load)");
    hevsim_powertrain::check_gears(p_, plan, report);
  }
  void begin(const hevsim::PowertrainRun& run) override {
    run_ = run;
    if (run.demand->at != hevsim::LoadPoint::wheel)
      throw hevsim::RuntimeError(
          "powertrain.conventional needs the load at the wheels (got a measured electrical load)");
    gears_ = hevsim_powertrain::plan_gears(p_, *run.demand, "powertrain.conventional");
  }
  void reset() override {
    fuel_kj_ = lv_kj_ = lv_out_kj_ = off_s_ = 0;
    restarts_ = 0;
    was_off_ = false;
    engine_->reset();
  }
  std::size_t mode() const override { return 0; }

  void evaluate(std::size_t k, std::size_t, const hevsim::Control& c, hevsim::Flows& out) const override {
    const hevsim::Demand& d = *run_.demand;
    planned({gears_[k], d.speed_mps[k], d.accel_mps2[k], d.wheel_force_n[k]}, c, out);
  }
  /// The gear as the run takes it: gear_source cycle, the point's channel `gear`; control, the
  /// strategy's; schedule, the schedule's without a history (point_gear).
  void evaluate_at(const hevsim::OperatingPoint& p, std::size_t, const hevsim::Control& c,
                   hevsim::Flows& out) const override {
    if (p.at != hevsim::LoadPoint::wheel)
      throw hevsim::RuntimeError(
          "powertrain.conventional needs the load at the wheels (got a measured electrical load)");
    int gear = 0;
    if (p_.gear_source == "cycle") {
      const double* g = p.channel("gear");
      if (!g)
        throw hevsim::RuntimeError("powertrain.conventional: gear_source cycle, but the operating point has no gear");
      gear = std::clamp(static_cast<int>(std::lround(*g)), 1, static_cast<int>(p_.gear_ratios.size()));
    } else if (p_.gear_source == "schedule") {
      gear = hevsim_powertrain::point_gear(p_, p.speed_mps);
    }
    planned({gear, p.speed_mps, p.accel_mps2, p.wheel_force_n}, c, out);
  }
  void step(std::size_t k, const hevsim::Control& c, hevsim::Bus& bus, hevsim::Flows& out) override {
    const double t = run_.trace->time_s[k];
    const bool off = p_.start_stop && !(run_.demand->speed_mps[k] > 0) && warm_enough();
    // Why decided first: the bus's loads (the OBD scheduler's draw) depend on whether the engine runs.
    const double other = bus.other_loads_kw(off ? hevsim::EngineState::off : hevsim::EngineState::delivering);
    if (off && lv_kj_ + other * dt_ <= p_.lv_usable_kwh * 3600.0) {
      key_off(other, out);
      lv_kj_ += other * dt_;
      lv_out_kj_ += other * dt_;
      off_s_ += dt_;
      was_off_ = true;
    } else {
      const double rch = lv_kj_ > 0 ? std::min(p_.lv_recharge_kw, lv_kj_ / (p_.lv_charge_efficiency * dt_)) : 0.0;
      const hevsim::Demand& d = *run_.demand;
      const Load L{gears_[k], d.speed_mps[k], d.accel_mps2[k], d.wheel_force_n[k]};
      hevsim::guarded(engine_type_, "fuel_kw()", k, t, [&] { compute(L, c, other, rch, out); });
      lv_kj_ = std::max(0.0, lv_kj_ - p_.lv_charge_efficiency * rch * dt_);
      warm_up(out);
      if (was_off_) ++restarts_;
      was_off_ = false;
    }
    hevsim::check_finite(out.fuel_kw, engine_type_, k, t, "fuel power");
    out.channel[kLvDeficit] = lv_kj_;
    fuel_kj_ += out.fuel_kw * dt_;
  }

  double fuel_lhv_mj_per_kg() const override { return engine_->fuel_lhv_mj_per_kg(); }
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["engine_type"] = engine_type_;
    j["gear_source"] = p_.gear_source;
    j["fuel_lhv_mj_per_kg"] = engine_->fuel_lhv_mj_per_kg();
    j["fuel_g"] = fuel_kj_ / engine_->fuel_lhv_mj_per_kg();
    j["engine"] = engine_->summary();
    if (p_.start_stop) {
      hevsim::Json s = hevsim::Json::object();
      s["engine_off_s"] = off_s_;
      s["restarts"] = static_cast<unsigned long>(restarts_);
      s["lv_accessory_kwh"] = lv_out_kj_ / 3600.0;
      // Why reported: a deficit left at the end is accessory energy the run's fuel has not paid for yet.
      s["lv_deficit_end_kwh"] = lv_kj_ / 3600.0;
      j["start_stop"] = s;
    }
    return j;
  }

 private:
  /// One interval's load: the planned gear (0: the strategy's) and the wheel side.
  struct Load {
    int gear;
    double v, a, force_n;
  };

  /// evaluate(): the run's flows with the accessories on the alternator and no 12 V recharge.
  void planned(const Load& L, const hevsim::Control& c, hevsim::Flows& out) const {
    out = hevsim::Flows{};
    if (p_.start_stop && !(L.v > 0)) {
      key_off(run_.accessory_kw, out);
      return;
    }
    compute(L, c, run_.accessory_kw, 0.0, out);
    // Why: a planner minimising fuel would otherwise choose gears in which the engine cannot follow
    // the trace (less work, less fuel) or would turn faster than it can.
    out.feasible = !(out.trace_miss_kw > 1e-9) && out.channel[kSpeed] <= engine_->max_speed_rad_s();
  }

  bool warm_enough() const { return !thermal_ || engine_->coolant_temp_c() >= p_.start_stop_min_coolant_c; }

  /// Keyed off at standstill: the 12 V battery powers the bus's other loads.
  void key_off(double other, hevsim::Flows& out) const {
    out.other_loads_kw = other;
    out.loss_kw[kLv] = -other;
    out.engine = hevsim::EngineState::off;
    out.channel[kGearChan] = 1;
    if (thermal_) out.channel[kCoolant] = engine_->coolant_temp_c();
  }

  /// The run's warm-up: the fuel of the warm engine times the factor at the present temperature
  /// (the extra fuel is engine loss); then the temperature advances over the interval.
  void warm_up(hevsim::Flows& out) {
    const double brake_kw = out.channel[kSpeed] * out.channel[kTorque] / 1000.0;
    const double factor = engine_->warmup_fuel_factor();
    const double extra = out.fuel_kw * (factor - 1.0);
    out.fuel_kw += extra;
    out.loss_kw[kEngine] += extra;
    if (thermal_) out.channel[kCoolant] = engine_->coolant_temp_c();
    engine_->advance(dt_, out.fuel_kw, std::max(0.0, brake_kw));
  }

  /// One interval with the engine running; the alternator carries `other` plus the 12 V recharge `rch`.
  void compute(const Load& in, const hevsim::Control& c, double other, double rch, hevsim::Flows& out) const {
    int gear = in.gear > 0
                   ? in.gear
                   : std::clamp(static_cast<int>(std::lround(c.value[0])), 1, static_cast<int>(p_.gear_ratios.size()));
    hevsim_powertrain::ShaftLoad L = hevsim_powertrain::shaft_load(p_, gear, in.v, in.a, in.force_n);
    const double alt_in = (other + rch) / p_.alternator_efficiency;  // kW the alternator takes from the engine
    const bool unlocked = in.v < p_.converter_lockup_speed_mps;
    // Kick-down: a lower gear while the scheduled one asks more torque than the engine has.
    while (p_.kickdown && in.gear > 0 && gear > 1 && L.tg > 0 && short_of_torque(L, alt_in, unlocked)) {
      const hevsim_powertrain::ShaftLoad lower = hevsim_powertrain::shaft_load(p_, gear - 1, in.v, in.a, in.force_n);
      if (engine_speed(lower, unlocked) > engine_->max_speed_rad_s()) break;
      L = lower;
      --gear;
    }
    out.other_loads_kw = other;
    out.loss_kw[kAlternator] = alt_in - other - rch;
    out.loss_kw[kLv] = rch;
    out.channel[kGearChan] = gear;
    out.channel[kEngineOn] = 1;
    out.engine = hevsim::EngineState::delivering;
    if (!(L.w > 0))
      idle(alt_in, 0.0, L, out);
    else if (L.tg > 0)
      drive(L, alt_in, unlocked, out);
    else if (L.w >= engine_->idle_speed_rad_s() && !unlocked)
      coast(L, alt_in, out);
    else
      idle(alt_in, -L.tg * L.w / 1000.0, L, out);
  }

  /// Idling declutched with the accessories on the engine; the brakes take `friction_kw`.
  void idle(double alt_in, double friction_kw, const hevsim_powertrain::ShaftLoad& L, hevsim::Flows& out) const {
    const double w_idle = engine_->idle_speed_rad_s();
    const double te = alt_in * 1000.0 / w_idle;
    double fuel = 0;
    engine_fuel(w_idle, te, fuel);
    if (L.w > 0) {
      double wheel = 0, gear_loss = 0;
      hevsim_powertrain::gear_out(p_, L.tg, L.w, wheel, gear_loss);
      out.wheel_kw = wheel + friction_kw;
      out.friction_brake_kw = friction_kw;
      out.loss_kw[kGear] = gear_loss;
    }
    out.fuel_kw = fuel;
    out.loss_kw[kEngine] = fuel - alt_in;
    out.channel[kSpeed] = w_idle;
    out.channel[kTorque] = te;
  }

  /// Engine speed while driving: with the shaft, or faster with the clutch or converter slipping.
  double engine_speed(const hevsim_powertrain::ShaftLoad& L, bool unlocked) const {
    return std::max(unlocked ? L.w / (1.0 - p_.converter_slip) : L.w, engine_->idle_speed_rad_s());
  }
  /// Whether driving needs more brake torque than the engine has at its speed.
  bool short_of_torque(const hevsim_powertrain::ShaftLoad& L, double alt_in, bool unlocked) const {
    const double w_eng = engine_speed(L, unlocked);
    return L.tg + engine_->inertia_kg_m2() * L.dw + alt_in * 1000.0 / w_eng > engine_->max_torque_nm(w_eng);
  }

  /// Driving: the engine turns with the shaft, or faster with the clutch or converter slipping.
  void drive(const hevsim_powertrain::ShaftLoad& L, double alt_in, bool unlocked, hevsim::Flows& out) const {
    const double inertia = engine_->inertia_kg_m2() * L.dw;
    const double w_eng = engine_speed(L, unlocked);
    const double t_acc = alt_in * 1000.0 / w_eng;
    double te = L.tg + inertia + t_acc;
    // Above its highest speed the engine gives nothing: the request is trace miss (never free fuel).
    const double tmax = w_eng <= engine_->max_speed_rad_s() ? engine_->max_torque_nm(w_eng) : 0.0;
    double miss = 0;
    if (te > tmax) {
      miss = te - tmax;
      te = tmax;
    }
    if (te < 0) te = 0;  // the inertia of a decelerating engine covers the load
    double fuel = 0;
    engine_fuel(w_eng, te, fuel);
    const double tg = L.tg - miss;
    double wheel = 0, gear_loss = 0;
    hevsim_powertrain::gear_out(p_, tg, L.w, wheel, gear_loss);
    out.fuel_kw = fuel;
    out.wheel_kw = wheel;
    out.trace_miss_kw = std::max(0.0, L.wheel_kw - wheel);
    out.loss_kw[kEngine] = fuel - te * w_eng / 1000.0;
    out.loss_kw[kGear] = gear_loss;
    out.loss_kw[kClutch] =
        (te - tg - inertia - t_acc) * w_eng / 1000.0 + tg * (w_eng - L.w) / 1000.0;  // slip (and rounding)
    out.loss_kw[kInertia] = inertia * w_eng / 1000.0;
    out.channel[kSpeed] = w_eng;
    out.channel[kTorque] = te;
  }

  /// Braking or coasting coupled above idle speed: the fuel-cut engine drags, the alternator's load
  /// and the inertia are on the shaft too; the brakes take the rest.
  void coast(const hevsim_powertrain::ShaftLoad& L, double alt_in, hevsim::Flows& out) const {
    double wheel = 0, gear_loss = 0;
    hevsim_powertrain::gear_out(p_, L.tg, L.w, wheel, gear_loss);
    out.loss_kw[kGear] = gear_loss;
    const double inertia = engine_->inertia_kg_m2() * L.dw;
    const double drag = engine_->drag_torque_nm(L.w);
    const double t_acc = alt_in * 1000.0 / L.w;
    const double absorbed = drag + inertia + t_acc;  // torque the engine side takes from the shaft
    double te = 0;
    double brake = L.tg + absorbed;  // <= 0 means the brakes must add braking
    if (brake > 0) {
      // The drag and accessories need more than the braking gives: the engine fires for the rest.
      te = brake;
      brake = 0;
    }
    double fuel = 0;
    engine_fuel(L.w, te, fuel);
    const double friction = -brake * L.w / 1000.0;
    out.fuel_kw = fuel;
    out.wheel_kw = wheel + friction;
    out.friction_brake_kw = friction;
    out.loss_kw[kEngine] = fuel - te * L.w / 1000.0;
    out.loss_kw[kDrag] = drag * L.w / 1000.0;
    out.loss_kw[kInertia] = inertia * L.w / 1000.0;
    out.engine = te > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::fired;
    out.channel[kSpeed] = L.w;
    out.channel[kTorque] = te;
  }

  /// Fuel for brake torque te at w, at least the idle fuel when idling without load.
  void engine_fuel(double w, double te, double& fuel) const {
    fuel = 0;
    if (te > 0) {
      if (!engine_->fuel_kw(w, te, fuel)) fuel = 0;
      if (w <= engine_->idle_speed_rad_s()) fuel = std::max(fuel, engine_->idle_fuel_kw());
    } else if (w <= engine_->idle_speed_rad_s()) {
      fuel = engine_->idle_fuel_kw();
    }
  }

  Params p_;
  double dt_;
  hevsim::Owned<hevsim::Engine> engine_;
  std::string engine_type_;
  bool thermal_ = false;
  hevsim::PowertrainRun run_;
  std::vector<int> gears_;
  double fuel_kj_ = 0, lv_kj_ = 0, lv_out_kj_ = 0, off_s_ = 0;
  std::size_t restarts_ = 0;
  bool was_off_ = false;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Powertrain, ConventionalPowertrain, "powertrain.conventional",
              "Conventional vehicle: engine, clutch or torque converter, multi-speed gearbox, optional key-off "
              "start-stop with a 12 V battery, no HV battery")
