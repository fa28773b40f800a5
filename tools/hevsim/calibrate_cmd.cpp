// `hevsim calibrate MODEL [LOG] --out DIR`: fits road-load parameters (or the motor map's
// efficiency scale) of MODEL to the test log scenario LOG; `hevsim calibrate --fuel SET --out DIR`
// fits a model's fuel to the fuel-flow logs of a calibration set (docs/calibration.md). The fit itself is
// the library call kernel::calibrate (framework/calibrate/); this file is its command line.
#include "calibrate_cmd.hpp"

#include <hevsim/logger.hpp>
#include <iostream>

#include "calibrate/calibrate.hpp"
#include "calibrate/fuel.hpp"
#include "kernel/logging.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/registry.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::cli {
namespace {

constexpr int kOk = 0, kRuntime = 1, kConfig = 2, kPlugin = 3;

const char* kCalibrateUsage =
    "usage: hevsim calibrate MODEL LOG --out DIR [--fit LIST] [--set key.path=value]... [--min-speed MPS] [--force]\n"
    "       hevsim calibrate MODEL --coastdown --out DIR [--fit LIST] ...\n"
    "       hevsim calibrate --fuel SET --out DIR [--fit KEYS] [--hold-out NAMES] [--set key.path=value]... [--force]\n"
    "  MODEL  scenario with vehicle.road_load (and a motor for motor_efficiency_scale)\n"
    "  LOG    scenario with vehicle.measured on the same cycle: a wheel-power log fits the road load,\n"
    "         a motor_electrical or bus log fits motor_efficiency_scale\n"
    "  --fit LIST        comma-separated: abc (= a_n,b_n_per_mps,c_n_per_mps2), physical\n"
    "                    (= rotating_inertia_factor,cd_a_m2,crr), any of those names, or motor_efficiency_scale\n"
    "                    (default: abc for a wheel-power or coast-down log, motor_efficiency_scale otherwise)\n"
    "  --coastdown       MODEL's cycle is a coast-down speed log (no tractive force): fits the road load from it\n"
    "  --min-speed MPS   leave out intervals slower than this (default 1 m/s)\n"
    "  --fuel SET        a fuel calibration set (docs/calibration.md#fuel): the model, the keys to fit with bounds,\n"
    "                    the tests (fuel-flow logs) in the calibration or the validation set; --fit KEYS takes a\n"
    "                    subset of its keys, --hold-out NAMES puts those tests or segments (and only those) in the\n"
    "                    validation set; writes DIR/fit.yaml, calibrated.yaml, fit.json, fuel.txt, trace_<test>.csv\n"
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

}  // namespace

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::cerr << "hevsim calibrate: warning: " << w << "\n";
}

/// `--fuel SET`: the fit of a model's fuel to fuel-flow logs.
void fuel_command(const std::string& set_file, const kernel::CalibrationRequest& cli,
                  const std::vector<std::string>& hold_out, const std::string& out, bool force, int verbosity) {
  kernel::Registry reg;
  reg.load_default();
  kernel::FuelCalibrationRequest req;
  req.set = kernel::read_fuel_set(set_file, reg);
  req.model_sets = cli.sets;
  req.fit_keys = cli.fit;
  req.hold_out = hold_out;
  const kernel::FuelCalibrationResult r = kernel::calibrate_fuel(req, reg);
  const std::string fragment = kernel::fuel_fragment_yaml(r), table = kernel::fuel_table_text(r);
  kernel::AtomicDir dir(out, force);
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
  if (verbosity >= 0) std::cout << fragment << "\n" << table;
  print_warnings(r.warnings);
  named_logger("hevsim").info("wrote " + out);
}

