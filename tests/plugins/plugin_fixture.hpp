#pragma once
// Test helpers: a registry loaded from the built plugin folder, and plugins made from YAML text
// through the same validation and creation path as `hevsim run`.
#include <catch2/catch.hpp>
#include <hevsim/plugin.hpp>
#include <sstream>
#include <string>

#include "kernel/logging.hpp"
#include "kernel/plant.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::test {

/// The built-in plugins, loaded once for the test process.
inline kernel::Registry& registry() {
  static kernel::Registry* r = [] {
    auto* reg = new kernel::Registry;  // Why leaked: plugin objects may outlive static destruction.
    reg->load_dir(HEVSIM_PLUGIN_DIR, true, "test");
    return reg;
  }();
  return *r;
}

/// Validates a section given as YAML text ({type: ..., ...}); throws ConfigError with all problems.
/// Relative paths resolve against the source tree's root.
inline Value resolve(const std::string& yaml, const std::string& role) {
  Value v = kernel::parse_yaml_text(yaml, std::string(HEVSIM_SOURCE_DIR) + "/test.yaml");
  Diagnostics d;
  Value r = kernel::resolve_section(v, role, role, registry(), d);
  d.throw_if_any();
  return r;
}

namespace detail {
class TestContext final : public Context {
 public:
  Logger& log() override { return named_logger("test"); }
  std::string data_dir() const override { return std::string(HEVSIM_SOURCE_DIR) + "/data"; }
  double time_step_s() const override { return 1.0; }
  unsigned threads() const override { return kernel::run_threads(); }
  Owned<PluginBase> create_any(const std::string& role, const Value& section) override {
    const kernel::TypeInfo* ti = registry().find(section.find("type")->text());
    if (!ti || ti->role != role) throw ConfigError(section.mark(), role, "wrong role");
    return Owned<PluginBase>(ti->create(section, *this).release(), PluginDeleter{ti->library_handle});
  }
};
}  // namespace detail

/// Makes a plugin of `Role` from YAML text, e.g. make<Battery>("{type: battery.rint, ...}").
template <class Role>
Owned<Role> make(const std::string& yaml) {
  Value r = resolve(yaml, Role::kRole);
  detail::TestContext ctx;
  return ctx.create<Role>(r);
}

/// Runs a whole scenario file (relative to the source tree) with --set overrides.
inline kernel::RunResult run_scenario(const std::string& rel, const std::vector<std::string>& sets = {}) {
  Value root = kernel::load_scenario(std::string(HEVSIM_SOURCE_DIR) + "/" + rel, sets);
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(root, registry(), d);
  d.throw_if_any();
  kernel::Plant plant = kernel::build_plant(resolved, registry());
  return kernel::run_plant(plant, rel);
}

/// A number of a run's summary, by dotted path; the test fails where the summary lacks it.
inline double num(const kernel::RunResult& r, const char* path) {
  const Json all = r.json();
  const Json* j = all.find_path(path);
  REQUIRE(j != nullptr);
  return j->number();
}

/// A number as --set text that reads back to the same double.
inline std::string str(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

}  // namespace hevsim::test
