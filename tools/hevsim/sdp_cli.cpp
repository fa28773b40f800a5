// `hevsim sdp train | show | keys`: the command lines of the SDP library (framework/sdp/,
// docs/sdp.md); the work is done there, the printing here.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "kernel/logging.hpp"
#include "sdp/sdp.hpp"

namespace fs = std::filesystem;

namespace hevsim::cli {
namespace {

struct SdpArgs {
  std::string file, out, policy;
  unsigned threads = 0;
  bool json = false, force = false, allow_plugins = false;
  Verbosity verb;
  CLI::App *train = nullptr, *show = nullptr, *keys = nullptr;
};

SdpArgs& sdp_args() {
  static SdpArgs a;
  return a;
}

int cmd_train(const SdpArgs& a) {
  std::error_code ec;
  if (fs::exists(a.out, ec) && !a.force) throw InputError("--out '" + a.out + "' exists; pass --force to replace it");
  if (fs::is_directory(a.out, ec)) throw InputError("--out '" + a.out + "' is a folder; give the policy file's name");
  kernel::Session session;
  const sdp::SdpSpec spec = sdp::load_sdp(session, a.file, a.allow_plugins);
  sdp::TrainOptions o;
  o.out = a.out;
  o.threads = a.threads;
  o.allow_scenario_code = a.allow_plugins;
  const sdp::TrainReport r = sdp::train(session, spec, o);
  if (a.json)
    std::cout << sdp::report_json(r).dump(2) << "\n";
  else if (a.verb.level() >= 0)
    std::cout << sdp::report_text(r);
  return kOk;
}

}  // namespace

CLI::App* add_sdp_cli(CLI::App& app) {
  SdpArgs& a = sdp_args();
  CLI::App* sdp = app.add_subcommand(
      "sdp", "causal policies by stochastic dynamic programming over a Markov chain of driving (docs/sdp.md)");
  sdp->require_subcommand(1, 1);
  a.train = sdp->add_subcommand("train",
                                "estimate the chain from training cycles, solve the infinite-horizon problem, write "
                                "the policy file strategy.sdp runs");
  a.train->add_option("sdp_file", a.file, "training file (hevsim_sdp: 1)")->required();
  a.train->add_option("--out,-o", a.out, "policy file to write (atomically)")->required();
  a.train->add_option("--threads,-j", a.threads, "threads (default: the file's threads, 0 = every core)")
      ->check(CLI::Range(1, 1024));
  a.train->add_flag("--force", a.force, "replace --out if it exists");
  a.train->add_flag("--json", a.json, "print the report as JSON");
  a.train->add_flag("--allow-plugin-paths", a.allow_plugins,
                    "load the plugin libraries the scenario's plugin_paths name (runs their code)");
  add_verbosity(*a.train, a.verb);
  a.show = sdp->add_subcommand("show", "check a policy file and print its header (what it was trained on and how)");
  a.show->add_option("policy", a.policy, "policy file")->required();
  add_verbosity(*a.show, a.verb);
  a.keys = sdp->add_subcommand("keys", "the training file's keys as a Markdown table (docs/sdp.md)");
  return sdp;
}

int run_sdp_cli(CLI::App&) {
  SdpArgs& a = sdp_args();
  kernel::set_log_level(a.verb.level());
  if (*a.train)
    return guarded(
        "hevsim sdp train", [&] { return cmd_train(a); }, "no policy was written");
  if (*a.show)
    return guarded("hevsim sdp show", [&] {
      std::cout << sdp::describe_policy(a.policy);
      return kOk;
    });
  std::cout << sdp::keys_markdown();
  return kOk;
}

}  // namespace hevsim::cli
