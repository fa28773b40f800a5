#pragma once
// Kernel-private: the simulation loop as an object that can be stepped from outside (the Python
// environment, tests). run_plant() is begin(), then step() for every interval, then finish(), so a
// stepped run goes through the same code as a whole one.
#include <cstddef>
#include <memory>
#include <string>

#include "kernel/export.hpp"
#include "kernel/runner.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

class Simulation {
 public:
  /// Who decides the control of each interval.
  enum class Decisions {
    strategy,  ///< the plant's strategy (prepared in begin()), or the powertrain's default control without one
    external,  ///< the caller, through step(const StrategyOutput&); the plant's strategy is not used
  };

  /// `plant` must outlive the simulation; one simulation at a time per plant (they share its plugins).
  Simulation(Plant& plant, std::string scenario_name, Recording recording = {}, const RunSetup& setup = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Resamples the cycle, takes the vehicle's demand, and for a powertrain run begins and resets
  /// the powertrain, the battery and the OBD scheduler (and prepares the strategy). Throws RuntimeError.
  void begin(Decisions who = Decisions::strategy);
  /// False for a cycle-only run (no powertrain): it is complete after begin().
  bool has_powertrain() const;
  /// Intervals of the trip, and the index of the next one to run.
  std::size_t intervals() const;
  std::size_t next_step() const;
  bool done() const { return next_step() >= intervals(); }
  /// What a strategy sees for the next interval (valid while !done()).
  StrategyInput input() const;
  /// Runs the next interval with the strategy's decision (Decisions::strategy only).
  void step();
  /// Runs the next interval with `decision` (its control values are checked to be finite).
  void step(const StrategyOutput& decision);
  /// Runs every remaining interval with the strategy's decisions.
  void run_to_end();
  /// After the last interval: checks the run's sums, fills the summary, runs the reports and hands
  /// the result over (the simulation is spent). Throws RuntimeError.
  RunResult finish();
  /// The result so far: trace and demand after begin(); with Recording::memory, every time-series
  /// column is sized to the whole trip at begin() (so pointers into it stay valid), rows below
  /// next_step() are filled.
  const RunResult& partial() const;
  /// The powertrain's flows and the battery's step of the last interval run.
  const Flows& last_flows() const;
  const BatteryStep& last_battery_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
