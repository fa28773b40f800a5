#include "kernel/runner.hpp"

#include "kernel/paths.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/plausibility.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hevsim::kernel {
namespace {

bool same_mark(const Mark& a, const Mark& b) { return a.file == b.file && a.line == b.line && a.col == b.col; }

/// The key path of a nested section inside its parent section ("segments[1]"), or "".
std::string child_key(const Value* parent, const Value& child) {
  if (!parent || !parent->is_map()) return "";
  for (const auto& e : parent->entries()) {
    if (e.value.is_map() && same_mark(e.value.mark(), child.mark())) return e.key;
    if (e.value.is_sequence())
      for (std::size_t i = 0; i < e.value.items().size(); ++i)
        if (same_mark(e.value.items()[i].mark(), child.mark())) return e.key + "[" + std::to_string(i) + "]";
  }
  return "";
}

/// Gives a plugin's configuration diagnostics their full key path and, where the plugin could not
/// know it, the scenario location of the key they name.
ConfigError locate(const ConfigError& e, const Value& section, const std::string& path, const std::string& role) {
  std::vector<Diagnostic> out;
  for (Diagnostic d : e.diagnostics()) {
    std::string rel = d.path;
    if (rel == path || rel.rfind(path + ".", 0) == 0) {
      rel = rel == path ? "" : rel.substr(path.size() + 1);
    } else if (rel == role || rel.rfind(role + ".", 0) == 0) {
      rel = rel == role ? "" : rel.substr(role.size() + 1);
    }
    d.path = join_path(path, rel);
    if (d.mark.file.empty() || (d.mark.line == 0 && d.mark.file[0] != '/')) {
      const std::string first = rel.substr(0, rel.find_first_of(".["));
      const Value::Entry* entry = first.empty() ? nullptr : section.find_entry(first);
      d.mark = entry ? entry->value.mark() : section.mark();
    }
    out.push_back(std::move(d));
  }
  return ConfigError(std::move(out));
}

class KernelContext final : public Context {
public:
  KernelContext(const Registry& reg, std::string name, double dt, std::string path = "", const Value* section = nullptr)
      : reg_(reg), name_(std::move(name)), dt_(dt), path_(std::move(path)), section_(section) {}
  Logger& log() override { return named_logger(name_); }
  std::string data_dir() const override { return kernel::data_dir(); }
  double time_step_s() const override { return dt_; }
  /// Creates the section of `path` (top level) or, from a plugin's constructor, a nested one.
  Owned<PluginBase> create_at(const std::string& role, const Value& section, const std::string& path) {
    const Value* t = section.find("type");
    if (!t) throw ConfigError(section.mark(), path, "missing 'type'");
    const TypeInfo* ti = reg_.find(t->text());
    if (!ti || ti->role != role)
      throw ConfigError(t->mark(), join_path(path, "type"), "unknown " + role + " type '" + t->text() + "'");
    KernelContext child(reg_, ti->type, dt_, path, &section);
    std::unique_ptr<PluginBase> made;
    try {
      made = ti->create(section, child);
    } catch (const ConfigError& e) {
      throw locate(e, section, path, role);
    } catch (const PluginError&) {
      throw;
    } catch (const std::exception& e) {
      throw PluginError("plugin '" + ti->type + "' (" + ti->library + ") failed in its constructor: " + e.what());
    } catch (...) {
      throw PluginError("plugin '" + ti->type + "' (" + ti->library + ") failed in its constructor with a non-standard exception");
    }
    if (!made) throw PluginError("plugin '" + ti->type + "' returned no object");
    return Owned<PluginBase>(made.release(), PluginDeleter{ti->library_handle});
  }
  Owned<PluginBase> create_any(const std::string& role, const Value& section) override {
    std::string key = child_key(section_, section);
    if (key.empty()) key = role;
    return create_at(role, section, join_path(path_, key));
  }

private:
  const Registry& reg_;
  std::string name_;
  double dt_;
  std::string path_;
  const Value* section_;
};

template <class Role>
void make(const Value& resolved, const char* key, const Registry& reg, double dt, Owned<Role>& out,
          std::string& type, Diagnostics& diags) {
  const Value* sec = resolved.find(key);
  if (!sec) return;
  type = sec->find("type")->text();
  try {
    KernelContext ctx(reg, "kernel", dt);
    Owned<PluginBase> p = ctx.create_at(Role::kRole, *sec, key);
    PluginDeleter del = p.get_deleter();
    out = Owned<Role>(static_cast<Role*>(p.release()), std::move(del));
  } catch (const ConfigError& e) {
    diags.merge(e);
  }
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string step_text(std::size_t k, double t) {
  return "at step " + std::to_string(k) + " (t = " + num(t) + " s)";
}

// A violation the kernel found in a plugin's output; its text already names plugin, step, value.
class OutputFault final : public RuntimeError {
public:
  using RuntimeError::RuntimeError;
};

[[noreturn, gnu::noinline, gnu::cold]] void fault(const std::string& plugin, std::size_t k, double t, const std::string& what, double value) {
  throw OutputFault("plugin '" + plugin + "' " + step_text(k, t) + ": " + what + " (got " + num(value) + ")");
}

[[noreturn, gnu::noinline, gnu::cold]] void not_finite(const std::string& plugin, std::size_t k, double t, const char* what, double v) {
  fault(plugin, k, t, std::string(what) + " is not finite", v);
}

// Why always_inline and the string built out of line: the loop calls this ~8 times a step.
[[gnu::always_inline]] inline void finite(double v, const std::string& plugin, std::size_t k, double t, const char* what) {
  if (!std::isfinite(v)) [[unlikely]] not_finite(plugin, k, t, what, v);
}

/// Index of the first NaN or infinity in x[0, n), or n (failure path only).
std::size_t first_nonfinite(const double* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return i;
  return n;
}

constexpr std::size_t kNoStep = static_cast<std::size_t>(-1);

/// "plugin 'X' at step k (t = ... s) in call" for an exception thrown inside a plugin call.
std::string call_site(const std::string* plugin, const char* call, std::size_t k, double t) {
  std::string s = "plugin '" + (plugin ? *plugin : std::string("?")) + "' ";
  if (k != kNoStep) s += step_text(k, t) + " ";
  return s + "in " + call;
}


}  // namespace

Plant build_plant(const Value& resolved, const Registry& reg) {
  Plant p;
  p.sim = simulation_spec().bind(*resolved.find("simulation"));
  Diagnostics diags;
  const double dt = p.sim.time_step_s;
  make(resolved, "cycle", reg, dt, p.cycle, p.cycle_type, diags);
  make(resolved, "vehicle", reg, dt, p.vehicle, p.vehicle_type, diags);
  make(resolved, "motor", reg, dt, p.motor, p.motor_type, diags);
  make(resolved, "genset", reg, dt, p.genset, p.genset_type, diags);
  make(resolved, "battery", reg, dt, p.battery, p.battery_type, diags);
  make(resolved, "strategy", reg, dt, p.strategy, p.strategy_type, diags);
  if (resolved.find("obd")) make(resolved, "obd", reg, dt, p.obd, p.obd_type, diags);
  if (const Value* reps = resolved.find("reports")) {
    for (std::size_t i = 0; i < reps->items().size(); ++i) {
      const Value& r = reps->items()[i];
      try {
        KernelContext ctx(reg, "kernel", dt);
        Owned<PluginBase> made = ctx.create_at("report", r, "reports[" + std::to_string(i) + "]");
        PluginDeleter del = made.get_deleter();
        p.reports.push_back(Owned<Report>(static_cast<Report*>(made.release()), std::move(del)));
        p.report_types.push_back(r.find("type")->text());
      } catch (const ConfigError& e) {
        diags.merge(e);
      }
    }
  }
  // Why `!resolved.find("motor")`: a motor section that failed to build has its own errors already.
  if (p.vehicle && p.battery && !p.motor && !resolved.find("motor") && p.vehicle->load_point() == LoadPoint::wheel)
    diags.error(resolved.mark(), "motor", "vehicle '" + p.vehicle_type + "' gives the load at the wheels, so a powertrain run needs a 'motor' section");
  if (p.obd && !p.battery) diags.error(resolved.find("obd")->mark(), "obd", "an OBD scheduler needs a powertrain (battery, gen-set)");
  diags.throw_if_any();
  if (!p.obd && p.genset) {
    if (const TypeInfo* none = reg.find("obd.none")) {
      KernelContext ctx(reg, "kernel", dt);
      Value sec = Value::map({});
      sec.set("type", Value::scalar("obd.none", {}));
      p.obd = ctx.create<ObdScheduler>(sec);
      p.obd_type = none->type;
    }
  }
  return p;
}

CycleTrace resample(const CycleTrace& in, double dt) {
  CycleTrace out;
  out.name = in.name;
  if (in.size() < 2) throw RuntimeError("cycle '" + in.name + "' has fewer than two samples");
  const double t0 = in.time_s.front(), t1 = in.time_s.back();
  const std::size_t n = checked_interval_count(t1 - t0, dt) + 1;  // limits::kRunIntervals
  out.time_s.resize(n);
  out.speed_mps.resize(n);
  out.grade_rad.resize(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * dt;
    while (j + 2 < in.size() && in.time_s[j + 1] <= t) ++j;
    const double a = in.time_s[j], b = in.time_s[j + 1];
    const double w = std::clamp((t - a) / (b - a), 0.0, 1.0);
    out.time_s[k] = t - t0;
    out.speed_mps[k] = in.speed_mps[j] + w * (in.speed_mps[j + 1] - in.speed_mps[j]);
    const double ga = in.grade_rad.empty() ? 0.0 : in.grade_rad[j];
    const double gb = in.grade_rad.empty() ? 0.0 : in.grade_rad[j + 1];
    out.grade_rad[k] = ga + w * (gb - ga);
  }
  for (const auto& part : in.parts) {
    const double t = in.time_s[std::min(part.first_sample, in.size() - 1)] - t0;
    const auto idx = static_cast<std::size_t>(std::llround(t / dt));
    out.parts.push_back({part.label, std::min(idx, n - 1)});
  }
  return out;
}

Json cycle_analysis(const CycleTrace& trace, const Demand& d, double dt) {
  Json j = Json::object();
  const std::size_t n = trace.size();
  double dist_m = 0, idle_s = 0, pos_j = 0, neg_j = 0, peak_w = -std::numeric_limits<double>::infinity(), vmax = 0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    dist_m += 0.5 * (trace.speed_mps[k] + trace.speed_mps[k + 1]) * dt;
    if (trace.speed_mps[k] == 0.0 && trace.speed_mps[k + 1] == 0.0) idle_s += dt;
  }
  for (double v : trace.speed_mps) vmax = std::max(vmax, v);
  const bool have_wheel = d.wheel_power_kw.size() + 1 == n;
  if (have_wheel)
    for (double p : d.wheel_power_kw) {
      const double w = p * 1000.0;
      if (w > 0) pos_j += w * dt;
      else neg_j += w * dt;
      peak_w = std::max(peak_w, w);
    }
  const double duration = n ? trace.time_s.back() - trace.time_s.front() : 0.0;
  const double km = dist_m / 1000.0;
  j["distance_km"] = km;
  j["duration_s"] = duration;
  j["max_speed_kmh"] = vmax * 3.6;
  j["idle_time_pct"] = duration > 0 ? 100.0 * idle_s / duration : 0.0;
  if (have_wheel) {
    j["positive_propulsion_energy_wh_per_km"] = km > 0 ? pos_j / 3600.0 / km : 0.0;
    j["peak_power_kw"] = peak_w / 1000.0;
    j["average_positive_power_kw"] = duration > 0 ? pos_j / duration / 1000.0 : 0.0;
    j["negative_energy_wh_per_km"] = km > 0 ? neg_j / 3600.0 / km : 0.0;
    j["positive_propulsion_energy_kwh"] = pos_j / 3.6e6;
    j["negative_energy_kwh"] = neg_j / 3.6e6;
  }
  if (!trace.parts.empty()) {
    Json parts = Json::array();
    for (std::size_t i = 0; i < trace.parts.size(); ++i) {
      const std::size_t a = trace.parts[i].first_sample;
      const std::size_t b = i + 1 < trace.parts.size() ? trace.parts[i + 1].first_sample : n - 1;
      double m = 0;
      for (std::size_t k = a; k < b; ++k) m += 0.5 * (trace.speed_mps[k] + trace.speed_mps[k + 1]) * dt;
      Json pj = Json::object();
      pj["label"] = trace.parts[i].label;
      pj["start_s"] = trace.time_s[a];
      pj["distance_km"] = m / 1000.0;
      parts.push_back(pj);
    }
    j["parts"] = parts;
  }
  return j;
}

