// `hevsim calibrate --fuel`: fits numeric keys of a model scenario to measured fuel-flow logs.
//
// Each test runs the model on the log's own speed (cycle.csv of its time and speed columns) with
// the test's overrides; the log's fuel column becomes fuel power per interval k of the model,
//   P_meas,k = q_k rho LHV (cm3_per_s),  q_k LHV (g_per_s),  q_k (kw)
// (q_k the interval's mean flow, sample_meaning interval_mean, or the mean of its two ends, instant;
// LHV the model engine's unless the test gives its own). For a segment s of N_s intervals with the
// measured fuel E_s = sum P_meas,k dt, the residuals (objective) are
//   cumulative    r_k = (sum_{j<=k} P_mod,j dt - sum_{j<=k} P_meas,j dt) / E_s / sqrt(N_s)
//   per_interval  r_k = (P_mod,k - P_meas,k) / (E_s / T_s) / sqrt(N_s)
//   total         r_s = (E_mod,s - E_s) / E_s
// so each segment weighs the same whatever its length, and the reported RMS is a share of fuel.
// The fit minimises sum r^2 over the calibration segments within the keys' bounds: NLopt's BOBYQA
// (COBYLA for one key) on the keys scaled to [0, 1], derivative-free (the model is piecewise smooth).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <hevsim/table.hpp>
#include <nlopt.hpp>

#include "calibrate/calibrate.hpp"
#include "calibrate/fuel.hpp"
#include "fuel_internal.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"

