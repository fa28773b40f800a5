// Scenario matrices, part 4b: reading JSON back (results files for compare, merge and resume;
// case.json and summary.json). nlohmann-json's SAX parser builds hevsim::Json directly, one tree,
// and every limit is checked as the tree grows: nesting, values, items per list or object (and a
// results file's case_ids and rows), duplicate keys; then a results file is validated field by
// field. Why not nlohmann's own tree: a second tree of a 64 MiB file took hundreds of MB, and
// its objects look keys up one by one (a file of 300 000 keys in one object parsed for minutes).
#include <cmath>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/text.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "matrix/limits.hpp"
#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {
namespace {

/// The first problem of a JSON text (a limit, a duplicate key); the reader adds the file name.
struct BadJson : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A syntax error, as nlohmann words it.
struct JsonSyntax : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using sax_json = nlohmann::json;

/// Builds a Json tree from SAX events within the limits of matrix/limits.hpp.
class Builder final : public nlohmann::json_sax<sax_json> {
 public:
  explicit Builder(bool results) : results_(results) {}
  Json take() { return std::move(root_); }

  bool null() override { return add(Json()); }
  bool boolean(bool b) override { return add(Json(b)); }
  bool number_integer(number_integer_t i) override { return add(Json(static_cast<double>(i))); }
  bool number_unsigned(number_unsigned_t u) override { return add(Json(static_cast<double>(u))); }
  bool number_float(number_float_t d, const string_t&) override { return add(Json(d)); }
  bool string(string_t& s) override { return add(Json(std::move(s))); }
  bool binary(binary_t&) override { throw BadJson("binary values are not JSON text"); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Frame& f = stack_.back();
    if (!f.keys.insert(k).second) throw BadJson("the key '" + excerpt(k, 64) + "' appears twice in one object");
    f.key = std::move(k);
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    throw JsonSyntax(excerpt(e.what(), 200));
  }

 private:
  struct Frame {
    Json value;
    std::string key_in_parent;  ///< its member name when the parent is an object
    std::string key;            ///< an object's next member name
    std::unordered_set<std::string> keys;
    std::size_t items = 0;
  };

  /// Counts a value about to be added at the present depth, in its container.
  void count() {
    if (++values_ > limits::kJsonValues)
      throw BadJson("more than " + std::to_string(limits::kJsonValues) +
                    " JSON values (numbers, strings, lists, objects); a results file of the most cases a matrix may "
                    "have needs fewer");
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    const std::string& top = stack_.size() == 2 ? stack_[0].key : std::string();
    if (results_ && stack_.size() == 2 && (top == "cases" || top == "case_ids") && f.items >= limits::kMatrixCases)
      throw BadJson("'" + top + "' holds more than " + std::to_string(limits::kMatrixCases) +
                    (top == "cases" ? " rows" : " ids") + ", more than the " + std::to_string(limits::kMatrixCases) +
                    " cases a matrix may have");
    if (++f.items > limits::kMatrixCases)
      throw BadJson(std::string("a JSON ") + (f.value.is_object() ? "object of more than " : "list of more than ") +
                    std::to_string(limits::kMatrixCases) + (f.value.is_object() ? " keys" : " items"));
  }
  bool add(Json v) {
    count();
    place(std::move(v), stack_.empty() ? std::string() : stack_.back().key);
    return true;
  }
  void place(Json v, const std::string& key) {
    if (stack_.empty()) {
      root_ = std::move(v);
    } else if (stack_.back().value.is_object()) {
      stack_.back().value.add_member(key, std::move(v));
    } else {
      stack_.back().value.push_back(std::move(v));
    }
  }
  bool open(Json container) {
    count();
    if (stack_.size() >= limits::kJsonDepth)
      throw BadJson("JSON nested more than " + std::to_string(limits::kJsonDepth) + " levels deep");
    Frame f;
    f.value = std::move(container);
    f.key_in_parent = stack_.empty() ? std::string() : stack_.back().key;
    stack_.push_back(std::move(f));
    return true;
  }
  bool close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    f.value.shrink_to_fit();
    place(std::move(f.value), f.key_in_parent);
    return true;
  }

  bool results_;
  std::size_t values_ = 0;
  std::vector<Frame> stack_;
  Json root_;
};

Json parse_limited(const std::string& text, bool results) {
  Builder b(results);
  sax_json::sax_parse(text, &b);
  return b.take();
}

const Json& need(const Json& o, const std::string& key, const std::string& where, Json::Kind t, const char* what) {
  const Json* v = o.find(key);
  if (!v) throw BadJson(where + "missing '" + key + "' (" + what + ")");
  if (v->kind() != t) throw BadJson(where + "'" + key + "' is not " + what);
  return *v;
}

void check_tolerance(const Json& t, const std::string& where) {
  if (!t.is_object()) throw BadJson(where + " is not an object {abs, rel}");
  for (const char* k : {"abs", "rel"}) {
    const Json* v = t.find(k);
    if (v && (v->kind() != Json::Kind::number || !(v->number() >= 0) || !std::isfinite(v->number())))
      throw BadJson(where + "." + k + " is not a number >= 0");
  }
}

using Kind = Json::Kind;