namespace {

// Column indices of the powertrain time series.
enum Col {
  c_time, c_speed, c_accel, c_grade, c_wheel_req, c_wheel, c_motor_elec, c_motor_loss, c_gear_loss, c_motor_rpm,
  c_motor_nm, c_shortfall, c_friction, c_accessory, c_bus_load, c_mode, c_gen_state, c_gen_cmd, c_gen_elec, c_fuel,
  c_eng_rpm, c_eng_nm, c_eng_loss, c_gen_loss, c_obd, c_batt, c_batt_i, c_voc, c_vbatt, c_batt_loss, c_unmet, c_soc,
  c_count
};
const char* kColNames[c_count] = {
    "time_s", "speed_mps", "accel_mps2", "grade_pct", "wheel_power_kw", "wheel_delivered_kw", "motor_elec_kw",
    "motor_loss_kw", "gear_loss_kw", "motor_speed_rpm", "motor_torque_nm", "trace_miss_kw", "friction_brake_kw",
    "accessory_kw", "bus_load_kw", "mode_cs", "genset_state", "genset_cmd_kw", "genset_elec_kw", "fuel_kw",
    "engine_speed_rpm", "engine_torque_nm", "engine_loss_kw", "generator_loss_kw", "obd_kw", "battery_kw",
    "battery_current_a", "battery_voc_v", "battery_voltage_v", "battery_loss_kw", "battery_unmet_kw", "soc_pct"};

}  // namespace

