#pragma once
/// One abstract class per role the simulation loop calls, and the value types passed between
/// them. Plugins implement these; the kernel owns the loop (see docs/architecture.md).
#include <hevsim/json.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace hevsim {

/// Base of everything a plugin makes. Its out-of-line destructor (the key function) lives in the
/// framework library so that type information agrees across libraries.
class PluginBase {
public:
  virtual ~PluginBase();
  PluginBase() = default;
  PluginBase(const PluginBase&) = delete;
  PluginBase& operator=(const PluginBase&) = delete;
};

/// A speed trace. Samples k = 0..N-1; intervals k = 0..N-2 lie between samples k and k+1.
struct CycleTrace {
  std::string name;
  std::vector<double> time_s;     ///< strictly increasing
  std::vector<double> speed_mps;  ///< >= 0
  std::vector<double> grade_rad;  ///< road grade angle alpha, same length (0 when not given)
  /// Labelled sample indices where a part begins (segments, laps), for per-part reporting.
  struct Part {
    std::string label;
    std::size_t first_sample;
  };
  std::vector<Part> parts;
  std::size_t size() const { return time_s.size(); }
};

/// Drive cycle role: provides its trace at its own sample times; the kernel resamples it.
class Cycle : public PluginBase {
public:
  static constexpr const char* kRole = "cycle";
  virtual CycleTrace trace() const = 0;
};

/// Where the load of a Demand is known. The loop starts its power flow from there.
enum class LoadPoint {
  wheel,             ///< tractive power at the wheels; the motor converts it
  motor_electrical,  ///< electrical power into the traction drive (measured)
  bus,               ///< net HV bus power excluding gen-set (measured); accessories included
};

/// The load per interval k (between samples k and k+1) of a resampled trace.
struct Demand {
  LoadPoint at = LoadPoint::wheel;
  std::vector<double> speed_mps;       ///< mean speed over the interval
  std::vector<double> accel_mps2;      ///< mean acceleration over the interval
  std::vector<double> wheel_force_n;   ///< tractive force at the wheels (negative: braking)
  std::vector<double> wheel_power_kw;  ///< tractive power at the wheels (negative: braking)
  /// When `at` is motor_electrical or bus: the known power per interval (kW, + = drawn).
  std::vector<double> power_kw;
};

/// Vehicle role: turns the trace into the load per interval (eq. 1-3 for the road-load model).
class Vehicle : public PluginBase {
public:
  static constexpr const char* kRole = "vehicle";
  /// `trace` is already resampled at the scenario time step `dt_s`.
  virtual Demand demand(const CycleTrace& trace, double dt_s) const = 0;
  /// Mass used for the vehicle (for reports), kg.
  virtual double mass_kg() const = 0;
  /// Where this vehicle's Demand gives the load (decides whether a motor is needed).
  virtual LoadPoint load_point() const { return LoadPoint::wheel; }
};

/// 2-D table role (efficiency or BSFC over speed and torque, ...).
class Map : public PluginBase {
public:
  static constexpr const char* kRole = "map";
  struct Axis {
    std::string name;  ///< e.g. "speed"
    std::string unit;  ///< e.g. "rpm"
    double min = 0, max = 0;
  };
  /// Value at (x, y): x along the row axis, y along the column axis.
  virtual double at(double x, double y) const = 0;
  virtual Axis x_axis() const = 0;
  virtual Axis y_axis() const = 0;
  /// What the values are, e.g. "efficiency" or "bsfc_g_per_kwh".
  virtual std::string quantity() const = 0;
  /// Out-of-range look-ups clamped so far (0 under the error policy).
  virtual std::size_t clamp_count() const = 0;
};

/// Result of converting a wheel power request through the traction drive for one interval.
struct MotorStep {
  double elec_kw = 0;            ///< electrical power into the drive (+ motoring, - regenerating)
  double wheel_kw = 0;           ///< power delivered at the wheels (after limits)
  double loss_kw = 0;            ///< motor + inverter losses
  double gear_loss_kw = 0;       ///< gear losses
  double shortfall_kw = 0;       ///< requested positive wheel power not delivered (trace miss)
  double friction_brake_kw = 0;  ///< braking power not regenerated (>= 0)
  double speed_rpm = 0;
  double torque_nm = 0;
};

