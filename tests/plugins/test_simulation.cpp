// kernel::Simulation (the loop stepped from outside) and kernel::Session (the Python module's
// facade): a run stepped with decisions given from outside is the whole run; misuse is refused.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "kernel/session.hpp"
#include "kernel/simulation.hpp"
#include "plugin_fixture.hpp"

using namespace hevsim;
using kernel::Simulation;

namespace {
kernel::Plant plant_of(const std::string& rel) {
  Value root = kernel::load_scenario(std::string(HEVSIM_SOURCE_DIR) + "/" + rel, {});
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(root, test::registry(), d);
  d.throw_if_any();
  return kernel::build_plant(resolved, test::registry());
}
const std::vector<double>& col(const kernel::RunResult& r, const std::string& n) {
  const std::vector<double>* c = r.series.column(n);
  REQUIRE(c);
  return *c;
}
}  // namespace

TEST_CASE("A run stepped with its own decisions given from outside is the whole run", "[simulation]") {
  const std::string rel = "scenarios/paper/eec_1lap_cs_rule_based.yaml";
  const kernel::RunResult whole = test::run_scenario(rel);
  kernel::Plant plant = plant_of(rel);
  Simulation sim(plant, rel);
  sim.begin(Simulation::Decisions::external);
  REQUIRE(sim.intervals() == whole.series.rows());
  const auto& cmd = col(whole, "genset_cmd_kw");
  const auto& mode = col(whole, "mode_cs");
  const auto& soc = col(whole, "soc_pct");
  double soc_before = whole.json().find_path("soc.initial_pct")->number();
  while (!sim.done()) {
    const std::size_t k = sim.next_step();
    const StrategyInput in = sim.input();
    CHECK(in.step == k);
    CHECK(in.soc_pct == soc_before);  // what a strategy sees: the SOC before the interval
    StrategyOutput so;
    so.control.value[0] = cmd[k];
    so.mode = static_cast<int>(mode[k]);
    sim.step(so);
    CHECK(sim.last_battery_step().soc_pct == soc[k]);
    soc_before = soc[k];
  }
  const kernel::RunResult stepped = sim.finish();
  REQUIRE(stepped.series.names() == whole.series.names());
  for (const auto& n : whole.series.names()) {
    INFO(n);
    CHECK(col(stepped, n) == col(whole, n));
  }
  for (const char* k : {"energy", "soc", "powertrain", "obd", "ec", "cycle"}) {
    INFO(k);
    CHECK(stepped.json().find(k)->dump() == whole.json().find(k)->dump());
  }
  CHECK(stepped.json().find_path("strategy.type")->string() == "external");
}

TEST_CASE("Simulation refuses misuse and stops after a failure", "[simulation]") {
  kernel::Plant plant = plant_of("scenarios/paper/eec_1lap_cs_rule_based.yaml");
  {
    Simulation sim(plant, "x");
    sim.begin(Simulation::Decisions::external);
    CHECK_THROWS_WITH(sim.step(), Catch::Contains("decisions are external"));
    CHECK_THROWS_WITH(sim.finish(), Catch::Contains("after 0 of"));
    StrategyOutput bad;
    bad.control.value[0] = std::numeric_limits<double>::quiet_NaN();
    sim.step(StrategyOutput{});
    CHECK_THROWS_WITH(sim.step(bad),
                      Catch::Contains("plugin 'external' at step 1") && Catch::Contains("control is not finite"));
    CHECK_THROWS_WITH(sim.step(StrategyOutput{}), Catch::Contains("failed earlier"));
  }
  {
    // The same plant again, with its strategy: the whole run, then nothing more.
    Simulation sim(plant, "x");
    sim.begin();
    sim.run_to_end();
    CHECK(sim.done());
    CHECK_THROWS_WITH(sim.step(), Catch::Contains("after the last interval"));
    const kernel::RunResult r = sim.finish();
    CHECK(r.json().find_path("strategy.type")->string() == "strategy.rule_based");
    CHECK_THROWS(sim.finish());
  }
}

TEST_CASE("Session: trees with extends, the opt-in for code named by scenarios", "[simulation][session]") {
  kernel::Session s;
  const Mark m{"<dict>", 0, 0};
  Value root = Value::map(m);
  root.set("hevsim", Value::scalar("1", m), m);
  root.set("extends",
           Value::scalar(std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_1lap_cs_rule_based.yaml", m, true), m);
  Value batt = Value::map(Mark{"<dict:battery>", 0, 0});
  batt.set("initial_soc_pct", Value::scalar("15", Mark{"<dict:battery.initial_soc_pct>", 0, 0}), m);
  root.set("battery", batt, m);
  kernel::ScenarioInput in;
  in.tree = root;
  in.sets = {"strategy.operating_point_kw=25"};
  const Value tree = kernel::Session::load(in);
  CHECK(tree.find("battery")->find("initial_soc_pct")->text() == "15");
  CHECK(tree.find("battery")->find("type")->text() == "battery.rint");  // from the extended file
  CHECK(tree.find("strategy")->find("operating_point_kw")->text() == "25");

  Value withpp = tree;
  Value pp = Value::sequence(m);
  pp.push_back(Value::scalar("/nonexistent", m, true));
  withpp.set("plugin_paths", pp, m);
  try {
    s.resolve(withpp, {}, "<dict>");
    FAIL("plugin_paths without the opt-in resolved");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].path == "plugin_paths");
    CHECK_THAT(e.diagnostics()[0].message, Catch::Contains("HEVSIM_ALLOW_SCENARIO_PLUGINS=1"));
  }
  kernel::ResolveOptions allow;
  allow.allow_scenario_code = true;
  CHECK_THROWS_AS(s.resolve(withpp, allow, "<dict>"), PluginError);  // allowed: the folder is looked for

  s.add_code_type("strategy.rule_based");  // any listed type is refused without the opt-in
  try {
    s.resolve(tree, {}, "<dict>");
    FAIL("a code-loading type resolved without the opt-in");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].path == "strategy.type");
  }
  const Value resolved = s.resolve(tree, allow, "<dict>");
  kernel::Plant p = s.build(resolved);
  CHECK(kernel::run_plant(p, "x").json().find_path("soc.initial_pct")->number() == 15);
}