RunResult run_plant_inner(Plant& p, const std::string& scenario_name);

RunResult run_plant(Plant& p, const std::string& scenario_name) {
  // Why the re-throw: errors leave as kernel-made objects whose text is copied, so nothing of
  // theirs depends on a plugin library that unwinding may unload.
  try {
    return run_plant_inner(p, scenario_name);
  } catch (const RuntimeError& e) {
    throw RuntimeError(std::string(e.what()));
  }
}

RunResult run_plant_inner(Plant& p, const std::string& scenario_name) {
  // Which plugin is being called, so that whatever it throws names it, the step and the time.
  // Why locals and a catch here: they live in (callee-saved) registers, so tracking costs a
  // register move per call, not a store.
  const std::string* who = nullptr;
  const char* call = "";
  std::size_t at_k = kNoStep;
  double at_t = 0;
  try {
  RunResult r;
  const double dt = p.sim.time_step_s;
  who = &p.cycle_type;
  call = "trace()";
  r.trace = resample(p.cycle->trace(), dt);
  who = &p.vehicle_type;
  call = "demand()";
  r.demand = p.vehicle->demand(r.trace, dt);
  const std::size_t n = r.trace.size() - 1;  // intervals
  const bool wheel_based = r.demand.at == LoadPoint::wheel;
  if (wheel_based && r.demand.wheel_power_kw.size() != n)
    throw OutputFault("plugin '" + p.vehicle_type + "': demand has " + std::to_string(r.demand.wheel_power_kw.size()) +
                       " intervals, the trace has " + std::to_string(n));
  if (!wheel_based && r.demand.power_kw.size() != n)
    throw OutputFault("plugin '" + p.vehicle_type + "': measured load has " + std::to_string(r.demand.power_kw.size()) +
                       " intervals, the trace has " + std::to_string(n));
  for (std::size_t k = 0; k < n && wheel_based; ++k) finite(r.demand.wheel_power_kw[k], p.vehicle_type, k, r.trace.time_s[k], "wheel power");
  for (std::size_t k = 0; k < n && !wheel_based; ++k) finite(r.demand.power_kw[k], p.vehicle_type, k, r.trace.time_s[k], "measured load");
  if (r.demand.speed_mps.size() == n)
    for (std::size_t k = 0; k < n; ++k) finite(r.demand.speed_mps[k], p.vehicle_type, k, r.trace.time_s[k], "speed");

  Json& s = r.summary;
  s = Json::object();
  Json meta = Json::object();
  meta["name"] = scenario_name;
  meta["time_step_s"] = dt;
  meta["intervals"] = n;
  meta["cycle_type"] = p.cycle_type;
  meta["vehicle_type"] = p.vehicle_type;
  meta["vehicle_mass_kg"] = p.vehicle->mass_kg();
  s["scenario"] = meta;
  s["cycle"] = cycle_analysis(r.trace, r.demand, dt);

  TimeSeries& ts = r.series;
  if (!p.powertrain()) {
    const std::size_t ct = ts.add_column("time_s"), cv = ts.add_column("speed_mps"), ca = ts.add_column("accel_mps2"),
                      cg = ts.add_column("grade_pct"), cf = ts.add_column("wheel_force_n"), cp = ts.add_column("wheel_power_kw");
    ts.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      ts.data(ct).push_back(r.trace.time_s[k]);
      ts.data(cv).push_back(r.demand.speed_mps.size() == n ? r.demand.speed_mps[k] : 0.5 * (r.trace.speed_mps[k] + r.trace.speed_mps[k + 1]));
      ts.data(ca).push_back(r.demand.accel_mps2.size() == n ? r.demand.accel_mps2[k] : 0.0);
      ts.data(cg).push_back(100.0 * std::tan(0.5 * (r.trace.grade_rad[k] + r.trace.grade_rad[k + 1])));
      ts.data(cf).push_back(r.demand.wheel_force_n.size() == n ? r.demand.wheel_force_n[k] : 0.0);
      ts.data(cp).push_back(wheel_based ? r.demand.wheel_power_kw[k] : r.demand.power_kw[k]);
    }
  } else {
    for (int c = 0; c < c_count; ++c) ts.add_column(kColNames[c]);
    std::vector<double*> col(c_count);
    for (int c = 0; c < c_count; ++c) {
      ts.data(static_cast<std::size_t>(c)).resize(n);
      col[static_cast<std::size_t>(c)] = ts.data(static_cast<std::size_t>(c)).data();
    }
    Battery& batt = *p.battery;
    call = "reset()";
    who = &p.battery_type;
    batt.reset();
    who = &p.genset_type;
    if (p.genset) p.genset->reset();
    who = &p.obd_type;
    if (p.obd) p.obd->reset();
    const double soc0 = batt.soc_pct();
    const double acc = r.demand.at == LoadPoint::bus ? 0.0 : p.sim.accessory_load_kw;

    if (p.strategy && p.strategy->plans_ahead()) {
      who = &p.motor_type;
      call = "step() while planning";
      Plan plan;
      plan.dt_s = dt;
      plan.time_s.assign(r.trace.time_s.begin(), r.trace.time_s.end() - 1);
      plan.speed_mps = r.demand.speed_mps;
      plan.bus_load_kw.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        if (wheel_based) {
          // Why no regen cap here: the charge the battery can take depends on the SOC path the
          // planner is choosing; its predict() applies the battery's limits to the net load.
          const MotorStep m = p.motor->step(r.demand.wheel_power_kw[k], r.demand.speed_mps[k], 1e9);
          plan.bus_load_kw[k] = m.elec_kw + acc;
        } else {
          plan.bus_load_kw[k] = r.demand.power_kw[k] + acc;
        }
      }
      plan.genset = p.genset.get();
      plan.battery = &batt;
      plan.obd = p.obd.get();
      who = &p.strategy_type;
      call = "prepare()";
      p.strategy->prepare(plan);
    }

    double gen_elec_prev = 0, voc_prev = 0, soc_min = soc0, soc_max = soc0;
    double e_fuel = 0, e_chem = 0, e_wheel = 0, e_wheel_pos = 0, e_regen_wheel = 0, e_mloss = 0, e_gloss = 0, e_eloss = 0,
           e_genloss = 0, e_bloss = 0, e_acc = 0, e_obd = 0, e_unmet = 0, e_friction = 0, e_short = 0, e_batt_out = 0,
           e_batt_in = 0, e_gen = 0, e_regen_elec = 0, e_traction = 0, throughput = 0, probe = 0;
    std::size_t cs_switches = 0, unmet_steps = 0;
    int mode_prev = 0;
    call = "step()";
    for (std::size_t k = 0; k < n; ++k) {
      const double t = r.trace.time_s[k];
      at_k = k;
      at_t = t;
      MotorStep m;
      double traction = 0;
      if (wheel_based) {
        // Why only when braking: the cap matters only for regeneration, and asking the battery
        // for its charge limit costs a full battery solve.
        double regen_cap = 0;
        if (r.demand.wheel_power_kw[k] < 0) {
          regen_cap = batt.max_charge_kw();
          if (p.sim.max_regen_current_a > 0 && voc_prev > 0)
            regen_cap = std::min(regen_cap, p.sim.max_regen_current_a * voc_prev / 1000.0);
          regen_cap = std::max(0.0, regen_cap + acc - std::max(0.0, gen_elec_prev));
        }
        who = &p.motor_type;
        m = p.motor->step(r.demand.wheel_power_kw[k], r.demand.speed_mps[k], regen_cap);
        // Why only elec_kw here: it feeds the rest of the step; the motor's other fields are only
        // recorded, and are checked over their columns after the loop (check_columns).
        finite(m.elec_kw, p.motor_type, k, t, "electrical power");
        traction = m.elec_kw;
      } else {
        traction = r.demand.power_kw[k];
      }
      const double bus_load = traction + acc;
      StrategyOutput so;
      GensetStep g;
      if (p.strategy) {
        StrategyInput in;
        in.step = k;
        in.time_s = t;
        in.dt_s = dt;
        in.soc_pct = batt.soc_pct();
        in.speed_mps = wheel_based || r.demand.speed_mps.size() == n ? r.demand.speed_mps[k] : 0.0;
        in.bus_load_kw = bus_load;
        who = &p.genset_type;
        in.genset_state = p.genset->state();
        who = &p.strategy_type;
        so = p.strategy->decide(in);
        finite(so.genset.elec_kw, p.strategy_type, k, t, "gen-set command");
        who = &p.genset_type;
        g = p.genset->step(so.genset, dt);
        finite(g.elec_kw, p.genset_type, k, t, "electrical power");
        finite(g.fuel_kw, p.genset_type, k, t, "fuel power");
        if (g.fuel_kw < 0) [[unlikely]] fault(p.genset_type, k, t, "negative fuel power", g.fuel_kw);
      }
      who = &p.obd_type;
      const double obd_kw = p.obd ? p.obd->step(t, dt, g.state == GensetState::generating) : 0.0;
      finite(obd_kw, p.obd_type, k, t, "OBD power");
      if (obd_kw < 0) [[unlikely]] fault(p.obd_type, k, t, "negative OBD power", obd_kw);
      const double req = bus_load + obd_kw - g.elec_kw;
      who = &p.battery_type;
      const BatteryStep b = batt.step(req, dt);
      finite(b.soc_pct, p.battery_type, k, t, "SOC");
      finite(b.power_kw, p.battery_type, k, t, "battery power");
      finite(b.voc_v, p.battery_type, k, t, "open-circuit voltage");  // feeds the next step's regen cap
      if (!(b.soc_pct >= 0 && b.soc_pct <= 100)) [[unlikely]] fault(p.battery_type, k, t, "SOC outside 0-100 %", b.soc_pct);
      gen_elec_prev = g.elec_kw;
      voc_prev = b.voc_v;
      if (so.mode != mode_prev) ++cs_switches;
      mode_prev = so.mode;

      col[c_time][k] = t;
      col[c_speed][k] = r.demand.speed_mps.size() == n ? r.demand.speed_mps[k] : 0.0;
      col[c_accel][k] = r.demand.accel_mps2.size() == n ? r.demand.accel_mps2[k] : 0.0;
      const double alpha = 0.5 * (r.trace.grade_rad[k] + r.trace.grade_rad[k + 1]);
      col[c_grade][k] = alpha == 0.0 ? 0.0 : 100.0 * std::tan(alpha);  // Why the test: most traces are flat
      col[c_wheel_req][k] = wheel_based ? r.demand.wheel_power_kw[k] : 0.0;
      col[c_wheel][k] = m.wheel_kw;
      col[c_motor_elec][k] = traction;
      col[c_motor_loss][k] = m.loss_kw;
      col[c_gear_loss][k] = m.gear_loss_kw;
      col[c_motor_rpm][k] = m.speed_rpm;
      col[c_motor_nm][k] = m.torque_nm;
      col[c_shortfall][k] = m.shortfall_kw;
      col[c_friction][k] = m.friction_brake_kw;
      col[c_accessory][k] = acc;
      col[c_bus_load][k] = bus_load;
      col[c_mode][k] = so.mode;
      col[c_gen_state][k] = static_cast<double>(static_cast<int>(g.state));
      col[c_gen_cmd][k] = so.genset.on ? so.genset.elec_kw : 0.0;
      col[c_gen_elec][k] = g.elec_kw;
      col[c_fuel][k] = g.fuel_kw;
      col[c_eng_rpm][k] = g.engine_speed_rpm;
      col[c_eng_nm][k] = g.engine_torque_nm;
      col[c_eng_loss][k] = g.engine_loss_kw;
      col[c_gen_loss][k] = g.generator_loss_kw;
      col[c_obd][k] = obd_kw;
      col[c_batt][k] = b.power_kw;
      col[c_batt_i][k] = b.current_a;
      col[c_voc][k] = b.voc_v;
      col[c_vbatt][k] = b.voltage_v;
      col[c_batt_loss][k] = b.loss_kw;
      col[c_unmet][k] = b.unmet_kw;
      col[c_soc][k] = b.soc_pct;

      const double h = dt / 3600.0;  // kW -> kWh
      e_fuel += g.fuel_kw * h;
      e_chem += (b.power_kw + b.loss_kw) * h;
      e_wheel += m.wheel_kw * h;
      if (m.wheel_kw > 0) e_wheel_pos += m.wheel_kw * h;
      else e_regen_wheel -= m.wheel_kw * h;
      if (traction < 0) e_regen_elec -= traction * h;
      else e_traction += traction * h;
      e_mloss += m.loss_kw * h;
      e_gloss += m.gear_loss_kw * h;
      e_eloss += g.engine_loss_kw * h;
      e_genloss += g.generator_loss_kw * h;
      e_bloss += b.loss_kw * h;
      e_acc += acc * h;
      e_obd += obd_kw * h;
      e_friction += m.friction_brake_kw * h;
      e_short += m.shortfall_kw * h;
      e_gen += g.elec_kw * h;
      if (b.power_kw > 0) e_batt_out += b.power_kw * h;
      else e_batt_in -= b.power_kw * h;
      // Why sign: unmet > 0 is load the battery could not serve; the loads got that much less.
      e_unmet += b.unmet_kw * h;
      if (b.unmet_kw > 1e-9) ++unmet_steps;
      throughput += (g.fuel_kw + std::fabs(b.power_kw + b.loss_kw) + std::fabs(m.wheel_kw)) * h;
      soc_min = std::min(soc_min, b.soc_pct);
      soc_max = std::max(soc_max, b.soc_pct);
      // The fields no energy sum takes in (a NaN or infinity anywhere shows in the sums).
      probe += ((m.speed_rpm + m.torque_nm) + (g.engine_speed_rpm + g.engine_torque_nm)) + (b.current_a + b.voltage_v);
    }
    // The outputs the loop does not feed back are checked once per run: NaN or infinity in any of
    // them makes an energy sum (or `probe`) non-finite. Only then are their columns scanned for
    // the first bad value (earliest step; within a step, in call order), reported as an inline
    // check would. Why not per step: ~20 more tests per step cost the loop several percent.
    const double sums[] = {e_fuel, e_chem, e_wheel, e_wheel_pos, e_regen_wheel, e_mloss, e_gloss, e_eloss, e_genloss,
                           e_bloss, e_obd, e_unmet, e_friction, e_short, e_batt_out, e_batt_in, e_gen, e_regen_elec,
                           e_traction, throughput, probe};
    bool all_finite = true;
    for (double v : sums) all_finite = all_finite && std::isfinite(v);
    if (!all_finite) [[unlikely]] {
      struct ColCheck {
        int col;
        const std::string* plugin;
        const char* what;
      };
      const ColCheck checks[] = {
          {c_wheel, &p.motor_type, "wheel power"}, {c_motor_loss, &p.motor_type, "motor loss"},
          {c_gear_loss, &p.motor_type, "gear loss"}, {c_motor_rpm, &p.motor_type, "speed"},
          {c_motor_nm, &p.motor_type, "torque"}, {c_shortfall, &p.motor_type, "trace miss"},
          {c_friction, &p.motor_type, "friction braking power"}, {c_eng_rpm, &p.genset_type, "engine speed"},
          {c_eng_nm, &p.genset_type, "engine torque"}, {c_eng_loss, &p.genset_type, "engine loss"},
          {c_gen_loss, &p.genset_type, "generator loss"}, {c_batt_i, &p.battery_type, "battery current"},
          {c_vbatt, &p.battery_type, "terminal voltage"}, {c_batt_loss, &p.battery_type, "battery loss"},
          {c_unmet, &p.battery_type, "unmet power"}};
      std::size_t first = n;
      const ColCheck* bad = nullptr;
      for (const auto& c : checks) {
        const std::size_t i = first_nonfinite(col[static_cast<std::size_t>(c.col)], std::min(first + 1, n));
        if (i < first) {
          first = i;
          bad = &c;
        }
      }
      if (bad)
        fault(*bad->plugin, first, r.trace.time_s[first], std::string(bad->what) + " is not finite",
              col[static_cast<std::size_t>(bad->col)][first]);
      throw OutputFault("an energy sum of the run is not finite (values too large: " + num(e_fuel) + " kWh fuel, " +
                        num(e_wheel) + " kWh at the wheels)");
    }
    at_k = kNoStep;
    call = "summary()";
    Json e = Json::object();
    e["fuel_kwh"] = e_fuel;
    e["battery_chemical_net_kwh"] = e_chem;
    e["battery_out_kwh"] = e_batt_out;
    e["battery_in_kwh"] = e_batt_in;
    e["wheel_net_kwh"] = e_wheel;
    e["wheel_propulsion_kwh"] = e_wheel_pos;
    e["regen_wheel_kwh"] = e_regen_wheel;
    e["regen_electrical_kwh"] = e_regen_elec;
    e["traction_electrical_kwh"] = e_traction;
    e["friction_brake_kwh"] = e_friction;
    e["trace_miss_kwh"] = e_short;
    e["genset_electrical_kwh"] = e_gen;
    Json losses = Json::object();
    losses["motor_kwh"] = e_mloss;
    losses["gear_kwh"] = e_gloss;
    losses["engine_kwh"] = e_eloss;
    losses["generator_kwh"] = e_genloss;
    losses["battery_kwh"] = e_bloss;
    e["losses"] = losses;
    e["accessory_kwh"] = e_acc;
    e["obd_kwh"] = e_obd;
    e["battery_unmet_kwh"] = e_unmet;
    e["battery_unmet_steps"] = unmet_steps;
    const double residual = (e_fuel + e_chem) - (e_wheel + e_mloss + e_gloss + e_eloss + e_genloss + e_bloss + e_acc + e_obd - e_unmet);
    e["balance_residual_kwh"] = residual;
    e["throughput_kwh"] = throughput;
    s["energy"] = e;
    Json soc = Json::object();
    soc["initial_pct"] = soc0;
    soc["final_pct"] = batt.soc_pct();
    soc["min_pct"] = soc_min;
    soc["max_pct"] = soc_max;
    soc["capacity_kwh"] = batt.capacity_kwh();
    s["soc"] = soc;
    if (p.genset) {
      who = &p.genset_type;
      Json gj = p.genset->counters();
      s["genset"] = gj;
    }
    if (p.strategy) {
      who = &p.strategy_type;
      Json sj = p.strategy->summary();
      sj["type"] = p.strategy_type;
      sj["mode_switches"] = cs_switches;
      s["strategy"] = sj;
    }
    if (p.obd) {
      who = &p.obd_type;
      Json oj = Json::object();
      oj["type"] = p.obd_type;
      oj["events"] = p.obd->events();
      oj["energy_kwh"] = p.obd->energy_kwh();
      s["obd"] = oj;
    }
  }

  RunRecord rec;
  rec.trace = &r.trace;
  rec.demand = &r.demand;
  rec.series = &r.series;
  rec.dt_s = dt;
  rec.summary = &r.summary;
  rec.battery = p.battery.get();
  at_k = kNoStep;
  call = "compute()";
  for (std::size_t i = 0; i < p.reports.size(); ++i) {
    who = &p.report_types[i];
    Json rj = p.reports[i]->compute(rec);
    s[p.reports[i]->key()] = rj;
  }
  s["warnings"] = plausibility_warnings(s, r.trace);  // implausible inputs and results (kernel/plausibility.hpp)
  return r;
  } catch (const OutputFault&) {
    throw;
  } catch (const RuntimeError& e) {
    throw RuntimeError(call_site(who, call, at_k, at_t) + ": " + e.what());
  } catch (const ConfigError& e) {
    throw RuntimeError(call_site(who, call, at_k, at_t) + ": " + e.what());
  } catch (const std::exception& e) {
    throw RuntimeError(call_site(who, call, at_k, at_t) + ": threw " + e.what());
  } catch (...) {
    throw RuntimeError(call_site(who, call, at_k, at_t) + ": threw a non-standard exception");
  }
}

std::string timeseries_csv(const TimeSeries& ts) {
  std::string out;
  const auto& names = ts.names();
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (c) out += ',';
    out += names[c];
  }
  out += '\n';
  const std::size_t rows = ts.rows();
  out.reserve(out.size() + rows * names.size() * 10);
  char buf[40];
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (c) out += ',';
      double v = ts.data(c)[r];
      if (v == 0.0) v = 0.0;  // no "-0"
      auto res = std::to_chars(buf, buf + sizeof buf, v);
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
  return out;
}

}  // namespace hevsim::kernel
