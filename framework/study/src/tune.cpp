// `hevsim tune`: the optimiser around the evaluator, the resume journal and the outputs
// (study/tune.hpp, docs/tuning.md).
#include "study/tune.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/text.hpp>
#include <map>
#include <nlopt.hpp>

#include "kernel/output.hpp"
#include "kernel/recording.hpp"
#include "kernel/yaml_io.hpp"
#include "tune_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::study {
namespace {

using detail::CaseRun;
using detail::Evaluation;
using detail::Evaluator;
using Clock = std::chrono::steady_clock;

/// The reduced objective over the cases (NaN when a case failed).
double reduce(const TuneSpec& s, const std::vector<CaseRun>& runs) {
  double sum = 0;
  for (const auto& r : runs) {
    if (!r.ok) return std::nan("");
    sum += r.objective;
  }
  return s.objective_sum || runs.empty() ? sum : sum / static_cast<double>(runs.size());
}

/// The constraints' slack per constraint (largest of bound - value for a minimum, value - bound
/// for a maximum, over the cases; <= 0 holds) against the baseline runs.
std::vector<double> slack(const TuneSpec& s, const std::vector<CaseRun>& runs, const std::vector<CaseRun>& base) {
  std::vector<double> out;
  for (std::size_t k = 0; k < s.constraints.size(); ++k) {
    const TuneConstraint& c = s.constraints[k];
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const double v = runs[i].ok ? runs[i].constraint[k] : std::nan("");
      const double ref = c.relative_to_baseline && i < base.size() ? base[i].constraint[k] : 0.0;
      if (!std::isfinite(v)) {
        worst = std::numeric_limits<double>::max();
        continue;
      }
      if (c.min) worst = std::max(worst, (ref + *c.min) - v);
      if (c.max) worst = std::max(worst, v - (ref + *c.max));
    }
    out.push_back(runs.empty() ? 0.0 : worst);
  }
  return out;
}

/// The tune's state: every evaluation in order, the journal, the budget.
struct Run {
  Run(kernel::Session& s, const TuneSpec& sp, Evaluator& t, std::vector<CaseRun> b, detail::Journal& j, TuneEvents* e)
      : session(s),
        spec(sp),
        train(t),
        base_runs(std::move(b)),
        base_objective(reduce(sp, base_runs)),
        journal(j),
        events(e) {}
  kernel::Session& session;
  const TuneSpec& spec;
  Evaluator& train;
  std::vector<CaseRun> base_runs;
  double base_objective = 0;
  detail::Journal& journal;
  TuneEvents* events;
  Clock::time_point t0 = Clock::now();
  std::vector<Evaluation> evals;
  std::map<std::vector<double>, std::size_t> seen;  // unit point -> index in evals
  double search_seconds = 0;                        ///< the global and local passes (replays included)
  std::size_t search_runs = 0;                      ///< case runs made by them (replayed evaluations run nothing)
  std::size_t replayed = 0, budget = 0;
  std::string phase;
  bool out_of_time = false;
  std::exception_ptr failure;  // what a callback threw (NLopt swallows exceptions)

  std::vector<std::string> sets_of(const std::vector<double>& x) const {
    std::vector<std::string> s;
    for (std::size_t i = 0; i < x.size(); ++i) s.push_back(spec.parameters[i].key + "=" + format_exact(x[i]));
    return s;
  }

  Evaluation compute(const std::vector<double>& u) {
    Evaluation e;
    e.u = u;
    e.phase = phase;
    for (std::size_t i = 0; i < u.size(); ++i) e.x.push_back(detail::to_value(spec.parameters[i], u[i]));
    const std::vector<CaseRun> runs = train.run(sets_of(e.x));
    e.objective = reduce(spec, runs);
    for (const auto& r : runs) {
      e.case_objective.push_back(r.ok ? r.objective : std::nan(""));
      if (!r.ok && e.error.empty()) e.error = r.error;
    }
    e.slack = slack(spec, runs, base_runs);
    for (double s : e.slack) e.violation += std::max(0.0, s);
    e.feasible = std::isfinite(e.objective) && e.violation <= 0;
    // Why 10 x the baseline for a failed case: finite (the optimisers need numbers), and worse than
    // any candidate that runs.
    e.penalized = std::isfinite(e.objective) ? e.objective + spec.algorithm.penalty * e.violation
                                             : 10.0 * std::fabs(base_objective) + spec.algorithm.penalty;
    return e;
  }

