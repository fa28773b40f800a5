#include "kernel/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <hevsim/text.hpp>
#include <stdexcept>
#include <thread>

#include "kernel/digest.hpp"
#include "kernel/logging.hpp"
#include "kernel/paths.hpp"
#include "kernel/scenario.hpp"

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
    if (d.mark.file.empty() || (d.mark.line == 0 && d.mark.file[0] != '/')) d.mark = value_at_path(section, rel).mark();
    out.push_back(std::move(d));
  }
  return ConfigError(std::move(out));
}

class KernelContext final : public Context {
 public:
  KernelContext(const Registry& reg, std::string name, double dt, unsigned threads, std::string path = "",
                const Value* section = nullptr)
      : reg_(reg), name_(std::move(name)), dt_(dt), threads_(threads), path_(std::move(path)), section_(section) {}
  Logger& log() override { return named_logger(name_); }
  std::string data_dir() const override { return kernel::data_dir(); }
  double time_step_s() const override { return dt_; }
  unsigned threads() const override { return threads_; }
  /// Creates the section of `path` (top level) or, from a plugin's constructor, a nested one.
  Owned<PluginBase> create_at(const std::string& role, const Value& section, const std::string& path) {
    const Value* t = section.find("type");
    if (!t) throw ConfigError(section.mark(), path, "missing 'type'");
    const TypeInfo* ti = reg_.find(t->text());
    if (!ti || ti->role != role)
      throw ConfigError(t->mark(), join_path(path, "type"), "unknown " + role + " type '" + t->text() + "'");
    KernelContext child(reg_, ti->type, dt_, threads_, path, &section);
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
      throw PluginError("plugin '" + ti->type + "' (" + ti->library +
                        ") failed in its constructor with a non-standard exception");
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
  unsigned threads_;
  std::string path_;
  const Value* section_;
};

void make_part(const Registry& reg, double dt, unsigned threads, const RoleInfo& role, const Value& section,
               const std::string& path, std::vector<Plant::Part>& out, Diagnostics& diags) {
  try {
    KernelContext ctx(reg, "kernel", dt, threads);
    Plant::Part part;
    part.object = ctx.create_at(role.name, section, path);
    part.type = section.find("type")->text();
    out.push_back(std::move(part));
  } catch (const ConfigError& e) {
    diags.merge(e);
  }
}

/// A procedure against the scenario's cycle, and the one heating value: `fuel:` against the engine's.
void check_procedure_and_fuel(Plant& p, const Value& resolved, Diagnostics& diags) {
  if (const Procedure* proc = p.procedure()) {
    const Value* cyc = resolved.find("cycle");
    if (proc->uses_scenario_cycle() && !p.cycle() && !cyc)
      diags.error(resolved.find("procedure")->mark(), "cycle",
                  "procedure '" + p.type(RoleId::procedure) +
                      "' drives the scenario's cycle, so it needs a 'cycle' section (the test cycle it repeats)");
  }
  const Powertrain* pt = p.powertrain();
  const double engine_lhv = pt ? pt->fuel_lhv_mj_per_kg() : 0.0;
  p.fuel_lhv_mj_per_kg = engine_lhv;
  const Value* fuel = resolved.find("fuel");
  if (!fuel) return;
  const FuelParams f = fuel_spec().bind(*fuel);
  if (f.density_kg_per_l) p.fuel_density_kg_per_l = *f.density_kg_per_l;
  if (!f.lhv_mj_per_kg) return;
  // Why an error: two heating values give one run two fuel masses (the engine's and a report's).
  if (engine_lhv > 0 && std::fabs(*f.lhv_mj_per_kg - engine_lhv) > 1e-9 * engine_lhv) {
    const Value* v = fuel->find("lhv_mj_per_kg");
    diags.error(v ? v->mark() : fuel->mark(), "fuel.lhv_mj_per_kg",
                "differs from the heating value of the powertrain's engine (" + format_number(engine_lhv) +
                    " MJ/kg, powertrain '" + p.type(RoleId::powertrain) + "'): give one heating value (got " +
                    format_number(*f.lhv_mj_per_kg) + ")");
    return;
  }
  p.fuel_lhv_mj_per_kg = *f.lhv_mj_per_kg;
}

}  // namespace

bool threads_from_environment() { return std::getenv("HEVSIM_THREADS") != nullptr; }

