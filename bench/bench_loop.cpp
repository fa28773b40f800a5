// Simulated steps per second of the kernel loop (with time-series recording, without file I/O):
//   build/bin/bench_loop [SCENARIO] [REPEATS]
// Plugins are built once; each repeat runs the whole trip (reset, prepare, loop, reports).
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace hevsim;
using namespace hevsim::kernel;

int main(int argc, char** argv) {
  std::string scen = argc > 1 ? argv[1] : std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_3lap_rule_based.yaml";
  if (!std::filesystem::exists(scen)) scen = std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_cycle_analysis.yaml";
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  try {
    Registry reg;
    reg.load_default();
    Diagnostics d;
    Value resolved = resolve_scenario(load_scenario(scen, {}), reg, d);
    d.throw_if_any();
    Plant plant = build_plant(resolved, reg);
    std::vector<double> times;
    std::size_t steps = 0;
    for (int i = 0; i < repeats + 3; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      RunResult r = run_plant(plant, "bench");
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      steps = r.series.rows();
      if (i >= 3) times.push_back(s);  // first runs warm caches
    }
    std::sort(times.begin(), times.end());
    const double med = times[times.size() / 2];
    std::printf("bench_loop %s\n  %zu steps per run, %d runs: median %.3f ms per run (min %.3f ms), %.2f million steps/s\n",
                std::filesystem::path(scen).filename().c_str(), steps, repeats, med * 1e3, times.front() * 1e3,
                static_cast<double>(steps) / med / 1e6);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
