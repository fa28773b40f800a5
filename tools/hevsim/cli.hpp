#pragma once
// Shared by the command lines of tools/hevsim: exit codes, verbosity options, usage errors and the
// one error ladder every subcommand runs under.
#include <functional>
#include <hevsim/diagnostics.hpp>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hevsim::cli {

constexpr int kOk = 0, kRuntime = 1, kConfig = 2, kPlugin = 3;

/// Prints diagnostics compiler-style, at most limits::kPrintedDiagnostics of them and then how
/// many more, and the count ("3 errors; nothing was run").
void print_diags(const std::vector<Diagnostic>& d, const char* what);

/// Logging level of a subcommand: -v / -vv more, -q errors only.
struct Verbosity {
  int v = 0;
  bool q = false;
  int level() const { return q ? -1 : v; }
};
/// Adds -v (repeatable) and -q to a subcommand.
void add_verbosity(CLI::App& sub, Verbosity& out);

/// "PREFIX: error: MESSAGE" and a pointer to the subcommand's --help; returns kConfig.
int usage_error(const std::string& prefix, const std::string& message, const std::string& help_of);

/// Runs `work` and turns whatever it throws into one message on stderr and the exit code:
///   ConfigError       its diagnostics (file:line:col: error: key.path: ...), "N errors; <nothing_done>"  2
///   InputError        "PREFIX: error: ..." (a folder, file or option named in the message)          2
///   PluginError       "hevsim: plugin error: ..."                                                  3
///   CalibrationError  "PREFIX: fit failed: ..."                                                    1
///   RuntimeError      "PREFIX: run failed: ..." (plugin, step and value named)                      1
///   anything else     "PREFIX: failed: ..."                                                         1
/// Every subcommand (run, validate, matrix ..., calibrate, tune, gap) returns through it.
int guarded(const std::string& prefix, const std::function<int()>& work, const char* nothing_done = "nothing was run");

/// Runs a tool (hevsim-plot, hevsim-study-plot) without a shell (every argument passed as one,
/// whatever it holds), with -q when `quiet`, and waits for it; false when it could not run or failed.
bool run_tool(const std::string& tool, std::vector<std::string> args, bool quiet);

/// hevsim gap and hevsim tune (study_cli.cpp): registered on `app`, run after app.parse().
struct StudyCommands {
  CLI::App* gap = nullptr;
  CLI::App* tune = nullptr;
};
StudyCommands add_study_cli(CLI::App& app);
int run_study_cli(const StudyCommands& c);

/// hevsim sdp train | show | keys (sdp_cli.cpp): registered on `app`, run after app.parse().
CLI::App* add_sdp_cli(CLI::App& app);
int run_sdp_cli(CLI::App& sdp);

/// hevsim matrix: registers the subcommand and its own subcommands on `app`; run_matrix_cli()
/// executes whichever was chosen (after app.parse()).
CLI::App* add_matrix_cli(CLI::App& app);
int run_matrix_cli(CLI::App& matrix);

}  // namespace hevsim::cli