namespace hevsim::kernel {
namespace fuel_detail {

Value* number_at(Value& root, const std::string& key) {
  Value* cur = &root;
  for (const auto& part : split_key_path(key)) {
    if (!cur->is_map()) return nullptr;
    cur = cur->find(part);
    if (!cur) return nullptr;
  }
  double d = 0;
  return cur->is_scalar() && cur->parse_double(d) ? cur : nullptr;
}

void set_number(Value& root, const std::string& key, double v) {
  Value* at = number_at(root, key);
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  *at = Value::scalar(b, at->mark());
}

namespace {

/// The test's log as the model's cycle: its own time and speed columns.
Value cycle_for(const FuelTest& t, const Mark& m) {
  Value c = Value::map(m);
  c.set("type", Value::scalar("cycle.csv", m), m);
  c.set("file", Value::scalar(t.log, m, true), m);
  c.set("time_column", Value::scalar(t.time_column, m, true), m);
  c.set("speed_column", Value::scalar(t.speed_column, m, true), m);
  c.set("speed_unit", Value::scalar(t.speed_unit, m, true), m);
  return c;
}

/// The log's fuel as power (kW, LHV) per interval of `time_s` (the model's samples).
std::vector<double> measured_kw(const FuelTest& t, const std::vector<double>& time_s, double lhv) {
  const CsvTable tab = read_csv_table(t.log, Mark{t.log, 0, 0}, t.name + ".log");
  const int ti = tab.index(t.time_column), fi = tab.index(t.fuel_column);
  if (ti < 0 || fi < 0)
    throw ConfigError(Mark{t.log, 1, 1}, t.name + (ti < 0 ? ".time_column" : ".fuel_column"),
                      tab.no_column(ti < 0 ? t.time_column : t.fuel_column));
  const auto& tl = tab.columns[static_cast<std::size_t>(ti)];
  const auto& q = tab.columns[static_cast<std::size_t>(fi)];
  const double scale = t.fuel_unit == "kw" ? 1.0 : t.fuel_unit == "g_per_s" ? lhv : t.density_kg_per_l * lhv;
  std::vector<double> out(time_s.size() - 1);
  for (std::size_t k = 0; k + 1 < time_s.size(); ++k) {
    const double a = time_s[k], b = time_s[k + 1];
    double v = 0;
    if (t.sample_meaning == "instant") {
      v = 0.5 * (interp1(tl, q, a) + interp1(tl, q, b));
    } else {
      // The mean of the held samples over [a, b] (each row holds until the next row's time).
      std::size_t r = 0;
      double e = 0, at = a;
      for (;;) {
        while (r + 1 < tl.size() && tl[r + 1] <= at) ++r;
        if (at >= b - 1e-12) break;
        const double next = r + 1 < tl.size() ? std::min(b, tl[r + 1]) : b;
        e += q[r] * (next - at);
        at = next;
      }
      v = e / (b - a);
    }
    out[k] = v * scale;
  }
  return out;
}

}  // namespace

TestModel prepare(const FuelTest& t, const Value& model_root, const FuelCalibrationSet& set, Session& session,
                  bool allow_scenario_code) {
  TestModel p;
  p.test = &t;
  Value root = model_root;
  root.set("cycle", cycle_for(t, Mark{set.file, 1, 1}), Mark{set.file, 1, 1});
  Diagnostics diags;
  for (const auto& s : t.sets) apply_set(root, s, diags);
  diags.throw_if_any();
  ResolveOptions ro;
  ro.allow_scenario_code = allow_scenario_code;
  p.resolved = session.resolve(root, ro, set.file + ": test " + t.name);
  PrepareOptions po;
  po.threads = 1;
  po.resolve = ro;
  p.run = std::make_shared<kernel::Prepared>(session.prepare_resolved(p.resolved, set.model, po));
  p.run->name = t.name;
  const Plant& plant = p.run->plant;
  const double dt = plant.sim.time_step_s;
  const CycleTrace tr = resample(plant.cycle()->trace(), dt);
  p.time_s = tr.time_s;
  double lhv = t.lhv_mj_per_kg;
  if (!(lhv > 0) && plant.powertrain()) lhv = plant.powertrain()->fuel_lhv_mj_per_kg();
  if (!(lhv > 0) && t.fuel_unit != "kw")
    throw InputError("test '" + t.name +
                     "': the model's powertrain names no fuel heating value; give fuel_lhv_mj_per_kg");
  p.lhv = lhv;
  p.measured_kw = measured_kw(t, p.time_s, lhv);
  for (const auto& s : t.segments) {
    TestModel::Seg seg;
    seg.name = s.name;
    seg.validation = s.validation;
    for (std::size_t k = 0; k + 1 < p.time_s.size(); ++k)
      if (p.time_s[k] >= s.from_s - 1e-9 && p.time_s[k + 1] <= s.to_s + 1e-9) {
        seg.k.push_back(k);
        seg.energy_kj += p.measured_kw[k] * (p.time_s[k + 1] - p.time_s[k]);
      }
    if (seg.k.empty())
      throw InputError("segment '" + s.name + "' of test '" + t.name + "' holds no interval of the log");
    p.segs.push_back(seg);
  }
  return p;
}

std::vector<double> run_fuel(const TestModel& p, const std::vector<FuelFitKey>& keys, const std::vector<double>& x,
                             Session& session, std::vector<std::string>* warnings) {
  std::vector<std::string> sets;
  for (std::size_t j = 0; j < keys.size(); ++j) sets.push_back(keys[j].key + "=" + format_exact(x[j]));
  if (!sets.empty()) session.reconfigure(*p.run, sets);
  RunOutputs outs;
  outs.keep_series = true;
  const RunResult r = session.run(*p.run, outs);
  if (warnings)
    for (const auto& w : r.summary.warnings) warnings->push_back(w.message);
  const std::vector<double>* f = r.series.column("fuel_kw");
  if (!f) return std::vector<double>(p.measured_kw.size(), 0.0);
  return *f;
}

double segment_kj(const TestModel& p, const TestModel::Seg& s, const std::vector<double>& kw) {
  double e = 0;
  for (std::size_t k : s.k) e += kw[k] * (p.time_s[k + 1] - p.time_s[k]);
  return e;
}

void append_residuals(const TestModel& p, const std::vector<double>& model_kw, const std::string& objective,
                      std::vector<double>& r) {
  for (const auto& s : p.segs) {
    if (s.validation) continue;
    const double e = s.energy_kj;
    if (objective == "total") {
      r.push_back((segment_kj(p, s, model_kw) - e) / e);
      continue;
    }
    const double w = 1.0 / std::sqrt(static_cast<double>(s.k.size()));
    double cm = 0, cs = 0, seconds = 0;
    for (std::size_t k : s.k) seconds += p.time_s[k + 1] - p.time_s[k];
    const double mean_kw = e / seconds;
    for (std::size_t k : s.k) {
      const double dt = p.time_s[k + 1] - p.time_s[k];
      cm += model_kw[k] * dt;
      cs += p.measured_kw[k] * dt;
      r.push_back(objective == "cumulative" ? w * (cm - cs) / e : w * (model_kw[k] - p.measured_kw[k]) / mean_kw);
    }
  }
}

std::vector<double> minimise(const std::function<double(const std::vector<double>&)>& f, std::vector<double> u,
                             int max_evaluations, std::string& algorithm) {
  const unsigned n = static_cast<unsigned>(u.size());
  // Why COBYLA for one key: BOBYQA's quadratic model needs two dimensions.
  nlopt::opt opt(n >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, n);
  algorithm = n >= 2 ? "NLopt LN_BOBYQA" : "NLopt LN_COBYLA";
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_xtol_rel(1e-7);
  opt.set_ftol_rel(1e-12);
  opt.set_maxeval(max_evaluations);
  opt.set_initial_step(std::vector<double>(n, 0.05));
  std::exception_ptr failed;
  struct Ctx {
    const std::function<double(const std::vector<double>&)>* f;
    std::exception_ptr* failed;
  } ctx{&f, &failed};
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        auto* c = static_cast<Ctx*>(data);
        try {
          return (*c->f)(x);
        } catch (...) {
          // Why: an exception must not cross NLopt's C code; forced_stop ends the run cleanly.
          *c->failed = std::current_exception();
          throw nlopt::forced_stop();
        }
      },
      &ctx);
  double best = 0;
  try {
    opt.optimize(u, best);
  } catch (const nlopt::roundoff_limited&) {
    // The best point so far is kept in u: the objective cannot be lowered further at double precision.
  } catch (const nlopt::forced_stop&) {
  }
  if (failed) std::rethrow_exception(failed);
  return u;
}

}  // namespace fuel_detail
}  // namespace hevsim::kernel