/// Traction motor role (single-speed drive).
class Motor : public PluginBase {
public:
  static constexpr const char* kRole = "motor";
  /// `max_regen_kw` (>= 0): electrical power the bus can absorb now.
  virtual MotorStep step(double wheel_power_kw, double speed_mps, double max_regen_kw) const = 0;
};

enum class GensetState { off = 0, warmup = 1, generating = 2 };
const char* to_string(GensetState s);

/// What the strategy asks of the gen-set for the next interval.
struct GensetCommand {
  bool on = false;
  double elec_kw = 0;  ///< requested electrical output when generating
};

struct GensetStep {
  GensetState state = GensetState::off;
  double elec_kw = 0;  ///< net electrical power into the bus (negative while spinning the engine)
  double fuel_kw = 0;  ///< fuel power (LHV basis)
  double engine_speed_rpm = 0;
  double engine_torque_nm = 0;
  double engine_loss_kw = 0;
  double generator_loss_kw = 0;
  bool started = false;  ///< a start (crank) happened in this interval
};

/// A selectable steady operating point of a gen-set.
struct GensetPoint {
  double elec_kw = 0;
  double fuel_kw = 0;
  double engine_speed_rpm = 0;
  double engine_torque_nm = 0;
};

/// What a start costs, for planners: after a start the set does not generate for `delay_s`, and
/// meanwhile burns `fuel_kw` and draws `bus_kw` from the HV bus.
struct GensetStart {
  double delay_s = 0;
  double fuel_kw = 0;
  double bus_kw = 0;
};

/// Gen-set role (engine + generator). Stateful: start, warm-up, generating, shut-down.
class Genset : public PluginBase {
public:
  static constexpr const char* kRole = "genset";
  virtual void reset() = 0;
  virtual GensetStep step(const GensetCommand& cmd, double dt_s) = 0;
  virtual GensetState state() const = 0;
  /// The operating points a strategy may choose from, by increasing electrical power.
  virtual std::vector<GensetPoint> operating_points() const = 0;
  /// Steady fuel power for an electrical output (for optimizers); false when infeasible.
  virtual bool fuel_for(double elec_kw, double& fuel_kw) const = 0;
  virtual double max_elec_kw() const = 0;
  /// The start transient (warm-up) as step() models it; none by default.
  virtual GensetStart start_transient() const { return {}; }
  /// Counters for the summary (starts, warm-up time, ...).
  virtual Json counters() const = 0;
};

struct BatteryStep {
  double power_kw = 0;  ///< terminal power delivered (+ discharge)
  double current_a = 0; ///< + discharge
  double voc_v = 0;
  double voltage_v = 0;
  double loss_kw = 0;
  double soc_pct = 0;  ///< after the step
  double unmet_kw = 0; ///< requested power beyond the battery's limits (not delivered)
};

/// One-step SOC transitions from a fixed set of states, prepared once (see Battery::prepare_states).
/// step() is called concurrently from several threads (strategy.dp's backward pass): it must not
/// modify anything it shares.
class BatteryStepTable {
public:
  virtual ~BatteryStepTable();
  /// soc_next[j] = predict(state first + j, power_kw, dt_s), limits applied, for j < count
  /// (first + count <= size()). Why a range: an optimiser can then work through the states in
  /// cache-sized tiles.
  virtual void step(double power_kw, double dt_s, std::size_t first, std::size_t count, double* soc_next) const = 0;
  /// Every prepared state.
  void step(double power_kw, double dt_s, double* soc_next) const { step(power_kw, dt_s, 0, size(), soc_next); }
  virtual std::size_t size() const = 0;
};

/// Battery role. SOC follows eq. (8): dSOC = -Voc I dt / (3.6e6 C) * 100 %.
class Battery : public PluginBase {
public:
  static constexpr const char* kRole = "battery";
  virtual void reset() = 0;  ///< back to the configured initial state
  virtual double soc_pct() const = 0;
  virtual double capacity_kwh() const = 0;
  /// Largest discharge (>= 0) and charge (>= 0) terminal power available now, kW.
  virtual double max_discharge_kw() const = 0;
  virtual double max_charge_kw() const = 0;
  virtual BatteryStep step(double power_kw, double dt_s) = 0;
  /// Stateless prediction for optimizers: SOC after drawing `power_kw` for `dt_s` from `soc_pct`,
  /// with the battery's limits applied as step() applies them; returns false when the request was
  /// beyond limits (soc_next is still the limited result). predict(), predict_many() and
  /// prepare_states() are called concurrently from several threads (strategy.dp's backward pass):
  /// like every const member they must not modify shared state.
  virtual bool predict(double soc_pct, double power_kw, double dt_s, double& soc_next) const = 0;
  /// predict() for many states at once (optimisers' inner loop), limits applied; soc_next[i] is NaN
  /// only where soc_pct[i] is NaN. The default calls predict() per state; models may override it
  /// with faster code that gives the same results.
  virtual void predict_many(const double* soc_pct, std::size_t n, double power_kw, double dt_s, double* soc_next) const;
  /// For optimisers that step the same states (a DP grid) again and again: everything about the
  /// states that does not depend on the power (OCV, resistance, limits) is computed once. The
  /// default wraps predict_many(); the table must not outlive the battery.
  virtual std::unique_ptr<BatteryStepTable> prepare_states(const double* soc_pct, std::size_t n) const;
};

