// DP throughput: (stages x SOC points x controls x modes) evaluations per second and peak memory:
//   build/bin/bench_dp [paper|large|large_warmup|parallel|power_split|all|battery] [--threads N] [--repeat R] [--set
//   key=value]...
//     paper         scenarios/paper/eec_3lap_dp_cs.yaml (CS part of 3 laps, 10 s decisions)
//     large         bench/dp_large.yaml (5607 x 10001 x 8, 1 s stages, gen-set without warm-up)
//     large_warmup  the same with the stand-in's 10 s warm-up planned (model_start: 11 modes)
//     parallel      scenarios/examples/parallel_hev_jn1015_dp.yaml (660 x 401 x 81, torque split)
//     power_split   scenarios/examples/power_split_prius_udds_dp.yaml (1369 x 401 x 241 joint points:
//                   engine off or on at 12 speeds x 20 torques)
//     battery       ns per state and step of the battery's prepared table and predict_many()
//     (default: paper, large, parallel and power_split)
//   --threads N     strategy.threads (0 = auto: HEVSIM_THREADS, else every core); the count is printed
//   --repeat R      R timed runs of each problem (one plant); prints every time and the median
//   --set k=v       passed on to the scenario (e.g. --set strategy.soc_resolution_pct=0.001)
//   HEVSIM_DP_KERNEL=scalar build/bin/bench_dp large    a narrower kernel, for comparison
// The time covers the whole run_plant (planning, DP, forward run; plant build excluded): the DP's
// backward pass dominates. Each problem also prints its plan against its simulation.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "dp/dp_kernel.hpp"
#include "dp/dp_threads.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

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

void bench(Registry& reg, const char* title, const std::string& scen, const std::vector<std::string>& sets,
           int repeat) {
  Diagnostics d;
  Value resolved = resolve_scenario(load_scenario(scen, sets), reg, d);
  d.throw_if_any();
  Plant plant = build_plant(resolved, reg);
  std::vector<double> times;
  RunResult r;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    r = run_plant(plant, title);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  const double s = sorted[sorted.size() / 2];  // the median (the upper one of an even count)
  const Json summary = r.json();
  const Json* st = summary.find("strategy");
  const double ev = st->find("evaluations")->number();
  const double pred = st->find("predicted_fuel_kwh")->number(), sim = summary.find_path("energy.fuel_kwh")->number();
  std::printf(
      "%s\n  %g stages x %g SOC points x %zu controls x %g modes = %.3g evaluations in %.3f s (median of %d): %.3g "
      "evaluations/s; "
      "peak RSS %.0f MiB\n  predicted fuel %.4f kWh, simulated %.4f kWh (%+.2f %%); final SOC %.3f %%\n",
      title, st->find("stages")->number(), st->find("soc_points")->number(), st->find("controls")->elements().size(),
      st->find("modes")->number(), ev, s, repeat, ev / s, peak_rss_kib() / 1024.0, pred, sim, (sim / pred - 1) * 100,
      summary.find_path("soc.final_pct")->number());
  if (repeat > 1) {
    std::printf("  times (s):");
    for (double t : times) std::printf(" %.3f", t);
    std::printf("\n");
  }
}

