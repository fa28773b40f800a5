// Scenario loading: extends (deep merge, cycles), --set, validation against specs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "kernel/registry.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

using namespace hevsim;
using namespace hevsim::kernel;
namespace fs = std::filesystem;

namespace {
std::string tmpdir() {
  static const std::string d = [] {
    // Why the pid: ctest -j runs test cases of this binary in parallel processes.
    fs::path p = fs::path(HEVSIM_BINARY_DIR) / "tests" / ("tmp_scenario_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p / "sub");
    return p.string();
  }();
  return d;
}
std::string write(const std::string& rel, const std::string& text) {
  const std::string p = tmpdir() + "/" + rel;
  std::ofstream(p) << text;
  return p;
}
struct Params {
  double mass_kg = 0;
  std::string mode;
  std::vector<double> list;
};
Spec<Params> spec() {
  Spec<Params> s;
  s.number("mass_kg", &Params::mass_kg, "kg", "mass").def(1000).gt(0);
  s.choice("mode", &Params::mode, {"fast", "slow"}, "mode").def("fast");
  s.numbers("list", &Params::list, "", "values").def(std::vector<double>{1, 2}).ge(0);
  return s;
}
}  // namespace

TEST_CASE("deep merge: maps merge, scalars and lists replace, a new type replaces the section", "[scenario]") {
  Value base = parse_yaml_text("a: {x: 1, y: 2}\nl: [1, 2]\ns: {type: t.one, p: 1}\n", "b");
  deep_merge(base, parse_yaml_text("a: {y: 3, z: 4}\nl: [9]\ns: {type: t.two, q: 2}\n", "o"));
  CHECK(base.find("a")->find("x")->text() == "1");
  CHECK(base.find("a")->find("y")->text() == "3");
  CHECK(base.find("a")->find("z")->text() == "4");
  CHECK(base.find("l")->items().size() == 1);
  CHECK(base.find("s")->find("p") == nullptr);
  CHECK(base.find("s")->find("q")->text() == "2");
}

TEST_CASE("extends resolves relative to the file that names it and keeps marks", "[scenario]") {
  write("sub/base.yaml", "hevsim: 1\nvehicle: {type: vehicle.road_load, mass_kg: 2100, cd_a_m2: 0.75, crr: 0.009}\n");
  const std::string top = write("top.yaml", "hevsim: 1\nextends: sub/base.yaml\nvehicle:\n  mass_kg: 2800\n");
  const Value v = load_scenario(top, {});
  CHECK(v.find("extends") == nullptr);
  const Value* m = v.find("vehicle")->find("mass_kg");
  CHECK(m->text() == "2800");
  CHECK(m->mark().file == top);
  CHECK(m->mark().line == 4);
  const Value* cd = v.find("vehicle")->find("cd_a_m2");
  CHECK(cd->mark().file.find("base.yaml") != std::string::npos);
}

TEST_CASE("extends cycles are an error naming the chain", "[scenario]") {
  write("c1.yaml", "hevsim: 1\nextends: c2.yaml\n");
  write("c2.yaml", "hevsim: 1\nextends: c1.yaml\n");
  try {
    load_scenario(tmpdir() + "/c1.yaml", {});
    FAIL("no error");
  } catch (const ConfigError& e) {
    const std::string s = e.diagnostics()[0].str();
    CHECK(s.find("extends cycle") != std::string::npos);
    CHECK(s.find("c2.yaml:2:10") != std::string::npos);
  }
}

TEST_CASE("set overrides (--set) with marks on the command line, including type swaps", "[scenario]") {
  Value root = parse_yaml_text("vehicle: {type: vehicle.a, mass_kg: 1}\nreports: [{type: report.x, k: 1}]\n", "s.yaml");
  Diagnostics d;
  apply_set(root, "vehicle.mass_kg=2800", d);
  apply_set(root, "reports.0.k=5", d);
  apply_set(root, "simulation.time_step_s=0.5", d);
  REQUIRE(d.empty());
  CHECK(root.find("vehicle")->find("mass_kg")->text() == "2800");
  CHECK(root.find("vehicle")->find("mass_kg")->mark().file == "<--set vehicle.mass_kg=2800>");
  CHECK(root.find("reports")->items()[0].find("k")->text() == "5");
  CHECK(root.find("simulation")->find("time_step_s")->text() == "0.5");
  apply_set(root, "vehicle.type=vehicle.b", d);
  CHECK(root.find("vehicle")->find("mass_kg") == nullptr);
  apply_set(root, "reports.3.k=1", d);
  apply_set(root, "novalue", d);
  CHECK(d.size() == 2);
}

TEST_CASE("resolve_map fills defaults, checks kinds and ranges, and lists every problem", "[scenario][params]") {
  Registry reg;
  const auto s = spec();
  Diagnostics d;
  Value ok = resolve_map(s, parse_yaml_text("mass_kg: 5\n", "p.yaml"), "x", reg, d, false);
  REQUIRE(d.empty());
  CHECK(ok.find("mode")->text() == "fast");
  CHECK(ok.find("list")->items().size() == 2);
  const Params p = s.bind(ok);
  CHECK(p.mass_kg == 5);
  CHECK(p.list == std::vector<double>{1, 2});

  Diagnostics bad;
  resolve_map(s, parse_yaml_text("mass_kg: -3\nmode: fsat\nlist: [1, -1, x]\nmas_kg: 2\n", "p.yaml"), "veh", reg, bad,
              false);
  std::vector<std::string> msgs;
  for (const auto& x : bad.list()) msgs.push_back(x.str());
  REQUIRE(msgs.size() == 5);
  CHECK(msgs[0] == "p.yaml:4:1: error: veh.mas_kg: unknown key 'mas_kg' (did you mean 'mass_kg'?)");
  CHECK(msgs[1] == "p.yaml:1:10: error: veh.mass_kg: must be > 0 (got -3)");
  CHECK(msgs[2].find("p.yaml:2:7: error: veh.mode: unknown value 'fsat' (did you mean 'fast'?)") == 0);
  CHECK(msgs[3] == "p.yaml:3:11: error: veh.list[1]: must be >= 0 (got -1)");
  CHECK(msgs[4] == "p.yaml:3:15: error: veh.list[2]: expected a number (got x)");
}

TEST_CASE("a missing required key is reported at its map", "[scenario][params]") {
  Spec<Params> s;
  s.number("mass_kg", &Params::mass_kg, "kg", "Vehicle mass.").gt(0);
  Registry reg;
  Diagnostics d;
  resolve_map(s, parse_yaml_text("{}\n", "q.yaml"), "vehicle", reg, d, false);
  REQUIRE(d.size() == 1);
  CHECK(d.list()[0].str() == "q.yaml:1:1: error: vehicle.mass_kg: missing required key 'mass_kg' [kg]: Vehicle mass.");
}
