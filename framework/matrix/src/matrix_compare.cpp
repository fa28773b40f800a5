// Scenario matrices, part 5: comparing results with a baseline, merging shard outputs. Both read
// results files through read_results() (matrix_results.cpp): validated, within limits.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/text.hpp>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "kernel/output.hpp"
#include "matrix/limits.hpp"
#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

/// The tolerance of each metric (the default for those without their own), looked up once per
/// moved value: an index, since a results file may list thousands of metrics.
class Tolerances {
 public:
  explicit Tolerances(const Json& tols) {
    read(tols.find("default"), default_);
    if (const Json* per = tols.find("metrics"))
      for (const auto& kv : per->members()) {
        Tolerance t = default_;
        read(&kv.second, t);
        own_.emplace(kv.first, t);
      }
  }
  Tolerance of(const std::string& metric) const {
    auto it = own_.find(metric);
    return it == own_.end() ? default_ : it->second;
  }

 private:
  static void read(const Json* j, Tolerance& t) {
    if (!j) return;
    if (const Json* a = j->find("abs")) t.abs = a->number();
    if (const Json* r = j->find("rel")) t.rel = r->number();
  }
  Tolerance default_{0, 1e-9};
  std::unordered_map<std::string, Tolerance> own_;
};

}  // namespace

namespace {

/// The rows of one case's comparison; counts moved values and regressions.
void compare_case(const std::string& id, const Json& b, const Json& r, const Tolerances& tols, CompareReport& rep) {
  auto line = [&](std::string metric, std::string bv, std::string rv, std::string dl, std::string rel,
                  std::string verdict) {
    rep.rows.push_back({id, metric, bv, rv, dl, rel, verdict});
  };
  const std::string bs = b.find("status")->string(), rs = r.find("status")->string();
  if (bs != rs) {
    line("status", bs, rs, "-", "-",
         "REGRESSION: status changed" + (rs == "failed" ? " (" + excerpt(r.find("error")->string(), 200) + ")" : ""));
    ++rep.regressions;
  }
  std::unordered_map<std::string, const Json*> rm;  // Why an index: one lookup per baseline metric
  for (const auto& kv : r.find("metrics")->members()) rm.emplace(kv.first, &kv.second);
  for (const auto& mk : b.find("metrics")->members()) {
    const auto found = rm.find(mk.first);
    const Json* rv = found == rm.end() ? nullptr : found->second;
    const bool bnum = mk.second.kind() == Json::Kind::number;
    const bool rnum = rv && rv->kind() == Json::Kind::number;
    if (!bnum && !rnum) continue;
    if (bnum != rnum) {
      line(mk.first, bnum ? format_number(mk.second.number(), 6) : "-", rnum ? format_number(rv->number(), 6) : "-",
           "-", "-", "REGRESSION: metric missing");
      ++rep.regressions;
      continue;
    }
    const double bv = mk.second.number(), x = rv->number();
    if (bv == x) continue;
    ++rep.moved;
    const Tolerance t = tols.of(mk.first);
    const bool ok = within(x, bv, t);
    rep.regressions += !ok;
    const std::string lim = "(abs " + format_number(t.abs, 6) + ", rel " + format_number(t.rel, 6) + ")";
    line(mk.first, format_number(bv, 6), format_number(x, 6), format_number(x - bv, 6),
         bv != 0 ? format_number(100.0 * (x - bv) / std::fabs(bv), 6) + "%" : "-",
         (ok ? "within tolerance " : "REGRESSION: beyond tolerance ") + lim);
  }
}

}  // namespace

