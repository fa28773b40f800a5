// Scenario matrices, part 4: results files, written with hevsim::Json (results.json, results.csv).
// Read back (compare, merge, resume) by matrix_json.cpp, within limits and validated field by
// field, so a damaged or hostile file is an error naming what is wrong.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <hevsim/text.hpp>

#include "kernel/output.hpp"
#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

std::string num_text(const Json& j) {
  if (j.kind() != Json::Kind::number) return "";
  return j.dump(0);
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

}  // namespace

Json overrides_json(const MatrixCase& c) {
  Json o = Json::object();
  for (const auto& x : c.overrides) o[x.key] = x.text;
  return o;
}

Json make_row(const MatrixCase& c, const std::vector<std::string>& metrics) {
  Json r = Json::object();
  r["id"] = c.id;
  r["overrides"] = overrides_json(c);
  r["status"] = "failed";
  r["error"] = "";
  Json mj = Json::object();
  for (const auto& k : metrics) mj[k] = Json();
  r["metrics"] = mj;
  r["warnings"] = Json::array();
  r["seconds"] = 0.0;
  return r;
}

std::string fill_metrics(Json& row, const Json& summary, const std::vector<std::string>& metrics) {
  Json mj = Json::object();
  std::string err;
  for (const auto& k : metrics) {
    const Json* v = summary.find_path(k);
    if (!v || v->kind() != Json::Kind::number) {
      if (err.empty()) err = "summary.json has no number at '" + k + "'";
      mj[k] = Json();
    } else {
      mj[k] = *v;
    }
  }
  row["metrics"] = mj;
  Json w = Json::array();
  if (const Json* ws = summary.find("warnings"))
    for (const auto& x : ws->elements())
      if (const Json* m = x.find("message")) w.push_back(*m);
  row["warnings"] = w;
  return err;
}

Json case_counts(const std::vector<Json>& rows) {
  std::size_t ok = 0, warned = 0;
  for (const auto& r : rows) {
    ok += r.find("status")->string() == "ok";
    const Json* w = r.find("warnings");
    warned += w && !w->elements().empty();
  }
  Json s = Json::object();
  s["cases"] = rows.size();
  s["ok"] = ok;
  s["failed"] = rows.size() - ok;
  s["with_warnings"] = warned;
  return s;
}

Json results_json(const Matrix& m, const std::vector<Json>& rows, const std::string& shard, double wall, double run) {
  Json j = Json::object();
  j["hevsim_matrix_results"] = 1;
  j["matrix"] = m.file;
  Json ids = Json::array();
  for (const auto& c : m.cases) ids.push_back(c.id);
  j["case_ids"] = ids;
  Json ms = Json::array();
  for (const auto& k : m.metrics) ms.push_back(k);
  j["metrics"] = ms;
  j["tolerances"] = tolerances_json(m);
  j["shard"] = shard;
  Json arr = Json::array();
  for (const auto& r : rows) arr.push_back(r);
  j["counts"] = case_counts(rows);
  j["cases"] = arr;
  j["wall_seconds"] = wall;
  j["run_seconds"] = run;
  return j;
}

std::string results_csv(const std::vector<std::string>& metrics, const std::vector<Json>& rows) {
  std::string s = "id,status";
  for (const auto& k : metrics) s += "," + csv_cell(k);
  s += ",overrides,error,warnings,seconds\n";
  for (const auto& r : rows) {
    s += csv_cell(r.find("id")->string()) + "," + r.find("status")->string();
    for (const auto& k : metrics) {
      const Json* v = r.find("metrics")->find(k);
      s += "," + (v ? num_text(*v) : "");
    }
    std::string ov;
    for (const auto& kv : r.find("overrides")->members())
      ov += (ov.empty() ? "" : ";") + kv.first + "=" + kv.second.string();
    const Json* w = r.find("warnings");
    const std::size_t nw = w ? w->elements().size() : 0;
    // Why optional: a results file's rows need no seconds (validate_row), nor a baseline's.
    const Json* sec = r.find("seconds");
    s += "," + csv_cell(ov) + "," + csv_cell(r.find("error")->string()) + "," + std::to_string(nw) + "," +
         (sec ? num_text(*sec) : std::string()) + "\n";
  }
  return s;
}

void write_results(const std::string& dir, const Json& results) {
  const std::vector<Json>& rows = results.find("cases")->elements();  // Why a reference: 10 000 rows
  std::vector<std::string> metrics;
  for (const auto& k : results.find("metrics")->elements()) metrics.push_back(k.string());
  fs::create_directories(dir);
  write_file_atomic((fs::path(dir) / "results.csv").string(), results_csv(metrics, rows));
  write_file_atomic((fs::path(dir) / "results.json").string(), results.dump(2));
}

Json strip_timing(const Json& j) {
  Json o = Json::object();
  for (const auto& kv : j.members()) {
    if (kv.first == "wall_seconds" || kv.first == "run_seconds") continue;
    if (kv.first == "cases") {
      Json arr = Json::array();
      for (const auto& r : kv.second.elements()) {
        Json row = Json::object();
        for (const auto& rk : r.members())
          if (rk.first != "seconds") row[rk.first] = rk.second;
        arr.push_back(row);
      }
      o["cases"] = arr;
    } else {
      o[kv.first] = kv.second;
    }
  }
  return o;
}

}  // namespace hevsim::matrix
