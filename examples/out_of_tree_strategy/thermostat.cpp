// strategy.thermostat_ramp: an example strategy plugin built outside the hevsim tree.
// A thermostat with hysteresis: the gen-set is commanded on when SOC falls below soc_on_pct and
// off when SOC reaches soc_off_pct. Unlike strategy.rule_based (one fixed operating point), the
// power command ramps: it starts at start_kw once the gen-set generates and rises by
// ramp_kw_per_s up to max_kw, so a long charge moves to the gen-set's stronger operating points.
#include <algorithm>
#include <hevsim/plugin.hpp>

namespace {

class ThermostatRamp final : public hevsim::Strategy {
 public:
  struct Params {
    double soc_on_pct, soc_off_pct, start_kw, max_kw, ramp_kw_per_s;
  };

  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("soc_on_pct", &Params::soc_on_pct, "%", "The gen-set is commanded on below this SOC.")
        .def(14.0)
        .gt(0)
        .lt(100);
    s.number("soc_off_pct", &Params::soc_off_pct, "%", "The gen-set is commanded off at or above this SOC.")
        .def(17.0)
        .gt(0)
        .le(100);
    s.number("start_kw", &Params::start_kw, "kW", "Electrical power requested when the gen-set starts generating.")
        .def(10.0)
        .gt(0)
        .le(1000);
    s.number("max_kw", &Params::max_kw, "kW", "Upper end of the power ramp.").def(30.0).gt(0).le(1000);
    s.number("ramp_kw_per_s", &Params::ramp_kw_per_s, "kW/s", "How fast the request rises while generating.")
        .def(0.2)
        .ge(0)
        .le(100)
        .reason("Example value: 10 kW to 30 kW in 100 s.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_on_pct < p.soc_off_pct)) out.error("soc_on_pct", "must be below soc_off_pct");
      if (!(p.start_kw <= p.max_kw)) out.error("start_kw", "must not exceed max_kw");
    });
    return s;
  }

  ThermostatRamp(const Params& p, hevsim::Context&) : p_(p) {}

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    if (!on_ && in.soc_pct < p_.soc_on_pct) {
      on_ = cs_ = true;
      request_kw_ = p_.start_kw;
      ++starts_;
    } else if (on_ && in.soc_pct >= p_.soc_off_pct) {
      on_ = false;
    }
    // Ramp only while the gen-set actually generates (not during its warm-up).
    if (on_ && in.engine == hevsim::EngineState::delivering)
      request_kw_ = std::min(p_.max_kw, request_kw_ + p_.ramp_kw_per_s * in.dt_s);
    peak_kw_ = std::max(peak_kw_, on_ ? request_kw_ : 0.0);

    hevsim::StrategyOutput o;
    o.mode = cs_ ? 1 : 0;
    o.control.value[index_] = on_ ? request_kw_ : 0.0;  // 0 = off
    return o;
  }

  // The powertrain must offer a gen-set power command (a series hybrid).
  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (find(plan.controls) < 0)
      report.error("type", "strategy.thermostat_ramp commands 'genset_cmd_kw'; powertrain '" + plan.powertrain_type +
                               "' does not offer it");
  }
  void prepare(const hevsim::Plan& plan) override {
    const long i = find(plan.controls);
    if (i < 0) throw hevsim::RuntimeError("strategy.thermostat_ramp: no control 'genset_cmd_kw'");
    index_ = static_cast<std::size_t>(i);
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["genset_starts_commanded"] = starts_;
    j["peak_request_kw"] = peak_kw_;
    return j;
  }

 private:
  static long find(const std::vector<hevsim::ControlVariable>& vars) {
    for (std::size_t i = 0; i < vars.size(); ++i)
      if (vars[i].name == "genset_cmd_kw") return static_cast<long>(i);
    return -1;
  }
  Params p_;
  std::size_t index_ = 0;
  bool on_ = false, cs_ = false;
  double request_kw_ = 0, peak_kw_ = 0;
  long starts_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, ThermostatRamp, "strategy.thermostat_ramp",
              "Example (out of tree): SOC thermostat with hysteresis and a rising power ramp")
