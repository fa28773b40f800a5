// powertrain.fuel_cell (an example built out of tree against the installed SDK): a fuel-cell
// vehicle with a buffer battery. The traction drive is a shipped component (a `motor` section,
// e.g. motor.map); the fuel-cell system is this plugin's own:
//   P_fc (net electrical, the control)    in {0} or [min_power_kw, max_power_kw]
//   P_H2 = P_fc / eta(P_fc / max_power_kw) (eta: piecewise linear over the power fraction)
//   P_batt = P_trac + P_other - P_fc
// Losses: motor, gear (the drive's), fuel_cell (P_H2 - P_fc). Balance: P_H2 + P_batt = wheel + losses + P_other.
// Control `fc_power_kw`: candidates `power_levels` evenly spaced up to max_power_kw (and 0), so
// strategy.dp and strategy.ecms run on it unchanged.
#include <algorithm>
#include <hevsim/checks.hpp>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>

namespace {

class FuelCellPowertrain final : public hevsim::Powertrain {
 public:
  struct Params {
    hevsim::Value motor;
    double max_power_kw, min_power_kw;
    std::vector<double> efficiency_fraction, efficiency;
    int power_levels;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("motor", &Params::motor, "motor", "Traction drive (a shipped component such as motor.map).");
    s.number("max_power_kw", &Params::max_power_kw, "kW", "Largest net electrical power of the fuel-cell system.")
        .def(80.0)
        .gt(0)
        .le(1000)
        .reason("Example value: the class of a mid-size fuel-cell car's stack.");
    s.number("min_power_kw", &Params::min_power_kw, "kW", "Lowest power while on (below it the system is off).")
        .def(5.0)
        .ge(0)
        .le(1000)
        .reason("Example value: the system's own auxiliaries make lower net power wasteful.");
    s.numbers("efficiency_fraction", &Params::efficiency_fraction, "",
              "Power fractions (P / max) of the efficiency curve, increasing.")
        .def(std::vector<double>{0.05, 0.2, 0.5, 1.0})
        .min_items(2)
        .reason("Example curve: a peak near 20 % load.");
    s.numbers("efficiency", &Params::efficiency, "", "System efficiency (LHV) at those fractions.")
        .def(std::vector<double>{0.45, 0.58, 0.52, 0.42})
        .min_items(2)
        .reason("Example curve, typical of PEM systems.");
    s.integer("power_levels", &Params::power_levels, "", "Candidates offered to strategies (besides off).")
        .def(8)
        .ge(1)
        .le(200)
        .reason("Enough for a DP to trade stack efficiency against battery losses.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (p.efficiency.size() != p.efficiency_fraction.size())
        out.error("efficiency", "needs one value per efficiency_fraction");
      if (!(p.min_power_kw < p.max_power_kw)) out.error("min_power_kw", "must be below max_power_kw");
    });
    return s;
  }
  FuelCellPowertrain(const Params& p, hevsim::Context& ctx) : p_(p) {
    motor_ = ctx.create<hevsim::Motor>(p.motor);
    motor_type_ = p.motor.find("type")->text();
  }

  std::vector<hevsim::ControlVariable> control_space() const override {
    hevsim::ControlVariable v;
    v.name = "fc_power_kw";
    v.unit = "kW";
    v.max = p_.max_power_kw;
    v.candidates.push_back(0.0);
    for (int i = 0; i < p_.power_levels; ++i)
      v.candidates.push_back(p_.min_power_kw + (p_.max_power_kw - p_.min_power_kw) *
                                                   (p_.power_levels == 1 ? 1.0 : i / (p_.power_levels - 1.0)));
    return {v};
  }
  std::vector<std::string> loss_names() const override { return {"motor", "gear", "fuel_cell"}; }
  std::vector<std::string> channel_names() const override { return {"motor_elec_kw", "fc_power_kw"}; }

