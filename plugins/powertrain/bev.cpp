// powertrain.bev: battery-electric: the traction drive (a `motor` section: motor behind its
// single-speed gear) on the HV battery, nothing else.
//   P_batt = P_trac + P_other   (P_other: accessories + OBD from the bus)
// Within the bus's limits: the drive gets at most what the battery can deliver after the other
// loads (the rest of a motoring request is trace miss), and regenerates at most what the battery
// can take plus the other loads (the rest is friction braking). No controls, one mode.
// Balance per interval, exact: P_batt = wheel + motor + gear losses + P_other.
#include <algorithm>
#include <hevsim/checks.hpp>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>

namespace {

class BevPowertrain final : public hevsim::Powertrain {
 public:
  struct Params {
    hevsim::Value motor;
    double charger_kw;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("motor", &Params::motor, "motor", "Traction drive: motor behind its single-speed gear (eq. 4).");
    s.number("charger_kw", &Params::charger_kw, "kW", "On-board charger AC rating.")
        .def(6.6)
        .gt(0)
        .le(1000)
        .reason(
            "A common Level-2 on-board charger rating (not from a data sheet); reports read only that a BEV has a "
            "plug, the rating changes no figure.");
    return s;
  }
  double charger_kw() const override { return p_.charger_kw; }
  BevPowertrain(const Params& p, hevsim::Context& ctx) : p_(p) {
    motor_ = ctx.create<hevsim::Motor>(p.motor);
    motor_type_ = p.motor.find("type")->text();
  }

  std::vector<hevsim::ControlVariable> control_space() const override { return {}; }
  std::vector<std::string> loss_names() const override { return {"motor", "gear"}; }
  std::vector<std::string> channel_names() const override {
    return {"motor_elec_kw", "motor_speed_rpm", "motor_torque_nm"};
  }

  void begin(const hevsim::PowertrainRun& run) override {
    run_ = run;
    plan_load_.clear();
  }
  void reset() override {}
  std::size_t mode() const override { return 0; }

  void plan_controls(const std::vector<hevsim::Control>&) const override {
    if (!plan_load_.empty()) return;
    const hevsim::Demand& d = *run_.demand;
    const std::size_t n = run_.trace->size() - 1;
    plan_load_.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      plan_load_[k] = traction(k, 1e18, 1e18).elec_kw + (d.at == hevsim::LoadPoint::bus ? 0.0 : run_.accessory_kw);
  }
  void evaluate(std::size_t k, std::size_t, const hevsim::Control&, hevsim::Flows& out) const override {
    out = hevsim::Flows{};
    if (plan_load_.empty()) throw hevsim::RuntimeError("powertrain.bev: evaluate() before plan_controls()");
    out.battery_kw = plan_load_[k];
  }
  void evaluate_at(const hevsim::OperatingPoint& p, std::size_t, const hevsim::Control&,
                   hevsim::Flows& out) const override {
    out = hevsim::Flows{};
    if (p.at != hevsim::LoadPoint::wheel) {
      out.battery_kw = p.power_kw + (p.at == hevsim::LoadPoint::bus ? 0.0 : run_.accessory_kw);
      return;
    }
    // Why no guarded(): a point has no step; the planner that asks names the point.
    const hevsim::MotorStep m = motor_->step(p.wheel_power_kw, p.speed_mps, 1e18, 1e18);
    out.battery_kw = m.elec_kw + run_.accessory_kw;
  }

  void step(std::size_t k, const hevsim::Control&, hevsim::Bus& bus, hevsim::Flows& out) override {
    const double t = run_.trace->time_s[k];
    const double other = bus.other_loads_kw(hevsim::EngineState::off);
    const hevsim::Demand& d = *run_.demand;
    double regen_cap = 0, drive_cap = 0;
    if (d.at == hevsim::LoadPoint::wheel) {
      if (d.wheel_power_kw[k] < 0)
        regen_cap = std::max(0.0, bus.max_charge_kw() + other);
      else if (d.wheel_power_kw[k] > 0)
        drive_cap = std::max(0.0, bus.max_discharge_kw() - other);
    }
    const hevsim::MotorStep m = traction(k, regen_cap, drive_cap);
    hevsim::check_finite(m.elec_kw, motor_type_, k, t, "electrical power");
    out.battery_kw = m.elec_kw + other;
    out.other_loads_kw = other;
    out.wheel_kw = d.at == hevsim::LoadPoint::wheel ? m.wheel_kw : m.elec_kw;
    out.trace_miss_kw = m.shortfall_kw;
    out.friction_brake_kw = m.friction_brake_kw;
    out.loss_kw[0] = m.loss_kw;
    out.loss_kw[1] = m.gear_loss_kw;
    out.channel[0] = m.elec_kw;
    out.channel[1] = m.speed_rpm;
    out.channel[2] = m.torque_nm;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["motor_type"] = motor_type_;
    j["motor"] = motor_->summary();
    return j;
  }

 private:
  Params p_;
  /// The drive's step, or the measured electrical load as a step without losses.
  hevsim::MotorStep traction(std::size_t k, double regen_cap, double drive_cap) const {
    const hevsim::Demand& d = *run_.demand;
    if (d.at != hevsim::LoadPoint::wheel) {
      hevsim::MotorStep m;
      m.elec_kw = d.power_kw[k];
      return m;
    }
    return hevsim::guarded(motor_type_, "step()", k, run_.trace->time_s[k],
                           [&] { return motor_->step(d.wheel_power_kw[k], d.speed_mps[k], regen_cap, drive_cap); });
  }

  hevsim::Owned<hevsim::Motor> motor_;
  std::string motor_type_;
  hevsim::PowertrainRun run_;
  mutable std::vector<double> plan_load_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Powertrain, BevPowertrain, "powertrain.bev",
              "Battery-electric: the traction motor on the HV battery, within the battery's limits")