  const Evaluation& evaluate(const std::vector<double>& u) {
    auto it = seen.find(u);
    if (it != seen.end()) return evals[it->second];
    if (spec.algorithm.time_s > 0 && std::chrono::duration<double>(Clock::now() - t0).count() > spec.algorithm.time_s) {
      out_of_time = true;
      throw nlopt::forced_stop();
    }
    Evaluation e;
    if (evals.size() < journal.recorded().size()) {
      e = journal.recorded()[evals.size()];
      if (e.u != u)
        throw InputError("the journal differs from this tune at evaluation " + std::to_string(evals.size() + 1) +
                         " (another NLopt or changed data?); start again in a new folder");
      ++replayed;
    } else {
      e = compute(u);
      journal.append(e);
    }
    seen[u] = evals.size();
    evals.push_back(std::move(e));
    report();
    return evals.back();
  }

  const Evaluation* best() const {
    const Evaluation* b = nullptr;
    for (const auto& e : evals)
      if (!b || (e.feasible && (!b->feasible || e.objective < b->objective)) ||
          (!e.feasible && !b->feasible && e.penalized < b->penalized))
        b = &e;
    return b;
  }

  void report() {
    if (!events) return;
    TuneProgress p;
    p.phase = phase;
    p.evaluations = evals.size();
    p.budget = budget;
    p.replayed = replayed;
    const Evaluation* b = best();
    p.have_best = b && b->feasible;
    p.best = b ? (b->feasible ? b->objective : b->penalized) : 0.0;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
    events->progress(p);
  }
};

/// The evaluation at u; whatever it throws is kept for after the pass (NLopt swallows exceptions
/// and would report only "nlopt failure").
const Evaluation& guarded_evaluate(Run& r, const std::vector<double>& u) {
  try {
    return r.evaluate(u);
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    r.failure = std::current_exception();
    throw nlopt::forced_stop();
  }
}

double objective_cb(const std::vector<double>& u, std::vector<double>& grad, void* data) {
  (void)grad;
  return guarded_evaluate(*static_cast<Run*>(data), u).penalized;
}

double raw_objective_cb(const std::vector<double>& u, std::vector<double>& grad, void* data) {
  (void)grad;
  const Evaluation& e = guarded_evaluate(*static_cast<Run*>(data), u);
  return std::isfinite(e.objective) ? e.objective : e.penalized;
}

struct ConstraintData {
  Run* run;
  std::size_t k;
};
double constraint_cb(const std::vector<double>& u, std::vector<double>& grad, void* data) {
  (void)grad;
  const auto* c = static_cast<ConstraintData*>(data);
  const double s = guarded_evaluate(*c->run, u).slack[c->k];
  return std::isfinite(s) ? s : 1e300;
}

nlopt::algorithm algorithm_of(const std::string& name) {
  if (name == "GN_DIRECT_L") return nlopt::GN_DIRECT_L;
  if (name == "GN_CRS2_LM") return nlopt::GN_CRS2_LM;
  if (name == "LN_BOBYQA") return nlopt::LN_BOBYQA;
  if (name == "LN_COBYLA") return nlopt::LN_COBYLA;
  return nlopt::LN_SBPLX;
}

