// calibrate_fuel(): the fuel fit from request to result (fuel_fit.cpp holds its pieces). Before
// fitting, every test is prepared and every key is checked (a number in the resolved model, its
// bounds accepted by the plugin); after it, the result is checked for what would otherwise be a
// silent wrong answer (warnings, fuel.hpp): a log at an implausible level against the model, a
// key at its bound, a fit that barely lowered the residual, keys the logs cannot tell apart.
#include <algorithm>
#include <cmath>
#include <limits>

#include "calibrate/calibrate.hpp"
#include "calibrate/fuel.hpp"
#include "fuel_internal.hpp"
#include "kernel/plant.hpp"
#include "kernel/scenario.hpp"

namespace hevsim::kernel {
namespace {

using fuel_detail::TestModel;

/// A log whose fuel is more than this factor above or below the model's is implausible (a unit or
/// column mistake is far beyond it; a model that far off needs looking at before a fit).
constexpr double kLevelFactor = 2.0;
/// A fit that lowers the residual RMS by less than this share "barely helped".
constexpr double kBarelyLowered = 0.10;
/// Parameters whose estimates correlate beyond this are not separately determined.
constexpr double kCorrelated = 0.95;
/// A key within this share of its range from a bound is at the bound.
constexpr double kAtBound = 1e-4;

std::string pct(double share) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * share);
  return b;
}

std::vector<FuelFitKey> chosen_keys(const FuelCalibrationRequest& req) {
  if (req.fit_keys.empty()) return req.set.fit;
  std::vector<FuelFitKey> out;
  for (const auto& k : req.fit_keys) {
    const std::size_t eq = k.find('='), colon = k.find(':', eq);
    if (eq != std::string::npos) {  // key=min:max: a key of its own with its bounds
      FuelFitKey f{k.substr(0, eq), 0, 0};
      std::size_t a = 0, b = 0;
      try {
        if (colon == std::string::npos) throw std::invalid_argument("");
        f.lower = std::stod(k.substr(eq + 1, colon - eq - 1), &a);
        f.upper = std::stod(k.substr(colon + 1), &b);
      } catch (const std::exception&) {
        a = b = std::string::npos;
      }
      if (a != colon - eq - 1 || b != k.size() - colon - 1 || !(f.lower < f.upper))
        throw InputError("--fit " + k + ": expected key=min:max with min < max");
      out.push_back(f);
      continue;
    }
    auto it = std::find_if(req.set.fit.begin(), req.set.fit.end(), [&](const FuelFitKey& f) { return f.key == k; });
    if (it == req.set.fit.end()) {
      std::string known;
      for (const auto& f : req.set.fit) known += (known.empty() ? "" : ", ") + f.key;
      throw InputError("--fit " + k + ": not a key of the calibration set's fit list (known: " + known + ")");
    }
    out.push_back(*it);
  }
  return out;
}

/// The set with --hold-out applied: named tests or segments are validation, all others calibration.
FuelCalibrationSet with_hold_out(const FuelCalibrationRequest& req) {
  FuelCalibrationSet s = req.set;
  if (req.hold_out.empty()) return s;
  for (const auto& name : req.hold_out) {
    bool found = false;
    for (const auto& t : s.tests)
      for (const auto& g : t.segments) found = found || t.name == name || g.name == name;
    if (!found) throw InputError("--hold-out " + name + ": no test or segment of that name");
  }
  auto held = [&](const std::string& n) {
    return std::find(req.hold_out.begin(), req.hold_out.end(), n) != req.hold_out.end();
  };
  for (auto& t : s.tests)
    for (auto& g : t.segments) g.validation = held(t.name) || held(g.name);
  return s;
}

/// Each key a number of every test's resolved model with one value; the bounds accepted by its plugin.
std::vector<double> check_keys(const std::vector<FuelFitKey>& keys, std::vector<TestModel>& tests, Session& session,
                               bool allow) {
  std::vector<double> x0;
  for (const auto& k : keys) {
    const Value* v = fuel_detail::number_at(tests.front().resolved, k.key);
    if (!v)
      throw InputError("fit key " + k.key +
                       ": not a number of the resolved model (is the section there, e.g. `thermal:`?)");
    double d = 0;
    v->parse_double(d);
    for (auto& t : tests) {
      double e = std::nan("");
      if (const Value* w = fuel_detail::number_at(t.resolved, k.key)) w->parse_double(e);
      if (e != d)
        throw InputError("fit key " + k.key + ": test '" + t.test->name + "' sets it to another value (" +
                         format_number(e) + "); a fitted key is one value for every test");
    }
    for (double bound : {k.lower, k.upper}) {
      Value tree = tests.front().resolved;
      fuel_detail::set_number(tree, k.key, bound);
      ResolveOptions ro;
      ro.allow_scenario_code = allow;
      try {
        session.resolve(tree, ro, "fit key " + k.key);
      } catch (const ConfigError& e) {
        throw InputError("fit key " + k.key + ": the bound " + format_number(bound) +
                         " is outside what the plugin accepts: " + e.diagnostics().front().message);
      }
    }
    x0.push_back(d);
  }
  return x0;
}

