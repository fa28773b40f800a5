// Scenario matrices, part 3: validating every case, then running them on a thread pool with
// resume and shards. A first case runs alone to check the metric paths before the rest.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"
#include "matrix_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {
namespace {

std::string fmt_s(double s) {
  char b[32];
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0fs", s);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return b;
}

/// Progress on stderr: a bar with ETA on a terminal, one plain line per case otherwise.
class Progress {
 public:
  Progress(std::size_t total, bool quiet)
      : total_(total), quiet_(quiet), tty_(::isatty(fileno(stderr)) == 1), t0_(std::chrono::steady_clock::now()) {}
  void done(const std::string& id, bool ok, double secs, const std::string& err, std::size_t warnings) {
    std::lock_guard<std::mutex> lock(mu_);
    ++n_;
    failed_ += !ok;
    if (quiet_ && ok) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = n_ ? el / static_cast<double>(n_) * static_cast<double>(total_ - n_) : 0;
    if (tty_) {
      if (!ok) std::fprintf(stderr, "\r\033[Kmatrix: FAILED %s: %s\n", id.c_str(), excerpt(err, 2000).c_str());
      if (quiet_) return;
      const int w = 30;
      const int fill = total_ ? static_cast<int>(w * n_ / total_) : w;
      std::string bar(static_cast<std::size_t>(fill), '#');
      bar.append(static_cast<std::size_t>(w - fill), '.');
      std::fprintf(stderr, "\r\033[K[%s] %zu/%zu%s  ETA %s", bar.c_str(), n_, total_,
                   failed_ ? (" (" + std::to_string(failed_) + " failed)").c_str() : "", fmt_s(eta).c_str());
      if (n_ == total_) std::fprintf(stderr, "\n");
    } else {
      if (ok)
        std::fprintf(
            stderr, "matrix: [%zu/%zu] ok %s (%.2f s%s) ETA %s\n", n_, total_, id.c_str(), secs,
            warnings ? (", " + std::to_string(warnings) + (warnings == 1 ? " warning" : " warnings")).c_str() : "",
            fmt_s(eta).c_str());
      else
        std::fprintf(stderr, "matrix: [%zu/%zu] FAILED %s: %s\n", n_, total_, id.c_str(), excerpt(err, 2000).c_str());
    }
    std::fflush(stderr);
  }

 private:
  std::mutex mu_;
  std::size_t total_, n_ = 0, failed_ = 0;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
};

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
void check_metrics(const Matrix& m, const Json& summary, const std::string& id) {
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
      std::cerr << m.metric_marks[i].str() << ": warning: metrics: '" << excerpt(m.metrics[i], 80)
                << "' is not in the summary of case " << id
                << "; cases without it are recorded as failed (their folders are kept)\n";
  }
  d.throw_if_any();
}

struct CaseResult {
  std::string error;
  std::vector<std::string> warnings;  ///< the plant check's, kept for a run that then fails
  std::optional<CaseOutput> output;
  double seconds = 0;
};

