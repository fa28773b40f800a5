#pragma once
// Kernel-private: builds plugins from a resolved scenario and runs the simulation loop.
#include "kernel/registry.hpp"
#include "kernel/scenario.hpp"

#include <hevsim/plugin.hpp>

#include <string>

namespace hevsim::kernel {

/// Every plugin of one scenario, each owned with its library.
struct Plant {
  SimulationParams sim;
  Owned<Cycle> cycle;
  Owned<Vehicle> vehicle;
  Owned<Motor> motor;
  Owned<Genset> genset;
  Owned<Battery> battery;
  Owned<Strategy> strategy;
  Owned<ObdScheduler> obd;
  std::vector<Owned<Report>> reports;
  std::vector<std::string> report_types;
  std::string cycle_type, vehicle_type, motor_type, genset_type, battery_type, strategy_type, obd_type;
  bool powertrain() const { return battery != nullptr; }
};

/// Creates every plugin of a resolved scenario; all creation errors are collected (ConfigError),
/// plugin failures throw PluginError.
Plant build_plant(const Value& resolved, const Registry& reg);

/// Everything a run produced.
struct RunResult {
  CycleTrace trace;  // resampled
  Demand demand;
  TimeSeries series;
  Json summary;
};

/// Runs the loop (throws RuntimeError on a failed run, naming plugin, step and value).
RunResult run_plant(Plant& plant, const std::string& scenario_name);

/// Resamples a trace to a uniform step (linear in speed and grade).
CycleTrace resample(const CycleTrace& in, double dt_s);

/// Table 2 metrics of a demand (see docs/metrics.md).
Json cycle_analysis(const CycleTrace& trace, const Demand& demand, double dt_s);

/// Writes a time series as CSV text.
std::string timeseries_csv(const TimeSeries& ts);

}  // namespace hevsim::kernel