/// Points of the coarse pass: 3 levels per key up to 4 keys (81 points), else the centre and two
/// points on each axis.
std::size_t grid_points(std::size_t n) {
  std::size_t g = 1;
  for (std::size_t j = 0; j < n; ++j) g *= 3;
  return n <= 4 ? g : 2 * n + 1;
}

/// Where the local fits start: the model's own values and the two best points of a coarse grid over
/// the scaled keys (levels 1/6, 1/2 and 5/6 of each range). Why several: a key can sit where the
/// fuel does not depend on it (an idle-fuel floor below what the engine burns anyway), and a local
/// optimiser started there never leaves.
std::vector<std::vector<double>> starts(const std::function<double(const std::vector<double>&)>& f,
                                        const std::vector<double>& u0) {
  const std::size_t n = u0.size();
  const double levels[3] = {1.0 / 6.0, 0.5, 5.0 / 6.0};
  std::vector<std::vector<double>> points;
  if (n <= 4) {
    for (std::size_t i = 0; i < grid_points(n); ++i) {
      std::vector<double> u(n);
      for (std::size_t j = 0, c = i; j < n; ++j, c /= 3) u[j] = levels[c % 3];
      points.push_back(u);
    }
  } else {
    points.push_back(std::vector<double>(n, 0.5));
    for (std::size_t j = 0; j < n; ++j)
      for (double l : {levels[0], levels[2]}) {
        std::vector<double> u(n, 0.5);
        u[j] = l;
        points.push_back(u);
      }
  }
  std::vector<std::pair<double, std::size_t>> scored;
  for (std::size_t i = 0; i < points.size(); ++i) scored.push_back({f(points[i]), i});
  std::sort(scored.begin(), scored.end());
  std::vector<std::vector<double>> out{u0};
  for (std::size_t i = 0; i < scored.size() && out.size() < 3; ++i) out.push_back(points[scored[i].second]);
  return out;
}

/// The lowest of the local fits from each start.
std::vector<double> best_fit(const std::function<double(const std::vector<double>&)>& f,
                             const std::vector<std::vector<double>>& from, int max_evaluations, std::string& algorithm,
                             bool& exhausted, std::size_t& evaluations) {
  std::vector<double> best;
  double fbest = std::numeric_limits<double>::infinity();
  for (const auto& u0 : from) {
    const std::size_t before = evaluations;
    const std::vector<double> u = fuel_detail::minimise(f, u0, max_evaluations, algorithm);
    exhausted = exhausted || evaluations - before >= static_cast<std::size_t>(max_evaluations);
    const double v = f(u);
    if (v < fbest) {
      fbest = v;
      best = u;
    }
  }
  return best;
}

struct Runs {
  std::vector<std::vector<double>> kw;  // per test
  std::vector<double> residuals;
  std::vector<std::string> warnings;  // the runs' own, "test 'name': ..." (when asked for)
};

Runs run_all(const std::vector<TestModel>& tests, const std::vector<FuelFitKey>& keys, const std::vector<double>& x,
             const std::string& objective, Session& session, bool with_warnings = false) {
  Runs r;
  for (const auto& t : tests) {
    std::vector<std::string> w;
    r.kw.push_back(fuel_detail::run_fuel(t, keys, x, session, with_warnings ? &w : nullptr));
    for (const auto& m : w) r.warnings.push_back("test '" + t.test->name + "': " + m);
    fuel_detail::append_residuals(t, r.kw.back(), objective, r.residuals);
  }
  return r;
}

double rms(const std::vector<double>& r, std::size_t segments) {
  double s = 0;
  for (double v : r) s += v * v;
  return std::sqrt(s / static_cast<double>(std::max<std::size_t>(1, segments)));
}

