// What `hevsim calibrate --fuel` writes: the scenario fragment with the fitted keys (values,
// bounds, residuals and warnings in its header), the per-test table with the calibration and the
// validation set apart, fit.json, and one trace CSV per test (measured and modelled fuel power).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "calibrate/fuel.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {
namespace {

std::string g(double v, int digits = 6) {
  if (std::isnan(v)) return "n/a";
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

double err(double model, double measured) { return measured != 0 ? model / measured - 1.0 : std::nan(""); }

std::string signed_pct(double share) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f %%", 100.0 * share);
  return b;
}

}  // namespace

std::string fuel_fragment_yaml(const FuelCalibrationResult& r) {
  std::ostringstream h;
  h << "Scenario fragment written by hevsim calibrate --fuel: the sections holding the fitted keys.\n"
    << "Use it in place of the model's sections, or run calibrated.yaml (the whole scenario).\n"
    << "calibration set: " << r.set_file << "\nmodel: " << r.model_file << "\n"
    << "objective: " << r.objective << " (residual RMS, a share of each segment's fuel: " << g(r.rms_before)
    << " before, " << g(r.rms_after) << " after), " << r.algorithm << ", " << r.evaluations << " evaluations\n"
    << "fitted (value; before; bounds):\n";
  for (const auto& p : r.params)
    h << "  " << p.key << " = " << g(p.value, 8) << (p.at_bound ? " (AT ITS BOUND)" : "")
      << "  (before: " << g(p.before, 8) << "; bounds " << g(p.lower) << " .. " << g(p.upper) << ")\n";
  for (const auto& s : r.segments)
    h << "  " << (s.validation ? "validation " : "calibration") << " " << s.name << ": fuel "
      << signed_pct(err(s.before_kwh, s.measured_kwh)) << " before, " << signed_pct(err(s.after_kwh, s.measured_kwh))
      << " after\n";
  for (const auto& w : r.warnings) h << "WARNING: " << w << "\n";
  for (const auto& n : r.notes) h << "note: " << n << "\n";
  Value root = Value::map({});
  for (const auto& p : r.params) {
    const std::string top = split_key_path(p.key).front();
    if (!root.find(top))
      if (const Value* sec = r.calibrated.find(top)) root.set(top, *sec);
  }
  std::string head = h.str();
  if (!head.empty() && head.back() == '\n') head.pop_back();
  return emit_yaml(root, head);
}

std::string fuel_table_text(const FuelCalibrationResult& r) {
  std::ostringstream os;
  char line[320];
  os << "Fuel: measured and modelled per test segment (" << r.objective << " objective; fuel mass from the LHV)\n";
  std::snprintf(line, sizeof line, "%-12s %-22s %-18s %12s %12s %10s %12s %10s\n", "set", "segment", "test",
                "measured g", "before g", "before", "after g", "after");
  os << line;
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& s : r.segments) {
      if (s.validation != (pass == 1)) continue;
      const double to_g = 3600.0 / s.lhv_mj_per_kg;
      std::snprintf(line, sizeof line, "%-12s %-22s %-18s %12.1f %12.1f %10s %12.1f %10s\n",
                    s.validation ? "validation" : "calibration", s.name.c_str(), s.test.c_str(), s.measured_kwh * to_g,
                    s.before_kwh * to_g, signed_pct(err(s.before_kwh, s.measured_kwh)).c_str(), s.after_kwh * to_g,
                    signed_pct(err(s.after_kwh, s.measured_kwh)).c_str());
      os << line;
    }
  return os.str();
}

Json fuel_result_json(const FuelCalibrationResult& r) {
  Json j = Json::object();
  j["method"] = "fuel";
  j["calibration_set"] = r.set_file;
  j["model"] = r.model_file;
  j["objective"] = r.objective;
  j["algorithm"] = r.algorithm;
  j["evaluations"] = r.evaluations;
  j["residuals"] = r.residuals;
  j["residual_rms_before"] = r.rms_before;
  j["residual_rms_after"] = r.rms_after;
  Json ps = Json::array();
  for (std::size_t i = 0; i < r.params.size(); ++i) {
    const auto& p = r.params[i];
    Json q = Json::object();
    q["key"] = p.key;
    q["before"] = p.before;
    q["value"] = p.value;
    q["lower_bound"] = p.lower;
    q["upper_bound"] = p.upper;
    q["at_bound"] = p.at_bound;
    Json c = Json::array();
    if (i < r.correlation.size())
      for (double v : r.correlation[i]) c.push_back(Json(v));  // NaN is written as null
    q["correlation"] = c;
    ps.push_back(q);
  }
  j["parameters"] = ps;
  Json segs = Json::array();
  for (const auto& s : r.segments) {
    Json q = Json::object();
    q["set"] = s.validation ? "validation" : "calibration";
    q["test"] = s.test;
    q["segment"] = s.name;
    q["from_s"] = s.from_s;
    q["to_s"] = s.to_s;
    q["intervals"] = s.intervals;
    q["measured_kwh"] = s.measured_kwh;
    q["before_kwh"] = s.before_kwh;
    q["after_kwh"] = s.after_kwh;
    q["measured_g"] = s.measured_kwh * 3600.0 / s.lhv_mj_per_kg;
    q["error_before"] = err(s.before_kwh, s.measured_kwh);
    q["error_after"] = err(s.after_kwh, s.measured_kwh);
    segs.push_back(q);
  }
  j["segments"] = segs;
  Json w = Json::array();
  for (const auto& s : r.warnings) w.push_back(Json(s));
  j["warnings"] = w;
  Json n = Json::array();
  for (const auto& s : r.notes) n.push_back(Json(s));
  j["notes"] = n;
  return j;
}

std::string fuel_trace_csv(const FuelTrace& t) {
  std::ostringstream os;
  os << "time_s,measured_fuel_kw,model_before_fuel_kw,model_after_fuel_kw\n";
  for (std::size_t k = 0; k < t.time_s.size(); ++k)
    os << g(t.time_s[k], 10) << ',' << g(t.measured_kw[k], 10) << ',' << g(t.before_kw[k], 10) << ','
       << g(t.after_kw[k], 10) << '\n';
  return os.str();
}

}  // namespace hevsim::kernel
