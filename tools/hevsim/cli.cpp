// The pieces every subcommand shares (cli.hpp).
#include "cli.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <iostream>

#include "calibrate/calibrate.hpp"
#include "kernel/limits.hpp"

extern char** environ;

namespace hevsim::cli {

bool run_tool(const std::string& tool, std::vector<std::string> args, bool quiet) {
  args.insert(args.begin(), tool);
  if (quiet) args.push_back("-q");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return false;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void print_diags(const std::vector<Diagnostic>& d, const char* what) {
  const std::size_t shown = std::min(d.size(), limits::kPrintedDiagnostics);
  for (std::size_t i = 0; i < shown; ++i) std::cerr << d[i].str() << "\n";
  if (d.size() > shown) std::cerr << "... and " << d.size() - shown << " more errors not shown\n";
  std::cerr << d.size() << (d.size() == 1 ? " error" : " errors") << "; " << what << "\n";
}

void add_verbosity(CLI::App& sub, Verbosity& out) {
  sub.add_flag("-v", out.v, "more logging (-vv: debug)");
  sub.add_flag("-q", out.q, "errors only");
}

int usage_error(const std::string& prefix, const std::string& message, const std::string& help_of) {
  std::cerr << prefix << ": error: " << message << "\nrun '" << help_of << " --help' for the options\n";
  return kConfig;
}

int guarded(const std::string& prefix, const std::function<int()>& work, const char* nothing_done) {
  try {
    return work();
  } catch (const ConfigError& e) {
    print_diags(e.diagnostics(), nothing_done);
    return kConfig;
  } catch (const InputError& e) {
    std::cerr << prefix << ": error: " << excerpt(e.what(), 2000) << "\n";
    return kConfig;
  } catch (const PluginError& e) {
    std::cerr << "hevsim: plugin error: " << excerpt(e.what(), 2000) << "\n";
    return kPlugin;
  } catch (const kernel::CalibrationError& e) {
    std::cerr << prefix << ": fit failed: " << excerpt(e.what(), 2000) << "\n";
    return kRuntime;
  } catch (const RuntimeError& e) {
    std::cerr << prefix << ": run failed: " << excerpt(e.what(), 2000) << "\n";
    return kRuntime;
  } catch (const std::exception& e) {
    std::cerr << prefix << ": failed: " << excerpt(e.what(), 2000) << "\n";
    return kRuntime;
  }
}

}  // namespace hevsim::cli
