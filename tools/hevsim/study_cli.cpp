// `hevsim gap` (and `hevsim tune`): the command lines of the study library (framework/study/,
// docs/tuning.md); the work is done there, the printing here.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "kernel/logging.hpp"
#include "kernel/options.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "study/gap.hpp"
#include "study/tune.hpp"

namespace fs = std::filesystem;

namespace hevsim::cli {
namespace {

struct GapArgs {
  std::string base, other, out;
  study::GapOptions opt;
  bool plot = false, json = false, force = false;
  Verbosity verb;
};

GapArgs& gap_args() {
  static GapArgs a;
  return a;
}

/// hevsim-study-plot beside the executable; false (with a message) when it is not there or fails.
void study_plot(const std::string& file, const std::string& dir, bool quiet) {
  const std::string tool = (fs::path(kernel::executable_dir()) / "hevsim-study-plot").string();
  if (!fs::exists(tool))
    std::cerr << "hevsim: --plot: plotting tool not found at " << tool << "\n";
  else if (!run_tool(tool, {file, "--out", dir}, quiet))
    std::cerr << "hevsim: --plot failed; plots need Python 3 with matplotlib; the results are written\n";
}

int cmd_gap(const GapArgs& a) {
  const study::GapResult g = study::gap(a.base, a.other, a.opt);
  const std::string text = study::gap_text(g);
  const std::string json = study::gap_json(g).dump(2);
  if (!a.out.empty()) {
    kernel::AtomicDir dir(a.out, a.force);
    dir.write("gap.json", json);
    dir.write("gap.txt", text);
    dir.commit();
    if (a.plot) study_plot((fs::path(a.out) / "gap.json").string(), a.out, a.verb.level() < 0);
  } else if (a.plot) {
    std::cerr << "hevsim gap: --plot needs --out DIR (the plot is written there)\n";
  }
  if (a.json)
    std::cout << json;
  else if (a.verb.level() >= 0 || a.out.empty())
    std::cout << text;
  return kOk;
}

struct TuneArgs {
  std::string file;
  study::TuneOptions opt;
  bool allow_plugins = false, no_plot = false;
  Verbosity verb;
};

TuneArgs& tune_args() {
  static TuneArgs a;
  return a;
}

/// Evaluations, best so far and time on stderr: one line rewritten on a terminal, else a line
/// every 25 evaluations.
class TuneProgressPrinter final : public study::TuneEvents {
 public:
  explicit TuneProgressPrinter(bool quiet) : quiet_(quiet), tty_(::isatty(fileno(stderr)) == 1) {}
  ~TuneProgressPrinter() override {
    if (tty_ && printed_) std::fprintf(stderr, "\n");
  }
  void progress(const study::TuneProgress& p) override {
    if (quiet_) return;
    if (!tty_ && p.evaluations % 25 != 0 && p.evaluations > 1) return;
    const double rate = p.elapsed_s > 0 ? static_cast<double>(p.evaluations - p.replayed) / p.elapsed_s : 0.0;
    const double left =
        rate > 0 && p.budget > p.evaluations ? static_cast<double>(p.budget - p.evaluations) / rate : 0.0;
    std::string best = p.have_best ? format_number(p.best, 6) : p.evaluations ? "(none feasible yet)" : "-";
    std::fprintf(stderr, "%stune: %s, %zu/%zu evaluations%s, best %s, %.0f s, ~%.0f s left%s", tty_ ? "\r\033[K" : "",
                 p.phase.c_str(), p.evaluations, p.budget,
                 p.replayed ? (" (" + std::to_string(p.replayed) + " replayed)").c_str() : "", best.c_str(),
                 p.elapsed_s, left, tty_ ? "" : "\n");
    std::fflush(stderr);
    printed_ = true;
  }

