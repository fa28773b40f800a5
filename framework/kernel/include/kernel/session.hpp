#pragma once
// Kernel-private: the one path from a scenario to a run folder. Every front end (the CLI, matrices,
// calibration, Python) goes load -> resolve -> build -> check -> run -> write through a Session:
//   prepare()   load (extends, --set), the opt-in for scenario code, resolve, build, check;
//   run()       the loop, its warnings, and the run folder (RunFolder), written the same way for all.
// Hosts that change a scenario between the stages (Python: a strategy object in place of the
// scenario's) call the stages themselves and hand the Prepared to run().
#include <hevsim/value.hpp>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "kernel/export.hpp"
#include "kernel/plant.hpp"
#include "kernel/registry.hpp"
#include "kernel/run_folder.hpp"
#include "kernel/runner.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// A scenario: a file, or an in-memory tree (a Python dict), and `--set` assignments.
struct ScenarioInput {
  std::string file;               ///< "" for an in-memory tree
  Value tree;                     ///< the scenario when `file` is ""
  std::vector<std::string> sets;  ///< "key.path=value", applied after extends
  /// What an in-memory scenario is called in its resolved file's header ("a Python dict (hevsim.run)").
  std::string origin;
};

/// Whether code named by a scenario may run: `plugin_paths:` libraries and the types a host
/// registers with Session::add_code_type (strategy.python). The person running hevsim decides, with
/// the host's switch (`allow_scenario_code`: the CLI's --allow-plugin-paths, Python's
/// allow_scenario_code=True) or HEVSIM_ALLOW_SCENARIO_PLUGINS=1 in the environment.
struct ResolveOptions {
  bool allow_scenario_code = false;
  /// A component file that scenarios extend (required-section checks skipped).
  bool fragment = false;
};

/// HEVSIM_ALLOW_SCENARIO_PLUGINS=1 (read on every call).
bool scenario_code_allowed_by_env();

/// A scenario resolved, built and checked: what run() needs.
struct Prepared {
  std::string file;    ///< absolute scenario file, "" for a tree
  std::string origin;  ///< ScenarioInput::origin
  Value resolved;
  Plant plant;
  std::vector<Diagnostic> warnings;  ///< the plant check's (printed before a run, recorded with it)
  std::string name;                  ///< run_name()
  unsigned threads = 1;              ///< what the plugins were told they may use
  bool allow_scenario_code = false;  ///< the opt-in it was resolved with (reconfigure() keeps it)
};

struct PrepareOptions {
  ResolveOptions resolve;
  unsigned threads = 0;             ///< Context::threads() of the plugins (0: run_threads())
  bool trace_plausibility = false;  ///< the cycle's plausibility warnings at check time (validate)
};

/// Where a run's results go.
struct RunOutputs {
  /// The run folder: the time series streams into it, the resolved scenario and the summary are
  /// written into it; the caller commits it (after adding files of its own). nullptr: none.
  RunFolder* folder = nullptr;
  /// Keep the whole time series in RunResult::series (Python, tests).
  bool keep_series = false;
  /// A line for the resolved scenario's header naming what made the run ("Matrix: m.yaml, case x").
  std::string context;
};

class Session {
 public:
  /// Loads the built-in plugin folder (kernel::builtin_plugin_dir(), see set_prefix) and
  /// HEVSIM_PLUGIN_PATH. `opt_in_hint` tells a refused scenario how this host allows its code.
  explicit Session(std::string opt_in_hint = "pass --allow-plugin-paths (or set HEVSIM_ALLOW_SCENARIO_PLUGINS=1)");
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// The scenario tree: the file (extends, then sets) or the in-memory tree (its `extends:` files
  /// relative to the current folder merged under it, then sets). Throws ConfigError.
  static Value load(const ScenarioInput& in);
  /// The opt-in, then `plugin_paths:` (loaded when allowed), then validation. Every problem in one
  /// ConfigError. `origin` names the scenario in plugin load errors.
  Value resolve(const Value& root, const ResolveOptions& opts, const std::string& origin);
  /// Builds the plugins of a resolved scenario (ConfigError, PluginError); `threads` as in
  /// PrepareOptions. Safe from several threads once every scenario is resolved.
  Plant build(const Value& resolved, unsigned threads = 0);
  /// The plant checks (kernel/run_checks.hpp): throws ConfigError on errors, returns the warnings.
  std::vector<Diagnostic> check(const Plant& plant, const Value& resolved, bool trace_plausibility) const;
  /// load, resolve, build, check.
  Prepared prepare(const ScenarioInput& in, const PrepareOptions& opts);
  /// A Prepared from a resolved scenario (build and check; the matrix resolves its cases itself).
  Prepared prepare_resolved(Value resolved, const std::string& file, const PrepareOptions& opts);
  /// Changes a prepared scenario by `--set` assignments (key.path=value) and builds again only the
  /// plugins of the top-level sections they touch; the rest of the plant is kept. The changed
  /// sections are validated as resolve() validates them and the plant is checked again. For hosts
  /// that run one scenario many times with a few values changed (tuning). Throws ConfigError (the
  /// prepared scenario is unchanged then) and PluginError.
  void reconfigure(Prepared& p, const std::vector<std::string>& sets);
  /// Runs the loop (RuntimeError on a failed run), records the plant check's warnings and the
  /// scenario file in the summary, and writes the outputs. With a procedure: every run it asks for,
  /// in order, each run's time series (timeseries_NN_<label>.csv) and one summary (its `procedure`
  /// section holds every run's own summary; the top-level cycle, energy and SOC sum the runs).
  RunResult run(Prepared& p, const RunOutputs& out);

  /// Types whose sections make the host run code named by the scenario (refused without the opt-in).
  void add_code_type(const std::string& type);
  /// The registry; take lock() while using it if other threads may resolve at the same time.
  Registry& registry() { return reg_; }
  std::mutex& lock() { return mu_; }

 private:
  /// run() for a plant with a procedure (procedure.cpp).
  RunResult run_procedure(Prepared& p, const RunOutputs& out);
  Registry reg_;
  std::mutex mu_;
  std::set<std::string> code_types_;
  std::string hint_;
};

/// The name a run gets: the scenario's `name`, else the stem of its file ("scenario" without one).
std::string run_name(const Value& resolved, const std::string& file);

/// The header of a written scenario.resolved.yaml: what wrote it, `context` (a line, when not
/// empty), its source, and how to run it again.
std::string resolved_header(const std::string& source, const std::string& context = "");

/// Refuses (std::invalid_argument with the reason) an output folder `hevsim run` would refuse.
void check_run_folder(const std::string& dir, bool force);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