CompareReport compare_results(const std::string& results, const std::string& baseline, bool update) {
  const Json res = read_results(results);
  std::error_code ec;
  const bool have_base = fs::exists(baseline, ec) &&
                         (!fs::is_directory(baseline, ec) || fs::exists(fs::path(baseline) / "results.json", ec));
  std::string base_file = baseline;
  if (fs::is_directory(baseline, ec)) base_file = (fs::path(baseline) / "results.json").string();
  if (!have_base && !update)
    throw InputError("baseline '" + baseline + "' not found; pass --update-baseline to create it");
  CompareReport rep;
  rep.had_baseline = have_base;
  if (have_base) {
    const Json base = read_results(baseline);
    const Tolerances tols(*res.find("tolerances"));
    std::map<std::string, const Json*> rmap, bmap;
    for (const auto& r : res.find("cases")->elements()) rmap[r.find("id")->string()] = &r;
    for (const auto& r : base.find("cases")->elements()) bmap[r.find("id")->string()] = &r;
    for (const auto& kv : bmap) {
      auto it = rmap.find(kv.first);
      if (it == rmap.end()) {
        rep.rows.push_back({kv.first, "-", "-", "-", "-", "-", "REGRESSION: case missing from the results"});
        ++rep.regressions;
        continue;
      }
      ++rep.compared;
      compare_case(kv.first, *kv.second, *it->second, tols, rep);
    }
    for (const auto& kv : rmap)
      if (!bmap.count(kv.first))
        rep.rows.push_back({kv.first, "-", "-", "-", "-", "-", "new case (not in the baseline)"});
  }
  if (update) {
    const fs::path bp(base_file);
    if (bp.has_parent_path()) fs::create_directories(bp.parent_path(), ec);
    write_file_atomic(base_file, strip_timing(res).dump(2));
    rep.baseline_written = base_file;
  }
  return rep;
}

namespace {

/// Copies a case folder's regular files (never links or subfolders: a shard folder is input too)
/// into `to` through a temporary sibling, replacing `to` only when it is a hevsim output.
void copy_case_dir(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (fs::exists(to, ec) && !fs::is_empty(to, ec) && !is_hevsim_output(to.string()))
    throw InputError("'" + to.string() + "' exists and is not a hevsim output; merge will not replace it");
  const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-0");
  fs::remove_all(tmp, ec);
  fs::create_directory(tmp);
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::file_type t = fs::symlink_status(e.path()).type();
    if (t != fs::file_type::regular)
      throw InputError("'" + e.path().string() + "' is not a regular file; merge copies only the files hevsim writes");
    fs::copy_file(e.path(), tmp / e.path().filename());
  }
  fs::remove_all(to, ec);
  fs::rename(tmp, to);
}

}  // namespace

namespace {

/// One shard output: the folder its case folders are in, its rows, its timing and (the first
/// shard's only) the rest of its results file, which stands for all of them.
struct Shard {
  std::string dir;
  std::vector<Json> rows;
  double wall = 0, run = 0;
  Json settings;
};

/// The folder of a shard output given as a folder or as its results.json.
std::string shard_folder(const std::string& given) {
  std::error_code ec;
  if (fs::is_directory(given, ec)) return given;
  const fs::path parent = fs::path(given).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

/// Moves the member `key` out of an object (null when absent).
Json take_member(Json& o, const std::string& key) {
  for (auto& kv : o.members())
    if (kv.first == key) return std::move(kv.second);
  return Json();
}

/// Every row that ran must bring its case folder (a results file alone is not a shard output).
void check_case_folders(const Shard& s, const std::string& given) {
  std::error_code ec;
  for (const auto& r : s.rows) {
    if (r.find("status")->string() != "ok") continue;
    const std::string id = r.find("id")->string();  // validated: a plain folder name
    const fs::path dir = fs::path(s.dir) / "cases" / id;
    if (fs::symlink_status(dir, ec).type() != fs::file_type::directory ||
        !fs::is_regular_file(dir / "summary.json", ec))
      throw InputError(given + ": case '" + id + "' ran (status ok) but its folder " + dir.string() +
                       " with summary.json is missing: merge takes shard output folders, each with its cases/");
  }
}

/// The shards' results files, checked to be of one matrix run, within the case limit in all and
/// with their case folders, and `out` checked to be a folder merge may write into.
std::vector<Shard> read_shards(const std::string& out, const std::vector<std::string>& dirs) {
  std::vector<Shard> parts;
  std::size_t rows = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    Json r = read_results(dirs[i]);
    if (i > 0)
      for (const char* k : {"matrix", "case_ids", "metrics", "tolerances"})
        if (r.find(k)->dump(0) != parts[0].settings.find(k)->dump(0))
          throw InputError(dirs[i] + ": '" + k + "' differs from " + dirs[0] + "'s: not shards of one matrix run");
    Shard s;
    s.dir = shard_folder(dirs[i]);
    s.rows = std::move(take_member(r, "cases").elements());
    const Json* ws = r.find("wall_seconds");
    const Json* rs = r.find("run_seconds");
    s.wall = ws ? ws->number() : 0.0;
    s.run = rs ? rs->number() : 0.0;
    if (i == 0) s.settings = std::move(r);
    rows += s.rows.size();
    if (rows > limits::kMatrixCases)
      throw InputError(dirs[i] + ": the outputs hold more than " + std::to_string(limits::kMatrixCases) +
                       " case rows in all, more than the cases a matrix may have");
    check_case_folders(s, dirs[i]);
    parts.push_back(std::move(s));
  }
  // Why no emptiness rule: Slurm runs merge into the folder that holds the shards and logs. Merge
  // replaces only case folders that are hevsim outputs, and results files only in a hevsim output.
  std::error_code fe;
  if (fs::exists(out, fe) && !fs::is_directory(out, fe))
    throw InputError("output path '" + out + "' exists and is not a directory");
  if (!is_hevsim_output(out))
    for (const char* f : {"results.json", "results.csv"})
      if (fs::exists(fs::path(out) / f, fe))
        throw InputError("'" + out + "' holds a " + f + " but is not a hevsim output (no " + kOutputMarker +
                         " marker); merge will not replace it");
  return parts;
}

/// A merged row: the shard it came from, and the row (moved into the merged file at the end).
struct Found {
  Json* row;
  std::size_t shard;
};

/// The rows of every shard by id; throws on a case in two shards.
std::map<std::string, Found> gather_rows(std::vector<Shard>& parts, const std::vector<std::string>& dirs) {
  std::map<std::string, Found> rows;
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (auto& r : parts[i].rows) {
      const std::string id = r.find("id")->string();
      auto ins = rows.emplace(id, Found{&r, i});
      if (!ins.second)
        throw InputError("case '" + id + "' is in more than one of the merged outputs (" +
                         dirs[ins.first->second.shard] + ", " + dirs[i] + ")");
    }
  return rows;
}

/// The merged results file: the first shard's settings, shard "all", the rows in case order.
Json merged_results(Json& first, std::vector<Json*>& ordered, double wall, double run) {
  Json merged = Json::object();
  for (auto& kv : first.members()) {
    if (kv.first == "shard") {
      merged["shard"] = "all";
    } else if (kv.first == "cases") {
      Json arr = Json::array();
      for (Json* r : ordered) arr.push_back(std::move(*r));
      merged["counts"] = case_counts(arr.elements());
      merged.add_member("cases", std::move(arr));
    } else if (kv.first == "wall_seconds" || kv.first == "run_seconds") {
      merged[kv.first] = kv.first == "wall_seconds" ? wall : run;
    } else if (kv.first != "counts") {  // counts: written with the cases
      merged[kv.first] = std::move(kv.second);
    }
  }
  return merged;
}

}  // namespace

