// Section digests (kernel/digest.hpp): what makes two sections "the same plant" to something
// trained on one of them (strategy.sdp's policy file).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "kernel/digest.hpp"
#include "kernel/yaml_io.hpp"

using namespace hevsim;
namespace fs = std::filesystem;

namespace {
fs::path dir() {
  static const fs::path d = [] {
    fs::path p = fs::path(HEVSIM_BINARY_DIR) / "tests" / ("tmp_digest_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}
std::string digest(const std::string& yaml) {
  return kernel::section_digest(kernel::parse_yaml_text(yaml, "test.yaml"));
}
}  // namespace

TEST_CASE("a section's digest follows its values and its files' bytes, not how they are written", "[digest]") {
  const std::string a = (dir() / "a.csv").string(), b = (dir() / "b.csv").string();
  std::ofstream(a) << "x,y\n1,2\n";
  std::ofstream(b) << "x,y\n1,2\n";
  const std::string base = digest("{type: battery.rint, capacity_kwh: 18.9, file: " + a + "}");
  CHECK(base.size() == 16);
  // The same values: keys in another order, a number written otherwise, the same bytes elsewhere,
  // another initial state.
  CHECK(digest("{capacity_kwh: 18.90, type: battery.rint, file: " + a + "}") == base);
  CHECK(digest("{type: battery.rint, capacity_kwh: 1.89e1, file: " + b + "}") == base);
  CHECK(digest("{type: battery.rint, capacity_kwh: 18.9, file: " + a + ", initial_soc_pct: 55}") == base);
  // Other values, other bytes, another key.
  CHECK(digest("{type: battery.rint, capacity_kwh: 19, file: " + a + "}") != base);
  CHECK(digest("{type: battery.thevenin, capacity_kwh: 18.9, file: " + a + "}") != base);
  CHECK(digest("{type: battery.rint, capacity_kwh: 18.9, file: " + a + ", cells_series: 98}") != base);
  std::ofstream(b) << "x,y\n1,3\n";
  CHECK(digest("{type: battery.rint, capacity_kwh: 18.9, file: " + b + "}") != base);
  // Nested sections and lists count; a scalar cannot pass for a structure.
  CHECK(digest("{m: {a: [1, 2]}}") != digest("{m: {a: [1, 2, 3]}}"));
  CHECK(digest("{m: {a: [1, 2]}}") == digest("{m: {a: [1.0, 2]}}"));
  CHECK(digest("{m: '[1,2]'}") != digest("{m: [1, 2]}"));
}
