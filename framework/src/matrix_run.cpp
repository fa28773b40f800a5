// Scenario matrices, part 3: validating every case, then running them on a thread pool with
// resume and shards. A first case runs alone to check the metric paths before the rest.
#include "kernel/matrix.hpp"

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <fcntl.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace hevsim::kernel {
namespace {

std::string fmt_s(double s) {
  char b[32];
  if (s < 60) std::snprintf(b, sizeof b, "%.0fs", s);
  else std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return b;
}

/// Progress on stderr: a bar with ETA on a terminal, one plain line per case otherwise.
class Progress {
public:
  Progress(std::size_t total, bool quiet) : total_(total), quiet_(quiet), tty_(::isatty(fileno(stderr)) == 1),
                                            t0_(std::chrono::steady_clock::now()) {}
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
        std::fprintf(stderr, "matrix: [%zu/%zu] ok %s (%.2f s%s) ETA %s\n", n_, total_, id.c_str(), secs,
                     warnings ? (", " + std::to_string(warnings) + (warnings == 1 ? " warning" : " warnings")).c_str() : "",
                     fmt_s(eta).c_str());
      else std::fprintf(stderr, "matrix: [%zu/%zu] FAILED %s: %s\n", n_, total_, id.c_str(), excerpt(err, 2000).c_str());
    }
    std::fflush(stderr);
  }

private:
  std::mutex mu_;
  std::size_t total_, n_ = 0, failed_ = 0;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
};


// ---- inputs and outputs of one case ------------------------------------------------------------