void add_segments(FuelCalibrationResult& res, const std::vector<TestModel>& tests, const Runs& before,
                  const Runs& after) {
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const TestModel& p = tests[i];
    FuelTrace tr;
    tr.test = p.test->name;
    tr.time_s.assign(p.time_s.begin(), p.time_s.end() - 1);
    tr.measured_kw = p.measured_kw;
    tr.before_kw = before.kw[i];
    tr.after_kw = after.kw[i];
    res.traces.push_back(tr);
    for (const auto& s : p.segs) {
      FuelSegmentResult g;
      g.test = p.test->name;
      g.name = s.name;
      g.validation = s.validation;
      g.from_s = p.time_s[s.k.front()];
      g.to_s = p.time_s[s.k.back() + 1];
      g.intervals = s.k.size();
      g.lhv_mj_per_kg = p.lhv;
      g.measured_kwh = s.energy_kj / 3600.0;
      g.before_kwh = fuel_detail::segment_kj(p, s, before.kw[i]) / 3600.0;
      g.after_kwh = fuel_detail::segment_kj(p, s, after.kw[i]) / 3600.0;
      res.segments.push_back(g);
    }
  }
}

/// Jacobian of the residuals in the scaled keys at u (central differences, one-sided at a bound).
std::vector<std::vector<double>> jacobian(const std::function<std::vector<double>(const std::vector<double>&)>& r,
                                          const std::vector<double>& u) {
  std::vector<std::vector<double>> cols;
  const double h = 1e-3;
  for (std::size_t j = 0; j < u.size(); ++j) {
    std::vector<double> a = u, b = u;
    a[j] = std::max(0.0, u[j] - h);
    b[j] = std::min(1.0, u[j] + h);
    const auto ra = r(a), rb = r(b);
    std::vector<double> c(ra.size());
    for (std::size_t i = 0; i < ra.size(); ++i) c[i] = (rb[i] - ra[i]) / (b[j] - a[j]);
    cols.push_back(c);
  }
  return cols;
}

void add_warnings(FuelCalibrationResult& res, const std::vector<std::vector<double>>& jac, bool exhausted) {
  for (const auto& g : res.segments) {
    const double ratio = g.before_kwh > 0 ? g.measured_kwh / g.before_kwh : std::numeric_limits<double>::infinity();
    if (ratio > kLevelFactor || ratio < 1.0 / kLevelFactor)
      res.warnings.push_back("segment '" + g.name + "' of test '" + g.test + "': the log's fuel is " + pct(ratio) +
                             " of the model's (" + format_number(g.measured_kwh) + " against " +
                             format_number(g.before_kwh) +
                             " kWh): implausible for one car; check fuel_unit (cm3_per_s with the density, g_per_s "
                             "or kw), the column and the density before trusting the fit");
  }
  for (const auto& p : res.params)
    if (p.at_bound)
      res.warnings.push_back(p.key + " ended at its bound " + format_number(p.value) +
                             ": the logs ask for a value beyond [" + format_number(p.lower) + ", " +
                             format_number(p.upper) + "]; the model misses something the key is standing in for");
  if (res.rms_before > 0 && res.rms_after > (1.0 - kBarelyLowered) * res.rms_before)
    res.warnings.push_back("the fit lowered the residual RMS by only " + pct(1.0 - res.rms_after / res.rms_before) +
                           " (" + format_number(res.rms_before) + " -> " + format_number(res.rms_after) +
                           "): the fitted keys explain little of the difference to the logs");
  for (std::size_t j = 0; j < jac.size(); ++j) {
    double n = 0;
    for (double v : jac[j]) n += v * v;
    if (!(n > 0))
      res.warnings.push_back(res.params[j].key +
                             " does not change the fuel of the calibration logs at its fitted value " +
                             format_number(res.params[j].value) +
                             ": they cannot determine it there (a floor or switch the model does not reach)");
  }
  for (std::size_t a = 0; a < jac.size(); ++a)
    for (std::size_t b = a + 1; b < jac.size(); ++b)
      if (std::fabs(res.correlation[a][b]) > kCorrelated)
        res.warnings.push_back(res.params[a].key + " and " + res.params[b].key +
                               " are not separately determined by these logs (correlation " +
                               format_number(std::round(res.correlation[a][b] * 1000) / 1000) +
                               "): other pairs of values fit about as well");
  if (exhausted)
    res.warnings.push_back("a local fit stopped at max_evaluations before converging: raise it in the set file");
}

/// The fit's start in the scaled keys (0..1 over each key's bounds), the model's values clamped into
/// the bounds with a note for each that had to move.
std::vector<double> scaled_start(const std::vector<FuelFitKey>& keys, const std::vector<double>& x0,
                                 std::vector<std::string>& notes) {
  std::vector<double> u0;
  for (std::size_t j = 0; j < keys.size(); ++j) {
    const double c = std::clamp(x0[j], keys[j].lower, keys[j].upper);
    if (c != x0[j])
      notes.push_back(keys[j].key + ": the model's " + format_number(x0[j]) +
                      " lies outside the bounds; the fit "
                      "starts from " +
                      format_number(c));
    u0.push_back((c - keys[j].lower) / (keys[j].upper - keys[j].lower));
  }
  return u0;
}

