// `hevsim calibrate MODEL [LOG] --out DIR`: fits road-load parameters (or the motor map's
// efficiency scale) of MODEL to the test log scenario LOG (docs/calibration.md). The fit itself is
// the library call kernel::calibrate (framework/calibrate/); this file is its command line.
#include "calibrate_cmd.hpp"

#include <hevsim/logger.hpp>
#include <iostream>

#include "calibrate/calibrate.hpp"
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
    "                        [--allow-plugin-paths]\n"
    "       hevsim calibrate MODEL --coastdown --out DIR [--fit LIST] ...\n"
    "  MODEL  scenario with vehicle.road_load (and a motor for motor_efficiency_scale)\n"
    "  LOG    scenario with vehicle.measured on the same cycle: a wheel-power log fits the road load,\n"
    "         a motor_electrical or bus log fits motor_efficiency_scale\n"
    "  --fit LIST        comma-separated: abc (= a_n,b_n_per_mps,c_n_per_mps2), physical\n"
    "                    (= rotating_inertia_factor,cd_a_m2,crr), any of those names, or motor_efficiency_scale\n"
    "                    (default: abc for a wheel-power or coast-down log, motor_efficiency_scale otherwise)\n"
    "  --coastdown       MODEL's cycle is a coast-down speed log (no tractive force): fits the road load from it\n"
    "  --min-speed MPS   leave out intervals slower than this (default 1 m/s)\n"
    "  --allow-plugin-paths  load the plugin libraries the scenarios' plugin_paths name (runs their code)\n"
    "writes DIR/fit.yaml (scenario fragment with values, standard errors, residual RMS), DIR/calibrated.yaml,\n"
    "DIR/fit.json and DIR/table2.txt (before/after Table 2), all at once or not at all\n"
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

int calibrate_command(const std::vector<std::string>& args) {
  kernel::CalibrationRequest req;
  std::vector<std::string> pos;
  std::string out;
  bool force = false;
  int verbosity = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&](const std::string& opt) -> std::string {
      if (i + 1 >= args.size()) throw InputError(opt + " needs a value");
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
      else if (s == "--coastdown")
        req.coastdown = true;
      else if (s == "--min-speed" || s.rfind("--min-speed=", 0) == 0) {
        const std::string v = s == "--min-speed" ? value(s) : s.substr(12);
        std::size_t p = 0;
        req.min_speed_mps = std::stod(v, &p);
        if (p != v.size() || !(req.min_speed_mps >= 0))
          throw InputError("--min-speed needs a number >= 0 in m/s (got " + v + ")");
      } else if (s == "--force")
        force = true;
      else if (s == "--allow-plugin-paths")
        req.allow_scenario_code = true;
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
    } catch (const InputError& e) {
      return usage(e.what());
    } catch (const std::invalid_argument& e) {
      return usage(e.what());
    } catch (const std::out_of_range&) {
      return usage("number out of range in '" + s + "'");
    }
  }
  kernel::set_log_level(verbosity);
  if (pos.empty() || pos.size() > 2)
    return usage("calibrate takes MODEL and LOG scenario files (or MODEL with --coastdown)");
  if (out.empty()) return usage("calibrate needs --out DIR");
  req.model_file = pos[0];
  if (pos.size() == 2) req.log_file = pos[1];
  return guarded(
      "hevsim calibrate",
      [&] {
        const std::string err = kernel::check_output_dir(out, force);
        if (!err.empty()) return usage(err);
        kernel::Session session;
        const kernel::CalibrationResult r = kernel::calibrate(req, session);
        const std::string fragment = kernel::fragment_yaml(r), table = kernel::table2_text(r);
        kernel::AtomicDir dir(out, force);
        dir.write("fit.yaml", fragment);
        dir.write("calibrated.yaml",
                  kernel::emit_yaml(r.calibrated,
                                    "Calibrated scenario written by hevsim calibrate (see fit.yaml).\n"
                                    "Source: " +
                                        kernel::absolute(req.model_file) +
                                        "\nRun it with: hevsim run calibrated.yaml --out DIR"));
        dir.write("fit.json", kernel::result_json(r).dump(2));
        dir.write("table2.txt", table);
        dir.commit();
        if (verbosity >= 0) std::cout << fragment << "\n" << table;
        named_logger("hevsim").info("wrote " + out);
        return kOk;
      },
      "nothing was fitted");
}

}  // namespace hevsim::cli
