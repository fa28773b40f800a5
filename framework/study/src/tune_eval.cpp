// Running a tune's cases and keeping its journal (tune_parts.hpp).
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/text.hpp>
#include <thread>

#include "matrix/limits.hpp"
#include "tune_parts.hpp"

namespace hevsim::study::detail {
namespace {

/// Every numeric key path of a summary ("energy.fuel_kwh").
void number_paths(const Json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& kv : j.members()) {
    const std::string p = prefix.empty() ? kv.first : prefix + "." + kv.first;
    if (kv.second.kind() == Json::Kind::number)
      out.push_back(p);
    else if (kv.second.is_object())
      number_paths(kv.second, p, out);
  }
}

double number_at(const Json& summary, const std::string& path, double fallback) {
  const Json* v = summary.find_path(path);
  return v && v->kind() == Json::Kind::number ? v->number() : fallback;
}

}  // namespace

}  // namespace hevsim::study::detail

namespace hevsim::study {

double metric_value(const Json& summary, const std::string& path, double eta) {
  const bool per_km = path == kDerivedMetrics[1];
  if (path != kDerivedMetrics[0] && !per_km) return detail::number_at(summary, path, std::nan(""));
  const double fuel = detail::number_at(summary, "energy.fuel_kwh", std::nan(""));
  const double chem = detail::number_at(summary, "energy.battery_chemical_net_kwh", 0.0);  // no battery: nothing stored
  const double km = detail::number_at(summary, "cycle.distance_km", std::nan(""));
  if (!(eta > 0)) return std::nan("");
  const double kwh = fuel + chem / eta;
  return per_km ? (km > 0 ? 1000.0 * kwh / km : std::nan("")) : kwh;
}

}  // namespace hevsim::study

