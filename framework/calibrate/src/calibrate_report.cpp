// What `hevsim calibrate` writes: the scenario fragment (fitted section, standard errors and
// residual RMS in its header), the before / after Table 2 rows, and the machine-readable result.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "calibrate/calibrate.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {
namespace {

std::string g(double v, int digits = 6) { return std::isnan(v) ? "n/a" : format_number(v, digits); }

}  // namespace

const std::vector<CycleTableRow>& cycle_table_rows() {
  static const std::vector<CycleTableRow> rows = {
      {"positive_propulsion_energy_wh_per_km", "Positive propulsion energy", "Wh/km"},
      {"peak_power_kw", "Peak power output", "kW"},
      {"average_positive_power_kw", "Average positive power", "kW"},
      {"idle_time_pct", "Percent idle time", "%"},
      {"negative_energy_wh_per_km", "Negative (braking) energy", "Wh/km"},
      {"distance_km", "Distance", "km"},
      {"duration_s", "Duration", "s"}};
  return rows;
}

void add_fit_warnings(CalibrationResult& r) {
  FitReport& f = r.fit;
  const char* key = "positive_propulsion_energy_wh_per_km";
  const Json* m = r.measured.kind() == Json::Kind::object ? r.measured.find(key) : nullptr;
  const Json* b = r.before.kind() == Json::Kind::object ? r.before.find(key) : nullptr;
  if (m && b && b->number() > 0) {
    const double ratio = m->number() / b->number();
    // Why 2: a car's real load differs from a fair model's by tens of percent; a unit or column
    // mistake (kW read as W, fuel flow read as power) by far more.
    if (ratio > 2.0 || ratio < 0.5)
      f.warnings.push_back("the log's positive " + r.table_quantity + " energy is " + g(100.0 * ratio, 4) +
                           " % of the model's (" + g(m->number(), 5) + " against " + g(b->number(), 5) +
                           " Wh/km): implausible for one vehicle; check the log's column and unit (kW) before "
                           "trusting the fit");
  }
  for (const auto& p : f.params)
    if (p.at_bound)
      f.warnings.push_back(p.name + " ended at its bound " + g(p.value) +
                           ": the log asks for a value the model "
                           "cannot physically take");
  if (f.rms_before > 0 && f.rms_after > 0.9 * f.rms_before)
    f.warnings.push_back("the fit lowered the residual RMS by only " +
                         g(100.0 * (1.0 - f.rms_after / f.rms_before), 3) + " % (" + g(f.rms_before) + " -> " +
                         g(f.rms_after) + " " + f.residual_unit +
                         "): the fitted parameters explain little of the difference to the log");
}

std::string fragment_yaml(const CalibrationResult& r) {
  std::ostringstream h;
  const FitReport& f = r.fit;
  h << "Scenario fragment written by hevsim calibrate: the fitted '" << r.section_key << "' section.\n"
    << "Use it in place of the model's section, or run calibrated.yaml (the whole scenario).\n"
    << "model: " << r.model_file << "\n"
    << "log:   " << (r.log_file.empty() ? "(coast-down: the model's own cycle)" : r.log_file) << "\n"
    << "method: " << f.method << ", " << f.samples << " intervals used, " << f.dof << " degrees of freedom\n"
    << "residual RMS: " << g(f.rms_before) << " " << f.residual_unit << " before, " << g(f.rms_after) << " "
    << f.residual_unit << " after\n"
    << "fitted (value +- standard error; before):\n";
  for (const auto& p : f.params)
    h << "  " << p.name << " = " << g(p.value, 8) << (p.at_bound ? " (at its bound)" : " +- " + g(p.standard_error, 3))
      << " " << p.unit << "  (before: " << g(p.before, 8) << ")\n";
  if (const Json* a = r.vehicle_after.find("a_lbf")) {
    auto n = [&](const char* k) {
      const Json* j = r.vehicle_after.find(k);
      return j ? j->number() : std::nan("");
    };
    h << "equivalents: A " << g(a->number()) << " lbf, B " << g(n("b_lbf_per_mph")) << " lbf/mph, C "
      << g(n("c_lbf_per_mph2")) << " lbf/mph^2; CdA " << g(n("equivalent_cd_a_m2")) << " m^2, Crr "
      << g(n("equivalent_crr")) << "\n";
  }
  for (const auto& w : f.warnings) h << "WARNING: " << w << "\n";
  for (const auto& note : f.notes) h << "note: " << note << "\n";
  Value root = Value::map({});
  if (r.section_key == "motor") {
    if (const Value* m = r.calibrated.find("motor"))
      root.set("motor", *m);
    else if (const Value* pt = r.calibrated.find("powertrain"))
      root.set("powertrain", *pt);
  } else {
    root.set(r.section_key, *r.calibrated.find(r.section_key));
  }
  std::string head = h.str();
  if (!head.empty() && head.back() == '\n') head.pop_back();
  return emit_yaml(root, head);
}

