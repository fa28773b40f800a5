// Scenario matrices, part 3: validating every case, then running them on a thread pool with
// resume and shards. A first case runs alone to check the metric paths before the rest.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/session.hpp"
#include "kernel/yaml_io.hpp"
#include "matrix_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

/// Every numeric key path of a summary ("energy.fuel_kwh"), for "did you mean".
void number_paths(const Json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& kv : j.members()) {
    const std::string p = prefix.empty() ? kv.first : prefix + "." + kv.first;
    if (kv.second.kind() == Json::Kind::number)
      out.push_back(p);
    else if (kv.second.is_object())
      number_paths(kv.second, p, out);
  }
}

/// The metrics against a first case's summary, before the other cases run: a metric that summary
/// lacks but nearly names (a typo) is an error at its line in the matrix file; one it lacks
/// entirely may belong to other cases' plugins (a warning).
void check_metrics(const Matrix& m, const Json& summary, const std::string& id, Events& ev) {
  std::vector<std::string> paths;
  number_paths(summary, "", paths);
  Diagnostics d;
  for (std::size_t i = 0; i < m.metrics.size(); ++i) {
    const Json* v = summary.find_path(m.metrics[i]);
    if (v && v->kind() == Json::Kind::number) continue;
    const std::string dym = did_you_mean(m.metrics[i], paths);
    if (!dym.empty())
      d.error(m.metric_marks[i], "metrics",
              "'" + excerpt(m.metrics[i], 80) + "' is not a number in the summary of case " + id + " (did you mean '" +
                  dym + "'?)");
    else
      ev.warning(m.metric_marks[i].str() + ": warning: metrics: '" + excerpt(m.metrics[i], 80) +
                 "' is not in the summary of case " + id +
                 "; cases without it are recorded as failed (their folders are kept)");
  }
  d.throw_if_any();
}

struct CaseResult {
  std::string error;
  std::vector<std::string> warnings;  ///< the plant check's, kept for a run that then fails
  std::optional<CaseOutput> output;
  double seconds = 0;
};

/// Builds, checks and runs one case through the session. With `case_dir`, its time series streams
/// into the case's temporary folder (committed by finish_case); without (the probe run before any
/// folder exists), the folder is kept in memory. `threads`: each case's share of the cores.
CaseResult run_case(Session& session, const Matrix& m, const MatrixCase& c, const Value& res, const fs::path* case_dir,
                    unsigned threads) {
  CaseResult cr;
  const auto c0 = std::chrono::steady_clock::now();
  try {
    PrepareOptions po;
    po.threads = threads;
    Prepared p = session.prepare_resolved(res, c.base, po);
    for (const auto& w : p.warnings) cr.warnings.push_back(w.path.empty() ? w.message : w.path + ": " + w.message);
    auto folder = case_dir ? std::make_unique<RunFolder>(case_dir->string(), true) : std::make_unique<RunFolder>();
    folder->hash_files(true);
    RunOutputs outs;
    outs.folder = folder.get();
    outs.context = "Matrix: " + absolute(m.file) + ", case " + c.id;
    const RunResult r = session.run(p, outs);
    CaseOutput o;
    o.summary = r.json();
    o.folder = std::move(folder);
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    cr.output = std::move(o);
  } catch (const ConfigError& e) {
    for (const auto& x : e.diagnostics()) cr.error += (cr.error.empty() ? "" : "; ") + x.str();
  } catch (const std::exception& e) {
    cr.error = e.what();
  } catch (...) {
    cr.error = "unknown exception";
  }
  cr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  return cr;
}

}  // namespace

Events::~Events() = default;

