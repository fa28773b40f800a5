// The hevsim command line: run, validate, plugins, schema. Exit codes: 0 ok, 1 runtime failure,
// 2 configuration (or usage) error, 3 plugin load error.
#include "calibrate_cmd.hpp"
#include "kernel/logging.hpp"
#include "kernel/matrix.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/registry.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/schema.hpp"
#include "kernel/yaml_io.hpp"

#include <hevsim/logger.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace hevsim;
using namespace hevsim::kernel;

namespace {

constexpr int kOk = 0, kRuntime = 1, kConfig = 2, kPlugin = 3;

const char* kUsage =
    "usage: hevsim <command> [options]\n"
    "  run SCENARIO --out DIR [--set key.path=value]... [--force] [--plot]\n"
    "                                 simulate; writes DIR/summary.json, timeseries.csv, scenario.resolved.yaml\n"
    "  validate SCENARIO [--set ...] [--fragment]\n"
    "                                 check a scenario (and load its data files) without running it;\n"
    "                                 --fragment checks a component file that scenarios extend\n"
    "  plugins [list|describe TYPE|reference] [--json]\n"
    "                                 the loaded plugin types and their parameters\n"
    "  compare-cycle A B [--set ...]  Table 2 (wheel energy and power) of two scenarios side by side\n"
    "  calibrate MODEL LOG --out DIR  fit road load or motor efficiency to a test log (hevsim calibrate --help)\n"
    "  schema [--out DIR]             write JSON Schemas (scenario + one per plugin type)\n"
    "  matrix run|list|validate|compare|merge ...\n"
    "                                 scenario matrices as regression suites (hevsim matrix --help)\n"
    "  --version\n"
    "common options: -v / -vv more logging, -q errors only\n"
    "exit codes: 0 ok, 1 runtime failure, 2 configuration error, 3 plugin load error\n";

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::vector<std::string> sets;
  std::string out;
  bool force = false, json = false, plot = false, fragment = false;
  int verbosity = 0;
};

int usage_error(const std::string& msg) {
  std::cerr << "hevsim: error: " << msg << "\n" << kUsage;
  return kConfig;
}

void print_diags(const std::vector<Diagnostic>& d) {
  for (const auto& x : d) std::cerr << x.str() << "\n";
  std::cerr << d.size() << (d.size() == 1 ? " error" : " errors") << "; nothing was run\n";
}

std::string scenario_name(const Value& resolved, const std::string& file) {
  if (const Value* n = resolved.find("name")) return n->text();
  return fs::path(file).stem().string();
}

/// Loads, extends, applies --set, loads plugin_paths, validates. Returns the resolved scenario.
Value prepare(Registry& reg, const std::string& file, const std::vector<std::string>& sets, bool fragment = false) {
  Value root = load_scenario(file, sets);
  for (const auto& dir : scenario_plugin_paths(root)) reg.load_dir(dir, true, file + ": plugin_paths");
  Diagnostics diags;
  Value resolved = resolve_scenario(root, reg, diags, fragment);
  diags.throw_if_any();
  return resolved;
}

