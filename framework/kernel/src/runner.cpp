// The simulation loop: load from cycle and vehicle, control from the strategy, flows from the
// powertrain, state from the battery, draw from the OBD scheduler; a generic energy ledger and a
// column table built from what the powertrain declares.
#include "kernel/runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <hevsim/checks.hpp>
#include <memory>

#include "kernel/ledger.hpp"
#include "kernel/plausibility.hpp"
#include "kernel/recording.hpp"
#include "kernel/simulation.hpp"

namespace hevsim::kernel {
namespace {

constexpr std::size_t kNoStep = static_cast<std::size_t>(-1);

/// "plugin 'X' at step k (t = ... s) in call" for an exception thrown inside a plugin call.
std::string call_site(const std::string* plugin, const char* call, std::size_t k, double t) {
  std::string s = "plugin '" + (plugin ? *plugin : std::string("?")) + "' ";
  if (k != kNoStep) s += step_text(k, t) + " ";
  return s + "in " + call;
}

/// Which plugin the loop is calling, so that whatever it throws names it, the step and the time.
/// Why plain members read in one catch: tracking costs a store per call, not a try block.
struct CallSite {
  const std::string* who = nullptr;
  const char* call = "";
  std::size_t k = kNoStep;
  double t = 0;
  void at(const std::string& plugin, const char* c) {
    who = &plugin;
    call = c;
  }
};

/// The HV bus as the powertrain sees it during one step.
class KernelBus final : public Bus {
 public:
  KernelBus(Battery* b, ObdScheduler* obd, const std::string& obd_type, double acc_kw, double dt)
      : batt_(b), obd_(obd), obd_type_(obd_type), acc_(acc_kw), dt_(dt) {}
  void begin(std::size_t k, double t) {
    k_ = k;
    t_ = t;
    calls_ = 0;
    obd_kw_ = 0;
  }
  double max_discharge_kw() override { return batt_ ? batt_->max_discharge_kw() : 0.0; }
  double max_charge_kw() override { return batt_ ? batt_->max_charge_kw() : 0.0; }
  double battery_voc_v() override { return batt_ ? batt_->voc_v() : 0.0; }
  double other_loads_kw(EngineState engine) override {
    ++calls_;
    engine_ = engine;
    if (obd_) {
      obd_kw_ = guarded(obd_type_, "step()", k_, t_, [&] { return obd_->step(t_, dt_, engine); });
      check_finite(obd_kw_, obd_type_, k_, t_, "OBD power");
      if (obd_kw_ < 0) [[unlikely]]
        fault(obd_type_, k_, t_, "negative OBD power", obd_kw_);
    }
    return acc_ + obd_kw_;
  }
  int calls() const { return calls_; }
  double obd_kw() const { return obd_kw_; }
  double accessory_kw() const { return acc_; }

 private:
  Battery* batt_;
  ObdScheduler* obd_;
  const std::string& obd_type_;
  double acc_, dt_, t_ = 0, obd_kw_ = 0;
  std::size_t k_ = 0;
  int calls_ = 0;
  EngineState engine_ = EngineState::off;
};

/// The row layout of a powertrain run: kernel columns, the control variables, the powertrain's
/// losses and channels, the battery's columns; and for each column, whose value it is and what to
/// call it should it be NaN or infinite.
struct Layout {
  enum Base { time, speed, accel, grade, wheel_req, wheel, miss, friction, accessory, mode, engine, fuel, obd, count };
  enum Batt { b_power, b_current, b_voc, b_voltage, b_loss, b_unmet, b_soc, b_count };
  std::size_t controls = 0, losses = 0, channels = 0, control0 = 0, loss0 = 0, channel0 = 0, batt0 = 0;
  bool battery = false;
  std::vector<std::string> names;
  struct Source {
    const std::string* plugin;  ///< nullptr: the kernel's own value
    std::string what;
  };
  std::vector<Source> source;

