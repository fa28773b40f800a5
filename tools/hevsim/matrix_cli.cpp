// The `hevsim matrix` command line (run, list, validate, compare, merge); the work is done by the
// framework's matrix library (framework/matrix/, docs/matrix.md).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "kernel/logging.hpp"
#include "kernel/scenario.hpp"
#include "matrix/matrix.hpp"

namespace hevsim::cli {
namespace {

struct MatrixArgs {
  kernel::MatrixRunOptions run;
  std::string file, shard, results, baseline, out;
  std::vector<std::string> dirs;
  bool update = false, allow_plugins = false;
  Verbosity verb;
};

MatrixArgs& args() {
  static MatrixArgs a;
  return a;
}

bool parse_shard(const std::string& s, int& k, int& n) {
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t p1 = 0, p2 = 0;
    k = std::stoi(s.substr(0, slash), &p1);
    n = std::stoi(s.substr(slash + 1), &p2);
    return p1 == slash && p2 == s.size() - slash - 1 && n >= 1 && k >= 0 && k < n;
  } catch (...) {
    return false;
  }
}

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
  run->add_option("--jobs,-j", a.run.jobs, "cases run at once (threads)")->check(CLI::Range(1, 4096));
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

int run_matrix_cli(CLI::App& m) {
  MatrixArgs& a = args();
  kernel::set_log_level(a.verb.level());
  kernel::allow_scenario_plugins(a.allow_plugins);
  try {
    if (m.got_subcommand("run")) {
      if (a.run.out.empty()) return usage_error("hevsim matrix", "run needs --out DIR", "hevsim matrix run");
      if (!a.shard.empty()) {
        if (!parse_shard(a.shard, a.run.shard_k, a.run.shard_n))
          return usage_error("hevsim matrix", "--shard needs K/N with 0 <= K < N (got " + a.shard + ")",
                             "hevsim matrix run");
        a.run.sharded = true;
      }
      a.run.quiet = a.verb.q;
      return kernel::run_matrix(a.run);
    }
    if (m.got_subcommand("list")) return kernel::list_matrix(a.file, false);
    if (m.got_subcommand("validate")) return kernel::list_matrix(a.file, true);
    if (m.got_subcommand("compare")) return kernel::compare_results(a.results, a.baseline, a.update);
    if (m.got_subcommand("merge")) return kernel::merge_results(a.out, a.dirs);
    return usage_error("hevsim matrix", "no matrix subcommand given", "hevsim matrix");
  } catch (const ConfigError& e) {
    print_diags(e.diagnostics(), "nothing was run");
    return kConfig;
  } catch (const PluginError& e) {
    std::cerr << "hevsim: plugin error: " << e.what() << "\n";
    return kPlugin;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hevsim matrix: error: " << e.what() << "\n";
    return kConfig;
  } catch (const std::exception& e) {
    std::cerr << "hevsim matrix: failed: " << e.what() << "\n";
    return kRuntime;
  }
}

}  // namespace hevsim::cli