namespace hevsim::study::detail {

Evaluator::Evaluator(kernel::Session& session, const TuneSpec& spec, const matrix::Matrix& cases, unsigned jobs,
                     bool allow, const Value* strategy)
    : s_(session), spec_(spec), jobs_(std::max(1u, jobs)) {
  kernel::ResolveOptions ro;
  ro.allow_scenario_code = allow;
  resolved_ = matrix::validate_cases(cases, session, ro);
  for (const auto& c : cases.cases) {
    ids_.push_back(c.id);
    bases_.push_back(c.base);
  }
  if (strategy) {
    // The reference: each case with its strategy section replaced, validated again.
    Diagnostics d;
    for (auto& r : resolved_) {
      Value tree = r;
      tree.set("strategy", *strategy, strategy->mark());
      try {
        r = session.resolve(tree, ro, "reference");
      } catch (const ConfigError& e) {
        d.merge(e);
      }
    }
    d.throw_if_any();
  }
  prepared_.resize(jobs_);
  for (auto& w : prepared_) w.resize(resolved_.size());
}

Evaluator::~Evaluator() = default;

CaseRun Evaluator::run_one(unsigned worker, std::size_t c, const std::vector<std::string>& sets) {
  CaseRun out;
  try {
    auto& slot = prepared_[worker][c];
    if (!slot) {
      kernel::PrepareOptions po;
      po.threads = 1;
      po.resolve.allow_scenario_code = true;  // resolved already, with the user's opt-in
      slot = std::make_unique<kernel::Prepared>(s_.prepare_resolved(resolved_[c], bases_[c], po));
    }
    if (!sets.empty()) s_.reconfigure(*slot, sets);
    const Json summary = s_.run(*slot, kernel::RunOutputs()).json();
    out.objective = metric_value(summary, spec_.objective, spec_.correction_efficiency);
    for (const auto& k : spec_.constraints)
      out.constraint.push_back(metric_value(summary, k.metric, spec_.correction_efficiency));
    for (const auto& m : spec_.report) out.report.push_back(metric_value(summary, m, spec_.correction_efficiency));
    out.ok = std::isfinite(out.objective);
    if (!out.ok) out.error = "the summary has no number at '" + spec_.objective + "'";
    if (c == 0 && paths_.empty()) {
      number_paths(summary, "", paths_);
      for (const char* d : kDerivedMetrics) paths_.push_back(d);
    }
  } catch (const ConfigError& e) {
    for (const auto& x : e.diagnostics()) out.error += (out.error.empty() ? "" : "; ") + x.path + ": " + x.message;
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

std::vector<CaseRun> Evaluator::run(const std::vector<std::string>& sets) {
  std::vector<CaseRun> out(resolved_.size());
  std::atomic<std::size_t> next{0};
  auto work = [&](unsigned w) {
    for (;;) {
      const std::size_t c = next.fetch_add(1);
      if (c >= out.size()) return;
      out[c] = run_one(w, c, sets);
    }
  };
  const unsigned n = static_cast<unsigned>(std::min<std::size_t>(jobs_, out.size()));
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < n; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  runs_ += out.size();
  return out;
}

double to_value(const TuneParameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  double x = p.log ? std::exp(std::log(p.min) + u * (std::log(p.max) - std::log(p.min))) : p.min + u * (p.max - p.min);
  if (p.integer) x = std::round(x);
  return std::clamp(x, p.min, p.max);
}

double to_unit(const TuneParameter& p, double x) {
  x = std::clamp(x, p.min, p.max);
  return p.log ? (std::log(x) - std::log(p.min)) / (std::log(p.max) - std::log(p.min)) : (x - p.min) / (p.max - p.min);
}

Json evaluation_json(const Evaluation& e) {
  Json j = Json::object();
  j["phase"] = e.phase;
  Json u = Json::array(), x = Json::array(), s = Json::array(), c = Json::array();
  for (double v : e.u) u.push_back(v);
  for (double v : e.x) x.push_back(v);
  for (double v : e.slack) s.push_back(v);
  for (double v : e.case_objective) c.push_back(v);
  j["u"] = u;
  j["x"] = x;
  j["objective"] = e.objective;
  j["violation"] = e.violation;
  j["slack"] = s;
  j["penalized"] = e.penalized;
  j["feasible"] = e.feasible;
  j["case_objective"] = c;
  if (!e.error.empty()) j["error"] = e.error;
  return j;
}

namespace {

bool numbers(const Json* a, std::size_t n, std::vector<double>& out) {
  if (!a || a->kind() != Json::Kind::array || a->elements().size() != n) return false;
  out.clear();
  for (const auto& v : a->elements()) {
    if (v.kind() != Json::Kind::number) return false;
    out.push_back(v.number());
  }
  return true;
}

Evaluation evaluation_of(const Json& j, std::size_t np, std::size_t nc, const std::string& where) {
  Evaluation e;
  const Json* ph = j.find("phase");
  const Json* ob = j.find("objective");
  const Json* vi = j.find("violation");
  const Json* pe = j.find("penalized");
  const Json* fe = j.find("feasible");
  const Json* co = j.find("case_objective");
  const bool ok = ph && ph->kind() == Json::Kind::string && numbers(j.find("u"), np, e.u) &&
                  numbers(j.find("x"), np, e.x) && numbers(j.find("slack"), nc, e.slack) && pe &&
                  pe->kind() == Json::Kind::number && vi && vi->kind() == Json::Kind::number && fe &&
                  fe->kind() == Json::Kind::boolean && co && co->kind() == Json::Kind::array &&
                  co->elements().size() <= limits::kMatrixCases;
  if (!ok) throw InputError(where + ": not a tune journal entry of this tuning file (its fields differ)");
  e.phase = ph->string();
  e.objective = ob && ob->kind() == Json::Kind::number ? ob->number() : std::nan("");
  e.violation = vi->number();
  e.penalized = pe->number();
  e.feasible = fe->boolean();
  for (const auto& v : co->elements())
    e.case_objective.push_back(v.kind() == Json::Kind::number ? v.number() : std::nan(""));
  if (const Json* er = j.find("error"); er && er->kind() == Json::Kind::string) e.error = er->string();
  return e;
}

}  // namespace

Journal::Journal(const std::string& file, const std::string& key, std::size_t np, std::size_t nc, bool resume)
    : file_(file) {
  std::string text, err;
  if (resume && read_regular_file(file, limits::kResultsFileBytes, "tune journals", text, err)) {
    std::size_t pos = 0, line = 0;
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) break;  // a partial last line: the run was killed while writing it
      const std::string row = text.substr(pos, nl - pos);
      pos = nl + 1;
      const std::string where = file + ":" + std::to_string(++line);
      const Json j = matrix::parse_json(row, where);
      if (line == 1) {
        const Json* k = j.find("key");
        if (!k || k->kind() != Json::Kind::string || k->string() != key)
          throw InputError(file +
                           ": the journal is of another tuning file or other scenarios (changed since?); "
                           "start again in a new folder");
        continue;
      }
      recorded_.push_back(evaluation_of(j, np, nc, where));
    }
    // Drop a partial last line before appending: the next entry must start on a line of its own.
    if (pos < text.size() && !recorded_.empty()) {
      std::error_code ec;
      std::filesystem::resize_file(file, pos, ec);
      if (ec) throw InputError("cannot truncate the partial last line of '" + file + "': " + ec.message());
    }
  }
  f_ = std::fopen(file.c_str(), recorded_.empty() ? "w" : "a");
  if (!f_) throw InputError("cannot write '" + file + "'");
  if (recorded_.empty()) {
    Json h = Json::object();
    h["hevsim_tune_journal"] = 1;
    h["key"] = key;
    std::fprintf(f_, "%s\n", h.dump(0).c_str());
    std::fflush(f_);
  }
}

Journal::~Journal() {
  if (f_) std::fclose(f_);
}

void Journal::append(const Evaluation& e) {
  std::fprintf(f_, "%s\n", evaluation_json(e).dump(0).c_str());
  std::fflush(f_);
}

}  // namespace hevsim::study::detail
