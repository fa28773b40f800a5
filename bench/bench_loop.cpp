// Simulated steps per second of the kernel loop, with the time series kept in memory and without
// (the CLI's streamed path with output.timeseries: none), and the rate of the time-series writer
// (kernel/recording.hpp) on the run's own series: formatting alone (into memory) and into a file.
//   build/bin/bench_loop [SCENARIO] [REPEATS]
// Plugins are built once; each repeat runs the whole trip (reset, prepare, loop, reports).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "kernel/recording.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

using namespace hevsim;
using namespace hevsim::kernel;

int main(int argc, char** argv) {
  std::string scen = argc > 1 ? argv[1] : std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_3lap_rule_based.yaml";
  if (!std::filesystem::exists(scen))
    scen = std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_cycle_analysis.yaml";
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  try {
    Registry reg;
    reg.load_default();
    Diagnostics d;
    Value resolved = resolve_scenario(load_scenario(scen, {}), reg, d);
    d.throw_if_any();
    Plant plant = build_plant(resolved, reg);
    std::vector<double> times, bare;
    std::size_t steps = 0;
    RunResult last;
    Recording none;
    none.memory = false;
    // Interleaved, so that both see the same machine.
    for (int i = 0; i < repeats + 3; ++i) {
      auto t0 = std::chrono::steady_clock::now();
      RunResult r = run_plant(plant, "bench");
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      t0 = std::chrono::steady_clock::now();
      run_plant(plant, "bench", none);
      const double b = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      steps = r.series.rows();
      if (i >= 3) {  // first runs warm caches
        times.push_back(s);
        bare.push_back(b);
      }
      if (i == 0) last = std::move(r);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const double med = median(times), med_bare = median(bare);
    std::printf(
        "bench_loop %s\n  %zu steps per run, %d runs: median %.3f ms per run (min %.3f ms), %.2f million steps/s\n",
        std::filesystem::path(scen).filename().c_str(), steps, repeats, med * 1e3,
        *std::min_element(times.begin(), times.end()) * 1e3, static_cast<double>(steps) / med / 1e6);
    std::printf("  without keeping the series (streamed runs): median %.3f ms, %.2f million steps/s (%.2fx)\n",
                med_bare * 1e3, static_cast<double>(steps) / med_bare / 1e6, med / med_bare);

    // The writer on this run's series: into memory (formatting alone) and into a new file.
    const std::string file =
        (std::filesystem::temp_directory_path() / ("hevsim_bench_loop_" + std::to_string(::getpid()) + ".csv"))
            .string();
    std::vector<double> to_mem, to_file;
    std::size_t bytes = 0;
    for (int i = 0; i < 23; ++i) {
      auto t0 = std::chrono::steady_clock::now();
      const std::string text = timeseries_csv(last.series);
      const double m = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      bytes = text.size();
      std::filesystem::remove(file);
      t0 = std::chrono::steady_clock::now();
      {
        CsvWriter w = CsvWriter::to_file(file, 1);
        w.open(last.series.names(), last.series.rows());
        std::vector<double> row(last.series.names().size());
        for (std::size_t k = 0; k < last.series.rows(); ++k) {
          for (std::size_t c = 0; c < row.size(); ++c) row[c] = last.series.data(c)[k];
          w.row(k, row.data());
        }
        w.close();
      }
      const double f = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (i >= 3) {
        to_mem.push_back(m);
        to_file.push_back(f);
      }
    }
    std::filesystem::remove(file);
    const double mm = median(to_mem), mf = median(to_file);
    std::printf(
        "  timeseries.csv writer: %.2f MB per run; formatting %.0f MB/s, into a file %.0f MB/s (median of 20)\n",
        static_cast<double>(bytes) / 1e6, static_cast<double>(bytes) / mm / 1e6, static_cast<double>(bytes) / mf / 1e6);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
