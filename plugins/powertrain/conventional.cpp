// powertrain.conventional: an engine through a clutch and a multi-speed gearbox (gearbox.hpp), no
// HV battery. Per interval (shaft speed w, acceleration dw, gearbox torque T_g):
//   T = T_g + J_e dw + T_acc,  T_acc = P_other / (eta_alt w)   (accessories and OBD through the alternator)
//   driving (T_g > 0): the engine gives T; below idle speed the clutch slips: the engine turns at
//   idle speed and the slip T (w_idle - w) is a loss; above its maximum torque the rest is trace miss.
//   braking or coasting (T_g <= 0): fuel cut, the engine's drag T_e0(w) and the friction brakes
//   take the braking; below idle speed the engine idles declutched.
//   standstill: the engine idles (idle fuel + accessories), or is off with start_stop when the bus
//   has nothing to power.
// Control: none, or `gear` with gear_source control. Losses: engine, gear, engine_drag, clutch,
// alternator, inertia (J_e w dw, either sign). Balance per interval, exact:
//   fuel = wheel + losses + P_other,  wheel = delivered wheel power + friction braking.
#include <algorithm>
#include <cmath>
#include <hevsim/checks.hpp>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>

#include "gearbox.hpp"

namespace {

using hevsim_powertrain::GearboxParams;

class ConventionalPowertrain final : public hevsim::Powertrain {
 public:
  struct Params : GearboxParams {
    hevsim::Value engine;
    bool start_stop = false;
    double alternator_efficiency = 0.6;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("engine", &Params::engine, "engine", "Combustion engine (e.g. engine.curves).");
    hevsim_powertrain::declare_gearbox(s, "schedule",
                                       "A conventional car shifts by itself; US test cycles prescribe no gears.");
    s.boolean("start_stop", &Params::start_stop, "Engine off at standstill (when the bus has nothing to power).")
        .def(false)
        .reason("Off by default: the simplest conventional car idles at standstill.");
    s.number("alternator_efficiency", &Params::alternator_efficiency, "",
             "Mechanical to electrical efficiency for the accessories.")
        .def(0.6)
        .gt(0)
        .le(1)
        .reason("Typical claw-pole alternator efficiency at part load (50-65 %).");
    return s;
  }

  ConventionalPowertrain(const Params& p, hevsim::Context& ctx) : p_(p), dt_(ctx.time_step_s()) {
    engine_ = ctx.create<hevsim::Engine>(p.engine);
    engine_type_ = p.engine.find("type")->text();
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
    return {"engine", "gear", "engine_drag", "clutch", "alternator", "inertia"};
  }
  std::vector<std::string> channel_names() const override { return {"gear", "engine_speed_rad_s", "engine_torque_nm"}; }

  void begin(const hevsim::PowertrainRun& run) override {
    run_ = run;
    if (run.demand->at != hevsim::LoadPoint::wheel)
      throw hevsim::RuntimeError(
          "powertrain.conventional needs the load at the wheels (got a measured electrical load)");
    gears_ = hevsim_powertrain::plan_gears(p_, *run.demand, "powertrain.conventional");
  }
  void reset() override { fuel_kj_ = 0; }
  std::size_t mode() const override { return 0; }

  void evaluate(std::size_t k, std::size_t, const hevsim::Control& c, hevsim::Flows& out) const override {
    out = hevsim::Flows{};
    compute(k, c, run_.accessory_kw, out);
  }
  void step(std::size_t k, const hevsim::Control& c, hevsim::Bus& bus, hevsim::Flows& out) override {
    const double t = run_.trace->time_s[k];
    // Whether the engine runs is known before the bus's loads (it runs unless stopped by start-stop
    // at standstill, and then only with nothing to power).
    const double other = bus.other_loads_kw(hevsim::EngineState::delivering);
    hevsim::guarded(engine_type_, "fuel_kw()", k, t, [&] { compute(k, c, other, out); });
    hevsim::check_finite(out.fuel_kw, engine_type_, k, t, "fuel power");
    fuel_kj_ += out.fuel_kw * dt_;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["engine_type"] = engine_type_;
    j["gear_source"] = p_.gear_source;
    j["fuel_lhv_mj_per_kg"] = engine_->fuel_lhv_mj_per_kg();
    j["fuel_g"] = fuel_kj_ / engine_->fuel_lhv_mj_per_kg();
    return j;
  }