std::vector<Value> validate_cases(const Matrix& m, Session& session, const ResolveOptions& opts) {
  std::vector<Value> resolved;
  Diagnostics all;
  std::map<std::string, std::size_t> first;  // same problem in many cases: reported once
  std::vector<Diagnostic> out;
  std::vector<std::vector<std::string>> in_cases;
  for (const auto& c : m.cases) {
    Diagnostics d;
    resolved.push_back(resolve_case(c, session, opts, d));
    for (Diagnostic x : d.list()) {
      const std::string tag = " [case " + c.id + "]";
      if (x.message.size() >= tag.size() && x.message.compare(x.message.size() - tag.size(), tag.size(), tag) == 0)
        x.message.resize(x.message.size() - tag.size());
      const std::string key = x.str();
      auto it = first.find(key);
      if (it == first.end()) {
        first.emplace(key, out.size());
        out.push_back(x);
        in_cases.push_back({c.id});
      } else {
        in_cases[it->second].push_back(c.id);
      }
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    Diagnostic x = out[i];
    const auto& ids = in_cases[i];
    if (ids.size() == 1)
      x.message += " [case " + ids[0] + "]";
    else if (ids.size() == m.cases.size())
      x.message += " [all " + std::to_string(ids.size()) + " cases]";
    else
      x.message += " [cases " + ids[0] + ", " + ids[1] +
                   (ids.size() > 2 ? " and " + std::to_string(ids.size() - 2) + " more" : "") + "]";
    all.add(x);
  }
  all.throw_if_any();
  return resolved;
}

std::vector<ListedCase> list_matrix(Session& session, const std::string& file, bool validate,
                                    const ResolveOptions& opts) {
  const Matrix m = load_matrix(file);
  if (validate) validate_cases(m, session, opts);
  std::vector<ListedCase> out;
  for (const auto& c : m.cases) {
    std::string ov;
    for (const auto& x : c.overrides) ov += (ov.empty() ? "" : " ") + x.key + "=" + x.text;
    out.push_back({c.id, ov});
  }
  return out;
}

namespace {

/// An output folder `run` may use: new, empty, or (with --resume) a hevsim matrix output. True
/// when it holds earlier results.
bool check_matrix_out(const RunOptions& o) {
  std::error_code ec;
  const fs::path out(o.out);
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError("output path '" + o.out + "' exists and is not a directory");
  const bool existing = fs::exists(out, ec) && !fs::is_empty(out, ec);
  if (existing && !o.resume)
    throw InputError("output directory '" + o.out +
                     "' exists and is not empty; pass --resume to continue it or choose another");
  if (existing && !is_hevsim_output(o.out))
    throw InputError("output directory '" + o.out + "' is not a hevsim output (it has no " + kOutputMarker +
                     " marker); --resume continues only a folder hevsim wrote");
  return existing;
}

/// The cases of one shard: their rows, input hashes, which are kept from an earlier run (with
/// --resume) and which must run, and a summary to check the metrics on.
struct ShardPlan {
  std::vector<std::size_t> mine;  ///< case indexes of this shard
  std::vector<Json> rows;
  std::vector<std::string> hashes;
  std::vector<std::size_t> pending;  ///< indexes into `mine` still to run
  std::size_t resumed = 0;
  std::optional<Json> probe;
  std::string probe_id;
};

ShardPlan plan_shard(const Matrix& m, const RunOptions& o, const std::vector<Value>& resolved, const Registry& reg,
                     bool existing) {
  ShardPlan sp;
  for (std::size_t i = 0; i < m.cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(o.shard_n)) == o.shard_k) sp.mine.push_back(i);
  sp.rows.resize(sp.mine.size());
  sp.hashes.resize(sp.mine.size());
  const fs::path cases_dir = fs::path(o.out) / "cases";
  for (std::size_t j = 0; j < sp.mine.size(); ++j) {
    const MatrixCase& c = m.cases[sp.mine[j]];
    sp.rows[j] = make_row(c, m.metrics);
    sp.hashes[j] = input_hash(resolved[sp.mine[j]], reg);
    double secs = 0;
    std::optional<Json> summary = existing ? complete_case(cases_dir / c.id, c, sp.hashes[j], secs) : std::nullopt;
    if (!summary) {
      sp.pending.push_back(j);
      continue;
    }
    const std::string err = fill_metrics(sp.rows[j], *summary, m.metrics);
    sp.rows[j]["status"] = err.empty() ? "ok" : "failed";
    sp.rows[j]["error"] = err;
    sp.rows[j]["seconds"] = secs;
    ++sp.resumed;
    if (!sp.probe) {
      sp.probe = std::move(summary);
      sp.probe_id = c.id;
    }
  }
  return sp;
}

/// Records a case's result in its row and writes its folder (also when a metric is missing: the
/// run succeeded and its outputs show why).
/// Counts finished cases and tells the caller, one case at a time.
class Tally {
 public:
  Tally(std::size_t total, Events* ev) : total_(total), ev_(ev) {}
  void done(const std::string& id, bool ok, double secs, const std::string& err, std::size_t warnings) {
    std::lock_guard<std::mutex> lock(mu_);
    ++n_;
    if (ev_) ev_->case_done({id, ok, secs, err, warnings, n_, total_});
  }

 private:
  std::mutex mu_;
  std::size_t total_, n_ = 0;
  Events* ev_;
};

/// Records a case's result in its row and writes its folder (also when a metric is missing: the
/// run succeeded and its outputs show why).
void finish_case(const Matrix& m, const MatrixCase& c, const fs::path& cases_dir, Json& row, CaseResult& cr,
                 const std::string& in_hash, Tally& tally) {
  std::string err = cr.error;
  if (cr.output) {
    err = fill_metrics(row, cr.output->summary, m.metrics);
    try {
      write_case(cases_dir / c.id, c, *cr.output, in_hash);
    } catch (const std::exception& e) {
      err = e.what();
    }
  } else if (!cr.warnings.empty()) {
    Json w = Json::array();
    for (const auto& x : cr.warnings) w.push_back(x);
    row["warnings"] = w;
  }
  row["status"] = err.empty() ? "ok" : "failed";
  row["error"] = err;
  row["seconds"] = cr.seconds;
  const Json* w = row.find("warnings");
  tally.done(c.id, err.empty(), cr.seconds, err, w ? w->elements().size() : 0);
}

/// Makes OUT/cases/ and the marker, and removes temporaries of killed runs (the case folders
/// themselves appear only whole).
fs::path prepare_out(const RunOptions& o) {
  std::error_code ec;
  const fs::path out(o.out), cases_dir = out / "cases";
  fs::create_directories(cases_dir, ec);
  if (ec) throw InputError("cannot create '" + cases_dir.string() + "': " + ec.message());
  if (!is_hevsim_output(o.out))
    write_file_atomic((out / kOutputMarker).string(), output_marker_text("hevsim matrix run"));
  remove_stale_temporaries(cases_dir.string());
  remove_stale_temporaries(o.out, "results.json");
  remove_stale_temporaries(o.out, "results.csv");
  return cases_dir;
}

/// The pending cases of a shard, `jobs` at a time; `first` (the probe) is finished already run.
void run_pending(Session& session, const Matrix& m, const std::vector<Value>& resolved, ShardPlan& sp,
                 const fs::path& cases_dir, const RunOptions& o, unsigned case_threads,
                 std::optional<CaseResult>& first, Events* events) {
  Tally tally(sp.pending.size(), events);
  auto finish = [&](std::size_t j, CaseResult& cr) {
    finish_case(m, m.cases[sp.mine[j]], cases_dir, sp.rows[j], cr, sp.hashes[j], tally);
  };
  std::size_t start = 0;
  if (first) {
    finish(sp.pending.front(), *first);
    start = 1;
  }
  std::atomic<std::size_t> next{start};
  auto worker = [&] {
    for (;;) {
      const std::size_t p = next.fetch_add(1);
      if (p >= sp.pending.size()) return;
      const std::size_t j = sp.pending[p], i = sp.mine[j];
      const fs::path dir = cases_dir / m.cases[i].id;
      CaseResult cr = run_case(session, m, m.cases[i], resolved[i], &dir, case_threads);
      finish(j, cr);
    }
  };
  const std::size_t left = sp.pending.size() - std::min(start, sp.pending.size());
  const std::size_t nthreads =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)), std::max<std::size_t>(1, left));
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t + 1 < nthreads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace

