// `hevsim calibrate MODEL [LOG] --out DIR`: fits road-load parameters (or the motor map's
// efficiency scale) of MODEL to the test log scenario LOG; `hevsim calibrate --fuel SET --out DIR`
// fits a model's fuel to the fuel-flow logs of a calibration set (docs/calibration.md). The fit itself is
// the library call kernel::calibrate (framework/calibrate/); this file is its command line.
#include "calibrate_cmd.hpp"

#include <hevsim/logger.hpp>
#include <iostream>

#include "calibrate/calibrate.hpp"
#include "calibrate/fuel.hpp"
#include "cli.hpp"
#include "kernel/logging.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/session.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::cli {
namespace {

const char* kCalibrateUsage =
    "usage: hevsim calibrate MODEL LOG --out DIR [--fit LIST] [--set key.path=value]... [--min-speed MPS] [--force]\n"
    "       hevsim calibrate MODEL --coastdown --out DIR [--fit LIST] ...\n"
    "       hevsim calibrate --fuel SET --out DIR [--model MODEL] [--fit KEYS] [--hold-out NAMES] [--set "
    "key.path=value]...\n"
    "  MODEL  scenario with vehicle.road_load (and a motor for motor_efficiency_scale)\n"
    "  LOG    scenario with vehicle.measured on the same cycle: a wheel-power log fits the road load,\n"
    "         a motor_electrical or bus log fits motor_efficiency_scale\n"
    "  --fit LIST        comma-separated: abc (= a_n,b_n_per_mps,c_n_per_mps2), physical\n"
    "                    (= rotating_inertia_factor,cd_a_m2,crr), any of those names, or motor_efficiency_scale\n"
    "                    (default: abc for a wheel-power or coast-down log, motor_efficiency_scale otherwise)\n"
    "  --coastdown       MODEL's cycle is a coast-down speed log (no tractive force): fits the road load from it\n"
    "  --min-speed MPS   leave out intervals slower than this (default 1 m/s)\n"
    "  --allow-plugin-paths  load the plugin libraries the scenarios' plugin_paths name (runs their code)\n"
    "  --fuel SET        a fuel calibration set (docs/calibration.md#fuel): the model, the keys to fit with bounds,\n"
    "                    the tests (fuel-flow logs) in the calibration or the validation set; --fit KEYS takes a\n"
    "                    subset of its keys (key=min:max adds one), --hold-out NAMES puts those tests or segments\n"
    "                    (and only those) in the validation set, --model MODEL calibrates another model scenario\n"
    "                    on the same tests;\n"
    "                    writes DIR/fit.yaml, calibrated.yaml, fit.json, fuel.txt, trace_<test>.csv\n"
    "writes DIR/fit.yaml (scenario fragment with values, standard errors, residual RMS), DIR/calibrated.yaml,\n"
    "DIR/fit.json and DIR/table2.txt (before/after Table 2), all at once or not at all; warnings (an implausible\n"
    "log level, a parameter at its bound, a fit that barely lowered the residual) go to stderr and fit.json\n"
    "exit codes: 0 ok, 1 the data cannot give the fit, 2 usage or configuration error, 3 plugin load error\n";

int usage(const std::string& msg) {
  std::cerr << "hevsim calibrate: error: " << msg << "\n" << kCalibrateUsage;
  return kConfig;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  return out;
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::cerr << "hevsim calibrate: warning: " << w << "\n";
}

/// What the command line asked for.
struct Args {
  kernel::CalibrationRequest req;
  std::vector<std::string> pos, hold_out;
  std::string out, fuel_set, fuel_model;
  bool force = false, help = false;
  int verbosity = 0;
};

/// One option at args[i] (advancing i past its value); throws InputError on a bad one.
void parse_option(const std::vector<std::string>& args, std::size_t& i, Args& a) {
  const std::string& s = args[i];
  auto value = [&](const char* opt) -> std::string {
    const std::string eq = std::string(opt) + "=";
    if (s.rfind(eq, 0) == 0) return s.substr(eq.size());
    if (i + 1 >= args.size()) throw InputError(std::string(opt) + " needs a value");
    return args[++i];
  };
  auto is = [&](const char* opt) { return s == opt || s.rfind(std::string(opt) + "=", 0) == 0; };
  if (s == "-o" || is("--out"))
    a.out = value(s == "-o" ? "-o" : "--out");
  else if (is("--fit"))
    for (const auto& f : split_list(value("--fit"))) a.req.fit.push_back(f);
  else if (is("--set"))
    a.req.sets.push_back(value("--set"));
  else if (is("--fuel"))
    a.fuel_set = value("--fuel");
  else if (is("--model"))
    a.fuel_model = value("--model");
  else if (is("--hold-out"))
    for (const auto& f : split_list(value("--hold-out"))) a.hold_out.push_back(f);
  else if (s == "--coastdown")
    a.req.coastdown = true;
  else if (is("--min-speed")) {
    const std::string v = value("--min-speed");
    std::size_t p = 0;
    a.req.min_speed_mps = std::stod(v, &p);
    if (p != v.size() || !(a.req.min_speed_mps >= 0))
      throw InputError("--min-speed needs a number >= 0 in m/s (got " + v + ")");
  } else if (s == "--force")
    a.force = true;
  else if (s == "--allow-plugin-paths")
    a.req.allow_scenario_code = true;
  else if (s == "-q")
    a.verbosity = -1;
  else if (s == "-v")
    a.verbosity = std::max(a.verbosity, 1);
  else if (s == "-h" || s == "--help")
    a.help = true;
  else if (!s.empty() && s[0] == '-')
    throw InputError("unknown option '" + s + "'");
  else
    a.pos.push_back(s);
}

/// `--fuel SET`: the fit of a model's fuel to fuel-flow logs.
void fuel_command(const Args& a) {
  kernel::Session session;
  kernel::FuelCalibrationRequest req;
  req.set = kernel::read_fuel_set(a.fuel_set, session.registry());
  req.allow_scenario_code = a.req.allow_scenario_code;
  if (!a.fuel_model.empty()) req.set.model = a.fuel_model;
  req.model_sets = a.req.sets;
  req.fit_keys = a.req.fit;
  req.hold_out = a.hold_out;
  const kernel::FuelCalibrationResult r = kernel::calibrate_fuel(req, session);
  const std::string fragment = kernel::fuel_fragment_yaml(r), table = kernel::fuel_table_text(r);
  kernel::AtomicDir dir(a.out, a.force);
  dir.write("fit.yaml", fragment);
  dir.write("calibrated.yaml", kernel::emit_yaml(r.calibrated,
                                                 "Calibrated scenario written by hevsim calibrate --fuel "
                                                 "(see fit.yaml).\nSource: " +
                                                     kernel::absolute(r.model_file) +
                                                     "\nRun it with: hevsim run calibrated.yaml --out DIR"));
  dir.write("fit.json", kernel::fuel_result_json(r).dump(2));
  dir.write("fuel.txt", table);
  for (const auto& t : r.traces) dir.write("trace_" + t.test + ".csv", kernel::fuel_trace_csv(t));
  dir.commit();
  if (a.verbosity >= 0) std::cout << fragment << "\n" << table;
  print_warnings(r.warnings);
  named_logger("hevsim").info("wrote " + a.out);
}

/// MODEL LOG (or MODEL --coastdown): the road-load or motor fit.
void road_load_command(const Args& a) {
  kernel::Session session;
  const kernel::CalibrationResult r = kernel::calibrate(a.req, session);
  const std::string fragment = kernel::fragment_yaml(r), table = kernel::table2_text(r);
  kernel::AtomicDir dir(a.out, a.force);
  dir.write("fit.yaml", fragment);
  dir.write("calibrated.yaml", kernel::emit_yaml(r.calibrated,
                                                 "Calibrated scenario written by hevsim calibrate (see fit.yaml).\n"
                                                 "Source: " +
                                                     kernel::absolute(a.req.model_file) +
                                                     "\nRun it with: hevsim run calibrated.yaml --out DIR"));
  dir.write("fit.json", kernel::result_json(r).dump(2));
  dir.write("table2.txt", table);
  dir.commit();
  if (a.verbosity >= 0) std::cout << fragment << "\n" << table;
  print_warnings(r.fit.warnings);
  named_logger("hevsim").info("wrote " + a.out);
}

/// The arguments' combination: "" when it makes sense, else the usage error.
std::string check_args(const Args& a) {
  if (!a.fuel_set.empty() && (!a.pos.empty() || a.req.coastdown))
    return "--fuel takes the model and the logs from the calibration set: give no MODEL, LOG or --coastdown";
  if (a.fuel_set.empty() && (!a.hold_out.empty() || !a.fuel_model.empty()))
    return "--hold-out and --model belong to --fuel";
  if (a.fuel_set.empty() && (a.pos.empty() || a.pos.size() > 2))
    return "calibrate takes MODEL and LOG scenario files (or MODEL with --coastdown)";
  if (a.out.empty()) return "calibrate needs --out DIR";
  return "";
}

}  // namespace

int calibrate_command(const std::vector<std::string>& args) {
  Args a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    try {
      parse_option(args, i, a);
    } catch (const InputError& e) {
      return usage(e.what());
    } catch (const std::invalid_argument& e) {
      return usage(e.what());
    } catch (const std::out_of_range&) {
      return usage("number out of range in '" + args[i] + "'");
    }
  }
  if (a.help) {
    std::cout << kCalibrateUsage;
    return kOk;
  }
  kernel::set_log_level(a.verbosity);
  if (const std::string bad = check_args(a); !bad.empty()) return usage(bad);
  if (!a.pos.empty()) a.req.model_file = a.pos[0];
  if (a.pos.size() == 2) a.req.log_file = a.pos[1];
  return guarded(
      "hevsim calibrate",
      [&] {
        const std::string err = kernel::check_output_dir(a.out, a.force);
        if (!err.empty()) return usage(err);
        if (!a.fuel_set.empty())
          fuel_command(a);
        else
          road_load_command(a);
        return kOk;
      },
      "nothing was fitted");
}

}  // namespace hevsim::cli