// ns per state and step of the battery's two optimiser paths on the paper problem's pack: the
// prepared step table (grid states) and predict_many() (any states: a stage's later steps).
void bench_battery(Registry& reg, const std::string& scen, const std::vector<std::string>& sets) {
  Diagnostics d;
  Value resolved = resolve_scenario(load_scenario(scen, sets), reg, d);
  d.throw_if_any();
  Plant plant = build_plant(resolved, reg);
  const Battery& b = *plant.battery();
  const std::size_t n = 512, reps = 20000;
  // Two tiles of 512 states: spaced 0.01 % (one state per cell of the dense tables: a 0.01 % DP
  // grid) and 0.001 % (ten per cell: the paper DP at 0.001 %, where neighbours share cells).
  for (double spacing : {5.0 / (n - 1), 0.001}) {
    std::vector<double> grid(n), x(n);
    for (std::size_t i = 0; i < n; ++i) grid[i] = 12.0 + spacing * static_cast<double>(i);
    const auto table = b.prepare_states(grid.data(), n);
    for (double p : {20.0, -20.0}) {
      auto t0 = std::chrono::steady_clock::now();
      for (std::size_t r = 0; r < reps; ++r) table->step(p, 1.0, 0, n, x.data());
      const double ts = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      x = grid;
      t0 = std::chrono::steady_clock::now();
      for (std::size_t r = 0; r < reps; ++r)
        b.predict_many(x.data(), n, r % 2 ? p : -p, 1.0, x.data());  // in place, as the DP does
      const double pm = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::vector<double> y(n);
      x = grid;
      t0 = std::chrono::steady_clock::now();
      for (std::size_t r = 0; r < reps; r += 2) {  // two arrays, in turn
        b.predict_many(x.data(), n, -p, 1.0, y.data());
        b.predict_many(y.data(), n, p, 1.0, x.data());
      }
      const double pm2 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf(
          "battery, states %.4f %% apart, %s: prepared table %.2f ns, predict_many %.2f ns in place, %.2f ns between "
          "two arrays, "
          "per state and step (%zu states x %zu)\n",
          spacing, p > 0 ? "discharge first" : "charge first", ts / (n * reps) * 1e9, pm / (n * reps) * 1e9,
          pm2 / (n * reps) * 1e9, n, reps);
    }
  }
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_dp [paper|large|large_warmup|parallel|power_split|all|battery] [--threads N] [--repeat R] "
               "[--set "
               "key=value]...\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string src = HEVSIM_SOURCE_DIR;
  std::string which = "both";
  long threads = 0, repeat = 1;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto number = [&](long& out, long lo, long hi) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtol(argv[++i], &end, 10);
      return *end == '\0' && out >= lo && out <= hi;
    };
    if (a == "--threads") {
      if (!number(threads, 0, 1024)) return usage();
    } else if (a == "--repeat") {
      if (!number(repeat, 1, 1000)) return usage();
    } else if (a == "--set") {
      if (i + 1 >= argc) return usage();
      sets.push_back(argv[++i]);
    } else if (a == "paper" || a == "large" || a == "large_warmup" || a == "parallel" || a == "power_split" ||
               a == "all" || a == "battery") {
      which = a;
    } else {
      return usage();
    }
  }
  sets.insert(sets.begin(), "strategy.threads=" + std::to_string(threads));  // a --set of its own comes later and wins
  // The kernel strategy.dp picks: the widest this CPU has, unless HEVSIM_DP_KERNEL asks for a
  // narrower one (the plugin calls the same function); the threads: as the solver resolves them.
  const char* kernel = nullptr;
  hevsim_dp::kernel::relax_best(&kernel);
  try {
    std::printf("DP kernel: %s; threads: %zu (asked %ld, 0 = auto)\n", kernel,
                hevsim_dp::threads::resolve(static_cast<std::size_t>(threads)), threads);
    Registry reg;
    reg.load_default();
    const int rep = static_cast<int>(repeat);
    if (which == "battery") bench_battery(reg, src + "/scenarios/paper/eec_3lap_dp_cs.yaml", sets);
    if (which == "both" || which == "all" || which == "paper")
      bench(reg, "paper problem: eec_3lap_dp_cs.yaml (CS part of 3 laps, 10 s decisions)",
            src + "/scenarios/paper/eec_3lap_dp_cs.yaml", sets, rep);
    if (which == "both" || which == "all" || which == "large")
      bench(reg,
            "large problem: bench/dp_large.yaml (3 laps whole trip, 1 s stages, 10,001 SOC points on 12-100 %, 8 "
            "controls, no warm-up)",
            src + "/bench/dp_large.yaml", sets, rep);
    if (which == "both" || which == "all" || which == "parallel")
      bench(
          reg,
          "parallel problem: parallel_hev_jn1015_dp.yaml (JN1015, 660 x 401 SOC points x 81 torque splits, 1 s stages)",
          src + "/scenarios/examples/parallel_hev_jn1015_dp.yaml", sets, rep);
    if (which == "both" || which == "all" || which == "power_split")
      bench(reg,
            "power-split problem: power_split_prius_udds_dp.yaml (UDDS, 1369 x 401 SOC points x 241 joint points: "
            "engine off or 12 speeds x 20 torques, 1 s stages)",
            src + "/scenarios/examples/power_split_prius_udds_dp.yaml", sets, rep);
    if (which == "all" || which == "large_warmup") {
      std::vector<std::string> w = {"powertrain.genset.warmup_s=10", "strategy.model_start=true"};
      w.insert(w.end(), sets.begin(), sets.end());
      bench(reg, "large problem with the 10 s warm-up planned (11 modes)", src + "/bench/dp_large.yaml", w, rep);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dp: %s\n", e.what());
    return 1;
  }
  return 0;
}
