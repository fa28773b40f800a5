// Scenario matrices, part 5: comparing results with a baseline, merging shard outputs. Both read
// results files through read_results() (matrix_results.cpp): validated, within limits.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/text.hpp>
#include <map>
#include <stdexcept>

#include "kernel/output.hpp"
#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

Tolerance tolerance_for(const Json& tols, const std::string& metric) {
  Tolerance t{0, 1e-9};
  auto read = [](const Json* j, Tolerance& t) {
    if (!j) return;
    if (const Json* a = j->find("abs")) t.abs = a->number();
    if (const Json* r = j->find("rel")) t.rel = r->number();
  };
  read(tols.find("default"), t);
  if (const Json* per = tols.find("metrics")) read(per->find(metric), t);
  return t;
}

}  // namespace

namespace {

/// The rows of one case's comparison; counts moved values and regressions.
void compare_case(const std::string& id, const Json& b, const Json& r, const Json& tols, CompareReport& rep) {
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
  const Json* rm = r.find("metrics");
  for (const auto& mk : b.find("metrics")->members()) {
    const Json* rv = rm->find(mk.first);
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
    const Tolerance t = tolerance_for(tols, mk.first);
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
    const Json& tols = *res.find("tolerances");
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

/// The shards' results files, checked to be of one matrix run, and `out` checked to be a folder
/// merge may write into.
std::vector<Json> read_shards(const std::string& out, const std::vector<std::string>& dirs) {
  std::vector<Json> parts;
  for (const auto& d : dirs) parts.push_back(read_results(d));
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
  for (std::size_t i = 1; i < parts.size(); ++i)
    for (const char* k : {"matrix", "case_ids", "metrics", "tolerances"})
      if (parts[i].find(k)->dump(0) != parts[0].find(k)->dump(0))
        throw InputError(dirs[i] + ": '" + k + "' differs from " + dirs[0] + "'s: not shards of one matrix run");
  return parts;
}

}  // namespace

MergeReport merge_results(const std::string& out, const std::vector<std::string>& dirs) {
  const std::vector<Json> parts = read_shards(out, dirs);
  const Json& first = parts[0];
  std::map<std::string, std::pair<Json, std::size_t>> rows;
  double wall = 0, run = 0;  // timing of the slowest shard
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Json* ws = parts[i].find("wall_seconds");
    const Json* rs = parts[i].find("run_seconds");
    wall = std::max(wall, ws ? ws->number() : 0.0);
    run = std::max(run, rs ? rs->number() : 0.0);
    for (const auto& r : parts[i].find("cases")->elements()) {
      const std::string id = r.find("id")->string();
      if (!rows.emplace(id, std::make_pair(r, i)).second)
        throw InputError("case '" + id + "' is in more than one of the merged outputs (" + dirs[rows[id].second] +
                         ", " + dirs[i] + ")");
    }
  }
  std::vector<std::string> missing;
  std::vector<Json> ordered;
  for (const auto& idj : first.find("case_ids")->elements()) {
    auto it = rows.find(idj.string());
    if (it == rows.end())
      missing.push_back(idj.string());
    else
      ordered.push_back(it->second.first);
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
  for (const auto& r : ordered) {
    const std::string id = r.find("id")->string();  // validated: a plain folder name
    const fs::path src = fs::path(dirs[rows[id].second]) / "cases" / id;
    const fs::path dst = fs::path(out) / "cases" / id;
    if (fs::symlink_status(src, ec).type() != fs::file_type::directory) continue;
    if (fs::exists(dst, ec) && fs::equivalent(src, dst, ec)) continue;
    copy_case_dir(src, dst);
  }
  Json merged = Json::object();
  for (const auto& kv : first.members()) {
    if (kv.first == "shard")
      merged["shard"] = "all";
    else if (kv.first == "cases") {
      Json arr = Json::array();
      for (const auto& r : ordered) arr.push_back(r);
      merged["counts"] = case_counts(ordered);
      merged["cases"] = arr;
    } else if (kv.first == "counts") {
      // written with cases
    } else if (kv.first == "wall_seconds" || kv.first == "run_seconds") {
      merged[kv.first] = kv.first == "wall_seconds" ? wall : run;
    } else {
      merged[kv.first] = kv.second;
    }
  }
  write_results(out, merged);
  rep.cases = ordered.size();
  rep.failed = static_cast<std::size_t>(merged.find("counts")->find("failed")->number());
  return rep;
}

}  // namespace hevsim::matrix
