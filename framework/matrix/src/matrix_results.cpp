// Scenario matrices, part 4: results files. Written with hevsim::Json (results.json, results.csv);
// read back with nlohmann-json (compare, merge, resume) within size and depth limits, and
// validated field by field, so a damaged or hostile file is an error naming what is wrong.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "kernel/output.hpp"
#include "matrix/limits.hpp"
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

Json from_nlohmann(const nlohmann::ordered_json& j) {
  switch (j.type()) {
    case nlohmann::ordered_json::value_t::null:
      return Json();
    case nlohmann::ordered_json::value_t::boolean:
      return Json(j.get<bool>());
    case nlohmann::ordered_json::value_t::number_integer:
    case nlohmann::ordered_json::value_t::number_unsigned:
    case nlohmann::ordered_json::value_t::number_float:
      return Json(j.get<double>());
    case nlohmann::ordered_json::value_t::string:
      return Json(j.get<std::string>());
    case nlohmann::ordered_json::value_t::array: {
      Json a = Json::array();
      for (const auto& x : j) a.push_back(from_nlohmann(x));
      return a;
    }
    case nlohmann::ordered_json::value_t::object: {
      Json o = Json::object();
      for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = from_nlohmann(it.value());
      return o;
    }
    default:
      return Json();
  }
}

/// Thrown at the first problem of a results file; the reader adds the file name.
struct BadResults : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const nlohmann::ordered_json& need(const nlohmann::ordered_json& o, const std::string& key, const std::string& where,
                                   nlohmann::ordered_json::value_t t, const char* what) {
  auto it = o.find(key);
  if (it == o.end()) throw BadResults(where + "missing '" + key + "' (" + what + ")");
  const bool ok = t == nlohmann::ordered_json::value_t::number_float ? it->is_number() : it->type() == t;
  if (!ok) throw BadResults(where + "'" + key + "' is not " + what);
  return *it;
}

void check_tolerance(const nlohmann::ordered_json& t, const std::string& where) {
  if (!t.is_object()) throw BadResults(where + " is not an object {abs, rel}");
  for (const char* k : {"abs", "rel"}) {
    auto it = t.find(k);
    if (it != t.end() && (!it->is_number() || !(it->get<double>() >= 0) || !std::isfinite(it->get<double>())))
      throw BadResults(where + "." + k + " is not a number >= 0");
  }
}

/// Every field compare, merge and resume read, with its type; ids as strict as generated ones.
void validate_results(const nlohmann::ordered_json& j) {
  using vt = nlohmann::ordered_json::value_t;
  if (!j.is_object()) throw BadResults("the top level is not an object");
  const auto& ver = need(j, "hevsim_matrix_results", "", vt::number_float, "the format version 1");
  if (ver.get<double>() != 1) throw BadResults("unsupported format version (expected hevsim_matrix_results: 1)");
  need(j, "matrix", "", vt::string, "the matrix file, a string");
  const auto& shard = need(j, "shard", "", vt::string, "a string: all or K/N");
  const auto& ids = need(j, "case_ids", "", vt::array, "the list of the matrix's case ids");
  const auto& metrics = need(j, "metrics", "", vt::array, "the list of metric key paths");
  const auto& tols = need(j, "tolerances", "", vt::object, "an object {default, metrics}");
  const auto& cases = need(j, "cases", "", vt::array, "the list of case rows");
  std::set<std::string> all_ids, metric_names, row_ids;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto& x = ids[i];
    if (!x.is_string() || !valid_case_id(x.get<std::string>()))
      throw BadResults("case_ids[" + std::to_string(i) +
                       "] is not a case id (letters, digits and . _ - +, at most 200)");
    if (!all_ids.insert(x.get<std::string>()).second)
      throw BadResults("case_ids[" + std::to_string(i) + "] is listed twice");
  }
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    if (!metrics[i].is_string() || metrics[i].get<std::string>().empty())
      throw BadResults("metrics[" + std::to_string(i) + "] is not a key path");
    metric_names.insert(metrics[i].get<std::string>());
  }
  if (tols.contains("default")) check_tolerance(tols["default"], "tolerances.default");
  if (tols.contains("metrics")) {
    if (!tols["metrics"].is_object()) throw BadResults("tolerances.metrics is not an object");
    for (auto it = tols["metrics"].begin(); it != tols["metrics"].end(); ++it)
      check_tolerance(it.value(), "tolerances.metrics." + excerpt(it.key(), 64));
  }
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string where = "cases[" + std::to_string(i) + "]: ";
    const auto& r = cases[i];
    if (!r.is_object()) throw BadResults(where + "a case row is not an object");
    const std::string id = need(r, "id", where, vt::string, "the case id, a string").get<std::string>();
    if (!valid_case_id(id))
      throw BadResults(where + "id '" + excerpt(id, 64) +
                       "' is not a case id (letters, digits and . _ - +, at most 200)");
    if (!all_ids.count(id)) throw BadResults(where + "id '" + id + "' is not in case_ids");
    if (!row_ids.insert(id).second) throw BadResults(where + "case '" + id + "' appears twice");
    const std::string st = need(r, "status", where, vt::string, "ok or failed").get<std::string>();
    if (st != "ok" && st != "failed")
      throw BadResults(where + "status is not ok or failed (got '" + excerpt(st) + "')");
    need(r, "error", where, vt::string, "a string");
    const auto& ov = need(r, "overrides", where, vt::object, "an object key -> value text");
    for (auto it = ov.begin(); it != ov.end(); ++it)
      if (!it.value().is_string()) throw BadResults(where + "overrides." + excerpt(it.key(), 64) + " is not a string");
    const auto& mv = need(r, "metrics", where, vt::object, "an object metric -> number or null");
    for (const auto& m : metric_names) {
      auto it = mv.find(m);
      if (it == mv.end()) throw BadResults(where + "metrics has no '" + excerpt(m, 80) + "'");
      if (!it->is_number() && !it->is_null())
        throw BadResults(where + "metrics." + excerpt(m, 80) + " is not a number or null");
    }
    if (r.contains("seconds") && !r["seconds"].is_number()) throw BadResults(where + "'seconds' is not a number");
    if (r.contains("warnings")) {
      if (!r["warnings"].is_array()) throw BadResults(where + "'warnings' is not a list");
      for (const auto& w : r["warnings"])
        if (!w.is_string()) throw BadResults(where + "'warnings' holds something other than text");
    }
  }
  if (shard.get<std::string>() == "all" && row_ids.size() != all_ids.size())
    throw BadResults("an unsharded result must hold every case of case_ids: " + std::to_string(row_ids.size()) +
                     " of " + std::to_string(all_ids.size()) + " rows");
  if (all_ids.empty()) throw BadResults("the results hold no cases");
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
    s += "," + csv_cell(ov) + "," + csv_cell(r.find("error")->string()) + "," + std::to_string(nw) + "," +
         num_text(*r.find("seconds")) + "\n";
  }
  return s;
}

