#pragma once
// Kernel-private: scenario files (extends, --set) and their validation against plugin specs.
#include <hevsim/value.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kernel/export.hpp"
#include "kernel/registry.hpp"
#include "kernel/tree_limits.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

constexpr int kFormatVersion = 1;

/// Reads `file`, follows `extends:` (deep merge, cycle detection), applies `--set` overrides.
/// The files and the --set values count together against the value-tree limits (`budget`, or
/// one of its own made with TreeSource::scenario()). Throws ConfigError.
Value load_scenario(const std::string& file, const std::vector<std::string>& sets, TreeBudget* budget = nullptr);

/// "a.b.c" -> {"a", "b", "c"} (empty parts kept, so callers can report them).
std::vector<std::string> split_key_path(const std::string& path);

/// The value at a key path inside `root` ("segments[1].pause_s", "controls[2]"), or the deepest
/// part of it that exists (`root` itself for "" or a first part it lacks): where a message
/// about that key is located.
const Value& value_at_path(const Value& root, const std::string& path);

/// Applies one "key.path=value" override (its value counted in `budget` when given). `extends`
/// cannot be set: the files it names are read before any override applies.
void apply_set(Value& root, const std::string& assignment, Diagnostics& diags, TreeBudget* budget = nullptr);

/// Deep merge: maps merge key by key, anything else is replaced; a map whose `type` differs from
/// the base's replaces the base map entirely (parameters of another type do not carry over).
void deep_merge(Value& base, const Value& over);

/// Folders named by `plugin_paths:` (resolved against the file that names them). Loading them
/// runs their code: only Session::resolve does, after the opt-in.
std::vector<std::string> scenario_plugin_paths(const Value& root);

/// Validates the whole scenario and returns it fully resolved: every default filled in, every
/// path absolute, `extends` gone. All problems go to `diags`.
/// A `fragment` (a component file that scenarios extend) skips the required-section checks.
Value resolve_scenario(const Value& root, const Registry& reg, Diagnostics& diags, bool fragment = false);

/// Validates one plugin section `{type: role.name, ...}` and returns it resolved.
Value resolve_section(const Value& section, const std::string& role, const std::string& path, const Registry& reg,
                      Diagnostics& diags);

/// Validates a plain map against a spec (no `type` key).
Value resolve_map(const ParamSpec& spec, const Value& in, const std::string& path, const Registry& reg,
                  Diagnostics& diags, bool allow_type_key);

/// The kernel's own top-level settings (`simulation:`).
struct SimulationParams {
  double time_step_s = 1.0;
  double accessory_load_kw = 0.0;
};
const Spec<SimulationParams>& simulation_spec();

/// What a run writes (`output:`): the time series in full, every n-th interval, or not at all.
struct OutputParams {
  std::string timeseries = "full";
  int every_n = 10;
  /// Rows of a trip of `intervals` intervals that are written: 0 .. intervals-1, every
  /// `step()`-th and the last (step() == 1: all; none: no row).
  std::size_t step() const {
    return timeseries == "full" ? 1 : timeseries == "every_n" ? static_cast<std::size_t>(every_n) : 0;
  }
};
const Spec<OutputParams>& output_spec();

/// The fuel the engine burns (`fuel:`): the one heating value and density every report uses. Both
/// optional; a heating value must agree with the engine's (Powertrain::fuel_lhv_mj_per_kg()).
struct FuelParams {
  std::optional<double> lhv_mj_per_kg, density_kg_per_l;
};
const Spec<FuelParams>& fuel_spec();

/// The kernel's own settings maps (no `type` key): "simulation", "output".
struct KernelSettings {
  const char* key;
  const ParamSpec& spec;
};
const std::vector<KernelSettings>& kernel_settings();

/// Top-level keys and which role each section holds ("" for non-plugin keys).
struct TopKey {
  std::string key;
  std::string role;  // section role, or "" for kernel keys
  bool list = false;
  bool required = false;
  std::string help;
};
const std::vector<TopKey>& top_level_keys();

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