unsigned run_threads() {
  constexpr unsigned kMax = 1024;
  if (const char* env = std::getenv("HEVSIM_THREADS")) {
    const std::string v(env);
    unsigned value = 0;
    bool ok = !v.empty() && v.size() <= 4;
    for (char c : v) {
      ok = ok && c >= '0' && c <= '9';
      if (ok) value = value * 10 + static_cast<unsigned>(c - '0');
    }
    if (!ok || value < 1 || value > kMax)
      throw InputError("HEVSIM_THREADS must be a whole number 1 .. 1024 (got '" + excerpt(v, 40) + "')");
    return value;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : std::min(hw, kMax);
}

const std::string& Plant::type(RoleId id) const {
  static const std::string none;
  const auto& v = of(id);
  return v.empty() ? none : v.front().type;
}

Plan Plant::plan() const {
  Plan plan;
  plan.dt_s = sim.time_step_s;
  plan.powertrain = powertrain();
  plan.powertrain_type = type(RoleId::powertrain);
  if (plan.powertrain) plan.controls = plan.powertrain->control_space();
  plan.battery = battery();
  plan.obd = obd();
  plan.digests = digests;
  plan.fuel_lhv_mj_per_kg = fuel_lhv_mj_per_kg;
  plan.fuel_density_kg_per_l = fuel_density_kg_per_l;
  return plan;
}

Plant build_plant(const Value& resolved, const Registry& reg, unsigned threads) {
  Plant p;
  p.sim = simulation_spec().bind(*resolved.find("simulation"));
  p.digests = plant_digests(resolved);
  if (const Value* o = resolved.find("output")) p.output = output_spec().bind(*o);
  if (threads == 0) threads = run_threads();
  Diagnostics diags;
  const double dt = p.sim.time_step_s;
  for (std::size_t r = 0; r < kRoleCount; ++r) {
    const RoleInfo& role = kKernelRoles[r];
    const Value* sec = resolved.find(role.key);
    if (!sec) continue;
    if (role.list) {
      for (std::size_t i = 0; i < sec->items().size(); ++i)
        make_part(reg, dt, threads, role, sec->items()[i], std::string(role.key) + "[" + std::to_string(i) + "]",
                  p.parts[r], diags);
    } else {
      make_part(reg, dt, threads, role, *sec, role.key, p.parts[r], diags);
    }
  }
  // What the built plugins need of each other (known only once they exist).
  const Powertrain* pt = p.powertrain();
  if (pt && pt->needs_battery() && !p.battery() && !resolved.find("battery"))
    diags.error(resolved.mark(), "battery",
                "powertrain '" + p.type(RoleId::powertrain) + "' has an HV battery, so it needs a 'battery' section");
  if (pt && !pt->needs_battery() && resolved.find("battery"))
    diags.error(resolved.find("battery")->mark(), "battery",
                "powertrain '" + p.type(RoleId::powertrain) + "' has no HV battery; remove the 'battery' section");
  if (pt && pt->control_space().size() > kMaxControls)
    diags.error(resolved.find("powertrain")->mark(), "powertrain",
                "powertrain '" + p.type(RoleId::powertrain) + "' declares " +
                    std::to_string(pt->control_space().size()) + " control variables; at most " +
                    std::to_string(kMaxControls));
  if (pt && pt->loss_names().size() > kMaxLosses)
    diags.error(resolved.find("powertrain")->mark(), "powertrain",
                "powertrain '" + p.type(RoleId::powertrain) + "' declares more than " + std::to_string(kMaxLosses) +
                    " loss terms");
  check_procedure_and_fuel(p, resolved, diags);
  diags.throw_if_any();
  // Why a default OBD scheduler: summaries then always report OBD events for powertrain runs.
  if (pt && !p.obd()) {
    if (reg.find("obd.none")) {
      Value sec = Value::map({});
      sec.set("type", Value::scalar("obd.none", {}));
      make_part(reg, dt, threads, role_info(RoleId::obd), sec, "obd", p.parts[static_cast<std::size_t>(RoleId::obd)],
                diags);
      diags.throw_if_any();
    }
  }
  return p;
}

void rebuild_role(Plant& p, const Value& resolved, RoleId id, const Registry& reg, unsigned threads) {
  if (threads == 0) threads = run_threads();
  const RoleInfo& role = role_info(id);
  std::vector<Plant::Part> parts;
  Diagnostics diags;
  if (const Value* sec = resolved.find(role.key)) {
    if (role.list) {
      for (std::size_t i = 0; i < sec->items().size(); ++i)
        make_part(reg, p.sim.time_step_s, threads, role, sec->items()[i],
                  std::string(role.key) + "[" + std::to_string(i) + "]", parts, diags);
    } else {
      make_part(reg, p.sim.time_step_s, threads, role, *sec, role.key, parts, diags);
    }
  }
  diags.throw_if_any();
  p.parts[static_cast<std::size_t>(id)] = std::move(parts);
  p.digests = plant_digests(resolved);
}

}  // namespace hevsim::kernel
