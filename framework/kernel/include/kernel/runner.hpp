#pragma once
// Kernel-private: runs the simulation loop over a built plant.
#include <hevsim/plugin.hpp>
#include <memory>
#include <string>
#include <vector>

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
  RunTotals totals;  ///< what reports read of the run
  /// A run of a procedure (RunSetup::procedure): the reports are not computed; their streams of the
  /// run (one per report, nullptr where it has none) and the procedure's are kept for the session.
  std::vector<std::shared_ptr<ReportStream>> report_streams;
  std::shared_ptr<ReportStream> procedure_stream;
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

/// How one run of a procedure differs from the scenario's own run.
struct RunSetup {
  const CycleTrace* trace = nullptr;  ///< the trace to drive (unresampled); nullptr: the scenario's cycle
  double initial_soc_pct = -1;        ///< >= 0: the battery starts there (Battery::reset_to)
  /// The procedure the run belongs to: its stream is opened, and the reports are left to the session.
  const Procedure* procedure = nullptr;
};

/// Runs the loop (throws RuntimeError on a failed run, naming plugin, step and value).
RunResult run_plant(Plant& plant, const std::string& scenario_name, Recording recording = {},
                    const RunSetup& setup = {});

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