  Layout() = default;
  Layout(const Powertrain& pt, bool with_battery, const std::string& pt_type, const std::string& batt_type,
         const std::string& strat_type) {
    static const char* const kBase[count] = {
        "time_s",        "speed_mps",         "accel_mps2",   "grade_pct", "wheel_power_kw", "wheel_delivered_kw",
        "trace_miss_kw", "friction_brake_kw", "accessory_kw", "mode_cs",   "engine_state",   "fuel_kw",
        "obd_kw"};
    static const char* const kBaseWhat[count] = {"time",
                                                 "speed",
                                                 "acceleration",
                                                 "grade",
                                                 "requested wheel power",
                                                 "wheel power",
                                                 "trace miss",
                                                 "friction braking power",
                                                 "accessory power",
                                                 "mode",
                                                 "engine state",
                                                 "fuel power",
                                                 "OBD power"};
    for (std::size_t i = 0; i < count; ++i) {
      names.push_back(kBase[i]);
      const bool from_pt = i == wheel || i == miss || i == friction;
      source.push_back({from_pt ? &pt_type : nullptr, kBaseWhat[i]});
    }
    const auto vars = pt.control_space();
    controls = vars.size();
    control0 = names.size();
    for (const auto& v : vars) {
      names.push_back(v.name);
      source.push_back({&strat_type, "control"});
    }
    const auto ln = pt.loss_names();
    losses = ln.size();
    loss0 = names.size();
    for (const auto& l : ln) {
      names.push_back(l + "_loss_kw");
      source.push_back({&pt_type, l + " loss"});
    }
    const auto cn = pt.channel_names();
    channels = cn.size();
    channel0 = names.size();
    for (const auto& c : cn) {
      names.push_back(c);
      source.push_back({&pt_type, c});
    }
    battery = with_battery;
    batt0 = names.size();
    if (battery) {
      static const char* const kBatt[b_count] = {
          "battery_kw",      "battery_current_a", "battery_voc_v", "battery_voltage_v",
          "battery_loss_kw", "battery_unmet_kw",  "soc_pct"};
      static const char* const kBattWhat[b_count] = {"battery power",
                                                     "battery current",
                                                     "open-circuit voltage",
                                                     "terminal voltage",
                                                     "battery loss",
                                                     "unmet power",
                                                     "SOC"};
      for (std::size_t i = 0; i < b_count; ++i) {
        names.push_back(kBatt[i]);
        source.push_back({&batt_type, kBattWhat[i]});
      }
    }
  }
};

/// Checks the demand a vehicle gave and fills what the kernel derives (gears from the trace).
void check_demand(Demand& d, const CycleTrace& trace, std::size_t n, const std::string& vehicle_type) {
  const bool wheel_based = d.at == LoadPoint::wheel;
  if (wheel_based && d.wheel_power_kw.size() != n)
    throw PluginFault("plugin '" + vehicle_type + "': demand has " + std::to_string(d.wheel_power_kw.size()) +
                      " intervals, the trace has " + std::to_string(n));
  if (!wheel_based && d.power_kw.size() != n)
    throw PluginFault("plugin '" + vehicle_type + "': measured load has " + std::to_string(d.power_kw.size()) +
                      " intervals, the trace has " + std::to_string(n));
  for (std::size_t k = 0; k < n && wheel_based; ++k)
    check_finite(d.wheel_power_kw[k], vehicle_type, k, trace.time_s[k], "wheel power");
  for (std::size_t k = 0; k < n && !wheel_based; ++k)
    check_finite(d.power_kw[k], vehicle_type, k, trace.time_s[k], "measured load");
  if (d.speed_mps.size() == n)
    for (std::size_t k = 0; k < n; ++k) check_finite(d.speed_mps[k], vehicle_type, k, trace.time_s[k], "speed");
  if (d.speed_mps.size() != n) {
    d.speed_mps.resize(n);
    for (std::size_t k = 0; k < n; ++k) d.speed_mps[k] = 0.5 * (trace.speed_mps[k] + trace.speed_mps[k + 1]);
  }
  if (d.accel_mps2.size() != n) d.accel_mps2.assign(n, 0.0);
  // The trace's channels per interval (the value of the interval's first sample), unless the
  // vehicle gave one of that name.
  for (const Channel& c : trace.channels)
    if (!d.channel(c.name)) d.channels.push_back({c.name, std::vector<double>(c.values.begin(), c.values.end() - 1)});
  for (const Channel& c : d.channels)
    if (c.values.size() != n)
      throw PluginFault("plugin '" + vehicle_type + "': demand channel '" + c.name + "' has " +
                        std::to_string(c.values.size()) + " intervals, the trace has " + std::to_string(n));
}

/// The column names of a cycle-only run (no powertrain).
std::vector<std::string> load_only_names() {
  return {"time_s", "speed_mps", "accel_mps2", "grade_pct", "wheel_force_n", "wheel_power_kw"};
}

/// Cycle-only run: the load per interval, as rows.
template <class Emit>
void load_only_rows(const RunResult& r, std::size_t n, Emit&& emit) {
  const bool wheel_based = r.demand.at == LoadPoint::wheel;
  double v[6];
  for (std::size_t k = 0; k < n; ++k) {
    v[0] = r.trace.time_s[k];
    v[1] = r.demand.speed_mps[k];
    v[2] = r.demand.accel_mps2[k];
    v[3] = 100.0 * std::tan(0.5 * (r.trace.grade_rad[k] + r.trace.grade_rad[k + 1]));
    v[4] = r.demand.wheel_force_n.size() == n ? r.demand.wheel_force_n[k] : 0.0;
    v[5] = wheel_based ? r.demand.wheel_power_kw[k] : r.demand.power_kw[k];
    emit(k, v);
  }
}

/// Where every row goes: the sinks and the reports' streams.
struct Rows {
  std::vector<RowSink*> sinks;
  struct Stream {
    ReportStream* stream;
    const std::string* type;
  };
  std::vector<Stream> streams;
  void emit(std::size_t k, const double* v, CallSite& site) const {
    if (!sinks.empty()) {
      site.at(kernel_name(), "writing the time series");
      for (RowSink* s : sinks) s->row(k, v);
    }
    for (const Stream& s : streams) {
      site.at(*s.type, "row()");
      s.stream->row(k, v);
    }
  }
  static const std::string& kernel_name() {
    static const std::string s = "kernel";
    return s;
  }
};

/// The powertrain loop, one interval at a time: fills the time series and the summary's energy,
/// SOC and plugin sections.
struct PowertrainLoop {
  Plant& p;
  RunResult& r;
  CallSite& site;
  const std::size_t n;
  const double dt;
  const bool external;
  Powertrain& pt;
  Battery* const batt;
  Strategy* const strat;
  ObdScheduler* const obd;
  const std::string& pt_type;
  const std::string& batt_type;
  const std::string& strat_type;
  const std::string& obd_type;
  const double acc;
  Layout lay;
  std::vector<double> row;
  const Rows* rows = nullptr;  // set before the first step
  double soc0 = 0;
  EnergyLedger ledger;
  KernelBus bus;
  double soc_min = 0, soc_max = 0;
  std::size_t cs_switches = 0;
  int mode_prev = 0;
  EngineState engine_prev = EngineState::off;
  Control fallback;
  std::size_t nc = 0, nl = 0, nch = 0;
  double h = 0;       // kW -> kWh
  std::size_t k = 0;  // next interval
  Flows f;
  BatteryStep b;