/// Runs one NLopt pass; a stop by the budget or NLopt's own tolerances is a normal end.
void pass(Run& r, const std::string& method, int evaluations, std::vector<double> u0, bool local) {
  if (method == "none" || evaluations <= 0) return;
  const std::size_t n = u0.size();
  nlopt::srand(r.spec.algorithm.seed);
  nlopt::opt opt(algorithm_of(method), static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(evaluations);
  std::vector<ConstraintData> cd;
  if (method == "LN_COBYLA") {
    opt.set_min_objective(raw_objective_cb, &r);
    for (std::size_t k = 0; k < r.spec.constraints.size(); ++k) cd.push_back({&r, k});
    for (auto& c : cd) opt.add_inequality_constraint(constraint_cb, &c, 0.0);
  } else {
    opt.set_min_objective(objective_cb, &r);
  }
  if (local) {
    opt.set_initial_step(0.1);
    opt.set_xtol_rel(1e-4);
  }
  r.phase = local ? "local" : "global";
  r.budget += static_cast<std::size_t>(evaluations);
  double f = 0;
  try {
    opt.optimize(u0, f);
  } catch (const nlopt::forced_stop&) {
    if (r.failure) std::rethrow_exception(r.failure);
    if (!r.out_of_time) throw;
  } catch (const nlopt::roundoff_limited&) {
  }
}

/// The metric of the objective and of each constraint, checked on the baseline's first case
/// before anything else runs: a name the summary lacks is an error at its line (did you mean).
void check_metrics(const TuneSpec& spec, const std::vector<CaseRun>& base, const Evaluator& ev,
                   const std::vector<std::string>& paths) {
  Diagnostics d;
  auto missing = [&](const std::string& m, const Mark& at, const std::string& path) {
    const std::string dym = did_you_mean(m, paths);
    d.error(at, path,
            "'" + excerpt(m, 80) + "' is not a number in the baseline's summary of case " + ev.ids().front() +
                (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
  };
  if (base.empty()) return;
  if (!base.front().ok && !std::isfinite(base.front().objective) &&
      base.front().error.find("no number at") != std::string::npos)
    missing(spec.objective, spec.objective_mark, "objective");
  else if (!base.front().ok)
    throw RuntimeError("the baseline of case " + ev.ids().front() + " failed: " + base.front().error);
  for (std::size_t k = 0; k < spec.constraints.size(); ++k)
    if (!std::isfinite(base.front().constraint[k]))
      missing(spec.constraints[k].metric, spec.constraints[k].mark, "constraints[" + std::to_string(k) + "]");
  for (std::size_t k = 0; k < spec.report.size(); ++k)
    if (!std::isfinite(base.front().report[k]))
      missing(spec.report[k], spec.report_marks[k], "report[" + std::to_string(k) + "]");
  d.throw_if_any();
}

/// An output folder tune may use: new, empty, or (with resume) a hevsim tune output.
void prepare_out(const TuneOptions& o) {
  std::error_code ec;
  if (o.out.empty()) throw InputError("tune needs an output folder (--out DIR)");
  const bool exists = fs::exists(o.out, ec);
  if (exists && !fs::is_directory(o.out, ec))
    throw InputError("output path '" + o.out + "' exists and is not a directory");
  const bool full = exists && !fs::is_empty(o.out, ec);
  if (full && !o.resume)
    throw InputError("output directory '" + o.out +
                     "' exists and is not empty; pass --resume to continue it or choose another");
  if (full && !kernel::is_hevsim_output(o.out))
    throw InputError("output directory '" + o.out +
                     "' is not a hevsim output; --resume continues only a folder hevsim wrote");
  fs::create_directories(o.out, ec);
  if (ec) throw InputError("cannot create '" + o.out + "': " + ec.message());
  if (!kernel::is_hevsim_output(o.out))
    kernel::write_file_atomic((fs::path(o.out) / kernel::kOutputMarker).string(),
                              kernel::output_marker_text("hevsim tune"));
}

/// One metric of a case in its baseline, tuned and reference runs: {baseline, tuned, reference}
/// (null where a run failed or lacks it).
Json three_runs(std::vector<double> CaseRun::*field, std::size_t k, const CaseRun& base, const CaseRun& tuned,
                const CaseRun* ref) {
  Json v = Json::object();
  auto put = [&](const char* name, const CaseRun& run) {
    const std::vector<double>& x = run.*field;
    v[name] = run.ok && k < x.size() && std::isfinite(x[k]) ? Json(x[k]) : Json();
  };
  put("baseline", base);
  put("tuned", tuned);
  if (ref) put("reference", *ref);
  return v;
}

Json case_rows(const TuneSpec& spec, const std::string& set, const Evaluator& ev, const std::vector<CaseRun>& base,
               const std::vector<CaseRun>& tuned, const std::vector<CaseRun>* ref) {
  Json rows = Json::array();
  for (std::size_t i = 0; i < ev.size(); ++i) {
    // The constraints of this case alone: held-out cases are not tuned on, so they may fail them.
    // The baseline against itself, to tell a case no strategy of the family can meet from one the
    // tuned values fail.
    const std::vector<double> sl = slack(spec, {tuned[i]}, {base[i]});
    const std::vector<double> bl = slack(spec, {base[i]}, {base[i]});
    Json unmet = Json::array(), base_unmet = Json::array(), values = Json::object();
    for (std::size_t k = 0; k < sl.size(); ++k) {
      const TuneConstraint& c = spec.constraints[k];
      if (sl[k] > 0) unmet.push_back(c.text);
      if (bl[k] > 0) base_unmet.push_back(c.text);
      values[c.metric] = three_runs(&CaseRun::constraint, k, base[i], tuned[i], ref ? &(*ref)[i] : nullptr);
    }
    Json r = Json::object();
    r["id"] = ev.ids()[i];
    r["set"] = set;
    const Json none;
    auto num = [&](const CaseRun& c) { return c.ok ? Json(c.objective) : none; };
    r["baseline"] = num(base[i]);
    r["tuned"] = num(tuned[i]);
    r["reference"] = ref ? num((*ref)[i]) : none;
    const double gap = ref && (*ref)[i].ok && base[i].ok ? base[i].objective - (*ref)[i].objective : 0.0;
    r["gap_closed"] = gap > 0 && tuned[i].ok ? Json((base[i].objective - tuned[i].objective) / gap) : none;
    r["constraints_met"] = unmet.elements().empty();
    if (!unmet.elements().empty()) r["constraints_unmet"] = unmet;
    r["baseline_constraints_met"] = base_unmet.elements().empty();
    if (!base_unmet.elements().empty()) r["baseline_constraints_unmet"] = base_unmet;
    r["constraint_metrics"] = values;
    Json rep = Json::object();
    for (std::size_t k = 0; k < spec.report.size(); ++k) {
      rep[spec.report[k]] = three_runs(&CaseRun::report, k, base[i], tuned[i], ref ? &(*ref)[i] : nullptr);
    }
    r["report"] = rep;
    if (!tuned[i].ok) r["error"] = tuned[i].error;
    rows.push_back(r);
  }
  return rows;
}

Json set_summary(const TuneSpec& spec, const std::vector<CaseRun>& base, const std::vector<CaseRun>& tuned,
                 const std::vector<CaseRun>* ref) {
  Json j = Json::object();
  const double b = reduce(spec, base), t = reduce(spec, tuned), r = ref ? reduce(spec, *ref) : std::nan("");
  const Json none;
  j["cases"] = static_cast<unsigned long>(base.size());
  j["baseline"] = std::isfinite(b) ? Json(b) : none;
  j["tuned"] = std::isfinite(t) ? Json(t) : none;
  j["reference"] = std::isfinite(r) ? Json(r) : none;
  j["gap_closed"] = std::isfinite(r) && b - r > 0 && std::isfinite(t) ? Json((b - t) / (b - r)) : none;
  return j;
}

/// Every case set the tune reports on: its evaluator, the baseline runs, the reference's.
struct CaseSet {
  std::string name;
  std::unique_ptr<Evaluator> ev, bl, ref;  ///< the tuned strategy's cases, the baseline's, the reference's
  std::vector<CaseRun> base, ref_runs, tuned;
};

Json result_json(const TuneSpec& spec, Run& r, std::vector<CaseSet>& sets, const Evaluation& best, double seconds) {
  Json j = Json::object();
  j["hevsim_tune"] = kTuneFormatVersion;
  j["name"] = spec.name;
  j["file"] = spec.file;
  j["base"] = spec.base;
  Json ob = Json::object();
  ob["metric"] = spec.objective;
  ob["reduce"] = spec.objective_sum ? "sum" : "mean";
  ob["label"] = spec.objective + " (" + (spec.objective_sum ? "sum" : "mean") + " over the training cases)";
  j["objective"] = ob;
  Json ps = Json::array(), tuned_sets = Json::array(), bx = Json::object();
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const TuneParameter& p = spec.parameters[i];
    Json pj = Json::object();
    pj["key"] = p.key;
    pj["min"] = p.min;
    pj["max"] = p.max;
    pj["start"] = p.start ? Json(*p.start) : Json();
    pj["integer"] = p.integer;
    pj["scale"] = p.log ? "log" : "linear";
    ps.push_back(pj);
    bx[p.key] = best.x[i];
    tuned_sets.push_back(p.key + "=" + format_exact(best.x[i]));
  }
  j["parameters"] = ps;
  Json cs = Json::array();
  for (const auto& c : spec.constraints) cs.push_back(c.text);
  j["constraints"] = cs;
  Json al = Json::object();
  al["global"] = spec.algorithm.global;
  al["local"] = spec.algorithm.local;
  al["global_evaluations"] = spec.algorithm.global_evaluations;
  al["local_evaluations"] = spec.algorithm.local_evaluations;
  al["seed"] = static_cast<unsigned long>(spec.algorithm.seed);
  al["penalty"] = spec.algorithm.penalty;
  al["constraints"] = "penalty in the global pass (objective + penalty x violation); LN_COBYLA: inequality constraints";
  j["algorithm"] = al;
  Json base = Json::object();
  base["objective"] = r.base_objective;
  j["baseline"] = base;
  const CaseSet& tr = sets.front();
  if (tr.ref) {
    Json rf = Json::object();
    rf["objective"] = reduce(spec, tr.ref_runs);
    j["reference"] = rf;
  }
  Json bj = Json::object();
  bj["x"] = bx;
  bj["objective"] = best.objective;
  bj["feasible"] = best.feasible;
  bj["evaluation"] = static_cast<unsigned long>(&best - r.evals.data() + 1);
  j["best"] = bj;
  j["tuned_sets"] = tuned_sets;
  Json cases = Json::array(), summ = Json::object();
  for (auto& c : sets) {
    const Json rows = case_rows(spec, c.name, *c.ev, c.base, c.tuned, c.ref ? &c.ref_runs : nullptr);
    for (const auto& row : rows.elements()) cases.push_back(row);
    summ[c.name] = set_summary(spec, c.base, c.tuned, c.ref ? &c.ref_runs : nullptr);
  }
  j["cases"] = cases;
  j["summary"] = summ;
  Json ev = Json::array();
  for (const auto& e : r.evals) ev.push_back(detail::evaluation_json(e));
  j["evaluations"] = ev;
  std::size_t runs = 0;
  for (const auto& c : sets) runs += c.ev->runs() + (c.bl ? c.bl->runs() : 0) + (c.ref ? c.ref->runs() : 0);
  Json tm = Json::object();
  tm["seconds"] = seconds;
  tm["case_runs"] = static_cast<unsigned long>(runs);
  tm["evaluations"] = static_cast<unsigned long>(r.evals.size());
  tm["replayed"] = static_cast<unsigned long>(r.replayed);
  // The candidates' throughput: what bench/tune_throughput.sh reads.
  tm["search_seconds"] = r.search_seconds;
  tm["search_case_runs"] = static_cast<unsigned long>(r.search_runs);
  tm["search_case_runs_per_s"] =
      r.search_seconds > 0 ? Json(static_cast<double>(r.search_runs) / r.search_seconds) : Json();
  j["timing"] = tm;
  return j;
}

/// tuned.yaml: the base scenario, resolved, with the tuned values.
std::string tuned_yaml(kernel::Session& session, const TuneSpec& spec, const Evaluation& best, bool allow) {
  kernel::ScenarioInput in;
  in.file = spec.base;
  for (std::size_t i = 0; i < spec.parameters.size(); ++i)
    in.sets.push_back(spec.parameters[i].key + "=" + format_exact(best.x[i]));
  kernel::ResolveOptions ro;
  ro.allow_scenario_code = allow;
  const Value resolved = session.resolve(kernel::Session::load(in), ro, spec.base);
  return kernel::emit_yaml(resolved,
                           "Tuned scenario written by hevsim tune: the base scenario with the tuned values, every "
                           "default filled in.\nTuning file: " +
                               spec.file + "\nBase: " + spec.base + "\nRun it with: hevsim run tuned.yaml --out DIR");
}

/// Every evaluator of the tune (training and held-out cases, their baseline and reference
/// strategies), built before anything runs so that every case's problems are reported at once.
std::vector<CaseSet> make_sets(kernel::Session& session, const TuneSpec& spec, unsigned jobs, bool allow) {
  std::vector<CaseSet> sets;
  Diagnostics d;
  for (const char* name : {"training", "held_out"}) {
    const matrix::Matrix& cases = std::string(name) == "training" ? spec.training : spec.held_out;
    if (cases.cases.empty() && sets.size() == 1) break;
    CaseSet c;
    c.name = name;
    auto make = [&](std::unique_ptr<Evaluator>& ev, const Value* strategy) {
      try {
        ev = std::make_unique<Evaluator>(session, spec, cases, jobs, allow, strategy);
      } catch (const ConfigError& e) {
        d.merge(e);
      }
    };
    make(c.ev, nullptr);
    if (spec.baseline) make(c.bl, &*spec.baseline);
    if (spec.reference) make(c.ref, &*spec.reference);
    sets.push_back(std::move(c));
  }
  d.throw_if_any();
  return sets;
}

}  // namespace

Json tune(kernel::Session& session, const TuneSpec& spec, const TuneOptions& opts, TuneEvents* events) {
  const auto t0 = Clock::now();
  const unsigned jobs = opts.jobs ? opts.jobs : kernel::run_threads();
  std::vector<CaseSet> sets = make_sets(session, spec, jobs, opts.allow_scenario_code);
  // The baseline of the first case set first: it checks the metric names before anything is written.
  auto baseline = [&](CaseSet& c) {
    Evaluator& ev = c.bl ? *c.bl : *c.ev;
    c.base = ev.run({});
  };
  baseline(sets[0]);
  check_metrics(spec, sets[0].base, *sets[0].ev, (sets[0].bl ? *sets[0].bl : *sets[0].ev).metric_paths());
  if (opts.check_only) {
    Json j = Json::object();
    j["checked"] = true;
    j["parameters"] = static_cast<double>(spec.parameters.size());
    for (const auto& c : sets) j[c.name + "_cases"] = static_cast<double>(c.ev->size());
    return j;
  }
  prepare_out(opts);
  TuneProgress pg;
  pg.phase = "baseline and reference";
  if (events) events->progress(pg);
  for (auto& c : sets) {
    if (c.base.empty()) baseline(c);
    if (c.ref) c.ref_runs = c.ref->run({});
  }
  const std::string key = spec.text_hash + "/" + std::to_string(spec.parameters.size());
  detail::Journal journal((fs::path(opts.out) / "journal.jsonl").string(), key, spec.parameters.size(),
                          spec.constraints.size(), opts.resume);
  Run r(session, spec, *sets[0].ev, sets[0].base, journal, events);
  std::vector<double> u0;
  for (const auto& p : spec.parameters) u0.push_back(p.start ? detail::to_unit(p, *p.start) : 0.5);
  const auto search_t0 = Clock::now();
  const std::size_t search_runs0 = sets[0].ev->runs();
  r.phase = "start";
  r.budget = 1;
  guarded_evaluate(r, u0);
  if (r.failure) std::rethrow_exception(r.failure);
  pass(r, spec.algorithm.global, spec.algorithm.global_evaluations, u0, false);
  const std::string local =
      spec.algorithm.local == "auto" ? (spec.constraints.empty() ? "LN_BOBYQA" : "LN_COBYLA") : spec.algorithm.local;
  pass(r, local, spec.algorithm.local_evaluations, r.best()->u, true);
  r.search_seconds = std::chrono::duration<double>(Clock::now() - search_t0).count();
  r.search_runs = sets[0].ev->runs() - search_runs0;
  const Evaluation best = *r.best();
  for (auto& c : sets) c.tuned = c.ev->run(r.sets_of(best.x));
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  Json result = result_json(spec, r, sets, *r.best(), secs);
  const fs::path out(opts.out);
  kernel::write_file_atomic((out / "tuned.yaml").string(), tuned_yaml(session, spec, best, opts.allow_scenario_code));
  kernel::write_file_atomic((out / "tune.json").string(), result.dump(2));
  kernel::write_file_atomic((out / "table.txt").string(), tune_table(result));
  return result;
}

namespace {

std::string cell(const Json* v, bool pct = false) {
  if (!v || v->kind() != Json::Kind::number) return "-";
  char c[40];
  std::snprintf(c, sizeof c, pct ? "%.1f %%" : "%.3f", pct ? 100.0 * v->number() : v->number());
  return c;
}

/// One row: set, case, baseline, tuned, DP, gap closed, then free text (the constraints).
std::string table_line(const std::string& a, const std::string& b, const std::string& c, const std::string& d,
                       const std::string& e, const std::string& f, const std::string& g) {
  char l[160];
  std::snprintf(l, sizeof l, "%-10s %-28s %12s %12s %12s %11s", a.c_str(), excerpt(b, 28).c_str(), c.c_str(), d.c_str(),
                e.c_str(), f.c_str());
  std::string s = std::string(l) + (g.empty() ? "" : "  " + g);
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s + "\n";
}

std::string constraint_text(const Json& r) {
  std::string held = "hold";
  if (const Json* u = r.find("constraints_unmet")) {
    held = "NOT MET:";
    for (const auto& x : u->elements()) held += " " + x.string() + ";";
  }
  if (const Json* u = r.find("baseline_constraints_unmet")) {
    held += " (baseline not:";
    for (const auto& x : u->elements()) held += " " + x.string() + ";";
    held += ")";
  }
  return held;
}

/// The report metrics, one block each: per case baseline, tuned and DP.
std::string report_blocks(const Json& t) {
  std::string s;
  const Json* first =
      t.find("cases") && !t.find("cases")->elements().empty() ? &t.find("cases")->elements()[0] : nullptr;
  const Json* rep = first ? first->find("report") : nullptr;
  if (!rep) return s;
  for (const auto& m : rep->members()) {
    s += "\nreported: " + m.first + "\n";
    for (const auto& r : t.find("cases")->elements()) {
      const Json* v = r.find_path("report")->find(m.first);
      s += table_line(r.find("set")->string(), r.find("id")->string(), cell(v ? v->find("baseline") : nullptr),
                      cell(v ? v->find("tuned") : nullptr), cell(v ? v->find("reference") : nullptr), "", "");
    }
  }
  return s;
}

}  // namespace

std::string tune_table(const Json& t) {
  const std::string name = t.find("name") ? t.find("name")->string() : std::string();
  const std::string metric = t.find_path("objective.metric")->string();
  const std::string reduce_text = t.find_path("objective.reduce")->string();
  std::string s = "tune " + name + ": " + metric + " per case, at the best feasible point of the training cases\n";
  s += table_line("set", "case", "baseline", "tuned", "DP", "gap closed", "constraints");
  for (const auto& r : t.find("cases")->elements())
    s += table_line(r.find("set")->string(), r.find("id")->string(), cell(r.find("baseline")), cell(r.find("tuned")),
                    cell(r.find("reference")), cell(r.find("gap_closed"), true), constraint_text(r));
  for (const auto& kv : t.find("summary")->members()) {
    const Json& m = kv.second;
    const std::string what =
        reduce_text + " of " + std::to_string(static_cast<long>(m.find("cases")->number())) + " cases";
    s += table_line(kv.first, what, cell(m.find("baseline")), cell(m.find("tuned")), cell(m.find("reference")),
                    cell(m.find("gap_closed"), true), "");
  }
  s += "best:";
  for (const auto& kv : t.find_path("best.x")->members())
    s += " " + kv.first + "=" + format_number(kv.second.number(), 6);
  s += t.find_path("best.feasible")->boolean() ? " (feasible)\n"
                                               : " (NOT feasible: no evaluation met every constraint)\n";
  return s + report_blocks(t);
}

}  // namespace hevsim::study