/// What a strategy sees each interval.
struct StrategyInput {
  std::size_t step = 0;
  double time_s = 0;
  double dt_s = 1;
  double soc_pct = 0;
  double speed_mps = 0;
  double bus_load_kw = 0;  ///< traction + accessories + OBD, before gen-set (+ = drawn)
  GensetState genset_state = GensetState::off;
};

struct StrategyOutput {
  GensetCommand genset;
  int mode = 0;  ///< 0 charge depleting, 1 charge sustaining
};

class ObdScheduler;

/// Read-only view of the plant and the whole trip, for strategies that plan ahead (DP).
struct Plan {
  double dt_s = 1;
  std::vector<double> time_s;       ///< interval start times
  std::vector<double> bus_load_kw;  ///< load per interval before gen-set and OBD
  std::vector<double> speed_mps;
  const Genset* genset = nullptr;
  const Battery* battery = nullptr;
  const ObdScheduler* obd = nullptr;
};

/// Energy-management strategy role.
class Strategy : public PluginBase {
public:
  static constexpr const char* kRole = "strategy";
  /// True for strategies that plan over the whole trip: only they get prepare() (building the
  /// Plan costs a pass of the motor over the trip).
  virtual bool plans_ahead() const { return false; }
  /// Called once before the run with the whole trip when plans_ahead(); planners solve here.
  /// May throw RuntimeError.
  virtual void prepare(const Plan& plan) { (void)plan; }
  virtual StrategyOutput decide(const StrategyInput& in) = 0;
  /// Strategy-specific results for the summary (e.g. DP predicted cost).
  virtual Json summary() const { return Json::object(); }
};

/// OBD scheduler role: diagnostic gen-set spins drawn from the HV bus.
class ObdScheduler : public PluginBase {
public:
  static constexpr const char* kRole = "obd";
  virtual void reset() = 0;
  /// Bus power (kW, >= 0) drawn for OBD in the interval starting at `time_s`, given whether
  /// the gen-set generated in it.
  virtual double step(double time_s, double dt_s, bool generating) = 0;
  /// Energy an OBD event would cost for a planning period of `period_s` without generation (kWh).
  virtual double planned_energy_kwh(double period_s) const = 0;
  virtual std::size_t events() const = 0;
  virtual double energy_kwh() const = 0;
};

/// Recorded per-interval channels of a run; names carry units ("soc_pct").
class TimeSeries {
public:
  std::size_t add_column(const std::string& name);
  const std::vector<std::string>& names() const { return names_; }
  /// nullptr when absent.
  const std::vector<double>* column(const std::string& name) const;
  std::vector<double>& data(std::size_t index) { return cols_[index]; }
  const std::vector<double>& data(std::size_t index) const { return cols_[index]; }
  std::size_t rows() const { return cols_.empty() ? 0 : cols_.front().size(); }
  void reserve(std::size_t n);

private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
};

/// What a report sees after the run.
struct RunRecord {
  const CycleTrace* trace = nullptr;  ///< resampled
  const Demand* demand = nullptr;
  const TimeSeries* series = nullptr;
  double dt_s = 1;
  const Json* summary = nullptr;  ///< the summary so far (cycle, energy, ...)
  const Battery* battery = nullptr;
};

/// Report role: adds derived metrics (e.g. SAE J1711 / J2841) to the summary.
class Report : public PluginBase {
public:
  static constexpr const char* kRole = "report";
  /// The summary key this report fills, e.g. "ec".
  virtual std::string key() const = 0;
  virtual Json compute(const RunRecord& run) const = 0;
};

}  // namespace hevsim
