// A procedure's runs (kernel/session.hpp, Session::run): the procedure names each run from the runs
// so far; the kernel runs them in order on the one plant (each from rest, at the SOC asked for or
// where the previous run ended), hands all of them to the reports at once and writes one run
// folder: each run's time series and one summary. The kernel knows no standard: what a run is for
// (`phase`) and when the procedure is complete are the procedure's.
#include <algorithm>
#include <hevsim/text.hpp>

#include "kernel/limits.hpp"
#include "kernel/output.hpp"
#include "kernel/plausibility.hpp"
#include "kernel/recording.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/session.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {
namespace {

/// Runs `f` (a procedure call); what escapes becomes a RuntimeError naming the procedure.
template <class F>
auto procedure_call(const std::string& type, const char* call, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const RuntimeError& e) {
    throw RuntimeError("plugin '" + type + "' in " + call + ": " + e.what());
  } catch (const std::exception& e) {
    throw RuntimeError("plugin '" + type + "' in " + call + ": threw " + e.what());
  }
}

void check_label(const std::string& type, const std::string& label, const std::vector<ProcedureFacts::Run>& runs) {
  bool ok = !label.empty() && label.size() <= 64;
  for (char c : label) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
  if (!ok)
    throw RuntimeError("plugin '" + type + "' named a run '" + excerpt(label, 64) +
                       "': a label is 1-64 lower-case letters, digits and '_'");
  for (const auto& r : runs)
    if (r.label == label) throw RuntimeError("plugin '" + type + "' named two runs '" + label + "'");
}

/// The record reports and the procedure read of a finished run, with `stream` as its stream.
RunRecord record_of(const RunResult& r, const Plant& p, ReportStream* stream, const ProcedureFacts::Run& run) {
  RunRecord rec;
  rec.trace = &r.trace;
  rec.demand = &r.demand;
  rec.dt_s = p.sim.time_step_s;
  rec.totals = &r.totals;
  rec.battery = p.battery();
  rec.stream = stream;
  rec.label = run.label;
  rec.phase = run.phase;
  return rec;
}

void add_energy(EnergyTotals& a, const EnergyTotals& b) {
  a.battery = a.battery || b.battery;
  a.fuel_kwh += b.fuel_kwh;
  a.battery_chemical_net_kwh += b.battery_chemical_net_kwh;
  a.battery_out_kwh += b.battery_out_kwh;
  a.battery_in_kwh += b.battery_in_kwh;
  a.wheel_net_kwh += b.wheel_net_kwh;
  a.wheel_propulsion_kwh += b.wheel_propulsion_kwh;
  a.regen_wheel_kwh += b.regen_wheel_kwh;
  a.friction_brake_kwh += b.friction_brake_kwh;
  a.trace_miss_kwh += b.trace_miss_kwh;
  if (a.losses.empty())
    a.losses = b.losses;
  else
    for (std::size_t i = 0; i < a.losses.size() && i < b.losses.size(); ++i) a.losses[i].second += b.losses[i].second;
  a.battery_loss_kwh += b.battery_loss_kwh;
  a.accessory_kwh += b.accessory_kwh;
  a.obd_kwh += b.obd_kwh;
  a.battery_unmet_kwh += b.battery_unmet_kwh;
  a.battery_unmet_steps += b.battery_unmet_steps;
  a.balance_residual_kwh += b.balance_residual_kwh;
  a.throughput_kwh += b.throughput_kwh;
}

/// The whole procedure: the runs' cycles, energy and SOC together (scenario facts from the first).
RunSummary whole(const std::vector<std::unique_ptr<RunResult>>& runs) {
  RunSummary s;
  const RunSummary& first = runs.front()->summary;
  s.scenario = first.scenario;
  s.scenario.intervals = 0;
  s.vehicle = first.vehicle;
  s.battery = Json::object();
  double idle_s = 0;
  for (const auto& r : runs) {
    const RunSummary& x = r->summary;
    s.scenario.intervals += x.scenario.intervals;
    s.cycle.distance_km += x.cycle.distance_km;
    s.cycle.duration_s += x.cycle.duration_s;
    s.cycle.max_speed_kmh = std::max(s.cycle.max_speed_kmh, x.cycle.max_speed_kmh);
    idle_s += x.cycle.idle_time_pct / 100.0 * x.cycle.duration_s;
    if (x.energy) {
      if (!s.energy) s.energy = EnergyTotals();
      add_energy(*s.energy, *x.energy);
    }
    if (x.soc) {
      if (!s.soc) s.soc = SocFacts{x.soc->initial_pct, x.soc->final_pct, x.soc->min_pct, x.soc->max_pct, 0};
      s.soc->final_pct = x.soc->final_pct;
      s.soc->min_pct = std::min(s.soc->min_pct, x.soc->min_pct);
      s.soc->max_pct = std::max(s.soc->max_pct, x.soc->max_pct);
      s.soc->capacity_kwh = x.soc->capacity_kwh;
    }
  }
  s.cycle.idle_time_pct = s.cycle.duration_s > 0 ? 100.0 * idle_s / s.cycle.duration_s : 0.0;
  return s;
}

RunTotals whole_totals(const std::vector<std::unique_ptr<RunResult>>& runs) {
  RunTotals t = runs.front()->totals;
  for (std::size_t i = 1; i < runs.size(); ++i) {
    const RunTotals& x = runs[i]->totals;
    t.distance_km += x.distance_km;
    t.duration_s += x.duration_s;
    t.fuel_kwh += x.fuel_kwh;
    t.battery_chemical_out_kwh += x.battery_chemical_out_kwh;
    t.tractive_positive_kwh += x.tractive_positive_kwh;
    t.trace_miss_kwh += x.trace_miss_kwh;
    t.soc_final_pct = x.soc_final_pct;
  }
  return t;
}

}  // namespace