 private:
  void compute(std::size_t k, const hevsim::Control& c, double other, hevsim::Flows& out) const {
    const hevsim::Demand& d = *run_.demand;
    const int gear = gears_[k] > 0 ? gears_[k]
                                   : std::clamp(static_cast<int>(std::lround(c.value[0])), 1,
                                                static_cast<int>(p_.gear_ratios.size()));
    const hevsim_powertrain::ShaftLoad L =
        hevsim_powertrain::shaft_load(p_, gear, d.speed_mps[k], d.accel_mps2[k], d.wheel_force_n[k]);
    const double w_idle = engine_->idle_speed_rad_s();
    const double alt_in = other / p_.alternator_efficiency;  // kW the accessories take from the engine
    out.other_loads_kw = other;
    out.loss_kw[4] = alt_in - other;
    out.channel[0] = gear;
    out.engine = hevsim::EngineState::delivering;
    double fuel = 0;
    if (!(L.w > 0)) {
      // Standstill: idle with the accessories on the engine, or off.
      if (p_.start_stop && other == 0.0) {
        out.engine = hevsim::EngineState::off;
        return;
      }
      const double te = alt_in * 1000.0 / w_idle;
      engine_fuel(w_idle, te, fuel);
      out.fuel_kw = fuel;
      out.loss_kw[0] = fuel - alt_in;
      out.channel[1] = w_idle;
      out.channel[2] = te;
      return;
    }
    const double inertia = engine_->inertia_kg_m2() * L.dw;
    if (L.tg > 0) {
      // Driving: the engine turns with the shaft, or at idle speed with the clutch slipping.
      const double w_eng = std::max(L.w, w_idle);
      const double t_acc = alt_in * 1000.0 / w_eng;
      double te = L.tg + inertia + t_acc;
      const double tmax = engine_->max_torque_nm(w_eng);
      double miss = 0;
      if (te > tmax) {
        miss = te - tmax;
        te = tmax;
      }
      if (te < 0) te = 0;  // the inertia of a decelerating engine covers the load
      engine_fuel(w_eng, te, fuel);
      const double tg = L.tg - miss;
      double wheel = 0, gear_loss = 0;
      hevsim_powertrain::gear_out(p_, tg, L.w, wheel, gear_loss);
      out.fuel_kw = fuel;
      out.wheel_kw = wheel;
      out.trace_miss_kw = std::max(0.0, L.wheel_kw - wheel);
      out.loss_kw[0] = fuel - te * w_eng / 1000.0;
      out.loss_kw[1] = gear_loss;
      out.loss_kw[3] =
          (te - tg - inertia - t_acc) * w_eng / 1000.0 + tg * (w_eng - L.w) / 1000.0;  // clutch slip (and rounding)
      out.loss_kw[5] = inertia * w_eng / 1000.0;
      out.channel[1] = w_eng;
      out.channel[2] = te;
      return;
    }
    // Braking or coasting: above idle speed the coupled, fuel-cut engine drags; the alternator's
    // load and the inertia are on the shaft too; the brakes take the rest. Below idle speed the
    // engine idles declutched and the brakes take everything.
    double wheel = 0, gear_loss = 0;
    hevsim_powertrain::gear_out(p_, L.tg, L.w, wheel, gear_loss);
    out.loss_kw[1] = gear_loss;
    if (L.w >= w_idle) {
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
      engine_fuel(L.w, te, fuel);
      const double friction = -brake * L.w / 1000.0;
      out.fuel_kw = fuel;
      out.wheel_kw = wheel + friction;
      out.friction_brake_kw = friction;
      out.loss_kw[0] = fuel - te * L.w / 1000.0;
      out.loss_kw[2] = drag * L.w / 1000.0;
      out.loss_kw[5] = inertia * L.w / 1000.0;
      out.engine = te > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::fired;
      out.channel[1] = L.w;
      out.channel[2] = te;
    } else {
      const double te = alt_in * 1000.0 / w_idle;
      engine_fuel(w_idle, te, fuel);
      const double friction = -L.tg * L.w / 1000.0;
      out.fuel_kw = fuel;
      out.wheel_kw = wheel + friction;
      out.friction_brake_kw = friction;
      out.loss_kw[0] = fuel - alt_in;
      out.channel[1] = w_idle;
      out.channel[2] = te;
    }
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
  hevsim::PowertrainRun run_;
  std::vector<int> gears_;
  double fuel_kj_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Powertrain, ConventionalPowertrain, "powertrain.conventional",
              "Conventional vehicle: engine, clutch and multi-speed gearbox, optional start-stop, no HV battery")