/// One case row: every field compare, merge and resume read, with its type.
void validate_row(const Json& r, std::size_t i, const std::set<std::string>& all_ids,
                  const std::set<std::string>& metric_names, std::set<std::string>& row_ids) {
  const std::string where = "cases[" + std::to_string(i) + "]: ";
  if (!r.is_object()) throw BadJson(where + "a case row is not an object");
  const std::string id = need(r, "id", where, Kind::string, "the case id, a string").string();
  if (!valid_case_id(id))
    throw BadJson(where + "id '" + excerpt(id, 64) + "' is not a case id (letters, digits and . _ - +, at most 200)");
  if (!all_ids.count(id)) throw BadJson(where + "id '" + id + "' is not in case_ids");
  if (!row_ids.insert(id).second) throw BadJson(where + "case '" + id + "' appears twice");
  const std::string st = need(r, "status", where, Kind::string, "ok or failed").string();
  if (st != "ok" && st != "failed") throw BadJson(where + "status is not ok or failed (got '" + excerpt(st) + "')");
  need(r, "error", where, Kind::string, "a string");
  for (const auto& kv : need(r, "overrides", where, Kind::object, "an object key -> value text").members())
    if (kv.second.kind() != Kind::string)
      throw BadJson(where + "overrides." + excerpt(kv.first, 64) + " is not a string");
  const Json& mv = need(r, "metrics", where, Kind::object, "an object metric -> number or null");
  // Why an index: a row's metrics are looked up once per metric name.
  std::unordered_map<std::string, const Json*> by_name;
  for (const auto& kv : mv.members()) by_name.emplace(kv.first, &kv.second);
  for (const auto& m : metric_names) {
    auto it = by_name.find(m);
    if (it == by_name.end()) throw BadJson(where + "metrics has no '" + excerpt(m, 80) + "'");
    if (it->second->kind() != Kind::number && it->second->kind() != Kind::null)
      throw BadJson(where + "metrics." + excerpt(m, 80) + " is not a number or null");
  }
  const Json* sec = r.find("seconds");
  if (sec && sec->kind() != Kind::number) throw BadJson(where + "'seconds' is not a number");
  if (const Json* w = r.find("warnings")) {
    if (w->kind() != Kind::array) throw BadJson(where + "'warnings' is not a list");
    for (const auto& x : w->elements())
      if (x.kind() != Kind::string) throw BadJson(where + "'warnings' holds something other than text");
  }
}

/// The top level of a results file; ids as strict as generated ones.
void validate_results(const Json& j) {
  if (!j.is_object()) throw BadJson("the top level is not an object");
  const Json& ver = need(j, "hevsim_matrix_results", "", Kind::number, "the format version 1");
  if (ver.number() != 1) throw BadJson("unsupported format version (expected hevsim_matrix_results: 1)");
  need(j, "matrix", "", Kind::string, "the matrix file, a string");
  const Json& shard = need(j, "shard", "", Kind::string, "a string: all or K/N");
  const Json& ids = need(j, "case_ids", "", Kind::array, "the list of the matrix's case ids");
  const Json& metrics = need(j, "metrics", "", Kind::array, "the list of metric key paths");
  const Json& tols = need(j, "tolerances", "", Kind::object, "an object {default, metrics}");
  const Json& cases = need(j, "cases", "", Kind::array, "the list of case rows");
  std::set<std::string> all_ids, metric_names, row_ids;
  for (std::size_t i = 0; i < ids.elements().size(); ++i) {
    const Json& x = ids.elements()[i];
    if (x.kind() != Kind::string || !valid_case_id(x.string()))
      throw BadJson("case_ids[" + std::to_string(i) + "] is not a case id (letters, digits and . _ - +, at most 200)");
    if (!all_ids.insert(x.string()).second) throw BadJson("case_ids[" + std::to_string(i) + "] is listed twice");
  }
  for (std::size_t i = 0; i < metrics.elements().size(); ++i) {
    const Json& m = metrics.elements()[i];
    if (m.kind() != Kind::string || m.string().empty())
      throw BadJson("metrics[" + std::to_string(i) + "] is not a key path");
    metric_names.insert(m.string());
  }
  if (const Json* d = tols.find("default")) check_tolerance(*d, "tolerances.default");
  if (const Json* tm = tols.find("metrics")) {
    if (!tm->is_object()) throw BadJson("tolerances.metrics is not an object");
    for (const auto& kv : tm->members()) check_tolerance(kv.second, "tolerances.metrics." + excerpt(kv.first, 64));
  }
  for (std::size_t i = 0; i < cases.elements().size(); ++i)
    validate_row(cases.elements()[i], i, all_ids, metric_names, row_ids);
  if (shard.string() == "all" && row_ids.size() != all_ids.size())
    throw BadJson("an unsharded result must hold every case of case_ids: " + std::to_string(row_ids.size()) + " of " +
                  std::to_string(all_ids.size()) + " rows");
  if (all_ids.empty()) throw BadJson("the results hold no cases");
}

}  // namespace

Json parse_json(const std::string& text, const std::string& origin) {
  try {
    return parse_limited(text, false);
  } catch (const JsonSyntax& e) {
    // nlohmann's messages quote no content beyond a few bytes at the error.
    throw InputError(origin + ": not valid JSON: " + e.what());
  } catch (const BadJson& e) {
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
  return parse_results(std::move(text), file);
}

Json parse_results(std::string text, const std::string& file) {
  try {
    Json j = parse_limited(text, true);
    text = std::string();  // Why: the text is no longer needed while the tree is checked and used
    validate_results(j);
    return j;
  } catch (const JsonSyntax& e) {
    throw InputError(file + ": not a hevsim matrix results file: not valid JSON: " + e.what());
  } catch (const BadJson& e) {
    throw InputError(file + ": not a hevsim matrix results file: " + e.what());
  }
}

}  // namespace hevsim::matrix