  PowertrainLoop(Plant& p_, RunResult& r_, std::size_t n_, double dt_, CallSite& site_, bool external_,
                 double start_soc_pct)
      : p(p_),
        r(r_),
        site(site_),
        n(n_),
        dt(dt_),
        external(external_),
        pt(*p.powertrain()),
        batt(p.battery()),
        strat(external ? nullptr : p.strategy()),
        obd(p.obd()),
        pt_type(p.type(RoleId::powertrain)),
        batt_type(p.type(RoleId::battery)),
        strat_type(external ? external_type() : p.type(RoleId::strategy)),
        obd_type(p.type(RoleId::obd)),
        acc(r.demand.at == LoadPoint::bus ? 0.0 : p.sim.accessory_load_kw),
        bus(batt, obd, obd_type, acc, dt) {
    // Why this order: the powertrain is begun and reset before its columns are laid out.
    begin_plugins(start_soc_pct);
    lay = Layout(pt, batt != nullptr, pt_type, batt_type, strat_type);
    row.assign((lay.names.size() + 3) / 4 * 4, 0.0);
    ledger = EnergyLedger(pt.loss_names());
    soc0 = batt ? batt->soc_pct() : 0.0;
    if (strat) {
      Plan plan = p.plan();
      plan.dt_s = dt;
      plan.intervals = n;
      plan.time_s.assign(r.trace.time_s.begin(), r.trace.time_s.end() - 1);
      plan.demand = &r.demand;
      site.at(strat_type, "prepare()");
      strat->prepare(plan);
    }
    soc_min = soc_max = soc0;
    fallback = pt.default_control();
    nc = lay.controls;
    nl = lay.losses;
    nch = lay.channels;
    h = dt / 3600.0;
  }
  static const std::string& external_type() {
    static const std::string s = "external";
    return s;
  }
  /// begin() and reset() of every stateful plugin.
  void begin_plugins(double start_soc_pct) {
    PowertrainRun run;
    run.dt_s = dt;
    run.trace = &r.trace;
    run.demand = &r.demand;
    run.accessory_kw = acc;
    site.at(pt_type, "begin()");
    pt.begin(run);
    site.at(pt_type, "reset()");
    pt.reset();
    if (batt) {
      site.at(batt_type, "reset()");
      batt->reset();
      if (start_soc_pct >= 0) {
        site.at(batt_type, "reset_to()");
        batt->reset_to(start_soc_pct);
      }
    }
    if (obd) {
      site.at(obd_type, "reset()");
      obd->reset();
    }
  }

