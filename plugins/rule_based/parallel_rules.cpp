// strategy.parallel_rules: a rule-based strategy for a parallel hybrid's torque split (the control
// `torque_split` u of powertrain.parallel: 1 electric, 0 engine only, < 0 the engine charges).
//   braking (wheel power <= 0):                   u = 1 (the machine regenerates, the engine decoupled)
//   electric: wheel power <= ev_max_power_kw, speed <= ev_max_speed_mps and SOC >= ev_min_soc_pct:  u = 1
//   engine otherwise, with an SOC-sustaining offset: u = clamp(gain * (SOC - soc_target_pct), min_split, max_split)
//             (below the target the engine charges through the machine, above it the machine assists).
#include <algorithm>
#include <hevsim/plugin.hpp>

namespace {

using hevsim::format_number;

class ParallelRules final : public hevsim::Strategy {
 public:
  struct Params {
    double ev_max_power_kw, ev_max_speed_mps, ev_min_soc_pct, soc_target_pct, gain_per_pct, min_split, max_split;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("ev_max_power_kw", &Params::ev_max_power_kw, "kW", "Electric driving up to this wheel power.")
        .def(6.0)
        .ge(0)
        .le(1000)
        .reason(
            "A small engine runs inefficiently below a few kW at the wheels; the example's machine gives about 20 kW.");
    s.number("ev_max_speed_mps", &Params::ev_max_speed_mps, "m/s", "Electric driving up to this speed.")
        .def(12.5)
        .ge(0)
        .le(100)
        .reason("About 45 km/h: urban driving, where the engine would run at low load.");
    s.number("ev_min_soc_pct", &Params::ev_min_soc_pct, "%", "No electric driving below this SOC.")
        .def(50.0)
        .ge(0)
        .le(100)
        .reason("Keeps a margin above the example's 40 % floor.");
    s.number("soc_target_pct", &Params::soc_target_pct, "%", "SOC the engine's charge offset steers to.")
        .def(55.5)
        .ge(0)
        .le(100)
        .reason("The parallel example's terminal window 55 .. 56 % (MODEL.md), its middle.");
    s.number("gain_per_pct", &Params::gain_per_pct, "1/%",
             "Torque split per % of SOC above the target while the engine runs.")
        .def(0.05)
        .ge(0)
        .le(10)
        .reason("5 % SOC below the target makes the engine carry 1.25 times the load (u = -0.25).");
    s.number("min_split", &Params::min_split, "", "Lowest split while the engine runs (most charging).")
        .def(-0.5)
        .ge(-1)
        .le(1)
        .reason("Limits the engine's extra torque to half the load.");
    s.number("max_split", &Params::max_split, "", "Highest split while the engine runs (most assist).")
        .def(0.3)
        .ge(-1)
        .lt(1)
        .reason("The machine assists with at most 30 % of the shaft torque when the SOC is high.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.min_split <= p.max_split))
        out.error("min_split", "must not exceed max_split = " + format_number(p.max_split) + " (got " +
                                   format_number(p.min_split) + ")");
    });
    return s;
  }
  ParallelRules(const Params& p, hevsim::Context&) : p_(p) {}

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (find(plan.controls) < 0)
      report.error("type", "strategy.parallel_rules decides 'torque_split' (powertrain.parallel); powertrain '" +
                               plan.powertrain_type + "' does not offer it");
  }
  void prepare(const hevsim::Plan& plan) override {
    const long i = find(plan.controls);
    if (i < 0) throw hevsim::RuntimeError("strategy.parallel_rules: no control 'torque_split'");
    index_ = static_cast<std::size_t>(i);
    ev_s_ = 0;
  }
  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    hevsim::StrategyOutput o;
    o.mode = 1;
    double u;
    if (in.wheel_power_kw <= 0) {
      u = 1.0;
    } else if (in.wheel_power_kw <= p_.ev_max_power_kw && in.speed_mps <= p_.ev_max_speed_mps &&
               in.soc_pct >= p_.ev_min_soc_pct) {
      u = 1.0;
      ev_s_ += in.dt_s;
    } else {
      u = std::clamp(p_.gain_per_pct * (in.soc_pct - p_.soc_target_pct), p_.min_split, p_.max_split);
    }
    o.control.value[index_] = u;
    return o;
  }
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["electric_driving_s"] = ev_s_;
    return j;
  }

 private:
  static long find(const std::vector<hevsim::ControlVariable>& vars) {
    for (std::size_t i = 0; i < vars.size(); ++i)
      if (vars[i].name == "torque_split") return static_cast<long>(i);
    return -1;
  }
  Params p_;
  std::size_t index_ = 0;
  double ev_s_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(
    hevsim::Strategy, ParallelRules, "strategy.parallel_rules",
    "Rule-based torque split for parallel hybrids: electric at low power and speed, engine with an SOC offset above")