namespace {

/// The runs the procedure asks for, run one after another; `results` and `done` (the procedure's
/// records of them) grow together, `facts.runs` names them.
void run_all(Prepared& p, const RunOutputs& out, std::vector<std::unique_ptr<RunResult>>& results,
             std::vector<RunRecord>& done, ProcedureFacts& facts) {
  Plant& plant = p.plant;
  const Procedure& proc = *plant.procedure();
  const std::string& type = plant.type(RoleId::procedure);
  const std::size_t max_runs = std::min(proc.max_runs(), limits::kProcedureRuns);
  const Plan plan = plant.plan();  // the plant without a trip
  std::size_t intervals = 0;
  for (;;) {
    ProcedureRun next;
    if (!procedure_call(type, "next()", [&] { return proc.next(plan, done, next); })) break;
    if (results.size() >= max_runs)
      throw RuntimeError("plugin '" + type + "' asked for more than " + std::to_string(max_runs) + " runs");
    check_label(type, next.label, facts.runs);
    ProcedureFacts::Run run{next.label, next.phase, "", Json()};
    RunSetup setup;
    setup.trace = next.trace.size() > 0 ? &next.trace : nullptr;
    setup.procedure = &proc;
    const RunSummary* prev = results.empty() ? nullptr : &results.back()->summary;
    setup.initial_soc_pct =
        next.initial_soc_pct >= 0 || !prev || !prev->soc ? next.initial_soc_pct : prev->soc->final_pct;
    char num[24];
    std::snprintf(num, sizeof num, "%02zu", results.size() + 1);
    // Why named without a folder too: the summary is the same whichever front end ran it.
    run.timeseries = "timeseries_" + std::string(num) + "_" + next.label + ".csv";
    Recording rec;
    rec.memory = out.keep_series;
    if (out.folder) rec.sink = &out.folder->timeseries_file(run.timeseries, plant.output.step(), p.threads > 1);
    auto r = std::make_unique<RunResult>(run_plant(plant, p.name + "/" + next.label, rec, setup));
    intervals += r->summary.scenario.intervals;
    if (intervals > limits::kProcedureIntervals)
      throw RuntimeError("plugin '" + type + "': its runs exceed " + std::to_string(limits::kProcedureIntervals) +
                         " intervals together");
    done.push_back(record_of(*r, plant, r->procedure_stream.get(), run));
    facts.runs.push_back(run);
    results.push_back(std::move(r));
  }
  if (results.empty()) throw RuntimeError("plugin '" + type + "' asked for no run");
}

/// Every report once, over all the runs (each run's record with this report's stream of it).
void compute_reports(const Plant& plant, const std::vector<std::unique_ptr<RunResult>>& results, RunResult& all) {
  const Json so_far = to_json(all.summary);
  const auto& reports = plant.of(RoleId::report);
  for (std::size_t i = 0; i < reports.size(); ++i) {
    std::vector<RunRecord> recs;
    for (std::size_t k = 0; k < results.size(); ++k)
      recs.push_back(
          record_of(*results[k], plant, results[k]->report_streams[i].get(), all.summary.procedure->runs[k]));
    RunRecord whole_rec = record_of(*results.back(), plant, nullptr, ProcedureFacts::Run{});
    whole_rec.totals = &all.totals;
    whole_rec.summary = &so_far;
    whole_rec.runs = &recs;
    whole_rec.procedure = &all.summary.procedure->facts;
    const Report& report = static_cast<const Report&>(*reports[i].object);
    all.summary.reports.emplace_back(
        report.key(), procedure_call(reports[i].type, "compute()", [&] { return report.compute(whole_rec); }));
  }
}

}  // namespace

RunResult Session::run_procedure(Prepared& p, const RunOutputs& out) {
  const Plant& plant = p.plant;
  const std::string& type = plant.type(RoleId::procedure);
  std::vector<std::unique_ptr<RunResult>> results;
  std::vector<RunRecord> done;
  ProcedureFacts facts;
  facts.type = type;
  run_all(p, out, results, done, facts);
  facts.facts = procedure_call(type, "compute()", [&] { return plant.procedure()->compute(done); });

  RunResult all;
  all.summary = whole(results);
  all.totals = whole_totals(results);
  for (std::size_t i = 0; i < results.size(); ++i) {
    const RunSummary& rs = results[i]->summary;
    for (const Warning& w : rs.warnings)
      all.summary.warnings.push_back({w.check, facts.runs[i].label + ": " + w.message});
    facts.runs[i].summary = to_json(rs);
  }
  if (const Json* w = facts.facts.find("warnings"))
    for (const Json& x : w->elements())
      if (x.kind() == Json::Kind::string) all.summary.warnings.push_back({"procedure", type + ": " + x.string()});
  all.summary.procedure = std::move(facts);
  compute_reports(plant, results, all);
  all.summary.output = results.back()->summary.output;
  all.summary.output.rows = 0;
  for (const auto& r : results) all.summary.output.rows += r->summary.output.rows;
  all.summary.scenario.name = p.name;
  all.summary.scenario.file = p.file;
  add_warnings(all.summary, p.warnings);
  if (out.folder) {
    out.folder->write("scenario.resolved.yaml",
                      emit_yaml(p.resolved, resolved_header(p.file.empty() ? p.origin : p.file, out.context)));
    out.folder->write("summary.json", to_json(all.summary).dump(2));
  }
  if (out.keep_series) all.series = std::move(results.back()->series);
  all.trace = std::move(results.back()->trace);
  all.demand = std::move(results.back()->demand);
  return all;
}

}  // namespace hevsim::kernel