  StrategyInput input() const {
    StrategyInput in;
    in.step = k;
    in.time_s = r.trace.time_s[k];
    in.dt_s = dt;
    in.soc_pct = batt ? batt->soc_pct() : 0.0;
    in.speed_mps = r.demand.speed_mps[k];
    in.accel_mps2 = r.demand.accel_mps2[k];
    in.wheel_power_kw = r.demand.at == LoadPoint::wheel ? r.demand.wheel_power_kw[k] : 0.0;
    in.powertrain_mode = pt.mode();
    in.engine = engine_prev;
    return in;
  }

  /// The control of interval k: `given`, else the strategy's, else the powertrain's default.
  [[gnu::always_inline]] inline StrategyOutput decide(const StrategyOutput* given, double t) {
    StrategyOutput so;
    so.control = fallback;
    if (given) {
      so = *given;
    } else if (strat) {
      const StrategyInput in = input();
      site.at(strat_type, "step()");
      so = strat->decide(in);
    } else {
      return so;
    }
    for (std::size_t i = 0; i < nc; ++i) check_finite(so.control.value[i], strat_type, k, t, "control");
    return so;
  }

  /// The powertrain's flows of interval k (checked), then the battery's step.
  [[gnu::always_inline]] inline void apply(const Control& c, double t) {
    f = Flows();
    bus.begin(k, t);
    site.at(pt_type, "step()");
    pt.step(k, c, bus, f);
    if (bus.calls() != 1) [[unlikely]]
      fault(pt_type, k, t, "asked the bus for its other loads a number of times other than once", bus.calls());
    check_finite(f.fuel_kw, pt_type, k, t, "fuel power");
    if (f.fuel_kw < 0) [[unlikely]]
      fault(pt_type, k, t, "negative fuel power", f.fuel_kw);
    check_finite(f.battery_kw, pt_type, k, t, "battery power");
    b = BatteryStep();
    if (batt) {
      site.at(batt_type, "step()");
      b = batt->step(f.battery_kw, dt);
      check_finite(b.soc_pct, batt_type, k, t, "SOC");
      check_finite(b.power_kw, batt_type, k, t, "battery power");
      if (!(b.soc_pct >= 0 && b.soc_pct <= 100)) [[unlikely]]
        fault(batt_type, k, t, "SOC outside 0-100 %", b.soc_pct);
      soc_min = std::min(soc_min, b.soc_pct);
      soc_max = std::max(soc_max, b.soc_pct);
    } else if (f.battery_kw != 0.0) [[unlikely]] {
      fault(pt_type, k, t, "battery power drawn by a powertrain without a battery", f.battery_kw);
    }
  }

