// Checks of a built plant before it runs; see kernel/run_checks.hpp.
#include "kernel/run_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <map>
#include <set>

#include "kernel/limits.hpp"
#include "kernel/plausibility.hpp"
#include "kernel/scenario.hpp"

namespace hevsim::kernel {
namespace {

/// Where the samples of the cycle's own trace come from (CycleTrace::sources), for messages
/// about the trip: a CSV row, or a key of the cycle section.
struct TripSources {
  const CycleTrace* raw = nullptr;
  const Value* cycle = nullptr;  ///< the cycle section of the resolved scenario
  double dt = 1;
  /// The place and key path of sample j; false when the cycle does not say.
  bool sample(std::size_t j, Mark& at, std::string& path) const {
    std::string key;
    if (!raw || !cycle || !raw->source_of(j, at, key)) return false;
    path = join_path("cycle", key);
    if (at.file.empty()) at = value_at_path(*cycle, key).mark();
    return true;
  }
  /// The sample whose value holds at the start of interval k of the resampled trip.
  std::size_t sample_at_interval(std::size_t k) const {
    const auto& t = raw->time_s;
    const double tk = t.front() + static_cast<double>(k) * dt;
    const auto it = std::upper_bound(t.begin(), t.end(), tk + 1e-9 * std::max(1.0, std::fabs(tk)));
    return it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
  }
};

class Report final : public PlantReport {
 public:
  Report(const Value& section, std::string path, const TripSources& trip, Diagnostics& errors,
         std::vector<Diagnostic>& warnings)
      : section_(section), path_(std::move(path)), trip_(trip), errors_(errors), warnings_(warnings) {}
  void error(const std::string& key, const std::string& message) override {
    errors_.error(value_at_path(section_, key).mark(), join_path(path_, key), message);
  }
  void warning(const std::string& key, const std::string& message) override {
    warnings_.push_back(Diagnostic{value_at_path(section_, key).mark(), join_path(path_, key), message});
  }
  void error_at(std::size_t interval, const std::string& key, const std::string& message) override {
    Mark at;
    std::string path;
    if (!trip_.raw || !trip_.sample(trip_.sample_at_interval(interval), at, path)) return error(key, message);
    errors_.error(at, path, message + " (" + join_path(path_, key) + ")");
  }

