// Checks of a built plant before it runs; see kernel/run_checks.hpp.
#include "kernel/run_checks.hpp"

#include <cmath>
#include <cstdlib>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <set>

#include "kernel/limits.hpp"
#include "kernel/plausibility.hpp"

namespace hevsim::kernel {
namespace {

/// The value (or, missing that, the section) a key path inside `section` names: "controls[2]".
Mark mark_in(const Value& section, const std::string& key) {
  const std::string first = key.substr(0, key.find_first_of(".["));
  const Value::Entry* e = first.empty() ? nullptr : section.find_entry(first);
  if (!e) return section.mark();
  const std::size_t br = key.find('[');
  if (br != std::string::npos && e->value.is_sequence()) {
    const std::size_t i = static_cast<std::size_t>(std::atol(key.c_str() + br + 1));
    if (i < e->value.items().size()) return e->value.items()[i].mark();
  }
  return e->value.mark();
}

class Report final : public PlantReport {
 public:
  Report(const Value& section, std::string path, Diagnostics& errors, std::vector<Diagnostic>& warnings)
      : section_(section), path_(std::move(path)), errors_(errors), warnings_(warnings) {}
  void error(const std::string& key, const std::string& message) override {
    errors_.error(mark_in(section_, key), join_path(path_, key), message);
  }
  void warning(const std::string& key, const std::string& message) override {
    warnings_.push_back(Diagnostic{mark_in(section_, key), join_path(path_, key), message});
  }

 private:
  const Value& section_;
  std::string path_;
  Diagnostics& errors_;
  std::vector<Diagnostic>& warnings_;
};

}  // namespace

std::size_t checked_interval_count(double duration_s, double dt_s) {
  const double q = std::floor(duration_s / dt_s + 1e-9);
  if (!(q >= 0) || !(q <= static_cast<double>(limits::kRunIntervals)))
    throw RuntimeError("a trip of " + format_number(duration_s) + " s at time steps of " + format_number(dt_s) +
                       " s is " + format_number(q) + " intervals, more than the limit of " +
                       std::to_string(limits::kRunIntervals));
  return static_cast<std::size_t>(q);
}

std::vector<Diagnostic> check_plant(const Plant& p, const Value& resolved, bool trace_plausibility) {
  Diagnostics errors;
  std::vector<Diagnostic> warnings;
  const double dt = p.sim.time_step_s;
  const CycleTrace trace = p.cycle() ? p.cycle()->trace() : CycleTrace();
  const double duration = trace.size() >= 2 ? trace.time_s.back() - trace.time_s.front() : 0.0;
  const double q = std::floor(duration / dt + 1e-9);
  const Value* sim = resolved.find("simulation");
  const Value* step = sim ? sim->find("time_step_s") : nullptr;
  if (!(q <= static_cast<double>(limits::kRunIntervals)))
    errors.error(step ? step->mark() : resolved.mark(), "simulation.time_step_s",
                 "the cycle's " + format_number(duration) + " s in steps of " + format_number(dt) + " s make " +
                     format_number(q) + " intervals, more than the limit of " + std::to_string(limits::kRunIntervals) +
                     " (choose a longer time_step_s)");
  // Every plugin of the plant checks itself against the rest (PluginBase::check_plant).
  Plan plan;
  plan.dt_s = dt;
  plan.powertrain = p.powertrain();
  plan.powertrain_type = p.type(RoleId::powertrain);
  if (plan.powertrain) plan.controls = plan.powertrain->control_space();
  plan.battery = p.battery();
  plan.obd = p.obd();
  plan.digests = p.digests;
  plan.fuel_lhv_mj_per_kg = p.fuel_lhv_mj_per_kg;
  plan.fuel_density_kg_per_l = p.fuel_density_kg_per_l;
  // Why one interval without a cycle: a procedure's own traces are not known before it runs.
  const std::size_t intervals = !p.cycle()                                        ? 1
                                : q <= static_cast<double>(limits::kRunIntervals) ? static_cast<std::size_t>(q)
                                                                                  : 0;
  plan.intervals = intervals;
  for (std::size_t r = 0; r < kRoleCount && intervals > 0; ++r) {
    const RoleInfo& role = kKernelRoles[r];
    const Value* sec = resolved.find(role.key);
    for (std::size_t i = 0; sec && i < p.parts[r].size(); ++i) {
      const Value* s = role.list ? (i < sec->items().size() ? &sec->items()[i] : nullptr) : sec;
      if (!s) continue;
      const std::string path =
          role.list ? std::string(role.key) + "[" + std::to_string(i) + "]" : std::string(role.key);
      Report rep(*s, path, errors, warnings);
      try {
        p.parts[r][i].object->check_plant(plan, rep);
      } catch (const std::exception& e) {
        errors.error(s->mark(), path, std::string("checking the plant failed: ") + e.what());
      }
    }
  }
  errors.throw_if_any();
  const Value* cyc = resolved.find("cycle");
  // Why a warning, not an error: a scenario that extends one with a cycle cannot remove it.
  if (p.procedure() && !p.procedure()->uses_scenario_cycle() && cyc)
    warnings.push_back(
        Diagnostic{cyc->mark(), "cycle",
                   "procedure '" + p.type(RoleId::procedure) + "' drives cycles of its own: this cycle is not run"});
  if (trace_plausibility)
    for (const auto& w : trace_warnings(trace))
      warnings.push_back(Diagnostic{cyc ? cyc->mark() : resolved.mark(), "cycle", w.second});
  return warnings;
}

std::string warning_text(const Diagnostic& d) {
  std::string s = excerpt(d.mark.str(), 4096) + ": warning: ";
  if (!d.path.empty()) s += excerpt(d.path, 160) + ": ";
  return s + excerpt(d.message, 2000);
}

void add_warnings(RunSummary& summary, const std::vector<Diagnostic>& warnings) {
  if (warnings.empty()) return;
  std::set<std::string> seen;
  std::vector<Warning> out;
  for (const auto& w : warnings) {
    if (!seen.insert(w.message).second) continue;
    out.push_back({"plant_check", w.path.empty() ? w.message : w.path + ": " + w.message});
  }
  for (const auto& old : summary.warnings) {
    bool dup = false;
    for (const auto& w : warnings) dup = dup || old.message.find(w.message) != std::string::npos;
    if (!dup) out.push_back(old);
  }
  summary.warnings = std::move(out);
}

}  // namespace hevsim::kernel
