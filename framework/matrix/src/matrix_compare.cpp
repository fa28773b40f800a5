// Scenario matrices, part 5: comparing results with a baseline, merging shard outputs. Both read
// results files through read_results() (matrix_results.cpp): validated, within limits.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/text.hpp>
#include <iostream>
#include <map>
#include <stdexcept>

#include "kernel/output.hpp"
#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {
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

std::string g6(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

void line(const std::string& c, const std::string& mt, const std::string& b, const std::string& r,
          const std::string& dl, const std::string& rel, const std::string& v) {
  std::printf("%-40s %-42s %14s %14s %12s %9s %s\n", c.c_str(), mt.c_str(), b.c_str(), r.c_str(), dl.c_str(),
              rel.c_str(), v.c_str());
}

}  // namespace

int compare_results(const std::string& results, const std::string& baseline, bool update) {
  const Json res = read_results(results);
  std::error_code ec;
  const bool have_base = fs::exists(baseline, ec) &&
                         (!fs::is_directory(baseline, ec) || fs::exists(fs::path(baseline) / "results.json", ec));
  std::string base_file = baseline;
  if (fs::is_directory(baseline, ec)) base_file = (fs::path(baseline) / "results.json").string();
  if (!have_base && !update)
    throw std::invalid_argument("baseline '" + baseline + "' not found; pass --update-baseline to create it");
  std::size_t regressions = 0, moved = 0, compared = 0;
  if (have_base) {
    const Json base = read_results(baseline);
    const Json& tols = *res.find("tolerances");
    std::map<std::string, const Json*> rmap, bmap;
    for (const auto& r : res.find("cases")->elements()) rmap[r.find("id")->string()] = &r;
    for (const auto& r : base.find("cases")->elements()) bmap[r.find("id")->string()] = &r;
    line("case", "metric", "baseline", "result", "delta", "rel", "verdict");
    for (const auto& kv : bmap) {
      const std::string& id = kv.first;
      auto it = rmap.find(id);
      if (it == rmap.end()) {
        line(id, "-", "-", "-", "-", "-", "REGRESSION: case missing from the results");
        ++regressions;
        continue;
      }
      ++compared;
      const std::string bs = kv.second->find("status")->string(), rs = it->second->find("status")->string();
      if (bs != rs) {
        line(id, "status", bs, rs, "-", "-",
             "REGRESSION: status changed" +
                 (rs == "failed" ? " (" + excerpt(it->second->find("error")->string(), 200) + ")" : ""));
        ++regressions;
      }
      const Json* bm = kv.second->find("metrics");
      const Json* rm = it->second->find("metrics");
      for (const auto& mk : bm->members()) {
        const Json* rv = rm->find(mk.first);
        const bool bnum = mk.second.kind() == Json::Kind::number;
        const bool rnum = rv && rv->kind() == Json::Kind::number;
        if (!bnum && !rnum) continue;
        if (bnum != rnum) {
          line(id, mk.first, bnum ? g6(mk.second.number()) : "-", rnum ? g6(rv->number()) : "-", "-", "-",
               "REGRESSION: metric missing");
          ++regressions;
          continue;
        }
        const double b = mk.second.number(), r = rv->number();
        if (b == r) continue;
        ++moved;
        const Tolerance t = tolerance_for(tols, mk.first);
        const bool ok = within(r, b, t);
        regressions += !ok;
        char lim[64];
        std::snprintf(lim, sizeof lim, "(abs %g, rel %g)", t.abs, t.rel);
        line(id, mk.first, g6(b), g6(r), g6(r - b), b != 0 ? g6(100.0 * (r - b) / std::fabs(b)) + "%" : "-",
             (ok ? "within tolerance " : "REGRESSION: beyond tolerance ") + std::string(lim));
      }
    }
    for (const auto& kv : rmap)
      if (!bmap.count(kv.first)) line(kv.first, "-", "-", "-", "-", "-", "new case (not in the baseline)");
    std::printf("compare: %zu cases compared, %zu metric values moved, %zu regressions\n", compared, moved,
                regressions);
  }
  if (update) {
    const fs::path bp(base_file);
    if (bp.has_parent_path()) fs::create_directories(bp.parent_path(), ec);
    write_file_atomic(base_file, strip_timing(res).dump(2));
    std::printf("compare: baseline written to %s\n", base_file.c_str());
    return 0;
  }
  return regressions ? 1 : 0;
}

namespace {

/// Copies a case folder's regular files (never links or subfolders: a shard folder is input too)
/// into `to` through a temporary sibling, replacing `to` only when it is a hevsim output.
void copy_case_dir(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (fs::exists(to, ec) && !fs::is_empty(to, ec) && !is_hevsim_output(to.string()))
    throw std::invalid_argument("'" + to.string() + "' exists and is not a hevsim output; merge will not replace it");
  const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-0");
  fs::remove_all(tmp, ec);
  fs::create_directory(tmp);
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::file_type t = fs::symlink_status(e.path()).type();
    if (t != fs::file_type::regular)
      throw std::invalid_argument("'" + e.path().string() +
                                  "' is not a regular file; merge copies only the files hevsim writes");
    fs::copy_file(e.path(), tmp / e.path().filename());
  }
  fs::remove_all(to, ec);
  fs::rename(tmp, to);
}

}  // namespace

int merge_results(const std::string& out, const std::vector<std::string>& dirs) {
  std::vector<Json> parts;
  for (const auto& d : dirs) parts.push_back(read_results(d));
  // Why no emptiness rule: Slurm runs merge into the folder that holds the shards and logs. Merge
  // replaces only case folders that are hevsim outputs, and results files only in a hevsim output.
  std::error_code fe;
  if (fs::exists(out, fe) && !fs::is_directory(out, fe))
    throw std::invalid_argument("output path '" + out + "' exists and is not a directory");
  if (!is_hevsim_output(out))
    for (const char* f : {"results.json", "results.csv"})
      if (fs::exists(fs::path(out) / f, fe))
        throw std::invalid_argument("'" + out + "' holds a " + f + " but is not a hevsim output (no " + kOutputMarker +
                                    " marker); merge will not replace it");
  const Json& first = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i)
    for (const char* k : {"matrix", "case_ids", "metrics", "tolerances"})
      if (parts[i].find(k)->dump(0) != first.find(k)->dump(0))
        throw std::invalid_argument(dirs[i] + ": '" + k + "' differs from " + dirs[0] +
                                    "'s: not shards of one matrix run");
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
        throw std::invalid_argument("case '" + id + "' is in more than one of the merged outputs (" +
                                    dirs[rows[id].second] + ", " + dirs[i] + ")");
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
  if (!missing.empty()) {
    std::cerr << "hevsim matrix: error: merge is incomplete: " << missing.size() << " of "
              << first.find("case_ids")->elements().size() << " cases are in none of the outputs (first: " << missing[0]
              << "); is a shard missing?\n";
    return 1;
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
  const std::size_t failed = static_cast<std::size_t>(merged.find("counts")->find("failed")->number());
  std::cerr << "matrix: merged " << parts.size() << " outputs, " << ordered.size() << " cases (" << failed
            << " failed) -> " << out << "\n";
  return failed ? 1 : 0;
}

}  // namespace hevsim::kernel