  /// Interval k's row: the kernel's columns, the controls, losses, channels and the battery's.
  [[gnu::always_inline]] inline void fill_row(const StrategyOutput& so, double t) {
    double* const v = row.data();
    v[Layout::time] = t;
    v[Layout::speed] = r.demand.speed_mps[k];
    v[Layout::accel] = r.demand.accel_mps2[k];
    const double alpha = 0.5 * (r.trace.grade_rad[k] + r.trace.grade_rad[k + 1]);
    v[Layout::grade] = alpha == 0.0 ? 0.0 : 100.0 * std::tan(alpha);  // Why the test: most traces are flat
    v[Layout::wheel_req] = r.demand.at == LoadPoint::wheel ? r.demand.wheel_power_kw[k] : 0.0;
    v[Layout::wheel] = f.wheel_kw;
    v[Layout::miss] = f.trace_miss_kw;
    v[Layout::friction] = f.friction_brake_kw;
    v[Layout::accessory] = acc;
    v[Layout::mode] = so.mode;
    v[Layout::engine] = static_cast<double>(static_cast<int>(f.engine));
    v[Layout::fuel] = f.fuel_kw;
    v[Layout::obd] = bus.obd_kw();
    for (std::size_t i = 0; i < nc; ++i) v[lay.control0 + i] = so.control.value[i];
    for (std::size_t i = 0; i < nl; ++i) v[lay.loss0 + i] = f.loss_kw[i];
    for (std::size_t i = 0; i < nch; ++i) v[lay.channel0 + i] = f.channel[i];
    if (batt) {
      double* const bb = v + lay.batt0;
      bb[Layout::b_power] = b.power_kw;
      bb[Layout::b_current] = b.current_a;
      bb[Layout::b_voc] = b.voc_v;
      bb[Layout::b_voltage] = b.voltage_v;
      bb[Layout::b_loss] = b.loss_kw;
      bb[Layout::b_unmet] = b.unmet_kw;
      bb[Layout::b_soc] = b.soc_pct;
    }
  }

  /// Every value of the row at once: NaN and infinity are the values whose exponent bits are all
  /// set, and adding 2^52 to those bits carries into the top bit only then. Four independent OR
  /// chains (the row's length is padded to a multiple of 4 with zeros).
  [[gnu::always_inline]] inline bool row_finite() const {
    constexpr std::uint64_t kExp = 0x7ff0000000000000ull, kCarry = 0x0010000000000000ull;
    std::uint64_t bad[4] = {0, 0, 0, 0};
    const double* const v = row.data();
    for (std::size_t i = 0, m = row.size(); i < m; i += 4)
      for (std::size_t j = 0; j < 4; ++j) {
        std::uint64_t u;
        std::memcpy(&u, v + i + j, sizeof u);
        bad[j] |= (u & kExp) + kCarry;
      }
    return ((bad[0] | bad[1] | bad[2] | bad[3]) >> 63) == 0;
  }

  /// Interval k with the strategy's decision, or with `given` when not null.
  [[gnu::always_inline]] inline void step(const StrategyOutput* given) {
    const double t = r.trace.time_s[k];
    site.k = k;
    site.t = t;
    const StrategyOutput so = decide(given, t);
    apply(so.control, t);
    if (so.mode != mode_prev) ++cs_switches;
    mode_prev = so.mode;
    engine_prev = f.engine;
    fill_row(so, t);
    if (!row_finite()) [[unlikely]]
      not_finite(t);
    ledger.add(f, batt ? &b : nullptr, acc, bus.obd_kw(), h);
    rows->emit(k, row.data(), site);
    ++k;
  }

  /// The first column of this step's row that is NaN or infinite, named after whose value it is.
  [[noreturn, gnu::noinline, gnu::cold]] void not_finite(double t) const {
    for (std::size_t i = 0; i < lay.names.size(); ++i)
      if (!std::isfinite(row[i])) {
        const Layout::Source& src = lay.source[i];
        fault(src.plugin ? *src.plugin : Rows::kernel_name(), k, t, src.what + " is not finite", row[i]);
      }
    throw PluginFault("a value of step " + std::to_string(k) + " is not finite");
  }