int cmd_run(const Args& a, bool validate_only) {
  if (a.positional.size() != 1) return usage_error(std::string(validate_only ? "validate" : "run") + " takes one SCENARIO file");
  if (!validate_only && a.out.empty()) return usage_error("run needs --out DIR");
  const std::string file = a.positional[0];
  const auto t0 = std::chrono::steady_clock::now();
  Registry reg;
  reg.load_default();
  if (validate_only && a.fragment) {
    // A component fragment: its sections are checked against their specs; it does not run alone.
    prepare(reg, file, a.sets, true);
    std::cout << file << ": ok (fragment)\n";
    return kOk;
  }
  Value resolved = prepare(reg, file, a.sets);
  if (!validate_only) {
    const std::string err = check_output_dir(a.out, a.force);
    if (!err.empty()) {
      std::cerr << "hevsim: error: " << err << "\n";
      return kConfig;
    }
  }
  Plant plant = build_plant(resolved, reg);
  if (validate_only) {
    std::cout << file << ": ok\n";
    return kOk;
  }
  const std::string name = scenario_name(resolved, file);
  RunResult r = run_plant(plant, name);
  AtomicDir out(a.out, a.force);
  std::string header = "Fully resolved scenario written by hevsim: every default filled in, paths absolute.\n"
                       "Source: " + absolute(file) + "\nRun it again with: hevsim run scenario.resolved.yaml --out DIR";
  out.write("scenario.resolved.yaml", emit_yaml(resolved, header));
  out.write("timeseries.csv", timeseries_csv(r.series));
  r.summary["scenario"]["file"] = absolute(file);
  out.write("summary.json", r.summary.dump(2));
  out.commit();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  named_logger("hevsim").info("wrote " + a.out + " (" + std::to_string(r.series.rows()) + " rows, " + std::to_string(ms) + " ms)");
  if (a.plot) {
    const std::string tool = (fs::path(executable_dir()) / "hevsim-plot").string();
    if (!fs::exists(tool)) {
      std::cerr << "hevsim: --plot: plotting tool not found at " << tool
                << " (cmake --install puts it beside hevsim; the build copies tools/hevsim-plot there)\n";
    } else {
      const std::string cmd = "'" + tool + "' '" + absolute(a.out) + "' --out '" + absolute(a.out) + "'" + (a.verbosity < 0 ? " -q" : "");
      if (std::system(cmd.c_str()) != 0)
        std::cerr << "hevsim: --plot failed; plots need Python 3 with matplotlib (Debian/Ubuntu: sudo apt-get install "
                     "python3-matplotlib; elsewhere: python3 -m pip install matplotlib); the results are written\n";
    }
  }
  return kOk;
}

int cmd_compare_cycle(const Args& a) {
  if (a.positional.size() != 2) return usage_error("compare-cycle takes two SCENARIO files");
  Registry reg;
  reg.load_default();
  Json res[2];
  for (int i = 0; i < 2; ++i) {
    Value resolved = prepare(reg, a.positional[static_cast<std::size_t>(i)], a.sets);
    Plant plant = build_plant(resolved, reg);
    res[i] = run_plant(plant, a.positional[static_cast<std::size_t>(i)]).summary;
  }
  struct Row {
    const char* key;
    const char* label;
    const char* unit;
  };
  const Row rows[] = {{"positive_propulsion_energy_wh_per_km", "Positive propulsion energy", "Wh/km"},
                      {"peak_power_kw", "Peak power output", "kW"},
                      {"average_positive_power_kw", "Average positive power", "kW"},
                      {"idle_time_pct", "Percent idle time", "%"},
                      {"negative_energy_wh_per_km", "Negative (braking) energy", "Wh/km"},
                      {"distance_km", "Distance", "km"},
                      {"duration_s", "Duration", "s"}};
  std::printf("%-28s %-6s %14s %14s %10s\n", "Table 2 (at the wheels)", "unit", "A", "B", "B vs A");
  std::printf("%-28s %-6s %14s %14s %10s\n", "", "", fs::path(a.positional[0]).stem().c_str(), fs::path(a.positional[1]).stem().c_str(), "");
  for (const auto& r : rows) {
    const Json* x = res[0].find_path(std::string("cycle.") + r.key);
    const Json* y = res[1].find_path(std::string("cycle.") + r.key);
    if (!x || !y) {
      std::printf("%-28s %-6s %14s %14s %10s\n", r.label, r.unit, x ? "" : "n/a", y ? "" : "n/a", "");
      continue;
    }
    const double dx = x->number(), dy = y->number();
    char diff[32] = "";
    if (dx != 0) std::snprintf(diff, sizeof diff, "%+.2f %%", 100.0 * (dy - dx) / std::fabs(dx));
    std::printf("%-28s %-6s %14.2f %14.2f %10s\n", r.label, r.unit, dx, dy, diff);
  }
  return kOk;
}