MergeReport merge_results(const std::string& out, const std::vector<std::string>& dirs) {
  std::vector<Shard> parts = read_shards(out, dirs);
  Json& first = parts[0].settings;
  double wall = 0, run = 0;  // timing of the slowest shard
  for (const auto& s : parts) {
    wall = std::max(wall, s.wall);
    run = std::max(run, s.run);
  }
  const auto rows = gather_rows(parts, dirs);
  std::vector<std::string> missing;
  std::vector<Json*> ordered;
  std::vector<std::pair<std::string, std::size_t>> folders;  // id, shard
  for (const auto& idj : first.find("case_ids")->elements()) {
    auto it = rows.find(idj.string());
    if (it == rows.end()) {
      missing.push_back(idj.string());
    } else {
      ordered.push_back(it->second.row);
      folders.emplace_back(it->first, it->second.shard);
    }
  }
  MergeReport rep;
  rep.outputs = parts.size();
  rep.expected = first.find("case_ids")->elements().size();
  if (!missing.empty()) {
    rep.missing = std::move(missing);
    return rep;
  }
  std::error_code ec;
  fs::create_directories(fs::path(out) / "cases", ec);
  if (!is_hevsim_output(out))
    write_file_atomic((fs::path(out) / kOutputMarker).string(), output_marker_text("hevsim matrix merge"));
  for (const auto& f : folders) {
    const fs::path src = fs::path(parts[f.second].dir) / "cases" / f.first;  // ids validated: plain folder names
    const fs::path dst = fs::path(out) / "cases" / f.first;
    if (fs::symlink_status(src, ec).type() != fs::file_type::directory) continue;  // a failed case without one
    if (fs::exists(dst, ec) && fs::equivalent(src, dst, ec)) continue;
    copy_case_dir(src, dst);
  }
  const Json merged = merged_results(first, ordered, wall, run);
  write_results(out, merged);
  rep.cases = ordered.size();
  rep.failed = static_cast<std::size_t>(merged.find("counts")->find("failed")->number());
  return rep;
}

}  // namespace hevsim::matrix
