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
  std::string objective = "ec.cs_fuel_corrected_wh_per_km";
  Mark objective_mark;
  bool objective_sum = false;  ///< sum over the cases (default: mean)
  std::vector<TuneConstraint> constraints;
  std::optional<Value> reference;  ///< the strategy section the DP reference runs with
  TuneAlgorithm algorithm;
  std::string text_hash;  ///< of the file's text (the resume journal must match it)
};

/// Reads and validates a tuning file (every problem at its place, ConfigError); parameters are
/// checked against the base scenario's plugin specs.
TuneSpec load_tune(kernel::Session& session, const std::string& file, bool allow_scenario_code = false);

struct TuneOptions {
  std::string out;    ///< output folder
  unsigned jobs = 0;  ///< cases run at once (0: every core)
  bool resume = false;
  bool allow_scenario_code = false;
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