 private:
  bool quiet_, tty_, printed_ = false;
};

int cmd_tune(TuneArgs& a) {
  kernel::Session session;
  const study::TuneSpec spec = study::load_tune(session, a.file, a.allow_plugins);
  a.opt.allow_scenario_code = a.allow_plugins;
  if (a.opt.check_only) {
    const Json c = study::tune(session, spec, a.opt);
    if (a.verb.level() >= 0)
      std::cout << a.file << ": ok (" << spec.parameters.size() << " parameters, "
                << static_cast<long>(c.find("training_cases")->number()) << " training cases"
                << (c.find("held_out_cases")
                        ? ", " + std::to_string(static_cast<long>(c.find("held_out_cases")->number())) + " held out"
                        : std::string())
                << ")\n";
    return kOk;
  }
  if (a.opt.out.empty()) throw InputError("tune needs an output folder (--out DIR), or --check");
  Json result;
  {
    TuneProgressPrinter progress(a.verb.level() < 0);
    result = study::tune(session, spec, a.opt, &progress);
  }
  if (!a.no_plot) study_plot((fs::path(a.opt.out) / "tune.json").string(), a.opt.out, true);
  if (a.verb.level() >= 0) std::cout << study::tune_table(result);
  return result.find_path("best.feasible")->boolean() ? kOk : kRuntime;
}

}  // namespace

StudyCommands add_study_cli(CLI::App& app) {
  StudyCommands c;
  GapArgs& a = gap_args();
  c.gap = app.add_subcommand("gap",
                             "attribute the fuel difference between two runs of the same trip to named terms "
                             "(docs/tuning.md); writes DIR/gap.json and gap.txt with --out");
  c.gap->add_option("base", a.base, "run folder of the base run (hevsim run --out)")->required();
  c.gap->add_option("other", a.other, "run folder of the other run, same trip")->required();
  c.gap->add_option("--out,-o", a.out, "output folder (new or empty; --force replaces a previous hevsim output)");
  c.gap->add_flag("--force", a.force, "replace --out if it is a previous hevsim output");
  c.gap->add_flag("--plot", a.plot, "plot both runs' operating points over their efficiency curve into --out");
  c.gap->add_flag("--json", a.json, "print gap.json instead of the table");
  c.gap
      ->add_option("--correction-efficiency", a.opt.correction_efficiency,
                   "fuel-to-stored-energy efficiency of the SOC correction (default: the base run's average "
                   "fuel-converter efficiency)")
      ->check(CLI::Range(0.01, 1.0));
  c.gap->add_option("--bin-kw", a.opt.bin_kw, "engine-output bin width of the operating-point tables (kW)")
      ->check(CLI::Range(0.1, 1000.0));
  add_verbosity(*c.gap, a.verb);
  TuneArgs& t = tune_args();
  c.tune = app.add_subcommand("tune",
                              "tune a strategy's parameters against an objective over training cases, reported on "
                              "held-out cases beside a DP reference (docs/tuning.md); writes DIR/tune.json, "
                              "tuned.yaml, table.txt, convergence.png");
  c.tune->add_option("tuning_file", t.file, "tuning file (hevsim_tune: 1)")->required();
  c.tune->add_option("--out,-o", t.opt.out, "output folder (new or empty; with --resume a previous hevsim tune)");
  c.tune->add_flag("--check", t.opt.check_only,
                   "validate the tuning file and every case, run the first baseline case (its metric names), "
                   "write nothing");
  // Why 0 is taken: it is hevsim.tune's jobs=0, every core, as when the option is left out.
  c.tune->add_option("--jobs,-j", t.opt.jobs, "cases run at once (0 or left out: every core)")
      ->check(CLI::Range(0, static_cast<int>(kernel::kMaxJobs)));
  c.tune->add_flag("--resume", t.opt.resume, "replay the journal of a killed tune in --out, then go on");
  c.tune->add_flag("--no-plot", t.no_plot, "do not draw convergence.png");
  c.tune->add_flag("--allow-plugin-paths", t.allow_plugins,
                   "load the plugin libraries the scenarios' plugin_paths name (runs their code)");
  add_verbosity(*c.tune, t.verb);
  return c;
}

int run_study_cli(const StudyCommands& c) {
  if (c.gap && *c.gap) {
    kernel::set_log_level(gap_args().verb.level());
    return guarded("hevsim gap", [&] { return cmd_gap(gap_args()); });
  }
  kernel::set_log_level(tune_args().verb.level());
  return guarded("hevsim tune", [&] { return cmd_tune(tune_args()); });
}

}  // namespace hevsim::cli
