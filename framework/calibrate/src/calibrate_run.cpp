// calibrate(): loads the model scenario and the log scenario, runs the fit of calibrate.cpp (road
// load) or the efficiency-scale fit (motor), writes the fitted values into the resolved model,
// validates it again through the plugin specs and computes the before / after Table 2 metrics.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <hevsim/table.hpp>
#include <limits>
#include <memory>

#include "calibrate/calibrate.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/session.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {
namespace {

struct Loaded {
  Value resolved;
  Plant plant;
  CycleTrace trace;
  Demand demand;
  double dt = 1;
};

Loaded build(const Value& resolved, Session& session) {
  Loaded l;
  l.resolved = resolved;
  l.plant = session.build(resolved);
  l.dt = l.plant.sim.time_step_s;
  l.trace = resample(l.plant.cycle()->trace(), l.dt);
  l.demand = l.plant.vehicle()->demand(l.trace, l.dt);
  return l;
}

Loaded load(const std::string& file, const std::vector<std::string>& sets, Session& session, bool allow_code) {
  ScenarioInput in;
  in.file = file;
  in.sets = sets;
  ResolveOptions o;
  o.allow_scenario_code = allow_code;
  return build(session.resolve(Session::load(in), o, file), session);
}

void set_number(Value& sec, const std::string& key, double v) {
  sec.set(key, Value::scalar(format_exact(v), sec.mark()), sec.mark());
}
double number_at(const Value& sec, const std::string& key, double fallback) {
  const Value* v = sec.find(key);
  double d = fallback;
  if (v) v->parse_double(d);
  return d;
}

/// The motor section (top level today; under `powertrain:` once scenarios move there).
Value* motor_section(Value& root) {
  if (Value* m = root.find("motor")) return m;
  if (Value* pt = root.find("powertrain")) return pt->find("motor");
  return nullptr;
}

/// Validates the calibrated scenario again; values a plugin rejects make the fit infeasible.
Value revalidate(const Value& calibrated, Session& session, bool allow_code) {
  ResolveOptions o;
  o.allow_scenario_code = allow_code;
  try {
    return session.resolve(calibrated, o, "the calibrated scenario");
  } catch (const ConfigError& e) {
    std::string msg;
    for (const auto& d : e.diagnostics()) msg += (msg.empty() ? "" : "; ") + d.path + ": " + d.message;
    throw CalibrationError("the fitted values are outside what the plugins accept: " + msg);
  }
}

void check_same_trace(const Loaded& model, const Loaded& log, const std::string& log_file) {
  const auto& a = model.trace;
  const auto& b = log.trace;
  if (model.dt != log.dt)
    throw InputError("the log scenario's time step (" + format_number(log.dt) + " s) differs from the model's (" +
                     format_number(model.dt) + " s)");
  std::size_t bad = a.size() == b.size() ? a.size() : 0;
  for (std::size_t k = 0; k < a.size() && k < b.size() && bad == a.size(); ++k)
    if (std::fabs(a.time_s[k] - b.time_s[k]) > 1e-9 || std::fabs(a.speed_mps[k] - b.speed_mps[k]) > 1e-6) bad = k;
  if (bad != a.size())
    throw InputError(log_file + ": the log scenario drives another cycle than the model (" + std::to_string(b.size()) +
                     " samples vs " + std::to_string(a.size()) + ", first difference at sample " + std::to_string(bad) +
                     "): give both the same cycle (the logged speed)");
}

std::vector<std::string> expand(const std::vector<std::string>& fit) {
  std::vector<std::string> out;
  for (const auto& f : fit) {
    if (f == "abc")
      out.insert(out.end(), {"a_n", "b_n_per_mps", "c_n_per_mps2"});
    else if (f == "physical")
      out.insert(out.end(), {"rotating_inertia_factor", "cd_a_m2", "crr"});
    else
      out.push_back(f);
  }
  return out;
}

void fit_vehicle(CalibrationResult& res, const CalibrationRequest& req, const Loaded& model, const Loaded* log,
                 const std::vector<std::string>& names) {
  if (model.plant.type(RoleId::vehicle) != "vehicle.road_load")
    throw InputError("road-load fits need a model whose vehicle is vehicle.road_load (got " +
                     model.plant.type(RoleId::vehicle) + ")");
  const Json vs = model.plant.vehicle()->summary();
  auto num = [&](const char* k) {
    const Json* j = vs.find(k);
    return j ? j->number() : 0.0;
  };
  const Value& veh = *model.resolved.find("vehicle");
  RoadLoadValues m;
  m.mass_kg = num("mass_kg");
  m.rotating_inertia_factor = num("rotating_inertia_factor");
  m.air_density_kg_m3 = num("air_density_kg_m3");
  m.gravity_m_s2 = num("gravity_m_s2");
  m.a_n = num("a_n");
  m.b_n_per_mps = num("b_n_per_mps");
  m.c_n_per_mps2 = num("c_n_per_mps2");
  m.cd_a_crr_form = !veh.find("coefficients");
  m.cd_a_m2 = number_at(veh, "cd_a_m2", 0);
  m.crr = number_at(veh, "crr", 0);
  std::vector<RoadLoadSample> samples(model.demand.speed_mps.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    samples[k].speed_mps = model.demand.speed_mps[k];
    samples[k].accel_mps2 = model.demand.accel_mps2[k];
    samples[k].grade_rad = 0.5 * (model.trace.grade_rad[k] + model.trace.grade_rad[k + 1]);
    samples[k].power_w = log ? 1000.0 * log->demand.wheel_power_kw[k] : 0.0;
  }
  res.fit = fit_road_load(samples, m, names, req.coastdown, req.min_speed_mps);
  Value& out = *res.calibrated.find("vehicle");
  auto fitted = [&](const std::string& n, double held) {
    for (const auto& p : res.fit.params)
      if (p.name == n) return p.value;
    return held;
  };
  auto named = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  const bool abc = named("a_n") || named("b_n_per_mps") || named("c_n_per_mps2");
  const bool phys = named("cd_a_m2") || named("crr");
  if (abc) {
    out.erase("cd_a_m2");
    out.erase("crr");
    Value c = Value::map(out.mark());
    c.set("units", Value::scalar("si", out.mark(), true), out.mark());
    set_number(c, "a_n", fitted("a_n", m.a_n));
    set_number(c, "b_n_per_mps", fitted("b_n_per_mps", m.b_n_per_mps));
    set_number(c, "c_n_per_mps2", fitted("c_n_per_mps2", m.c_n_per_mps2));
    out.set("coefficients", c, out.mark());
  } else if (phys) {
    out.erase("coefficients");
    set_number(out, "cd_a_m2",
               fitted("cd_a_m2", m.cd_a_crr_form ? m.cd_a_m2 : 2.0 * m.c_n_per_mps2 / m.air_density_kg_m3));
    set_number(out, "crr", fitted("crr", m.cd_a_crr_form ? m.crr : m.a_n / (m.mass_kg * m.gravity_m_s2)));
  }
  for (const auto& p : res.fit.params)
    if (p.name == "rotating_inertia_factor") set_number(out, p.name, p.value);
}

/// The calibrated scenario's motor section, once the model is checked to have a map.csv motor map it can scale.
Value* scalable_motor_section(Value& calibrated, const Loaded& model) {
  Value* motor = motor_section(calibrated);
  if (!model.plant.powertrain() || !motor)
    throw InputError("motor_efficiency_scale needs a model scenario with a powertrain that has a motor section");
  if (model.demand.at != LoadPoint::wheel)
    throw InputError("motor_efficiency_scale needs a model vehicle that gives wheel power");
  Value* map = motor->find("efficiency_map");
  if (!map || !map->find("type") || map->find("type")->text() != "map.csv" || !map->find("file"))
    throw InputError("motor_efficiency_scale scales the motor's efficiency_map, which must be a map.csv section");
  return motor;
}

/// Traction electrical power (kW) of the calibrated powertrain with its motor map scaled by s, at the
/// intervals `used` (every interval when `all`).
std::vector<double> traction_kw(const Value& calibrated, Session& session, const Loaded& model, double s,
                                const std::vector<std::size_t>& used, bool all) {
  // The powertrain with its motor map scaled by s, built through the real specs; its traction
  // electrical power per interval is its planning evaluation under its default control (for series
  // and battery-electric powertrains: no on-board generation), accessories left out.
  Value tree = calibrated;
  tree.erase("strategy");
  tree.erase("obd");
  tree.erase("reports");
  Value* mot = motor_section(tree);
  set_number(*mot->find("efficiency_map"), "value_scale", s);
  Plant p = session.build(tree);
  Powertrain& pt = *p.powertrain();
  PowertrainRun run;
  run.dt_s = model.dt;
  run.trace = &model.trace;
  run.demand = &model.demand;
  run.accessory_kw = 0;
  pt.begin(run);
  pt.reset();
  const Control c = pt.default_control();
  pt.plan_controls({c});
  std::vector<double> e;
  const std::size_t count = all ? model.demand.wheel_power_kw.size() : used.size();
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t k = all ? i : used[i];
    Flows f;
    pt.evaluate(k, 0, c, f);
    e.push_back(f.battery_kw);
  }
  return e;
}