  /// After the last interval: the sums checked, the summary's sections.
  void finish() {
    site.k = kNoStep;
    check_sums();
    RunSummary& s = r.summary;
    site.call = "summary()";
    s.energy = ledger.totals(batt != nullptr);
    if (batt) {
      s.soc = SocFacts{soc0, batt->soc_pct(), soc_min, soc_max, batt->capacity_kwh()};
      site.at(batt_type, "summary()");
      s.battery = batt->summary();
    }
    site.at(pt_type, "summary()");
    s.powertrain = PluginSection{pt_type, pt.summary()};
    if (strat || external) {
      PluginSection sec{strat_type, Json::object()};
      if (strat) {
        site.at(strat_type, "summary()");
        sec.facts = strat->summary();
      }
      s.strategy = sec;
      s.mode_switches = cs_switches;
    }
    if (obd) {
      site.at(obd_type, "summary()");
      s.obd = PluginSection{obd_type, Json::object()};
      s.obd_events = obd->events();
      s.obd_energy_kwh = obd->energy_kwh();
    }
  }

  // Every value of every row was checked as it was made; sums of finite values can still overflow.
  void check_sums() {
    if (!ledger.finite()) [[unlikely]]
      throw PluginFault(
          "an energy sum of the run is not finite (values too large: " + format_number(ledger.fuel_kwh()) +
          " kWh fuel, " + format_number(ledger.wheel_kwh()) + " kWh at the wheels)");
  }
};

/// What reports read of a run (RunRecord::totals): the summary's totals and the plant's fuel.
RunTotals run_totals(const RunSummary& s, const Plant& p) {
  RunTotals t;
  t.distance_km = s.cycle.distance_km;
  t.duration_s = s.cycle.duration_s;
  t.powertrain = s.energy.has_value();
  if (s.energy) {
    t.fuel_kwh = s.energy->fuel_kwh;
    t.battery_chemical_out_kwh = s.energy->battery_chemical_net_kwh;
    t.trace_miss_kwh = s.energy->trace_miss_kwh;
  }
  t.tractive_positive_kwh = s.cycle.at_wheels ? s.cycle.positive_propulsion_energy_kwh : 0.0;
  t.battery = s.soc.has_value();
  if (s.soc) {
    t.soc_initial_pct = s.soc->initial_pct;
    t.soc_final_pct = s.soc->final_pct;
    t.battery_capacity_kwh = s.soc->capacity_kwh;
  }
  t.fuel_lhv_mj_per_kg = p.fuel_lhv_mj_per_kg;
  t.fuel_density_kg_per_l = p.fuel_density_kg_per_l;
  t.charger_kw = p.powertrain() ? p.powertrain()->charger_kw() : 0.0;
  return t;
}

}  // namespace

struct Simulation::Impl {
  Plant& p;
  std::string name;
  RunResult r;
  CallSite site;
  double dt = 1;
  std::size_t n = 0;
  enum class State { created, running, finished, failed } state = State::created;
  std::unique_ptr<PowertrainLoop> loop;
  const Flows no_flows{};
  const BatteryStep no_step{};
  Recording recording;
  std::unique_ptr<SeriesSink> memory;
  Rows rows;
  std::vector<std::string> columns;
  std::vector<std::unique_ptr<ReportStream>> streams;  // per report, nullptr where it has none

  RunSetup setup;
  std::unique_ptr<ReportStream> proc_stream;

  Impl(Plant& plant, std::string nm, Recording rec, const RunSetup& s)
      : p(plant), name(std::move(nm)), recording(rec), setup(s) {}

  /// Runs f(); whatever escapes becomes a kernel-made RuntimeError naming the call site.
  // Why the copies into kernel-made errors: nothing of an error may depend on a plugin library
  // that unwinding may unload.
  template <class F>
  void guard(F&& f) {
    if (state == State::failed) throw RuntimeError("the simulation failed earlier and cannot go on");
    try {
      f();
      return;
    } catch (const PluginFault& e) {
      state = State::failed;
      throw RuntimeError(std::string(e.what()));
    } catch (const RuntimeError& e) {
      state = State::failed;
      throw RuntimeError(call_site(site.who, site.call, site.k, site.t) + ": " + e.what());
    } catch (const ConfigError& e) {
      state = State::failed;
      throw RuntimeError(call_site(site.who, site.call, site.k, site.t) + ": " + e.what());
    } catch (const std::exception& e) {
      state = State::failed;
      throw RuntimeError(call_site(site.who, site.call, site.k, site.t) + ": threw " + e.what());
    } catch (...) {
      state = State::failed;
      throw RuntimeError(call_site(site.who, site.call, site.k, site.t) + ": threw a non-standard exception");
    }
  }