/// The calibrated model: the model scenario itself (its own cycle) with the fitted values, validated again.
Value calibrated_model(const Value& root, const std::string& model_file, const std::vector<FuelFitKey>& keys,
                       const std::vector<double>& x, Session& session, bool allow_code) {
  ResolveOptions ro;
  ro.allow_scenario_code = allow_code;
  Value calibrated = session.resolve(root, ro, model_file);
  for (std::size_t j = 0; j < keys.size(); ++j) fuel_detail::set_number(calibrated, keys[j].key, x[j]);
  try {
    session.resolve(calibrated, ro, model_file);
  } catch (const ConfigError& e) {
    throw CalibrationError("the fitted values are outside what the plugins accept: " + e.diagnostics().front().message);
  }
  return calibrated;
}

}  // namespace

FuelCalibrationResult calibrate_fuel(const FuelCalibrationRequest& req, Session& session) {
  FuelCalibrationResult res;
  const FuelCalibrationSet set = with_hold_out(req);
  const std::vector<FuelFitKey> keys = chosen_keys(req);
  if (keys.empty()) throw CalibrationError("nothing to fit: the calibration set lists no fit keys");
  res.set_file = set.file;
  res.model_file = set.model;
  res.objective = set.objective;
  ScenarioInput in;
  in.file = set.model;
  in.sets = req.model_sets;
  const Value root = Session::load(in);
  std::vector<TestModel> tests;
  for (const auto& t : set.tests) tests.push_back(fuel_detail::prepare(t, root, set, session, req.allow_scenario_code));
  std::size_t cal_segments = 0;
  for (const auto& t : tests)
    for (const auto& s : t.segs) cal_segments += s.validation ? 0 : 1;
  if (cal_segments == 0) throw CalibrationError("no calibration segment: every test is held out for validation");
  const std::vector<double> x0 = check_keys(keys, tests, session, req.allow_scenario_code);
  const std::vector<double> u0 = scaled_start(keys, x0, res.notes);
  auto x_of = [&](const std::vector<double>& u) {
    std::vector<double> x(u.size());
    for (std::size_t j = 0; j < u.size(); ++j)
      x[j] = keys[j].lower + std::clamp(u[j], 0.0, 1.0) * (keys[j].upper - keys[j].lower);
    return x;
  };
  const Runs before = run_all(tests, keys, x0, set.objective, session);
  std::size_t evaluations = 0;
  auto residuals = [&](const std::vector<double>& u) {
    ++evaluations;
    return run_all(tests, keys, x_of(u), set.objective, session).residuals;
  };
  auto sum_sq = [&](const std::vector<double>& u) {
    double s = 0;
    for (double v : residuals(u)) s += v * v;
    return s;
  };
  bool exhausted = false;
  const std::vector<double> u =
      best_fit(sum_sq, starts(sum_sq, u0), set.max_evaluations, res.algorithm, exhausted, evaluations);
  res.algorithm = res.algorithm + " from the model's values and the best 2 of a " +
                  std::to_string(grid_points(keys.size())) + "-point grid";
  res.evaluations = evaluations;
  const std::vector<double> x = x_of(u);
  const Runs after = run_all(tests, keys, x, set.objective, session, true);
  res.residuals = after.residuals.size();
  res.rms_before = rms(before.residuals, cal_segments);
  res.rms_after = rms(after.residuals, cal_segments);
  for (std::size_t j = 0; j < keys.size(); ++j) {
    const double range = keys[j].upper - keys[j].lower;
    res.params.push_back({keys[j].key, x0[j], x[j], keys[j].lower, keys[j].upper,
                          x[j] - keys[j].lower <= kAtBound * range || keys[j].upper - x[j] <= kAtBound * range});
  }
  // Why per interval whatever the objective: cumulative residuals are integrals, so any two keys
  // that add fuel look collinear in them; per interval, keys acting in different intervals (idle
  // and driving) are told apart, as the log itself tells them apart.
  const auto jac = jacobian(
      [&](const std::vector<double>& v) { return run_all(tests, keys, x_of(v), "per_interval", session).residuals; },
      u);
  res.correlation = parameter_correlation(jac);
  add_segments(res, tests, before, after);
  add_warnings(res, jac, exhausted);
  // Why: what makes a run implausible (the car missing the trace) makes the fit absorb it silently.
  for (const auto& w : after.warnings) res.warnings.push_back(w + " (the fitted model)");
  res.calibrated = calibrated_model(root, set.model, keys, x, session, req.allow_scenario_code);
  return res;
}

}  // namespace hevsim::kernel