/// Fills the motor fit's report: residuals, the fitted scale and the notes on bound and data used.
void motor_report(FitReport& r, const ScalarFit& f, const std::string& method, std::size_t used, double rms_before,
                  double s_before, double s_max, double acc) {
  r.method = method;
  r.samples = used;
  r.dof = used - 1;
  r.residual_unit = "kW";
  r.rms_before = rms_before;
  r.rms_after = std::sqrt(f.rss / static_cast<double>(used));
  FittedParameter p;
  p.name = "motor_efficiency_scale";
  p.before = s_before;
  p.value = f.value;
  p.standard_error = f.standard_error;
  p.lower = 1e-6;
  p.upper = s_max;
  p.at_bound = f.at_bound;
  r.params.push_back(p);
  if (f.at_bound)
    r.notes.push_back("motor_efficiency_scale is at its bound " + format_number(f.value) +
                      (f.value >= s_max ? " (the map's best point reaches efficiency 1)" : "") +
                      "; no standard error is given for it");
  r.notes.push_back(
      "fitted on the motoring intervals (wheel power > 0): braking depends on brake blending the model does not know");
  if (acc > 0)
    r.notes.push_back("the bus log includes accessories: the model's accessory_load_kw (" + format_number(acc) +
                      " kW) was subtracted");
}

