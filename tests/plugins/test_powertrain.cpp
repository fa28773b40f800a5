// Whole-vehicle runs of the shipped paper scenarios: energy balance, eq. (8), rule-based timing.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {
const std::vector<double>& col(const kernel::RunResult& r, const char* name) {
  const std::vector<double>* c = r.series.column(name);
  REQUIRE(c != nullptr);
  return *c;
}
}  // namespace

// The energy balance of every shipped scenario: tests/plugins/test_architectures.cpp.

TEST_CASE("SOC follows eq. (8) from the logged Voc and current", "[powertrain][soc]") {
  const auto r = test::run_scenario("scenarios/paper/eec_3lap_rule_based.yaml");
  const double cap = r.json().find_path("soc.capacity_kwh")->number();
  double soc = r.json().find_path("soc.initial_pct")->number();
  const auto& voc = col(r, "battery_voc_v");
  const auto& cur = col(r, "battery_current_a");
  const auto& logged = col(r, "soc_pct");
  double worst = 0;
  for (std::size_t k = 0; k < voc.size(); ++k) {
    soc -= voc[k] * cur[k] * 1.0 / (3.6e6 * cap) * 100.0;  // hevsim: + current = discharge
    worst = std::max(worst, std::fabs(soc - logged[k]));
  }
  CHECK(worst < 1e-9);
  CHECK(r.json().find_path("soc.final_pct")->number() == Approx(logged.back()));
}

TEST_CASE("rule-based on three E&EC laps: CS once, 10 s between gen-set changes, window kept where the gen-set can",
          "[powertrain][rule_based]") {
  const auto r = test::run_scenario("scenarios/paper/eec_3lap_rule_based.yaml");
  const auto& mode = col(r, "mode_cs");
  const auto& cmd = col(r, "genset_cmd_kw");
  const auto& soc = col(r, "soc_pct");
  const auto& load = col(r, "bus_load_kw");
  const auto& gen = col(r, "genset_elec_kw");
  int switches = 0;
  for (std::size_t k = 1; k < mode.size(); ++k) {
    if (mode[k] != mode[k - 1]) ++switches;
    CHECK(mode[k] >= mode[k - 1]);  // never back to CD
  }
  CHECK(switches == 1);
  // Gen-set commands: no change within 10 s of the previous change.
  double last_change = -1e9;
  for (std::size_t k = 1; k < cmd.size(); ++k)
    if ((cmd[k] > 0) != (cmd[k - 1] > 0)) {
      CHECK(static_cast<double>(k) - last_change >= 10.0);
      last_change = static_cast<double>(k);
    }
  // In CS the SOC stays in the window: it never falls below SOC_low, and it only rises above
  // SOC_high while the gen-set is held on by its 10 s minimum on-time or the motor regenerates.
  const double high = 17.0, low = 12.0;
  bool in_cs = false;
  std::size_t below = 0;
  for (std::size_t k = 0; k < soc.size(); ++k) {
    if (mode[k] < 0.5) continue;
    if (!in_cs) {
      in_cs = true;
      continue;
    }
    if (soc[k] > high && soc[k] > soc[k - 1]) {
      bool recent_on = false;
      for (std::size_t j = k >= 11 ? k - 11 : 0; j < k; ++j)
        recent_on = recent_on || (cmd[j] > 0 && (j == 0 || cmd[j - 1] == 0));
      const bool crossing = cmd[k] > 0 && soc[k - 1] <= high;  // the step that crosses SOC_high, before the off command
      CHECK((recent_on || crossing || load[k] < 0));
    }
    CHECK(soc[k] >= low);
    if (soc[k] < low) ++below;
  }
  CHECK(r.json().find_path("strategy.cs_entry_soc_pct")->number() < 14.0);
  CHECK(r.json().find_path("strategy.cs_entry_soc_pct")->number() > 13.5);
  CHECK(below == 0);
  CHECK(r.json().find_path("strategy.soc_floor_crossings")->number() == 0);
  (void)gen;
}