  void begin(Decisions who) {
    if (state != State::created) throw RuntimeError("Simulation::begin() called twice");
    state = State::running;
    dt = p.sim.time_step_s;
    const std::string& cycle_type = p.type(RoleId::cycle);
    const std::string& vehicle_type = p.type(RoleId::vehicle);
    site.at(cycle_type, "trace()");
    if (!setup.trace && !p.cycle()) throw RuntimeError("the run names no trace and the scenario has no cycle");
    r.trace = resample(setup.trace ? *setup.trace : p.cycle()->trace(), dt);
    site.at(vehicle_type, "demand()");
    r.demand = p.vehicle()->demand(r.trace, dt);
    n = r.trace.size() - 1;  // intervals
    check_demand(r.demand, r.trace, n, vehicle_type);

    RunSummary& s = r.summary;
    s = RunSummary();
    s.scenario.name = name;
    s.scenario.time_step_s = dt;
    s.scenario.intervals = n;
    s.scenario.cycle_type = cycle_type;
    s.scenario.vehicle_type = vehicle_type;
    s.scenario.vehicle_mass_kg = p.vehicle()->mass_kg();
    s.vehicle = p.vehicle()->summary();
    s.cycle = cycle_analysis(r.trace, r.demand, dt);

    if (p.powertrain())
      loop = std::make_unique<PowertrainLoop>(p, r, n, dt, site, who == Decisions::external, setup.initial_soc_pct);
    columns = loop ? loop->lay.names : load_only_names();
    open_rows(columns);
    if (loop) {
      loop->rows = &rows;
    } else {
      load_only_rows(r, n, [&](std::size_t k, const double* v) { rows.emit(k, v, site); });
    }
  }

  /// The sinks and the reports' streams, told the columns before the first row.
  void open_rows(const std::vector<std::string>& names) {
    if (recording.memory) {
      memory = std::make_unique<SeriesSink>(r.series);
      rows.sinks.push_back(memory.get());
    }
    if (recording.sink) rows.sinks.push_back(recording.sink);
    site.at(Rows::kernel_name(), "opening the time series");
    for (RowSink* s : rows.sinks) s->open(names, n);
    RunStart start;
    start.trace = &r.trace;
    start.demand = &r.demand;
    start.dt_s = dt;
    start.intervals = n;
    start.columns = &names;
    for (const auto& rep : p.of(RoleId::report)) {
      site.at(rep.type, "open()");
      streams.push_back(static_cast<const Report&>(*rep.object).open(start));
      if (streams.back()) rows.streams.push_back({streams.back().get(), &rep.type});
    }
    if (setup.procedure) {
      site.at(p.type(RoleId::procedure), "open()");
      proc_stream = setup.procedure->open(start);
      if (proc_stream) rows.streams.push_back({proc_stream.get(), &p.type(RoleId::procedure)});
    }
  }

  void check_step(bool with_strategy) const {
    if (state == State::failed) throw RuntimeError("the simulation failed earlier and cannot go on");
    if (state != State::running) throw RuntimeError("Simulation::step() outside begin() .. finish()");
    if (!loop || loop->k >= n) throw RuntimeError("Simulation::step() after the last interval");
    if (with_strategy && loop->external)
      throw RuntimeError("Simulation::step(): decisions are external in this simulation");
  }

  /// Usage errors (thrown outside guard(): they leave the simulation usable).
  void check_finish() const {
    if (state == State::failed) throw RuntimeError("the simulation failed earlier and cannot go on");
    if (state != State::running) throw RuntimeError("Simulation::finish() outside begin() .. finish()");
    if (loop && loop->k != n)
      throw RuntimeError("Simulation::finish() after " + std::to_string(loop->k) + " of " + std::to_string(n) +
                         " intervals");
  }

