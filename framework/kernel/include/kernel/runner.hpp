#pragma once
// Kernel-private: runs the simulation loop over a built plant.
#include <hevsim/plugin.hpp>
#include <string>

#include "kernel/export.hpp"
#include "kernel/plant.hpp"
#include "kernel/summary.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// Everything a run produced.
struct RunResult {
  CycleTrace trace;  // resampled
  Demand demand;
  TimeSeries series;
  RunSummary summary;
  /// summary.json's object (serialised from `summary` on each call).
  Json json() const { return to_json(summary); }
};

class RowSink;

/// Where a run's rows go besides its reports.
struct Recording {
  /// Keep the whole time series in RunResult::series (memory grows with the run's length).
  bool memory = true;
  /// Also hand every row to this sink (e.g. a CsvWriter streaming timeseries.csv); not owned.
  RowSink* sink = nullptr;
};

/// Runs the loop (throws RuntimeError on a failed run, naming plugin, step and value).
RunResult run_plant(Plant& plant, const std::string& scenario_name, Recording recording = {});

/// Resamples a trace to a uniform step (linear in speed and grade, gears held).
CycleTrace resample(const CycleTrace& in, double dt_s);

/// The trip of a plant as its run will see it: `raw` (the cycle's trace) resampled to the time
/// step and the vehicle's demand with the trace's channels, checked as a run checks them. For
/// the plant checks (plugins check cycle channels before anything runs); false, with nothing
/// filled, when the vehicle fails to give a usable demand (the run then reports where it fails).
bool plan_trip(const Plant& plant, const CycleTrace& raw, CycleTrace& trace, Demand& demand);

/// Table 2 metrics of a demand (see docs/metrics.md).
CycleFacts cycle_analysis(const CycleTrace& trace, const Demand& demand, double dt_s);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