std::string table2_text(const CalibrationResult& r) {
  std::ostringstream os;
  char line[200];
  const bool have_log = r.measured.kind() == Json::Kind::object;
  os << "Table 2 (" << r.table_quantity << "): the model before and after calibration"
     << (have_log ? ", and the log" : "") << "\n";
  std::snprintf(line, sizeof line, "%-28s %-6s %12s %12s %12s %12s %12s\n", "quantity", "unit", "before", "after",
                have_log ? "log" : "", have_log ? "before-log" : "", have_log ? "after-log" : "");
  os << line;
  for (const auto& row : cycle_table_rows()) {
    const Json* b = r.before.find(row.key);
    const Json* a = r.after.find(row.key);
    const Json* m = have_log ? r.measured.find(row.key) : nullptr;
    if (!b || !a) continue;
    auto pct = [&](const Json* x) {
      if (!m || m->number() == 0) return std::string("");
      char p[32];
      std::snprintf(p, sizeof p, "%+.2f %%", 100.0 * (x->number() - m->number()) / std::fabs(m->number()));
      return std::string(p);
    };
    char log_cell[32] = "";
    if (m) std::snprintf(log_cell, sizeof log_cell, "%.2f", m->number());
    std::snprintf(line, sizeof line, "%-28s %-6s %12.2f %12.2f %12s %12s %12s\n", row.label, row.unit, b->number(),
                  a->number(), log_cell, pct(b).c_str(), pct(a).c_str());
    os << line;
  }
  return os.str();
}

Json result_json(const CalibrationResult& r) {
  Json j = Json::object();
  j["model"] = r.model_file;
  j["log"] = r.log_file;
  j["method"] = r.fit.method;
  j["section"] = r.section_key;
  j["samples"] = r.fit.samples;
  j["dof"] = r.fit.dof;
  j["residual_unit"] = r.fit.residual_unit;
  j["residual_rms_before"] = r.fit.rms_before;
  j["residual_rms_after"] = r.fit.rms_after;
  Json ps = Json::array();
  for (const auto& p : r.fit.params) {
    Json q = Json::object();
    q["name"] = p.name;
    q["unit"] = p.unit;
    q["before"] = p.before;
    q["value"] = p.value;
    q["standard_error"] = p.standard_error;  // NaN (at a bound) is written as null
    q["at_bound"] = p.at_bound;
    q["lower_bound"] = p.lower;
    if (std::isfinite(p.upper)) q["upper_bound"] = p.upper;
    ps.push_back(q);
  }
  j["parameters"] = ps;
  Json notes = Json::array();
  for (const auto& n : r.fit.notes) notes.push_back(Json(n));
  j["notes"] = notes;
  Json warnings = Json::array();
  for (const auto& w : r.fit.warnings) warnings.push_back(Json(w));
  j["warnings"] = warnings;
  Json t = Json::object();
  t["quantity"] = r.table_quantity;
  t["before"] = r.before;
  t["after"] = r.after;
  if (r.measured.kind() == Json::Kind::object) t["log"] = r.measured;
  j["table2"] = t;
  if (r.vehicle_after.kind() == Json::Kind::object) j["vehicle_after"] = r.vehicle_after;
  return j;
}

}  // namespace hevsim::kernel
