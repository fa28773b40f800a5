// The `hevsim matrix` command line (run, list, validate, compare, merge): options, progress and
// printing; the work is done by the matrix library (framework/matrix/, docs/matrix.md).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <hevsim/text.hpp>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "kernel/logging.hpp"
#include "kernel/options.hpp"
#include "matrix/matrix.hpp"

namespace hevsim::cli {
namespace {

struct MatrixArgs {
  matrix::RunOptions run;
  std::string file, shard, results, baseline, out;
  std::vector<std::string> dirs;
  bool update = false, allow_plugins = false;
  Verbosity verb;
};

MatrixArgs& args() {
  static MatrixArgs a;
  return a;
}

std::string fmt_s(double s) {
  char b[32];
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0fs", s);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return b;
}

/// Progress on stderr: a bar with ETA on a terminal, one plain line per case otherwise.
class Progress final : public matrix::Events {
 public:
  explicit Progress(bool quiet)
      : quiet_(quiet), tty_(::isatty(fileno(stderr)) == 1), t0_(std::chrono::steady_clock::now()) {}
  void warning(const std::string& text) override { std::cerr << text << "\n"; }
  void case_done(const matrix::CaseDone& c) override {
    failed_ += !c.ok;
    if (quiet_ && c.ok) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = c.done ? el / static_cast<double>(c.done) * static_cast<double>(c.total - c.done) : 0;
    const std::string err = excerpt(c.error, 2000);
    if (tty_) {
      if (!c.ok) std::fprintf(stderr, "\r\033[Kmatrix: FAILED %s: %s\n", c.id.c_str(), err.c_str());
      if (quiet_) return;
      const int w = 30;
      const int fill = c.total ? static_cast<int>(w * c.done / c.total) : w;
      std::string bar(static_cast<std::size_t>(fill), '#');
      bar.append(static_cast<std::size_t>(w - fill), '.');
      std::fprintf(stderr, "\r\033[K[%s] %zu/%zu%s  ETA %s", bar.c_str(), c.done, c.total,
                   failed_ ? (" (" + std::to_string(failed_) + " failed)").c_str() : "", fmt_s(eta).c_str());
      if (c.done == c.total) std::fprintf(stderr, "\n");
    } else if (c.ok) {
      const std::string w =
          c.warnings ? ", " + std::to_string(c.warnings) + (c.warnings == 1 ? " warning" : " warnings") : "";
      std::fprintf(stderr, "matrix: [%zu/%zu] ok %s (%.2f s%s) ETA %s\n", c.done, c.total, c.id.c_str(), c.seconds,
                   w.c_str(), fmt_s(eta).c_str());
    } else {
      std::fprintf(stderr, "matrix: [%zu/%zu] FAILED %s: %s\n", c.done, c.total, c.id.c_str(), err.c_str());
    }
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  std::size_t failed_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

CLI::App* add_matrix_cli(CLI::App& app) {
  MatrixArgs& a = args();
  CLI::App* m = app.add_subcommand("matrix", "scenario matrices as regression suites (docs/matrix.md)");
  m->require_subcommand(1);
  m->footer("exit codes: 0 ok, 1 failed cases or a regression, 2 configuration error, 3 plugin load error");
  CLI::App* run = m->add_subcommand("run",
                                    "validate every case, check the metrics on a first case, then run them all; writes "
                                    "DIR/cases/<id>/, DIR/results.csv and DIR/results.json");
  run->add_option("matrix", a.run.matrix, "matrix file")->required();
  run->add_option("--out,-o", a.run.out, "output folder (new or empty; with --resume a previous hevsim matrix output)");
  run->add_option("--jobs,-j", a.run.jobs, "cases run at once (threads, 1 to 4096)");
  run->add_flag("--resume", a.run.resume, "keep the case folders whose inputs and files are unchanged; run the rest");
  run->add_option("--shard", a.shard, "K/N: run every N-th case of the sorted ids starting at K (0 <= K < N)");
  run->add_flag("--allow-plugin-paths", a.allow_plugins,
                "load the plugin libraries the scenarios' plugin_paths name (runs their code)");
  add_verbosity(*run, a.verb);
  CLI::App* list = m->add_subcommand("list", "print the case ids and their overrides");
  list->add_option("matrix", a.file, "matrix file")->required();
  add_verbosity(*list, a.verb);
  CLI::App* val = m->add_subcommand("validate", "validate every case without running");
  val->add_option("matrix", a.file, "matrix file")->required();
  val->add_flag("--allow-plugin-paths", a.allow_plugins,
                "load the plugin libraries the scenarios' plugin_paths name (runs their code)");
  add_verbosity(*val, a.verb);
  CLI::App* cmp = m->add_subcommand("compare",
                                    "compare two results.json (or folders holding one) within the recorded tolerances; "
                                    "exit 1 on a regression");
  cmp->add_option("results", a.results, "results.json or its folder")->required();
  cmp->add_option("baseline", a.baseline, "baseline results.json or its folder")->required();
  cmp->add_flag("--update-baseline", a.update, "rewrite BASELINE from RESULTS (without timing)");
  add_verbosity(*cmp, a.verb);
  CLI::App* merge = m->add_subcommand("merge", "combine shard outputs into OUT as one unsharded run");
  merge->add_option("out", a.out, "output folder (new, empty or a previous merge)")->required();
  merge->add_option("dirs", a.dirs, "shard output folders")->required();
  add_verbosity(*merge, a.verb);
  return m;
}

namespace {

void compare_line(const std::string& c, const std::string& mt, const std::string& b, const std::string& r,
                  const std::string& dl, const std::string& rel, const std::string& v) {
  std::printf("%-40s %-42s %14s %14s %12s %9s %s\n", c.c_str(), mt.c_str(), b.c_str(), r.c_str(), dl.c_str(),
              rel.c_str(), v.c_str());
}

int cmd_run(MatrixArgs& a) {
  if (a.run.out.empty()) return usage_error("hevsim matrix", "run needs --out DIR", "hevsim matrix run");
  try {
    // Why here: the same checks as hevsim.matrix.run's (kernel/options.hpp).
    a.run.jobs = kernel::checked_jobs(a.run.jobs, "--jobs");
    if (!a.shard.empty()) {
      const kernel::Shard sh = kernel::parse_shard(a.shard, "--shard");
      a.run.shard_k = sh.k;
      a.run.shard_n = sh.n;
      a.run.sharded = true;
    }
  } catch (const InputError& e) {
    return usage_error("hevsim matrix", e.what(), "hevsim matrix run");
  }
  a.run.allow_scenario_code = a.allow_plugins;
  kernel::Session session;
  Progress progress(a.verb.q);
  const matrix::RunReport r = matrix::run_matrix(session, a.run, &progress);
  std::cerr << "matrix: " << r.cases << " cases (" << r.resumed << " resumed), " << r.ok << " ok, " << r.failed
            << " failed" << (r.with_warnings ? ", " + std::to_string(r.with_warnings) + " with warnings" : "") << ", "
            << format_number(r.wall_seconds, 3) << " s -> " << a.run.out << "/results.csv\n";
  return r.failed ? kRuntime : kOk;
}

int cmd_list(const MatrixArgs& a, bool validate) {
  kernel::Session session;
  kernel::ResolveOptions o;
  o.allow_scenario_code = a.allow_plugins;
  const auto cases = matrix::list_matrix(session, a.file, validate, o);
  for (const auto& c : cases) std::cout << c.id << "\t" << c.overrides << "\n";
  if (validate) std::cout << a.file << ": ok (" << cases.size() << " cases)\n";
  return kOk;
}

int cmd_compare(const MatrixArgs& a) {
  const matrix::CompareReport r = matrix::compare_results(a.results, a.baseline, a.update);
  if (r.had_baseline) {
    compare_line("case", "metric", "baseline", "result", "delta", "rel", "verdict");
    for (const auto& x : r.rows) compare_line(x.id, x.metric, x.baseline, x.result, x.delta, x.rel, x.verdict);
    std::printf("compare: %zu cases compared, %zu metric values moved, %zu regressions\n", r.compared, r.moved,
                r.regressions);
  }
  if (!r.baseline_written.empty()) {
    std::printf("compare: baseline written to %s\n", r.baseline_written.c_str());
    return kOk;
  }
  return r.regressions ? kRuntime : kOk;
}

int cmd_merge(const MatrixArgs& a) {
  const matrix::MergeReport r = matrix::merge_results(a.out, a.dirs);
  if (!r.missing.empty()) {
    std::cerr << "hevsim matrix: error: merge is incomplete: " << r.missing.size() << " of " << r.expected
              << " cases are in none of the outputs (first: " << r.missing[0] << "); is a shard missing?\n";
    return kRuntime;
  }
  std::cerr << "matrix: merged " << r.outputs << " outputs, " << r.cases << " cases (" << r.failed << " failed) -> "
            << a.out << "\n";
  return r.failed ? kRuntime : kOk;
}

}  // namespace

int run_matrix_cli(CLI::App& m) {
  MatrixArgs& a = args();
  kernel::set_log_level(a.verb.level());
  return guarded("hevsim matrix", [&] {
    if (m.got_subcommand("run")) return cmd_run(a);
    if (m.got_subcommand("list")) return cmd_list(a, false);
    if (m.got_subcommand("validate")) return cmd_list(a, true);
    if (m.got_subcommand("compare")) return cmd_compare(a);
    if (m.got_subcommand("merge")) return cmd_merge(a);
    return usage_error("hevsim matrix", "no matrix subcommand given", "hevsim matrix");
  });
}

}  // namespace hevsim::cli
