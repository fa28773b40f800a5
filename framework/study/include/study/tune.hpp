#pragma once
// `hevsim tune TUNE.yaml --out DIR`: moves strategy (or any numeric scenario) parameters within
// bounds to lower an objective summed or averaged over training cases, under constraints, with
// NLopt (a global derivative-free pass, then a local one), and reports every training and held-out
// case against the baseline and a DP reference. Format and method: docs/tuning.md.
#include <hevsim/json.hpp>
#include <hevsim/value.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kernel/session.hpp"
#include "matrix/matrix.hpp"

namespace hevsim::study {

constexpr int kTuneFormatVersion = 1;
/// Limits of a tuning file (docs/tuning.md), checked before anything runs: NLopt's DIRECT and
/// COBYLA keep O(n^2) state in the parameters and each evaluation runs every case.
constexpr std::size_t kMaxTuneParameters = 32;
constexpr std::size_t kMaxTuneConstraints = 64;
constexpr std::size_t kMaxTuneReport = 64;

/// One parameter the tuner moves: a scenario key path that holds a number.
struct TuneParameter {
  std::string key;
  Mark mark;
  double min = 0, max = 0;
  std::optional<double> start;  ///< default: the base scenario's value
  bool integer = false;
  bool log = false;  ///< searched on a log scale (min > 0)
};

/// A bound on a summary metric that must hold on every training case.
struct TuneConstraint {
  std::string metric;
  Mark mark;
  std::string text;  ///< as written ("soc.min_pct >= 12")
  std::optional<double> min, max;
  /// The bound is relative to the case's baseline run: value <= baseline + max (or >= baseline + min).
  bool relative_to_baseline = false;
};

struct TuneAlgorithm {
  std::string global = "GN_DIRECT_L";  ///< or GN_CRS2_LM, none
  std::string local = "auto";          ///< LN_BOBYQA, LN_COBYLA, LN_SBPLX, none; auto: COBYLA with constraints
  int global_evaluations = 120, local_evaluations = 120;
  double time_s = 0;  ///< 0: no time budget
  unsigned seed = 1;
  double penalty = 1000;  ///< objective units per unit of constraint violation (the global pass)
};

/// A tuning file, validated.
struct TuneSpec {
  std::string file;  ///< absolute
  std::string name;
  std::string base;  ///< absolute base scenario (tuned.yaml is it with the tuned values)
  matrix::Matrix training, held_out;
  std::vector<TuneParameter> parameters;
  /// A summary metric path, or one the tuner derives (kDerivedMetrics): the trip's SOC-corrected
  /// fuel, fuel + (chemical energy drawn from the battery) / correction_efficiency, per km or in kWh.
  std::string objective = "soc_corrected_fuel_wh_per_km";
  Mark objective_mark;
  bool objective_sum = false;  ///< sum over the cases (default: mean)
  std::vector<TuneConstraint> constraints;
  /// Metrics reported per case beside the objective (baseline, tuned, reference), not optimised.
  std::vector<std::string> report;
  std::vector<Mark> report_marks;
  std::optional<Value> reference;  ///< the strategy section the DP reference runs with
  /// The strategy section of the baseline runs (default: the base scenario's own): the strategy a
  /// tuned family is compared with, e.g. the shipped rule-based strategy for a tuned power follower.
  std::optional<Value> baseline;
  /// Fuel-to-stored-energy efficiency of the derived SOC-corrected metrics: one value for every
  /// run, so that stored energy is priced alike whatever the candidate (required by those metrics).
  double correction_efficiency = 0;
  Mark correction_mark;
  TuneAlgorithm algorithm;
  std::string text_hash;  ///< of the file's text (the resume journal must match it)
};

/// The metrics the tuner derives from every run's summary (beside its own key paths):
///   soc_corrected_fuel_kwh        E_fuel + E_chem,drawn / eta_c           (energy.fuel_kwh,
///   energy.battery_chemical_net_kwh) soc_corrected_fuel_wh_per_km  1000 (E_fuel + E_chem,drawn / eta_c) /
///   cycle.distance_km
inline const char* const kDerivedMetrics[] = {"soc_corrected_fuel_kwh", "soc_corrected_fuel_wh_per_km"};

/// The value of a metric (a summary path or a derived one) in a run's summary; NaN when absent.
double metric_value(const Json& summary, const std::string& path, double correction_efficiency);

/// The JSON Schema of tuning files (`hevsim schema` writes it as tune.schema.json).
const char* tune_schema_text();

/// Reads and validates a tuning file (every problem at its place, ConfigError); parameters are
/// checked against the base scenario's plugin specs.
TuneSpec load_tune(kernel::Session& session, const std::string& file, bool allow_scenario_code = false);
/// The same from a tree (a Python dict): `file` names where it stands for (relative paths in it
/// are relative to its folder; marks point into it); `text_hash`, the resume journal's key, is
/// that of the tree's YAML when empty.
TuneSpec load_tune(kernel::Session& session, const Value& root, const std::string& file,
                   const std::string& text_hash = "", bool allow_scenario_code = false);

struct TuneOptions {
  std::string out;    ///< output folder
  unsigned jobs = 0;  ///< cases run at once (0: every core)
  bool resume = false;
  bool allow_scenario_code = false;
  /// Validate everything and run the first baseline case (the metric names), write nothing; tune()
  /// then returns {checked, parameters, training_cases, held_out_cases}.
  bool check_only = false;
};

/// Progress while the tuner runs (from its thread).
struct TuneProgress {
  std::string phase;  ///< "baseline", "reference", "global", "local", "held-out"
  std::size_t evaluations = 0, budget = 0, replayed = 0;
  double best = 0;
  bool have_best = false;
  double elapsed_s = 0;
};

class TuneEvents {
 public:
  virtual ~TuneEvents();
  virtual void progress(const TuneProgress& p) { (void)p; }
};

/// Runs the tuning and writes OUT/tune.json, tuned.yaml and table.txt (each atomically; the
/// journal of every evaluation, journal.jsonl, lets --resume replay a killed run to the same
/// result). Returns tune.json's content. Throws ConfigError, InputError, PluginError, RuntimeError.
Json tune(kernel::Session& session, const TuneSpec& spec, const TuneOptions& opts, TuneEvents* events = nullptr);

/// The table of tune.json (printed and written as table.txt).
std::string tune_table(const Json& result);

}  // namespace hevsim::study