void fit_motor(CalibrationResult& res, const CalibrationRequest& req, const Loaded& model, const Loaded& log,
               Session& session) {
  Value* motor = scalable_motor_section(res.calibrated, model);
  const Value* map = motor->find("efficiency_map");
  const Grid2D grid = read_grid_csv(map->find("file")->text(), map->mark(), "motor.efficiency_map.file");
  const double top = *std::max_element(grid.values.begin(), grid.values.end());
  const double s_before = number_at(*map, "value_scale", 1.0), s_max = 1.0 / top;
  const double acc = log.demand.at == LoadPoint::bus ? model.plant.sim.accessory_load_kw : 0.0;
  const std::size_t n = model.demand.wheel_power_kw.size();
  std::vector<std::size_t> used;
  std::vector<double> y;
  for (std::size_t k = 0; k < n; ++k)
    // Why motoring only: while braking, the logged power depends on the vehicle's brake blending and
    // the battery's acceptance, which the model does not know.
    if (model.demand.speed_mps[k] > req.min_speed_mps && model.demand.wheel_power_kw[k] > 0.0) {
      used.push_back(k);
      y.push_back(log.demand.power_kw[k] - acc);
    }
  auto elec = [&](double s, bool all) { return traction_kw(res.calibrated, session, model, s, used, all); };
  if (used.size() < 2)
    throw CalibrationError("only " + std::to_string(used.size()) + " intervals with the motor turning: too few to fit");
  const ScalarFit f = fit_scalar([&](double s) { return elec(s, false); }, y, s_before, 1e-6, s_max);
  auto rms = [&](double s) {
    const auto e = elec(s, false);
    double ss = 0;
    for (std::size_t i = 0; i < e.size(); ++i) ss += (y[i] - e[i]) * (y[i] - e[i]);
    return std::sqrt(ss / static_cast<double>(e.size()));
  };
  motor_report(res.fit, f, log.demand.at == LoadPoint::bus ? "bus" : "motor_electrical", used.size(), rms(s_before),
               s_before, s_max, acc);
  set_number(*motor->find("efficiency_map"), "value_scale", f.value);
  res.section_key = "motor";
  res.table_quantity = "motor electrical power";
  auto as_wheel = [&](std::vector<double> kw) {
    Demand d;
    d.wheel_power_kw = std::move(kw);
    return d;
  };
  std::vector<double> meas(n);
  for (std::size_t k = 0; k < n; ++k) meas[k] = log.demand.power_kw[k] - acc;
  res.before = to_json(cycle_analysis(model.trace, as_wheel(elec(s_before, true)), model.dt));
  res.after = to_json(cycle_analysis(model.trace, as_wheel(elec(f.value, true)), model.dt));
  res.measured = to_json(cycle_analysis(model.trace, as_wheel(meas), model.dt));
}

}  // namespace

