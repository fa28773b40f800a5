// `hevsim gap` (and `hevsim tune`): the command lines of the study library (framework/study/,
// docs/tuning.md); the work is done there, the printing here.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "kernel/logging.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "study/gap.hpp"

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
  return c;
}

int run_study_cli(const StudyCommands& c) {
  if (c.gap && *c.gap) {
    kernel::set_log_level(gap_args().verb.level());
    return guarded("hevsim gap", [&] { return cmd_gap(gap_args()); });
  }
  return kOk;
}

}  // namespace hevsim::cli
