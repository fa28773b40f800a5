// DP throughput: (stages x SOC points x controls x modes) evaluations per second, single thread,
// and peak memory, on the paper's problem and on a large one:
//   build/bin/bench_dp            both problems
//   build/bin/bench_dp large      the large one only (paper: the paper's only)
//   HEVSIM_DP_KERNEL=scalar build/bin/bench_dp large    a narrower kernel, for comparison
// The time covers the whole run (plant build excluded): the DP's backward pass dominates.
#include "dp/dp_kernel.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace hevsim;
using namespace hevsim::kernel;

namespace {
long peak_rss_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

void bench(Registry& reg, const char* title, const std::string& scen, const std::vector<std::string>& sets) {
  Diagnostics d;
  Value resolved = resolve_scenario(load_scenario(scen, sets), reg, d);
  d.throw_if_any();
  Plant plant = build_plant(resolved, reg);
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = run_plant(plant, title);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Json* st = r.summary.find("strategy");
  const double ev = st->find("evaluations")->number();
  std::printf("%s\n  %g stages x %g SOC points x %zu controls x %g modes = %.3g evaluations in %.3f s: %.3g evaluations/s; "
              "peak RSS %.0f MiB; predicted fuel %.4f kWh, simulated %.4f kWh\n",
              title, st->find("stages")->number(), st->find("soc_points")->number(), st->find("controls")->elements().size(),
              st->find("modes")->number(), ev, s, ev / s, peak_rss_kib() / 1024.0, st->find("predicted_fuel_kwh")->number(),
              r.summary.find_path("energy.fuel_kwh")->number());
}
}  // namespace

int main(int argc, char** argv) {
  const std::string scen = std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_3lap_dp_cs.yaml";
  const std::string which = argc > 1 ? argv[1] : "both";
  // The kernel strategy.dp picks: the widest this CPU has, unless HEVSIM_DP_KERNEL asks for a
  // narrower one (the plugin calls the same function).
  const char* kernel = nullptr;
  hevsim_dp::kernel::relax_best(&kernel);
  std::printf("DP kernel: %s (single thread)\n", kernel);
  try {
    Registry reg;
    reg.load_default();
    if (which != "large") bench(reg, "paper problem: eec_3lap_dp_cs.yaml (CS part of 3 laps, 10 s decisions)", scen, {});
    if (which != "paper")
      bench(reg, "large problem: 3 laps whole trip, 1 s stages, 10,001 SOC points (12-100 %), 8 controls, no warm-up memory", scen,
            {"strategy.scope=whole_trip", "strategy.soc_min_pct=12", "strategy.soc_max_pct=100", "strategy.soc_resolution_pct=0.0088",
             "strategy.decision_period_s=1", "strategy.control_unit=power_kw", "strategy.controls=[0, 5, 10, 13, 16, 20, 23, 25]",
             "strategy.top_rule=false", "strategy.model_start=false", "strategy.terminal_soc_pct=14"});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dp: %s\n", e.what());
    return 1;
  }
  return 0;
}