CalibrationResult calibrate(const CalibrationRequest& req, Session& session) {
  CalibrationResult res;
  res.model_file = req.model_file;
  res.log_file = req.log_file;
  if (req.coastdown && !req.log_file.empty())
    throw InputError("--coastdown takes the speed trace from the model's cycle: give no log scenario");
  if (!req.coastdown && req.log_file.empty())
    throw InputError("calibrate needs a log scenario (vehicle.measured), or --coastdown");
  const Loaded model = load(req.model_file, req.sets, session, req.allow_scenario_code);
  std::unique_ptr<Loaded> log;
  if (!req.log_file.empty()) {
    log = std::make_unique<Loaded>(load(req.log_file, {}, session, req.allow_scenario_code));
    if (log->plant.type(RoleId::vehicle) != "vehicle.measured")
      throw InputError(req.log_file + ": the log scenario's vehicle must be vehicle.measured (got " +
                       log->plant.type(RoleId::vehicle) + ")");
    check_same_trace(model, *log, req.log_file);
  }
  const bool wheel_log = !log || log->demand.at == LoadPoint::wheel;
  std::vector<std::string> names = expand(req.fit);
  if (names.empty()) names = wheel_log ? expand({"abc"}) : std::vector<std::string>{"motor_efficiency_scale"};
  const bool motor_fit = std::find(names.begin(), names.end(), "motor_efficiency_scale") != names.end();
  if (motor_fit && names.size() > 1)
    throw InputError("motor_efficiency_scale is fitted alone (from a motor electrical or bus log)");
  if (motor_fit && wheel_log)
    throw InputError("motor_efficiency_scale needs a motor_electrical or bus log (vehicle.measured load_point)");
  if (!motor_fit && !wheel_log)
    throw InputError("road-load fits need a wheel-power log (load_point: wheel) or --coastdown; a " +
                     std::string(log->demand.at == LoadPoint::bus ? "bus" : "motor_electrical") +
                     " log fits motor_efficiency_scale");
  res.calibrated = model.resolved;
  if (motor_fit) {
    fit_motor(res, req, model, *log, session);
    revalidate(res.calibrated, session, req.allow_scenario_code);
    add_fit_warnings(res);
    return res;
  }
  fit_vehicle(res, req, model, log.get(), names);
  res.section_key = "vehicle";
  res.table_quantity = "wheel power";
  res.calibrated = revalidate(res.calibrated, session, req.allow_scenario_code);
  Loaded after;
  try {
    after = build(res.calibrated, session);
  } catch (const ConfigError& e) {
    std::string msg;
    for (const auto& d : e.diagnostics()) msg += (msg.empty() ? "" : "; ") + d.path + ": " + d.message;
    throw CalibrationError("the calibrated scenario does not build: " + msg);
  }
  res.vehicle_after = after.plant.vehicle()->summary();
  res.before = to_json(cycle_analysis(model.trace, model.demand, model.dt));
  res.after = to_json(cycle_analysis(after.trace, after.demand, after.dt));
  if (log) res.measured = to_json(cycle_analysis(log->trace, log->demand, log->dt));
  add_fit_warnings(res);
  return res;
}

}  // namespace hevsim::kernel
