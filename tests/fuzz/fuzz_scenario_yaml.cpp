// libFuzzer target: YAML text -> value tree -> scenario validation against the built-in plugins
// (kernel::parse_yaml_text + resolve_scenario). Any ConfigError is an expected outcome; a crash,
// a sanitizer report, or another exception escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "kernel/registry.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

using namespace hevsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static kernel::Registry* reg = [] {
    auto* r = new kernel::Registry;
    r->load_default();
    return r;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    Value root = kernel::parse_yaml_text(text, "fuzz.yaml");
    Diagnostics d;
    Value resolved = kernel::resolve_scenario(root, *reg, d);
    (void)resolved;
  } catch (const ConfigError&) {
  }
  return 0;
}