  void begin(const hevsim::PowertrainRun& run) override {
    run_ = run;
    plan_.clear();
  }
  void reset() override {}
  std::size_t mode() const override { return 0; }
  void plan_controls(const std::vector<hevsim::Control>&) const override {
    if (!plan_.empty()) return;
    const hevsim::Demand& d = *run_.demand;
    for (std::size_t k = 0; k < d.wheel_power_kw.size(); ++k)
      plan_.push_back(motor_->step(d.wheel_power_kw[k], d.speed_mps[k], 1e18, 1e18).elec_kw + run_.accessory_kw);
  }
  void evaluate(std::size_t k, std::size_t, const hevsim::Control& c, hevsim::Flows& out) const override {
    out = hevsim::Flows{};
    double h2 = 0;
    const double p = power(c.value[0]);
    if (!hydrogen(p, h2)) {
      out.feasible = false;
      return;
    }
    out.fuel_kw = h2;
    out.battery_kw = plan_[k] - p;
    out.engine = p > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::off;
  }
  void step(std::size_t k, const hevsim::Control& c, hevsim::Bus& bus, hevsim::Flows& out) override {
    const hevsim::Demand& d = *run_.demand;
    const double t = run_.trace->time_s[k];
    const double p = power(c.value[0]);
    double h2 = 0;
    if (!hydrogen(p, h2)) hevsim::fault("powertrain.fuel_cell", k, t, "fuel-cell power outside its range", p);
    const double other = bus.other_loads_kw(p > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::off);
    // The drive within the bus's headroom (the battery's limits plus the fuel cell's output).
    double regen = 0, drive = 0;
    if (d.wheel_power_kw[k] < 0)
      regen = std::max(0.0, bus.max_charge_kw() + other - p);
    else
      drive = std::max(0.0, bus.max_discharge_kw() + p - other);
    const hevsim::MotorStep m = hevsim::guarded(
        motor_type_, "step()", k, t, [&] { return motor_->step(d.wheel_power_kw[k], d.speed_mps[k], regen, drive); });
    hevsim::check_finite(m.elec_kw, motor_type_, k, t, "electrical power");
    out.fuel_kw = h2;
    out.battery_kw = m.elec_kw + other - p;
    out.other_loads_kw = other;
    out.wheel_kw = m.wheel_kw;
    out.trace_miss_kw = m.shortfall_kw;
    out.friction_brake_kw = m.friction_brake_kw;
    out.loss_kw[0] = m.loss_kw;
    out.loss_kw[1] = m.gear_loss_kw;
    out.loss_kw[2] = h2 - p;
    out.channel[0] = m.elec_kw;
    out.channel[1] = p;
    out.engine = p > 0 ? hevsim::EngineState::delivering : hevsim::EngineState::off;
  }

 private:
  double power(double cmd) const {
    return cmd < p_.min_power_kw * 0.5 ? 0.0 : std::clamp(cmd, p_.min_power_kw, p_.max_power_kw);
  }
  bool hydrogen(double p, double& h2) const {
    h2 = 0;
    if (p == 0.0) return true;
    if (p < p_.min_power_kw - 1e-9 || p > p_.max_power_kw + 1e-9) return false;
    const double f = p / p_.max_power_kw;
    const auto& x = p_.efficiency_fraction;
    const auto& y = p_.efficiency;
    std::size_t i = 0;
    while (i + 2 < x.size() && f > x[i + 1]) ++i;
    const double w = std::clamp((f - x[i]) / (x[i + 1] - x[i]), 0.0, 1.0);
    const double eta = y[i] + w * (y[i + 1] - y[i]);
    h2 = p / eta;
    return eta > 0;
  }
  Params p_;
  hevsim::Owned<hevsim::Motor> motor_;
  std::string motor_type_;
  hevsim::PowertrainRun run_;
  mutable std::vector<double> plan_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Powertrain, FuelCellPowertrain, "powertrain.fuel_cell",
              "Example (out of tree): fuel-cell system + buffer battery + a shipped traction motor")