 private:
  const Value& section_;
  std::string path_;
  const TripSources& trip_;
  Diagnostics& errors_;
  std::vector<Diagnostic>& warnings_;
};

std::string n_text(double q) { return format_number(q); }

/// What makes a trip longer than limits::kRunIntervals steps: the source (a file's rows, a key
/// such as a composite's pause_s) that holds more than half of its time, at its longest gap;
/// else the time step when a longer one would do, else the cycle.
void long_trip(const TripSources& src, const Value& resolved, double dt, double q, Diagnostics& errors) {
  const CycleTrace& raw = *src.raw;
  const double duration = raw.time_s.back() - raw.time_s.front();
  const std::string limit = std::to_string(limits::kRunIntervals);
  const std::string size = n_text(q) + " intervals of " + format_number(dt) + " s, more than the limit of " + limit;
  // Each sample's gap to the one before, summed per source (a file, or a key such as pause_s,
  // however many stretches of the trace it gave), with the longest gap of each.
  struct Group {
    double total = 0, longest = 0;
    std::size_t sample = 0;
    bool file = false;
  };
  std::map<std::string, Group> groups;
  std::size_t s = raw.sources.size(), next = 0;  // s: "no source" until the first one starts
  for (std::size_t i = 1; i < raw.size(); ++i) {
    while (next < raw.sources.size() && raw.sources[next].first_sample <= i) s = next++;
    if (s == raw.sources.size()) continue;
    Group& g = groups[raw.sources[s].file + "\n" + raw.sources[s].key];
    const double gap = raw.time_s[i] - raw.time_s[i - 1];
    g.total += gap;
    g.file = !raw.sources[s].file.empty();
    if (gap > g.longest) {
      g.longest = gap;
      g.sample = i;
    }
  }
  // Responsible: one gap between two rows of a file, or a key (a pause) summed over the trace,
  // that makes more than half of the trip.
  const Group* top = nullptr;
  for (const auto& kv : groups) {
    const double share = kv.second.file ? kv.second.longest : kv.second.total;
    if (share > 0.5 * duration && (!top || share > (top->file ? top->longest : top->total))) top = &kv.second;
  }
  Mark at;
  std::string path;
  if (top && src.sample(top->sample, at, path)) {
    const std::size_t i = top->sample;
    if (top->file)
      return errors.error(at, path,
                          "a time gap of " + format_number(top->longest) +
                              " s (t = " + format_number(raw.time_s[i - 1]) + " s to " + format_number(raw.time_s[i]) +
                              " s) makes the trip " + size);
    return errors.error(at, path,
                        "makes " + format_number(top->total) + " s of the trip's " + format_number(duration) +
                            " s: the trip is " + size);
  }
  const Value* sim = resolved.find("simulation");
  const Value* step = sim ? sim->find("time_step_s") : nullptr;
  const double longest_step = *simulation_spec().find("time_step_s")->max;
  const bool step_helps = duration / longest_step <= static_cast<double>(limits::kRunIntervals);
  const bool given = step && sim && !(step->mark().line == sim->mark().line && step->mark().col == sim->mark().col);
  if (step_helps && given)
    return errors.error(step->mark(), "simulation.time_step_s",
                        "the cycle's " + format_number(duration) + " s in steps of " + format_number(dt) + " s make " +
                            n_text(q) + " intervals, more than the limit of " + limit +
                            " (choose a longer time_step_s)");
  const Value* cyc = resolved.find("cycle");
  errors.error(cyc ? cyc->mark() : resolved.mark(), "cycle",
               "the cycle lasts " + format_number(duration) + " s: " + size +
                   (step_helps ? " (set a longer simulation.time_step_s, or shorten the cycle)"
                               : " (even at the longest time step, " + format_number(longest_step) + " s)"));
}

}  // namespace

std::size_t checked_interval_count(double duration_s, double dt_s) {
  const double q = std::floor(duration_s / dt_s + 1e-9);
  if (!(q >= 0) || !(q <= static_cast<double>(limits::kRunIntervals)))
    throw RuntimeError("a trip of " + format_number(duration_s) + " s at time steps of " + format_number(dt_s) +
                       " s is " + format_number(q) + " intervals, more than the limit of " +
                       std::to_string(limits::kRunIntervals));
  return static_cast<std::size_t>(q);
}

namespace {

/// Every plugin of the plant checks itself against the rest and the trip (PluginBase::check_plant).
void check_plugins(const Plant& p, const Value& resolved, const Plan& plan, const TripSources& trip,
                   Diagnostics& errors, std::vector<Diagnostic>& warnings) {
  for (std::size_t r = 0; r < kRoleCount; ++r) {
    const RoleInfo& role = kKernelRoles[r];
    const Value* sec = resolved.find(role.key);
    for (std::size_t i = 0; sec && i < p.parts[r].size(); ++i) {
      const Value* s = role.list ? (i < sec->items().size() ? &sec->items()[i] : nullptr) : sec;
      if (!s) continue;
      const std::string path =
          role.list ? std::string(role.key) + "[" + std::to_string(i) + "]" : std::string(role.key);
      Report rep(*s, path, trip, errors, warnings);
      try {
        p.parts[r][i].object->check_plant(plan, rep);
      } catch (const std::exception& e) {
        errors.error(s->mark(), path, std::string("checking the plant failed: ") + e.what());
      }
    }
  }
}

}  // namespace

std::vector<Diagnostic> check_plant(const Plant& p, const Value& resolved, bool trace_plausibility) {
  Diagnostics errors;
  std::vector<Diagnostic> warnings;
  const double dt = p.sim.time_step_s;
  const CycleTrace raw = p.cycle() ? p.cycle()->trace() : CycleTrace();
  const double duration = raw.size() >= 2 ? raw.time_s.back() - raw.time_s.front() : 0.0;
  const double q = std::floor(duration / dt + 1e-9);
  TripSources trip;
  trip.raw = raw.size() >= 2 ? &raw : nullptr;
  trip.cycle = resolved.find("cycle");
  trip.dt = dt;
  if (!(q <= static_cast<double>(limits::kRunIntervals)) && trip.raw) long_trip(trip, resolved, dt, q, errors);
  errors.throw_if_any();
  // The trip as the run will see it, so that plugins check the cycle's channels now.
  CycleTrace trace;
  Demand demand;
  Plan plan = p.plan();
  // Why one interval without a cycle: a procedure's own traces are not known before it runs.
  plan.intervals = !p.cycle() ? 1 : q >= 0 ? static_cast<std::size_t>(q) : 0;
  if (trip.raw && plan_trip(p, raw, trace, demand)) {
    plan.time_s.assign(trace.time_s.begin(), trace.time_s.end() - 1);
    plan.demand = &demand;
  }
  if (plan.intervals > 0) check_plugins(p, resolved, plan, trip, errors, warnings);
  errors.throw_if_any();
  const Value* cyc = resolved.find("cycle");
  // Why a warning, not an error: a scenario that extends one with a cycle cannot remove it.
  if (p.procedure() && !p.procedure()->uses_scenario_cycle() && cyc)
    warnings.push_back(
        Diagnostic{cyc->mark(), "cycle",
                   "procedure '" + p.type(RoleId::procedure) + "' drives cycles of its own: this cycle is not run"});
  if (trace_plausibility)
    for (const auto& w : trace_warnings(raw))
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