int calibrate_command(const std::vector<std::string>& args) {
  kernel::CalibrationRequest req;
  std::vector<std::string> pos, hold_out;
  std::string out, fuel_set;
  bool force = false;
  int verbosity = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&](const std::string& opt) -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(opt + " needs a value");
      return args[++i];
    };
    try {
      if (s == "--out" || s == "-o")
        out = value(s);
      else if (s.rfind("--out=", 0) == 0)
        out = s.substr(6);
      else if (s == "--fit")
        for (const auto& f : split_list(value(s))) req.fit.push_back(f);
      else if (s.rfind("--fit=", 0) == 0)
        for (const auto& f : split_list(s.substr(6))) req.fit.push_back(f);
      else if (s == "--set")
        req.sets.push_back(value(s));
      else if (s.rfind("--set=", 0) == 0)
        req.sets.push_back(s.substr(6));
      else if (s == "--fuel" || s.rfind("--fuel=", 0) == 0)
        fuel_set = s == "--fuel" ? value(s) : s.substr(7);
      else if (s == "--hold-out" || s.rfind("--hold-out=", 0) == 0)
        for (const auto& f : split_list(s == "--hold-out" ? value(s) : s.substr(11))) hold_out.push_back(f);
      else if (s == "--coastdown")
        req.coastdown = true;
      else if (s == "--min-speed" || s.rfind("--min-speed=", 0) == 0) {
        const std::string v = s == "--min-speed" ? value(s) : s.substr(12);
        std::size_t p = 0;
        req.min_speed_mps = std::stod(v, &p);
        if (p != v.size() || !(req.min_speed_mps >= 0))
          throw std::invalid_argument("--min-speed needs a number >= 0 in m/s (got " + v + ")");
      } else if (s == "--force")
        force = true;
      else if (s == "-q")
        verbosity = -1;
      else if (s == "-v")
        verbosity = std::max(verbosity, 1);
      else if (s == "-h" || s == "--help") {
        std::cout << kCalibrateUsage;
        return kOk;
      } else if (!s.empty() && s[0] == '-')
        return usage("unknown option '" + s + "'");
      else
        pos.push_back(s);
    } catch (const std::invalid_argument& e) {
      return usage(e.what());
    } catch (const std::out_of_range&) {
      return usage("number out of range in '" + s + "'");
    }
  }
  kernel::set_log_level(verbosity);
  if (!fuel_set.empty() && (!pos.empty() || req.coastdown))
    return usage("--fuel takes the model and the logs from the calibration set: give no MODEL, LOG or --coastdown");
  if (fuel_set.empty() && !hold_out.empty()) return usage("--hold-out belongs to --fuel");
  if (fuel_set.empty() && (pos.empty() || pos.size() > 2))
    return usage("calibrate takes MODEL and LOG scenario files (or MODEL with --coastdown)");
  if (out.empty()) return usage("calibrate needs --out DIR");
  if (!pos.empty()) req.model_file = pos[0];
  if (pos.size() == 2) req.log_file = pos[1];
  try {
    const std::string err = kernel::check_output_dir(out, force);
    if (!err.empty()) return usage(err);
    if (!fuel_set.empty()) {
      fuel_command(fuel_set, req, hold_out, out, force, verbosity);
      return kOk;
    }
    kernel::Registry reg;
    reg.load_default();
    const kernel::CalibrationResult r = kernel::calibrate(req, reg);
    const std::string fragment = kernel::fragment_yaml(r), table = kernel::table2_text(r);
    kernel::AtomicDir dir(out, force);
    dir.write("fit.yaml", fragment);
    dir.write("calibrated.yaml", kernel::emit_yaml(r.calibrated,
                                                   "Calibrated scenario written by hevsim calibrate (see fit.yaml).\n"
                                                   "Source: " +
                                                       kernel::absolute(req.model_file) +
                                                       "\nRun it with: hevsim run calibrated.yaml --out DIR"));
    dir.write("fit.json", kernel::result_json(r).dump(2));
    dir.write("table2.txt", table);
    dir.commit();
    if (verbosity >= 0) std::cout << fragment << "\n" << table;
    print_warnings(r.fit.warnings);
    named_logger("hevsim").info("wrote " + out);
    return kOk;
  } catch (const ConfigError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
    std::cerr << e.diagnostics().size() << (e.diagnostics().size() == 1 ? " error" : " errors")
              << "; nothing was fitted\n";
    return kConfig;
  } catch (const PluginError& e) {
    std::cerr << "hevsim: plugin error: " << e.what() << "\n";
    return kPlugin;
  } catch (const kernel::CalibrationError& e) {
    std::cerr << "hevsim calibrate: fit failed: " << e.what() << "\n";
    return kRuntime;
  } catch (const RuntimeError& e) {
    std::cerr << "hevsim calibrate: run failed: " << e.what() << "\n";
    return kRuntime;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hevsim calibrate: error: " << e.what() << "\n";
    return kConfig;
  } catch (const std::exception& e) {
    std::cerr << "hevsim calibrate: failed: " << e.what() << "\n";
    return kRuntime;
  }
}

}  // namespace hevsim::cli