  void compute_reports() {
    RunSummary& s = r.summary;
    const Json so_far = to_json(s);
    RunRecord rec;
    rec.trace = &r.trace;
    rec.demand = &r.demand;
    rec.dt_s = dt;
    rec.totals = &r.totals;
    rec.summary = &so_far;
    rec.battery = p.battery();
    const auto& reports = p.of(RoleId::report);
    for (std::size_t i = 0; i < reports.size(); ++i) {
      site.at(reports[i].type, "compute()");
      const Report& report = static_cast<const Report&>(*reports[i].object);
      rec.stream = streams[i].get();
      s.reports.emplace_back(report.key(), report.compute(rec));
    }
  }

  RunResult finish() {
    if (loop) loop->finish();
    site.k = kNoStep;
    site.at(Rows::kernel_name(), "writing the time series");
    for (RowSink* sk : rows.sinks) sk->close();
    RunSummary& s = r.summary;
    r.totals = run_totals(s, p);
    if (setup.procedure) {
      // Why no reports here: under a procedure they sum up every run at once (Session::run).
      for (auto& st : streams) r.report_streams.emplace_back(std::move(st));
      r.procedure_stream = std::move(proc_stream);
    } else {
      compute_reports();
    }
    streams.clear();
    s.output.timeseries = p.output.timeseries;
    s.output.every_n = p.output.every_n;
    const std::size_t step = p.output.step();
    s.output.rows = step == 0 || n == 0 ? 0 : (n - 1) / step + 1 + ((n - 1) % step != 0 ? 1 : 0);
    s.warnings = plausibility_warnings(s, r.trace);  // implausible inputs and results (kernel/plausibility.hpp)
    loop.reset();
    state = State::finished;
    return std::move(r);
  }
};

Simulation::Simulation(Plant& plant, std::string scenario_name, Recording recording, const RunSetup& setup)
    : impl_(std::make_unique<Impl>(plant, std::move(scenario_name), recording, setup)) {}
Simulation::~Simulation() = default;

void Simulation::begin(Decisions who) {
  impl_->guard([&] { impl_->begin(who); });
}
bool Simulation::has_powertrain() const { return impl_->loop != nullptr; }
std::size_t Simulation::intervals() const { return impl_->n; }
std::size_t Simulation::next_step() const { return impl_->loop ? impl_->loop->k : impl_->n; }
StrategyInput Simulation::input() const {
  if (!impl_->loop || impl_->loop->k >= impl_->n) throw RuntimeError("Simulation::input(): no next interval");
  return impl_->loop->input();
}
void Simulation::step() {
  impl_->check_step(true);
  impl_->guard([&] { impl_->loop->step(nullptr); });
}
void Simulation::step(const StrategyOutput& decision) {
  impl_->check_step(false);
  impl_->guard([&] { impl_->loop->step(&decision); });
}
void Simulation::run_to_end() {
  if (!impl_->loop) return;
  impl_->check_step(true);
  impl_->guard([&] {
    PowertrainLoop& l = *impl_->loop;
    while (l.k < impl_->n) l.step(nullptr);
  });
}
RunResult Simulation::finish() {
  impl_->check_finish();
  RunResult out;
  impl_->guard([&] { out = impl_->finish(); });
  return out;
}
const RunResult& Simulation::partial() const { return impl_->r; }
const Flows& Simulation::last_flows() const { return impl_->loop ? impl_->loop->f : impl_->no_flows; }
const BatteryStep& Simulation::last_battery_step() const { return impl_->loop ? impl_->loop->b : impl_->no_step; }

bool plan_trip(const Plant& p, const CycleTrace& raw, CycleTrace& trace, Demand& demand) {
  try {
    CycleTrace t = resample(raw, p.sim.time_step_s);
    Demand d = p.vehicle()->demand(t, p.sim.time_step_s);
    check_demand(d, t, t.size() - 1, p.type(RoleId::vehicle));
    trace = std::move(t);
    demand = std::move(d);
    return true;
  } catch (const std::exception&) {
    // Why silent: a vehicle that fails here fails in the run, with the step and plugin named.
    return false;
  }
}

RunResult run_plant(Plant& p, const std::string& scenario_name, Recording recording, const RunSetup& setup) {
  Simulation sim(p, scenario_name, recording, setup);
  sim.begin();
  sim.run_to_end();
  return sim.finish();
}

}  // namespace hevsim::kernel