RunReport run_matrix(Session& session, const RunOptions& o, Events* events) {
  const auto t0 = std::chrono::steady_clock::now();
  const Matrix m = load_matrix(o.matrix);
  ResolveOptions ro;
  ro.allow_scenario_code = o.allow_scenario_code;
  // Validation loads every case's plugin_paths, so the registry is complete (and then read-only).
  const std::vector<Value> resolved = validate_cases(m, session, ro);
  const bool existing = check_matrix_out(o);
  ShardPlan sp = plan_shard(m, o, resolved, session.registry(), existing);

  // Cores handed out: each of the jobs running at once gets an equal share, unless HEVSIM_THREADS
  // says how many threads every run may use.
  const std::size_t running =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)), std::max<std::size_t>(1, sp.pending.size()));
  const unsigned case_threads =
      threads_from_environment() ? run_threads() : std::max(1u, run_threads() / static_cast<unsigned>(running));

  // The metric paths, checked on one case before the others run (and before anything is written).
  Events quiet;
  Events& ev = events ? *events : quiet;
  const auto r0 = std::chrono::steady_clock::now();
  std::optional<CaseResult> first;
  if (!m.metrics.empty()) {
    if (sp.probe) {
      check_metrics(m, *sp.probe, sp.probe_id, ev);
    } else if (!sp.pending.empty()) {
      const std::size_t i = sp.mine[sp.pending.front()];
      first = run_case(session, m, m.cases[i], resolved[i], nullptr, case_threads);
      if (first->output) check_metrics(m, first->output->summary, m.cases[i].id, ev);
    }
  }
  const fs::path cases_dir = prepare_out(o);
  run_pending(session, m, resolved, sp, cases_dir, o, case_threads, first, events);

  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string shard = o.sharded ? std::to_string(o.shard_k) + "/" + std::to_string(o.shard_n) : "all";
  const Json results = results_json(m, sp.rows, shard, wall, run_s);
  write_results(o.out, results);
  RunReport rep;
  rep.cases = sp.rows.size();
  rep.resumed = sp.resumed;
  rep.failed = static_cast<std::size_t>(results.find("counts")->find("failed")->number());
  rep.ok = rep.cases - rep.failed;
  rep.with_warnings = static_cast<std::size_t>(results.find("counts")->find("with_warnings")->number());
  rep.wall_seconds = wall;
  return rep;
}

}  // namespace hevsim::matrix
