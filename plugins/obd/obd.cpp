// OBD schedulers: diagnostic gen-set spins drawn from the HV bus (paper section 2.4).
//
// obd.none: no events.
// obd.periodic_spin: time is cut into intervals [j T, (j+1) T), T = interval_s, aligned to t = 0.
// An interval in which the engine never ran (delivered power; with warmup_counts_as_running also
// fired without delivering) gets one event of event_energy_kwh.
// Decision at the interval's END: whether the gen-set generated is only known then (it is
// causal, and it cannot happen that an event is drawn and the gen-set generates later in the
// same interval). The event's energy is drawn in the interval's last step as the bus power
// event_energy * 3600 / dt, so the event lands in the same interval it is counted for (as the
// paper's 10 s DP periods assume) and no event is ever half drawn when the run ends.
// energy_kwh() is events() * event_energy_kwh exactly; the drawn sum equals it to round-off.
// A step belongs to the interval its start time lies in; it is the interval's last step when it
// reaches the interval's end. An unfinished last interval gets no event. interval_s >= dt.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <sstream>

namespace {

class NoObd final : public hevsim::ObdScheduler {
 public:
  using Params = hevsim::NoParams;
  static hevsim::Spec<Params> spec() { return {}; }
  NoObd(const Params&, hevsim::Context&) {}
  void reset() override {}
  double step(double, double, hevsim::EngineState) override { return 0.0; }
  double planned_energy_kwh(double) const override { return 0.0; }
  std::size_t events() const override { return 0; }
  double energy_kwh() const override { return 0.0; }
};

class PeriodicSpin final : public hevsim::ObdScheduler {
 public:
  struct Params {
    double event_energy_kwh, interval_s;
    bool warmup_counts_as_running;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("event_energy_kwh", &Params::event_energy_kwh, "kWh",
             "HV bus energy of one OBD event (spinning the engine).")
        .def(0.00497)
        .ge(0)
        .le(10)
        .reason("Paper section 2.4: 0.00497 kWh per event, the energy of spinning the engine for 10 s.");
    s.number("interval_s", &Params::interval_s, "s",
             "Length of the intervals (aligned to t = 0); one event per interval without generation.")
        .def(10.0)
        .gt(0)
        .le(86400)
        .reason("Paper section 2.4: an event in every 10 s interval in which the gen-set does not generate.");
    s.boolean("warmup_counts_as_running", &Params::warmup_counts_as_running,
              "Whether an interval in which the engine only runs fired without delivering power (start, warm-up) needs "
              "no event.")
        .def(false)
        .reason(
            "Paper section 2.4: 'The OBD event is performed in every 10-second interval when the gen-set does not "
            "operate to "
            "generate electricity': a warming-up gen-set does not generate, so the interval gets its event "
            "(docs/battery_strategy_ec.md).");
    return s;
  }
  PeriodicSpin(const Params& p, hevsim::Context& ctx) : p_(p) {
    const double dt = ctx.time_step_s();
    if (p.interval_s < dt - 1e-9) {
      std::ostringstream m;
      m << "must be at least the time step " << dt << " s (got " << p.interval_s << ")";
      throw hevsim::ConfigError(hevsim::Mark{}, "obd.interval_s", m.str());
    }
    reset();
  }
  void reset() override {
    events_ = 0;
    current_ = -1;
    generated_ = false;
  }
  bool counts_as_running(hevsim::EngineState e) const override {
    return e == hevsim::EngineState::delivering || (p_.warmup_counts_as_running && e == hevsim::EngineState::fired);
  }
  double step(double time_s, double dt_s, hevsim::EngineState engine) override {
    const bool generating = counts_as_running(engine);
    const double T = p_.interval_s;
    const double eps = 1e-9 * T;
    const long j = static_cast<long>(std::floor((time_s + eps) / T));
    if (j != current_) {
      current_ = j;
      generated_ = false;
    }
    generated_ = generated_ || generating;
    const bool last_step = time_s + dt_s >= static_cast<double>(j + 1) * T - eps;
    if (!last_step || dt_s <= 0) return 0.0;
    const bool event = !generated_;
    current_ = j + 1;  // the next step starts a new interval
    generated_ = false;
    if (!event) return 0.0;
    ++events_;
    return p_.event_energy_kwh * 3600.0 / dt_s;
  }
  double planned_energy_kwh(double period_s) const override {
    // Why proportional: a planning period of k intervals without generation has k events.
    return p_.event_energy_kwh * period_s / p_.interval_s;
  }
  std::size_t events() const override { return events_; }
  double energy_kwh() const override { return static_cast<double>(events_) * p_.event_energy_kwh; }

 private:
  Params p_;
  std::size_t events_ = 0;
  long current_ = -1;
  bool generated_ = false;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::ObdScheduler, NoObd, "obd.none", "No OBD events")
HEVSIM_PLUGIN(hevsim::ObdScheduler, PeriodicSpin, "obd.periodic_spin",
              "One gen-set spin event per interval without generation (paper section 2.4)")
