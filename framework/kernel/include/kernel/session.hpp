#pragma once
// Kernel-private: one registry for many runs in a host process (the Python module): scenarios
// from files or from in-memory trees, resolved and built under one lock, and the output folder
// written as `hevsim run` writes it.
#include <hevsim/value.hpp>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "kernel/plant.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"

namespace hevsim::kernel {

/// The environment's opt-in to code named by scenarios (`plugin_paths:` and types that load code,
/// such as strategy.python): HEVSIM_ALLOW_SCENARIO_PLUGINS=1. Read on every call.
// Why an environment variable: it is the same switch as the CLI's (--allow-plugin-paths), so a
// scenario loads code only where its user said so, whichever front end runs it.
bool scenario_code_allowed_by_env();

struct ResolveOptions {
  /// Allows `plugin_paths:` (loaded into the session's registry) and the code-loading types.
  bool allow_scenario_code = false;
  /// A component file that scenarios extend (required-section checks skipped).
  bool fragment = false;
};

class Session {
 public:
  /// Loads the built-in plugin folder (kernel::builtin_plugin_dir(), see set_prefix) and
  /// HEVSIM_PLUGIN_PATH. Throws PluginError.
  Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Reads a scenario file: extends, then the `--set` assignments. Throws ConfigError (file:line:col).
  static Value load_file(const std::string& file, const std::vector<std::string>& sets);
  /// An in-memory scenario tree: its `extends:` (files relative to the current folder) merged under
  /// it, then the assignments. Throws ConfigError.
  static Value load_tree(const Value& root, const std::vector<std::string>& sets);

  /// Checks the opt-in, loads `plugin_paths:` (when allowed) and resolves. Every problem in one
  /// ConfigError. `origin` names the scenario in plugin load errors.
  Value resolve(const Value& root, const ResolveOptions& opts, const std::string& origin);
  /// Builds the plugins of a resolved scenario (ConfigError, PluginError).
  Plant build(const Value& resolved);
  /// The checks `hevsim run` / `validate` make of a built plant (kernel/run_checks.hpp): throws
  /// ConfigError on errors, returns the warnings (add them to the run's summary).
  std::vector<Diagnostic> check(const Plant& plant, const Value& resolved, bool trace_plausibility);

  /// Types whose sections make the host run code named by the scenario (refused without the opt-in).
  void add_code_type(const std::string& type);
  /// The registry; take lock() while using it if other threads may resolve at the same time.
  Registry& registry() { return reg_; }
  std::mutex& lock() { return mu_; }

 private:
  Registry reg_;
  std::mutex mu_;
  std::set<std::string> code_types_;
};

/// The name a run gets: the scenario's `name`, else the stem of its file ("scenario" without one).
std::string run_name(const Value& resolved, const std::string& file);

/// Refuses (std::invalid_argument with the reason) an output folder `hevsim run` would refuse.
void check_run_folder(const std::string& dir, bool force);

/// Writes DIR/{scenario.resolved.yaml, timeseries.csv, summary.json} atomically, as `hevsim run`
/// does; `source_file` ("" for an in-memory scenario) goes into the header and summary.scenario.file.
void write_run_folder(const std::string& dir, bool force, const Value& resolved, RunResult& result,
                      const std::string& source_file, const std::string& source_note = "");

}  // namespace hevsim::kernel