int cmd_plugins(const Args& a) {
  Registry reg;
  reg.load_default();
  const std::string sub = a.positional.empty() ? "list" : a.positional[0];
  if (sub == "list") {
    if (a.json) {
      Json arr = Json::array();
      for (const auto& kv : reg.all()) {
        Json j = Json::object();
        j["type"] = kv.first;
        j["role"] = kv.second.role;
        j["help"] = kv.second.help;
        j["library"] = kv.second.library;
        arr.push_back(j);
      }
      std::cout << arr.dump(2);
      return kOk;
    }
    for (const auto& role : reg.roles()) {
      for (const auto& t : reg.types(role)) {
        const TypeInfo* ti = reg.find(t);
        std::printf("%-24s %s\n", t.c_str(), ti->help.c_str());
      }
    }
    return kOk;
  }
  if (sub == "describe") {
    if (a.positional.size() != 2) return usage_error("plugins describe takes one TYPE");
    const TypeInfo* ti = reg.find(a.positional[1]);
    if (!ti) {
      const std::string dym = did_you_mean(a.positional[1], reg.types());
      std::cerr << "hevsim: error: unknown plugin type '" << a.positional[1] << "'"
                << (dym.empty() ? "" : " (did you mean '" + dym + "'?)") << "\n";
      return kConfig;
    }
    std::cout << (a.json ? describe_json(*ti).dump(2) : describe_text(*ti));
    return kOk;
  }
  if (sub == "reference") {
    std::cout << reference_markdown(reg);
    return kOk;
  }
  return usage_error("unknown plugins subcommand '" + sub + "'");
}

int cmd_schema(const Args& a) {
  Registry reg;
  reg.load_default();
  const auto schemas = all_schemas(reg);
  if (a.out.empty()) {
    std::cout << schemas.at("scenario.schema.json");
    return kOk;
  }
  for (const auto& kv : schemas) {
    const fs::path p = fs::path(a.out) / kv.first;
    fs::create_directories(p.parent_path());
    write_file_atomic(p.string(), kv.second);
  }
  std::cout << "wrote " << schemas.size() << " schemas to " << a.out << "\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  // `matrix` has its own options (framework/src/matrix.cpp).
  if (argc > 1 && std::string(argv[1]) == "matrix") return matrix_command(std::vector<std::string>(argv + 2, argv + argc));
  if (argc > 1 && std::string(argv[1]) == "calibrate") return hevsim::cli::calibrate_command(std::vector<std::string>(argv + 2, argv + argc));
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* opt) -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(opt) + " needs a value");
      return argv[++i];
    };
    try {
      if (s == "--out" || s == "-o") a.out = value("--out");
      else if (s.rfind("--out=", 0) == 0) a.out = s.substr(6);
      else if (s == "--set") a.sets.push_back(value("--set"));
      else if (s.rfind("--set=", 0) == 0) a.sets.push_back(s.substr(6));
      else if (s == "--force") a.force = true;
      else if (s == "--json") a.json = true;
      else if (s == "--plot") a.plot = true;
      else if (s == "--fragment") a.fragment = true;
      else if (s == "-v") a.verbosity = std::max(a.verbosity, 1);
      else if (s == "-vv") a.verbosity = 2;
      else if (s == "-q") a.verbosity = -1;
      else if (s == "-h" || s == "--help" || s == "help") {
        std::cout << kUsage;
        return kOk;
      } else if (s == "--version") {
        std::cout << "hevsim " HEVSIM_VERSION " (plugin ABI " << kAbiVersion << ")\n";
        return kOk;
      } else if (!s.empty() && s[0] == '-') return usage_error("unknown option '" + s + "'");
      else if (a.command.empty()) a.command = s;
      else a.positional.push_back(s);
    } catch (const std::invalid_argument& e) {
      return usage_error(e.what());
    }
  }
  set_log_level(a.verbosity);
  try {
    if (a.command == "run") return cmd_run(a, false);
    if (a.command == "validate") return cmd_run(a, true);
    if (a.command == "plugins") return cmd_plugins(a);
    if (a.command == "schema") return cmd_schema(a);
    if (a.command == "compare-cycle") return cmd_compare_cycle(a);
    if (a.command.empty()) return usage_error("no command given");
    return usage_error("unknown command '" + a.command + "'");
  } catch (const ConfigError& e) {
    print_diags(e.diagnostics());
    return kConfig;
  } catch (const PluginError& e) {
    std::cerr << "hevsim: plugin error: " << e.what() << "\n";
    return kPlugin;
  } catch (const RuntimeError& e) {
    std::cerr << "hevsim: run failed: " << e.what() << "\n";
    return kRuntime;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hevsim: error: " << e.what() << "\n";
    return kConfig;
  } catch (const std::exception& e) {
    std::cerr << "hevsim: run failed: " << e.what() << "\n";
    return kRuntime;
  }
}