/// Builds, checks and runs one case. With `case_dir`, its time series streams into the case's
/// temporary folder (committed by finish_case); without (the probe run before any folder
/// exists), it stays in memory as text. `threads`: each case's share of the cores.
CaseResult run_case(const Matrix& m, const MatrixCase& c, const Value& res, const Registry& reg,
                    const fs::path* case_dir, unsigned threads) {
  CaseResult cr;
  const auto c0 = std::chrono::steady_clock::now();
  try {
    Plant plant = build_plant(res, reg, threads);
    const std::vector<Diagnostic> warnings = check_plant(plant, res, false);
    for (const auto& w : warnings) cr.warnings.push_back(w.path.empty() ? w.message : w.path + ": " + w.message);
    const Value* nm = res.find("name");
    std::unique_ptr<AtomicDir> folder;
    if (case_dir) folder = std::make_unique<AtomicDir>(case_dir->string(), true);
    std::string text;
    CsvWriter ts = case_timeseries(folder.get(), text, plant, threads);
    Recording rec;
    rec.memory = false;
    rec.sink = &ts;
    RunResult r = run_plant(plant, nm ? nm->text() : fs::path(c.base).stem().string(), rec);
    r.summary["scenario"]["file"] = c.base;
    add_warnings(r.summary, warnings);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    cr.output = case_output(m, c, res, r, secs);
    if (folder) {
      cr.output->streamed_bytes = ts.bytes();
      cr.output->streamed_fnv1a64 = ts.fnv1a64();
      cr.output->folder = std::move(folder);
    } else {
      cr.output->files["timeseries.csv"] = std::move(text);
    }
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

std::vector<Value> validate_cases(const Matrix& m, Registry& reg) {
  std::vector<Value> resolved;
  Diagnostics all;
  std::map<std::string, std::size_t> first;  // same problem in many cases: reported once
  std::vector<Diagnostic> out;
  std::vector<std::vector<std::string>> in_cases;
  for (const auto& c : m.cases) {
    Diagnostics d;
    resolved.push_back(resolve_case(c, reg, d));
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

int list_matrix(const std::string& file, bool validate) {
  const Matrix m = load_matrix(file);
  if (validate) {
    Registry reg;
    reg.load_default();
    validate_cases(m, reg);
  }
  for (const auto& c : m.cases) {
    std::string ov;
    for (const auto& x : c.overrides) ov += (ov.empty() ? "" : " ") + x.key + "=" + x.text;
    std::cout << c.id << "\t" << ov << "\n";
  }
  if (validate) std::cout << file << ": ok (" << m.cases.size() << " cases)\n";
  return 0;
}

namespace {

/// An output folder `run` may use: new, empty, or (with --resume) a hevsim matrix output. True
/// when it holds earlier results.
bool check_matrix_out(const MatrixRunOptions& o) {
  std::error_code ec;
  const fs::path out(o.out);
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw std::invalid_argument("output path '" + o.out + "' exists and is not a directory");
  const bool existing = fs::exists(out, ec) && !fs::is_empty(out, ec);
  if (existing && !o.resume)
    throw std::invalid_argument("output directory '" + o.out +
                                "' exists and is not empty; pass --resume to continue it or choose another");
  if (existing && !is_hevsim_output(o.out))
    throw std::invalid_argument("output directory '" + o.out + "' is not a hevsim output (it has no " + kOutputMarker +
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

ShardPlan plan_shard(const Matrix& m, const MatrixRunOptions& o, const std::vector<Value>& resolved,
                     const Registry& reg, bool existing) {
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
void finish_case(const Matrix& m, const MatrixCase& c, const fs::path& cases_dir, Json& row, CaseResult& cr,
                 const std::string& in_hash, Progress& progress) {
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
  progress.done(c.id, err.empty(), cr.seconds, err, w ? w->elements().size() : 0);
}

}  // namespace

int run_matrix(const MatrixRunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Matrix m = load_matrix(o.matrix);
  Registry reg;
  reg.load_default();
  // Validation loads every case's plugin_paths, so the registry is complete (and then read-only).
  const std::vector<Value> resolved = validate_cases(m, reg);
  const bool existing = check_matrix_out(o);
  ShardPlan sp = plan_shard(m, o, resolved, reg, existing);

  // Cores handed out: each of the jobs running at once gets an equal share, unless HEVSIM_THREADS
  // says how many threads every run may use.
  const std::size_t running =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)), std::max<std::size_t>(1, sp.pending.size()));
  const unsigned case_threads =
      threads_from_environment() ? run_threads() : std::max(1u, run_threads() / static_cast<unsigned>(running));

  // The metric paths, checked on one case before the others run (and before anything is written).
  const auto r0 = std::chrono::steady_clock::now();
  std::optional<CaseResult> first;
  if (!m.metrics.empty()) {
    if (sp.probe) {
      check_metrics(m, *sp.probe, sp.probe_id);
    } else if (!sp.pending.empty()) {
      const std::size_t i = sp.mine[sp.pending.front()];
      first = run_case(m, m.cases[i], resolved[i], reg, nullptr, case_threads);
      if (first->output) check_metrics(m, first->output->summary, m.cases[i].id);
    }
  }

  std::error_code ec;
  const fs::path out(o.out), cases_dir = out / "cases";
  fs::create_directories(cases_dir, ec);
  if (ec) throw std::invalid_argument("cannot create '" + cases_dir.string() + "': " + ec.message());
  if (!is_hevsim_output(o.out))
    write_file_atomic((out / kOutputMarker).string(), output_marker_text("hevsim matrix run"));
  // Temporaries of killed runs (the case folders themselves appear only whole).
  remove_stale_temporaries(cases_dir.string());
  remove_stale_temporaries(o.out, "results.json");
  remove_stale_temporaries(o.out, "results.csv");

  Progress progress(sp.pending.size(), o.quiet);
  auto finish = [&](std::size_t j, CaseResult& cr) {
    finish_case(m, m.cases[sp.mine[j]], cases_dir, sp.rows[j], cr, sp.hashes[j], progress);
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
      const std::size_t j = sp.pending[p];
      const fs::path dir = cases_dir / m.cases[sp.mine[j]].id;
      CaseResult cr = run_case(m, m.cases[sp.mine[j]], resolved[sp.mine[j]], reg, &dir, case_threads);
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

  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string shard = o.sharded ? std::to_string(o.shard_k) + "/" + std::to_string(o.shard_n) : "all";
  const Json results = results_json(m, sp.rows, shard, wall, run_s);
  write_results(o.out, results);
  const std::size_t failed = static_cast<std::size_t>(results.find("counts")->find("failed")->number());
  const std::size_t warned = static_cast<std::size_t>(results.find("counts")->find("with_warnings")->number());
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.2f", wall);
  std::cerr << "matrix: " << sp.rows.size() << " cases (" << sp.resumed << " resumed), " << sp.rows.size() - failed
            << " ok, " << failed << " failed" << (warned ? ", " + std::to_string(warned) + " with warnings" : "")
            << ", " << secs << " s -> " << o.out << "/results.csv\n";
  return failed ? 1 : 0;
}

}  // namespace hevsim::kernel