std::uint64_t fnv1a64(const char* p, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

std::string hex16(std::uint64_t h) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

/// Content hash and size of a regular file, read in pieces (a time series may be large); false
/// when it is not one.
bool hash_file(const fs::path& p, std::string& hash, std::uintmax_t& bytes) {
  std::error_code ec;
  if (fs::symlink_status(p, ec).type() != fs::file_type::regular) return false;
  const int fd = ::open(p.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  std::uint64_t h = 14695981039346656037ull;
  bytes = 0;
  char buf[1 << 16];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) {
    h = fnv1a64(buf, static_cast<std::size_t>(n), h);
    bytes += static_cast<std::uintmax_t>(n);
  }
  ::close(fd);
  if (n < 0) return false;
  hash = hex16(h);
  return true;
}

/// The data files a resolved section names (its path parameters, and those of nested sections).
void data_files(const Value& section, const Registry& reg, std::vector<std::string>& out) {
  if (!section.is_map()) return;
  const Value* t = section.find("type");
  const TypeInfo* ti = t && t->is_scalar() ? reg.find(t->text()) : nullptr;
  if (!ti) return;
  for (const auto& p : ti->spec.params()) {
    const Value* v = section.find(p.key);
    if (!v) continue;
    if (p.kind == ParamKind::path && v->is_scalar()) out.push_back(v->text());
    if (p.kind == ParamKind::section) data_files(*v, reg, out);
    if (p.kind == ParamKind::section_list && v->is_sequence())
      for (const auto& it : v->items()) data_files(it, reg, out);
  }
}

/// What a case's results depend on: its resolved scenario (extended files merged in) and the
/// content of every data file it names. Recorded in case.json; --resume reruns on a change.
std::string input_hash(const Value& resolved, const Registry& reg) {
  const std::string text = emit_yaml(resolved);
  std::uint64_t h = fnv1a64(text.data(), text.size());
  std::vector<std::string> files;
  for (const auto& e : resolved.entries()) {
    if (e.value.is_map()) data_files(e.value, reg, files);
    if (e.value.is_sequence())
      for (const auto& it : e.value.items()) data_files(it, reg, files);
  }
  for (const auto& f : files) {
    std::string content, err;
    h = fnv1a64(f.data(), f.size() + 1, h);  // the name and its terminating NUL
    if (read_regular_file(f, limits::kDataFileBytes, "data files", content, err)) h = fnv1a64(content.data(), content.size(), h);
    else h = fnv1a64(err.data(), err.size(), h);
  }
  return hex16(h);
}

const char* const kCaseFiles[] = {"scenario.resolved.yaml", "timeseries.csv", "summary.json"};

/// The outputs of one case before they are written.
struct CaseOutput {
  std::map<std::string, std::string> files;  ///< name -> content
  Json summary;
  double seconds = 0;
};

CaseOutput case_output(const Matrix& m, const MatrixCase& c, const Value& res, RunResult& r, double secs) {
  CaseOutput o;
  const std::string header = "Fully resolved scenario written by hevsim matrix: every default filled in, paths absolute.\n"
                             "Matrix: " + absolute(m.file) + ", case " + c.id + "\nSource: " + c.base +
                             "\nRun it again with: hevsim run scenario.resolved.yaml --out DIR";
  o.files["scenario.resolved.yaml"] = emit_yaml(res, header);
  o.files["timeseries.csv"] = timeseries_csv(r.series);
  o.files["summary.json"] = r.summary.dump(2);
  o.summary = r.summary;
  o.seconds = secs;
  return o;
}

/// Writes the case folder atomically; case.json records the inputs' hash and each file's size and
/// hash, so --resume can tell a whole folder from a damaged or stale one.
void write_case(const fs::path& dir, const MatrixCase& c, const CaseOutput& o, const std::string& in_hash) {
  AtomicDir out(dir.string(), true);
  Json files = Json::object();
  for (const char* name : kCaseFiles) {
    const std::string& content = o.files.at(name);
    out.write(name, content);
    Json f = Json::object();
    f["bytes"] = static_cast<unsigned long long>(content.size());
    f["fnv1a64"] = hex16(fnv1a64(content.data(), content.size()));
    files[name] = f;
  }
  Json cj = Json::object();
  cj["id"] = c.id;
  cj["base"] = c.base;
  cj["overrides"] = overrides_json(c);
  cj["input_hash"] = in_hash;
  cj["files"] = files;
  cj["seconds"] = o.seconds;
  out.write("case.json", cj.dump(2));
  out.commit();
}

/// A case folder --resume may keep: a hevsim output of this case, with these inputs, every file
/// whole. Returns its summary.
std::optional<Json> complete_case(const fs::path& dir, const MatrixCase& c, const std::string& in_hash, double& seconds) {
  if (!is_hevsim_output(dir.string())) return std::nullopt;
  try {
    const Json cj = read_json_file((dir / "case.json").string(), "case files");
    const Json* id = cj.find("id");
    const Json* base = cj.find("base");
    const Json* ov = cj.find("overrides");
    const Json* ih = cj.find("input_hash");
    const Json* files = cj.find("files");
    if (!id || !base || !ov || !ih || !files || id->string() != c.id || base->string() != c.base ||
        ov->dump(0) != overrides_json(c).dump(0) || ih->string() != in_hash)
      return std::nullopt;
    for (const char* name : kCaseFiles) {
      const Json* f = files->find(name);
      const Json* b = f ? f->find("bytes") : nullptr;
      const Json* h = f ? f->find("fnv1a64") : nullptr;
      std::string hash;
      std::uintmax_t bytes = 0;
      if (!b || !h || !hash_file(dir / name, hash, bytes) || static_cast<double>(bytes) != b->number() || hash != h->string())
        return std::nullopt;
    }
    if (const Json* s = cj.find("seconds")) seconds = s->number();
    return read_json_file((dir / "summary.json").string(), "summary files");
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// Every numeric key path of a summary ("energy.fuel_kwh"), for "did you mean".
void number_paths(const Json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& kv : j.members()) {
    const std::string p = prefix.empty() ? kv.first : prefix + "." + kv.first;
    if (kv.second.kind() == Json::Kind::number) out.push_back(p);
    else if (kv.second.is_object()) number_paths(kv.second, p, out);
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
      d.error(m.metric_marks[i], "metrics", "'" + excerpt(m.metrics[i], 80) + "' is not a number in the summary of case " + id +
                                                " (did you mean '" + dym + "'?)");
    else
      std::cerr << m.metric_marks[i].str() << ": warning: metrics: '" << excerpt(m.metrics[i], 80) << "' is not in the summary of case "
                << id << "; cases without it are recorded as failed (their folders are kept)\n";
  }
  d.throw_if_any();
}

struct CaseResult {
  std::string error;
  std::vector<std::string> warnings;  ///< the plant check's, kept for a run that then fails
  std::optional<CaseOutput> output;
  double seconds = 0;
};

/// Builds, checks and runs one case; the outputs stay in memory.
CaseResult run_case(const Matrix& m, const MatrixCase& c, const Value& res, const Registry& reg) {
  CaseResult cr;
  const auto c0 = std::chrono::steady_clock::now();
  try {
    Plant plant = build_plant(res, reg);
    const std::vector<Diagnostic> warnings = check_plant(plant, res, false);
    for (const auto& w : warnings) cr.warnings.push_back(w.path.empty() ? w.message : w.path + ": " + w.message);
    const Value* nm = res.find("name");
    RunResult r = run_plant(plant, nm ? nm->text() : fs::path(c.base).stem().string());
    r.summary["scenario"]["file"] = c.base;
    add_warnings(r.summary, warnings);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    cr.output = case_output(m, c, res, r, secs);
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
    if (ids.size() == 1) x.message += " [case " + ids[0] + "]";
    else if (ids.size() == m.cases.size()) x.message += " [all " + std::to_string(ids.size()) + " cases]";
    else x.message += " [cases " + ids[0] + ", " + ids[1] + (ids.size() > 2 ? " and " + std::to_string(ids.size() - 2) + " more" : "") + "]";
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

int run_matrix(const MatrixRunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Matrix m = load_matrix(o.matrix);
  Registry reg;
  reg.load_default();
  // Validation loads every case's plugin_paths, so the registry is complete (and then read-only).
  const std::vector<Value> resolved = validate_cases(m, reg);

  std::error_code ec;
  const fs::path out(o.out), cases_dir = out / "cases";
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw std::invalid_argument("output path '" + o.out + "' exists and is not a directory");
  const bool existing = fs::exists(out, ec) && !fs::is_empty(out, ec);
  if (existing && !o.resume)
    throw std::invalid_argument("output directory '" + o.out + "' exists and is not empty; pass --resume to continue it or choose another");
  if (existing && !is_hevsim_output(o.out))
    throw std::invalid_argument("output directory '" + o.out + "' is not a hevsim output (it has no " + kOutputMarker +
                                " marker); --resume continues only a folder hevsim wrote");

  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < m.cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(o.shard_n)) == o.shard_k) mine.push_back(i);
  std::vector<Json> rows(mine.size());
  std::vector<std::string> hashes(mine.size());
  std::vector<std::size_t> pending;
  std::size_t resumed = 0;
  std::optional<Json> probe;
  std::string probe_id;
  for (std::size_t j = 0; j < mine.size(); ++j) {
    const MatrixCase& c = m.cases[mine[j]];
    rows[j] = make_row(c, m.metrics);
    hashes[j] = input_hash(resolved[mine[j]], reg);
    double secs = 0;
    if (existing) {
      if (std::optional<Json> summary = complete_case(cases_dir / c.id, c, hashes[j], secs)) {
        const std::string err = fill_metrics(rows[j], *summary, m.metrics);
        rows[j]["status"] = err.empty() ? "ok" : "failed";
        rows[j]["error"] = err;
        rows[j]["seconds"] = secs;
        ++resumed;
        if (!probe) {
          probe = *summary;
          probe_id = c.id;
        }
        continue;
      }
    }
    pending.push_back(j);
  }

  // The metric paths, checked on one case before the others run (and before anything is written).
  const auto r0 = std::chrono::steady_clock::now();
  std::optional<CaseResult> first;
  if (!m.metrics.empty()) {
    if (probe) {
      check_metrics(m, *probe, probe_id);
    } else if (!pending.empty()) {
      const std::size_t j = pending.front();
      first = run_case(m, m.cases[mine[j]], resolved[mine[j]], reg);
      if (first->output) check_metrics(m, first->output->summary, m.cases[mine[j]].id);
    }
  }

  fs::create_directories(cases_dir, ec);
  if (ec) throw std::invalid_argument("cannot create '" + cases_dir.string() + "': " + ec.message());
  if (!is_hevsim_output(o.out)) write_file_atomic((out / kOutputMarker).string(), output_marker_text("hevsim matrix run"));
  // Temporaries of killed runs (the case folders themselves appear only whole).
  remove_stale_temporaries(cases_dir.string());
  remove_stale_temporaries(o.out, "results.json");
  remove_stale_temporaries(o.out, "results.csv");

  Progress progress(pending.size(), o.quiet);
  auto finish = [&](std::size_t j, CaseResult& cr) {
    const MatrixCase& c = m.cases[mine[j]];
    Json& row = rows[j];
    std::string err = cr.error;
    if (cr.output) {
      err = fill_metrics(row, cr.output->summary, m.metrics);
      // Why written even when a metric is missing: the run succeeded; its outputs show why.
      try {
        write_case(cases_dir / c.id, c, *cr.output, hashes[j]);
      } catch (const std::exception& e) {
        err = e.what();
      }
    }
    if (!cr.output && !cr.warnings.empty()) {
      Json w = Json::array();
      for (const auto& x : cr.warnings) w.push_back(x);
      row["warnings"] = w;
    }
    row["status"] = err.empty() ? "ok" : "failed";
    row["error"] = err;
    row["seconds"] = cr.seconds;
    const Json* w = row.find("warnings");
    progress.done(c.id, err.empty(), cr.seconds, err, w ? w->elements().size() : 0);
  };
  std::size_t start = 0;
  if (first) {
    finish(pending.front(), *first);
    start = 1;
  }
  std::atomic<std::size_t> next{start};
  auto worker = [&] {
    for (;;) {
      const std::size_t p = next.fetch_add(1);
      if (p >= pending.size()) return;
      const std::size_t j = pending[p];
      CaseResult cr = run_case(m, m.cases[mine[j]], resolved[mine[j]], reg);
      finish(j, cr);
    }
  };
  const std::size_t left = pending.size() - std::min(start, pending.size());
  const std::size_t nthreads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)), std::max<std::size_t>(1, left));
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t + 1 < nthreads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string shard = o.sharded ? std::to_string(o.shard_k) + "/" + std::to_string(o.shard_n) : "all";
  const Json results = results_json(m, rows, shard, wall, run_s);
  write_results(o.out, results);
  const std::size_t failed = static_cast<std::size_t>(results.find("counts")->find("failed")->number());
  const std::size_t warned = static_cast<std::size_t>(results.find("counts")->find("with_warnings")->number());
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.2f", wall);
  std::cerr << "matrix: " << rows.size() << " cases (" << resumed << " resumed), " << rows.size() - failed << " ok, " << failed
            << " failed" << (warned ? ", " + std::to_string(warned) + " with warnings" : "") << ", " << secs << " s -> " << o.out
            << "/results.csv\n";
  return failed ? 1 : 0;
}

}  // namespace hevsim::kernel