void write_results(const std::string& dir, const Json& results) {
  std::vector<Json> rows = results.find("cases")->elements();
  std::vector<std::string> metrics;
  for (const auto& k : results.find("metrics")->elements()) metrics.push_back(k.string());
  fs::create_directories(dir);
  write_file_atomic((fs::path(dir) / "results.csv").string(), results_csv(metrics, rows));
  write_file_atomic((fs::path(dir) / "results.json").string(), results.dump(2));
}

namespace {

/// nlohmann's parser with the depth checked as the value is built (before a deep value exists).
nlohmann::ordered_json parse_nlohmann(const std::string& text) {
  const auto depth_guard = [&](int depth, nlohmann::ordered_json::parse_event_t, nlohmann::ordered_json&) {
    if (depth > static_cast<int>(limits::kJsonDepth))
      throw BadResults("JSON nested more than " + std::to_string(limits::kJsonDepth) + " levels deep");
    return true;
  };
  return nlohmann::ordered_json::parse(text, depth_guard);
}

}  // namespace

Json parse_json(const std::string& text, const std::string& origin) {
  try {
    return from_nlohmann(parse_nlohmann(text));
  } catch (const nlohmann::ordered_json::exception& e) {
    // nlohmann's messages quote no content beyond a few bytes at the error.
    throw InputError(origin + ": not valid JSON: " + excerpt(e.what(), 200));
  } catch (const BadResults& e) {
    throw InputError(origin + ": " + e.what());
  }
}

Json read_json_file(const std::string& file, const std::string& what) {
  std::string text, err;
  if (!read_regular_file(file, limits::kResultsFileBytes, what, text, err)) throw InputError(err);
  return parse_json(text, file);
}

Json read_results(const std::string& path) {
  std::error_code ec;
  const std::string file = fs::is_directory(path, ec) ? (fs::path(path) / "results.json").string() : path;
  std::string text, err;
  if (!read_regular_file(file, limits::kResultsFileBytes, "results files", text, err)) throw InputError(err);
  try {
    const nlohmann::ordered_json j = parse_nlohmann(text);
    validate_results(j);
    return from_nlohmann(j);
  } catch (const nlohmann::ordered_json::exception& e) {
    throw InputError(file + ": not a hevsim matrix results file: not valid JSON: " + excerpt(e.what(), 200));
  } catch (const BadResults& e) {
    throw InputError(file + ": not a hevsim matrix results file: " + e.what());
  }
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
