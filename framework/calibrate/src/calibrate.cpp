// `hevsim calibrate` as a library call: fit road-load parameters (or the motor map's efficiency
// scale) of a model scenario to a test log, then validate and compare the calibrated scenario.
//
// Road load (docs/calibration.md), per interval k of the log with v_k > min_speed:
//   power method (wheel-power log):  P_k = v_k (i m a_k + m g sin(alpha_k) + A + B v_k + C v_k^2)
//   coast-down (speed-only log):     0   =      i m a_k + m g sin(alpha_k) + A + B v_k + C v_k^2
// linear in the fitted parameters; the CdA/Crr form enters as A = m g Crr, C = 1/2 rho CdA.
// The terms of parameters not fitted move to the known side. Bounds: i >= 1, all others >= 0.
// Motor: P_elec,k = motor(s).step(P_wheel,k, v_k) with the efficiency map scaled by s,
// 0 < s <= 1 / max(map); fitted by Gauss-Newton (calibrate_fit.cpp).
#include "calibrate/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <hevsim/table.hpp>
#include <limits>
#include <set>

#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

namespace hevsim::kernel {

const std::vector<std::pair<std::string, std::string>>& road_load_parameters() {
  static const std::vector<std::pair<std::string, std::string>> p = {
      {"rotating_inertia_factor", ""}, {"a_n", "N"},       {"b_n_per_mps", "N/(m/s)"},
      {"c_n_per_mps2", "N/(m/s)^2"},   {"cd_a_m2", "m^2"}, {"crr", ""}};
  return p;
}

namespace {

std::string joined(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

bool has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

/// The force per unit of parameter `name` in one sample (before the power method's factor v).
double unit_force(const std::string& name, const RoadLoadSample& s, const RoadLoadValues& m) {
  const double v = s.speed_mps;
  if (name == "rotating_inertia_factor") return m.mass_kg * s.accel_mps2;
  if (name == "a_n") return 1.0;
  if (name == "crr") return m.mass_kg * m.gravity_m_s2;
  if (name == "b_n_per_mps") return v;
  if (name == "c_n_per_mps2") return v * v;
  return 0.5 * m.air_density_kg_m3 * v * v;  // cd_a_m2
}

double before_value(const std::string& name, const RoadLoadValues& m) {
  if (name == "rotating_inertia_factor") return m.rotating_inertia_factor;
  if (name == "a_n") return m.a_n;
  if (name == "b_n_per_mps") return m.b_n_per_mps;
  if (name == "c_n_per_mps2") return m.c_n_per_mps2;
  if (name == "cd_a_m2") return m.cd_a_crr_form ? m.cd_a_m2 : 2.0 * m.c_n_per_mps2 / m.air_density_kg_m3;
  return m.cd_a_crr_form ? m.crr : m.a_n / (m.mass_kg * m.gravity_m_s2);  // crr
}

std::string describe_group(const std::vector<std::size_t>& g, const std::vector<std::string>& names,
                           const LinearDesign& d, std::size_t distinct_speeds) {
  if (g.size() == 1 && names[g[0]] == "rotating_inertia_factor")
    return "rotating_inertia_factor (the mass factor) is not identifiable: the log has no accelerations (a = 0 in "
           "every "
           "interval used); fit without it to hold it at the scenario's value";
  std::vector<std::string> who;
  for (std::size_t j : g) who.push_back(names[j]);
  if (g.size() == 1) {
    double norm = 0;
    for (double x : d.columns[g[0]]) norm += x * x;
    if (norm == 0) return who[0] + " is not identifiable: the log gives it no signal (its column is zero)";
  }
  return joined(who) +
         " are not identifiable together: their effects on this log are linearly dependent (the log holds " +
         std::to_string(distinct_speeds) + " distinct speed" + (distinct_speeds == 1 ? "" : "s") +
         "); fit fewer of them or use a log with more varied driving";
}

/// Rejects unknown, repeated, unidentifiable or mixed-form fit parameters before any fitting.
void check_road_load_names(const std::vector<std::string>& names, const RoadLoadValues& model, bool coastdown) {
  std::vector<std::string> known;
  for (const auto& p : road_load_parameters()) known.push_back(p.first);
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (!has(known, n))
      throw InputError("unknown fit parameter '" + n + "'; known: " + joined(known) + ", motor_efficiency_scale");
    if (!seen.insert(n).second) throw InputError("fit parameter '" + n + "' given twice");
  }
  if (names.empty()) throw InputError("nothing to fit");
  if (coastdown && has(names, "rotating_inertia_factor"))
    throw CalibrationError(
        "rotating_inertia_factor (the mass factor) is not identifiable from a coast-down: 0 = m_i a + F_road(v) "
        "holds for any common scale of m_i and F_road; hold it at the scenario's value (the test mass) and fit the "
        "road load");
  const bool abc = has(names, "a_n") || has(names, "b_n_per_mps") || has(names, "c_n_per_mps2");
  const bool phys = has(names, "cd_a_m2") || has(names, "crr");
  if (abc && phys)
    throw InputError(
        "the fit mixes the A/B/C form (a_n, b_n_per_mps, c_n_per_mps2) with the CdA/Crr form (cd_a_m2, crr): choose "
        "one");
  if (phys && !model.cd_a_crr_form && model.b_n_per_mps != 0)
    throw InputError("the scenario's road load has B = " + format_number(model.b_n_per_mps) +
                     " N/(m/s) and the CdA/Crr form has no B term: fit a_n, b_n_per_mps, c_n_per_mps2 instead");
}

/// The linear design of the intervals above min_speed; `speeds` gets their distinct speeds (in um/s).
LinearDesign road_load_design(const std::vector<RoadLoadSample>& samples, const RoadLoadValues& model,
                              const std::vector<std::string>& names, bool coastdown, double min_speed_mps,
                              std::set<long long>& speeds) {
  const bool fit_i = has(names, "rotating_inertia_factor"), fit_a = has(names, "a_n") || has(names, "crr"),
             fit_b = has(names, "b_n_per_mps"), fit_c = has(names, "c_n_per_mps2") || has(names, "cd_a_m2");
  const double mg = model.mass_kg * model.gravity_m_s2;

  LinearDesign d;
  d.names = names;
  d.columns.assign(names.size(), {});
  for (const auto& n : names) d.lower.push_back(n == "rotating_inertia_factor" ? 1.0 : 0.0);
  for (const auto& s : samples) {
    const double v = s.speed_mps;
    if (!(v > min_speed_mps)) continue;
    double fixed = s.grade_rad == 0.0 ? 0.0 : mg * std::sin(s.grade_rad);
    if (!fit_i) fixed += model.rotating_inertia_factor * model.mass_kg * s.accel_mps2;
    if (!fit_a) fixed += model.a_n;
    if (!fit_b) fixed += model.b_n_per_mps * v;
    if (!fit_c) fixed += model.c_n_per_mps2 * v * v;
    const double factor = coastdown ? 1.0 : v;
    d.y.push_back(coastdown ? -fixed : s.power_w - v * fixed);
    for (std::size_t j = 0; j < names.size(); ++j) d.columns[j].push_back(factor * unit_force(names[j], s, model));
    speeds.insert(std::llround(v * 1e6));
  }
  return d;
}

/// Throws when the design cannot be fitted: not a coast-down, too few intervals, or unidentifiable groups.
void check_road_load_design(const LinearDesign& d, const std::vector<RoadLoadSample>& samples,
                            const std::vector<std::string>& names, bool coastdown, double min_speed_mps,
                            std::size_t distinct_speeds) {
  const std::size_t n = d.y.size();
  if (coastdown) {
    // Why: a drive cycle fitted as a coast-down gives numbers, all wrong; a coast-down only slows.
    std::size_t speeding_up = 0;
    for (const auto& s : samples)
      if (s.speed_mps > min_speed_mps && s.accel_mps2 > 0) ++speeding_up;
    if (n > 0 && speeding_up * 10 > n)
      throw CalibrationError("not a coast-down: " + std::to_string(speeding_up) + " of " + std::to_string(n) +
                             " intervals accelerate (a coast-down has no tractive force, so it only slows down)");
  }
  if (n <= names.size())
    throw CalibrationError("only " + std::to_string(n) + " usable intervals (speed > " + format_number(min_speed_mps) +
                           " m/s) for " + std::to_string(names.size()) +
                           " parameters: the fit needs more than one interval per parameter");
  const auto groups = unidentifiable(d);
  if (!groups.empty()) {
    std::vector<std::string> msgs;
    for (const auto& g : groups) msgs.push_back(describe_group(g, names, d, distinct_speeds));
    throw CalibrationError(joined(msgs, "; "));
  }
}

/// The report of a road-load fit: residuals before and after, fitted parameters and their notes.
FitReport road_load_report(const LinearDesign& d, const LinearFit& fit, const RoadLoadValues& model,
                           const std::vector<std::string>& names, bool coastdown) {
  const std::size_t n = d.y.size();
  FitReport r;
  r.method = coastdown ? "coastdown" : "wheel_power";
  r.samples = n;
  r.dof = fit.dof;
  r.residual_unit = coastdown ? "N" : "kW";
  const double unit = coastdown ? 1.0 : 1e-3;
  double rss_before = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double e = d.y[i];
    for (std::size_t j = 0; j < names.size(); ++j) e -= d.columns[j][i] * before_value(names[j], model);
    rss_before += e * e;
  }
  r.rms_before = std::sqrt(rss_before / static_cast<double>(n)) * unit;
  r.rms_after = std::sqrt(fit.rss / static_cast<double>(n)) * unit;
  bool any_load = false, all_load_at_zero = true;
  for (std::size_t j = 0; j < names.size(); ++j) {
    FittedParameter p;
    p.name = names[j];
    for (const auto& k : road_load_parameters())
      if (k.first == p.name) p.unit = k.second;
    p.before = before_value(p.name, model);
    p.value = fit.x[j];
    p.standard_error = fit.standard_error[j];
    p.lower = d.lower[j];
    p.upper = std::numeric_limits<double>::infinity();
    p.at_bound = fit.at_bound[j];
    if (p.name != "rotating_inertia_factor") {
      any_load = true;
      all_load_at_zero = all_load_at_zero && p.at_bound;
    }
    if (p.at_bound)
      r.notes.push_back(p.name + " is at its bound " + format_number(p.lower) + ": the unbounded fit wants it lower" +
                        (p.name == "b_n_per_mps" ? " (EPA targets sometimes carry B < 0, a curve-fit artefact)" : "") +
                        "; no standard error is given for it");
    else if (!(p.standard_error < std::fabs(p.value)))
      r.notes.push_back(p.name + " is poorly identified: its standard error is as large as its value");
    r.params.push_back(p);
  }
  if (any_load && all_load_at_zero)
    throw CalibrationError(
        "no physical road load fits this log: every fitted coefficient (" + joined(names) +
        ") ends at its bound 0, i.e. the log asks for a negative resistance (is the power's sign reversed, "
        "or the mass far too high?)");
  return r;
}

}  // namespace

FitReport fit_road_load(const std::vector<RoadLoadSample>& samples, const RoadLoadValues& model,
                        const std::vector<std::string>& names, bool coastdown, double min_speed_mps) {
  check_road_load_names(names, model, coastdown);
  std::set<long long> speeds;
  const LinearDesign d = road_load_design(samples, model, names, coastdown, min_speed_mps, speeds);
  check_road_load_design(d, samples, names, coastdown, min_speed_mps, speeds.size());
  const LinearFit fit = bounded_least_squares(d);
  return road_load_report(d, fit, model, names, coastdown);
}

}  // namespace hevsim::kernel
