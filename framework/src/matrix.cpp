// Scenario matrices: expansion, validation, a thread-pool runner with resume and shards, results
// tables, baseline comparison and shard merging. See docs/matrix.md.
#include "kernel/matrix.hpp"

#include "kernel/logging.hpp"
#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/runner.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <unistd.h>

namespace fs = std::filesystem;

namespace hevsim::kernel {

namespace {


bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool plain_scalar_ok(const std::string& t) {
  if (t.empty()) return false;
  for (char c : t)
    if (c == ',' || c == '{' || c == '}' || c == '[' || c == ']' || c == '#' || c == '"' || c == '\'' || c == '\n') return false;
  if (t.find(": ") != std::string::npos || t.back() == ':' || t.front() == ' ' || t.back() == ' ') return false;
  const char f = t.front();
  return !(f == '&' || f == '*' || f == '!' || f == '|' || f == '>' || f == '%' || f == '@' || f == '`' || f == '?' ||
           (f == '-' && t.size() > 1 && t[1] == ' '));
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

std::uint32_t fnv1a(const std::string& s) {
  std::uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

const std::vector<std::string>& matrix_keys() {
  static const std::vector<std::string> k = {"hevsim_matrix", "name", "description", "base", "axes",
                                             "zip",           "exclude", "cases",    "metrics", "tolerances"};
  return k;
}

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 200) return false;
  const unsigned char f = static_cast<unsigned char>(id[0]);
  if (!std::isalnum(f)) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '+';
  });
}

struct Axis {
  std::string key;
  Mark key_mark;
  std::vector<Value> values;
  int dim = -1;
};

}  // namespace

std::string flow_text(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::null: return "null";
    case Value::Kind::scalar: return (v.quoted() || !plain_scalar_ok(v.text())) ? quote(v.text()) : v.text();
    case Value::Kind::sequence: {
      std::string s = "[";
      for (std::size_t i = 0; i < v.items().size(); ++i) s += (i ? ", " : "") + flow_text(v.items()[i]);
      return s + "]";
    }
    case Value::Kind::map: {
      std::string s = "{";
      for (std::size_t i = 0; i < v.entries().size(); ++i)
        s += (i ? ", " : "") + v.entries()[i].key + ": " + flow_text(v.entries()[i].value);
      return s + "}";
    }
  }
  return "";
}

std::string slug(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+';
    const char x = ok ? c : '_';
    if (x == '_' && !out.empty() && out.back() == '_') continue;
    out += x;
  }
  // Why: ids name folders; a leading '.' would hide one (and clash with the atomic temporaries).
  while (!out.empty() && (out.front() == '_' || out.front() == '.')) out.erase(out.begin());
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty()) out = "empty";
  if (out.size() > 48) {
    char h[16];
    std::snprintf(h, sizeof h, "%08x", fnv1a(text));
    out = out.substr(0, 39) + "-" + h;
  }
  return out;
}

Matrix load_matrix(const std::string& file) {
  const Value root = load_yaml_file(file);
  Diagnostics d;
  if (!root.is_map()) throw ConfigError(root.mark(), "", "a matrix must be a YAML map (got " + root.describe() + ")");
  for (const auto& e : root.entries())
    if (std::find(matrix_keys().begin(), matrix_keys().end(), e.key) == matrix_keys().end()) {
      const std::string dym = did_you_mean(e.key, matrix_keys());
      d.error(e.key_mark, e.key, "unknown matrix key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  const Value* ver = root.find("hevsim_matrix");
  std::int64_t vnum = 0;
  if (!ver) d.error(root.mark(), "hevsim_matrix", "missing format version (add `hevsim_matrix: 1`)");
  else if (!ver->parse_int(vnum) || vnum != kMatrixFormatVersion)
    d.error(ver->mark(), "hevsim_matrix", "unsupported matrix format version (got " + ver->describe() + ", expected 1)");

  Matrix m;
  m.file = file;
  const std::string dir = parent_dir(absolute(file));
  auto scenario_file = [&](const Value& v, const std::string& path) -> std::string {
    if (!v.is_scalar() || v.text().empty()) {
      d.error(v.mark(), path, "expected a scenario file name (got " + v.describe() + ")");
      return "";
    }
    const std::string abs = resolve_path(v.text(), dir);
    if (!fs::is_regular_file(abs)) d.error(v.mark(), path, "scenario file not found: " + abs);
    return abs;
  };
  if (const Value* b = root.find("base")) m.base = scenario_file(*b, "base");

  // Axes.
  std::vector<Axis> axes;
  if (const Value* ax = root.find("axes")) {
    if (!ax->is_map()) d.error(ax->mark(), "axes", "expected a map of key path -> list of values (got " + ax->describe() + ")");
    else
      for (const auto& e : ax->entries()) {
        const std::string path = "axes." + e.key;
        if (e.key.empty() || e.key.find("..") != std::string::npos || e.key.front() == '.' || e.key.back() == '.') {
          d.error(e.key_mark, path, "not a key path");
          continue;
        }
        if (!e.value.is_sequence() || e.value.items().empty()) {
          d.error(e.value.mark(), path, "expected a non-empty list of values (got " + e.value.describe() + ")");
          continue;
        }
        Axis a{e.key, e.key_mark, e.value.items(), -1};
        std::set<std::string> seen;
        for (const auto& v : a.values) {
          if (v.is_sequence() || v.is_null()) d.error(v.mark(), path, "axis values are scalars or flow maps (got " + v.describe() + ")");
          else if (!seen.insert(flow_text(v)).second) d.error(v.mark(), path, "value listed twice (got " + flow_text(v) + ")");
          if (e.key == "base") scenario_file(v, path);
        }
        axes.push_back(std::move(a));
      }
  }
  auto axis_index = [&](const std::string& k) -> int {
    for (std::size_t i = 0; i < axes.size(); ++i)
      if (axes[i].key == k) return static_cast<int>(i);
    return -1;
  };
  auto axis_names = [&] {
    std::vector<std::string> n;
    for (const auto& a : axes) n.push_back(a.key);
    return n;
  };
  auto unknown_axis = [&](const Mark& mk, const std::string& path, const std::string& k) {
    const std::string dym = did_you_mean(k, axis_names());
    d.error(mk, path, "'" + k + "' is not an axis" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
  };

  // Zip groups: dimensions that vary together.
  std::vector<std::vector<int>> dims;
  if (const Value* z = root.find("zip")) {
    if (!z->is_sequence()) d.error(z->mark(), "zip", "expected a list of groups of axis names (got " + z->describe() + ")");
    else
      for (std::size_t gi = 0; gi < z->items().size(); ++gi) {
        const Value& g = z->items()[gi];
        const std::string path = "zip." + std::to_string(gi);
        if (!g.is_sequence() || g.items().size() < 2) {
          d.error(g.mark(), path, "expected a list of at least two axis names (got " + g.describe() + ")");
          continue;
        }
        std::vector<int> group;
        for (const auto& k : g.items()) {
          const int ai = k.is_scalar() ? axis_index(k.text()) : -1;
          if (ai < 0) { unknown_axis(k.mark(), path, k.is_scalar() ? k.text() : k.describe()); continue; }
          if (axes[ai].dim >= 0) { d.error(k.mark(), path, "axis '" + k.text() + "' is already in a zip group"); continue; }
          if (!group.empty() && axes[ai].values.size() != axes[group.front()].values.size())
            d.error(k.mark(), path, "zipped axes need equal lengths ('" + axes[group.front()].key + "' has " +
                                        std::to_string(axes[group.front()].values.size()) + " values, '" + k.text() + "' has " +
                                        std::to_string(axes[ai].values.size()) + ")");
          axes[ai].dim = static_cast<int>(dims.size());
          group.push_back(ai);
        }
        dims.push_back(group);
      }
  }
  for (std::size_t i = 0; i < axes.size(); ++i)
    if (axes[i].dim < 0) {
      axes[i].dim = static_cast<int>(dims.size());
      dims.push_back({static_cast<int>(i)});
    }
  // Dimensions in the order of their first axis, so the expansion order follows the file.
  std::vector<int> dim_order(dims.size());
  for (std::size_t i = 0; i < dims.size(); ++i) dim_order[i] = static_cast<int>(i);
  std::sort(dim_order.begin(), dim_order.end(), [&](int a, int b) {
    return *std::min_element(dims[a].begin(), dims[a].end()) < *std::min_element(dims[b].begin(), dims[b].end());
  });

  // Exclusion rules.
  struct Rule {
    std::vector<std::pair<int, std::string>> match;
  };
  std::vector<Rule> rules;
  std::vector<int> rule_hits;
  std::vector<Mark> rule_marks;
  if (const Value* ex = root.find("exclude")) {
    if (!ex->is_sequence()) d.error(ex->mark(), "exclude", "expected a list of maps axis -> value (got " + ex->describe() + ")");
    else
      for (std::size_t ri = 0; ri < ex->items().size(); ++ri) {
        const Value& r = ex->items()[ri];
        const std::string path = "exclude." + std::to_string(ri);
        if (!r.is_map() || r.entries().empty()) {
          d.error(r.mark(), path, "expected a map axis -> value (got " + r.describe() + ")");
          continue;
        }
        Rule rule;
        for (const auto& e : r.entries()) {
          const int ai = axis_index(e.key);
          if (ai < 0) { unknown_axis(e.key_mark, path + "." + e.key, e.key); continue; }
          const std::string t = flow_text(e.value);
          bool found = false;
          for (const auto& v : axes[ai].values) found = found || flow_text(v) == t;
          if (!found) d.error(e.value.mark(), path + "." + e.key, "not one of the axis values, so the rule never matches (got " + t + ")");
          rule.match.emplace_back(ai, t);
        }
        rules.push_back(rule);
        rule_hits.push_back(0);
        rule_marks.push_back(r.mark());
      }
  }

  // The cartesian product over dimensions (zip groups move together), minus excluded cases.
  std::vector<MatrixCase> cases;
  if (!axes.empty() && d.empty()) {
    std::vector<std::size_t> idx(dims.size(), 0);
    for (;;) {
      std::vector<std::size_t> at(axes.size());
      for (std::size_t i = 0; i < axes.size(); ++i) at[i] = idx[static_cast<std::size_t>(axes[i].dim)];
      bool excluded = false;
      for (std::size_t ri = 0; ri < rules.size(); ++ri) {
        bool all = true;
        for (const auto& mt : rules[ri].match) all = all && flow_text(axes[mt.first].values[at[mt.first]]) == mt.second;
        if (all) { excluded = true; ++rule_hits[ri]; }
      }
      if (!excluded) {
        MatrixCase c;
        c.mark = axes[0].values[at[0]].mark();
        for (std::size_t i = 0; i < axes.size(); ++i) {
          const Value& v = axes[i].values[at[i]];
          c.overrides.push_back({axes[i].key, v, flow_text(v)});
        }
        cases.push_back(std::move(c));
      }
      // Odometer: the last dimension in file order turns fastest.
      int k = static_cast<int>(dim_order.size()) - 1;
      for (; k >= 0; --k) {
        const int dm = dim_order[static_cast<std::size_t>(k)];
        if (++idx[static_cast<std::size_t>(dm)] < axes[static_cast<std::size_t>(dims[dm].front())].values.size()) break;
        idx[static_cast<std::size_t>(dm)] = 0;
      }
      if (k < 0) break;
    }
    for (std::size_t ri = 0; ri < rules.size(); ++ri)
      if (rule_hits[ri] == 0) d.error(rule_marks[ri], "exclude." + std::to_string(ri), "rule matches no case");
  }

  // Explicit cases.
  std::vector<std::string> explicit_ids(cases.size());
  if (const Value* cs = root.find("cases")) {
    if (!cs->is_sequence()) d.error(cs->mark(), "cases", "expected a list of maps of overrides (got " + cs->describe() + ")");
    else
      for (std::size_t ci = 0; ci < cs->items().size(); ++ci) {
        const Value& cv = cs->items()[ci];
        const std::string path = "cases." + std::to_string(ci);
        if (!cv.is_map()) {
          d.error(cv.mark(), path, "expected a map of key path -> value (got " + cv.describe() + ")");
          continue;
        }
        MatrixCase c;
        c.mark = cv.mark();
        std::string id;
        for (const auto& e : cv.entries()) {
          if (e.key == "id") {
            if (!e.value.is_scalar() || !valid_id(e.value.text()))
              d.error(e.value.mark(), path + ".id", "an id is letters, digits and . _ - +, starting with a letter or digit (got " + e.value.describe() + ")");
            id = e.value.text();
            continue;
          }
          if (e.value.is_sequence() || e.value.is_null())
            d.error(e.value.mark(), path + "." + e.key, "override values are scalars or flow maps (got " + e.value.describe() + ")");
          if (e.key == "base") scenario_file(e.value, path + ".base");
          c.overrides.push_back({e.key, e.value, flow_text(e.value)});
        }
        cases.push_back(std::move(c));
        explicit_ids.push_back(id);
      }
  }
  if (cases.empty() && d.empty()) d.error(root.mark(), "", "the matrix has no cases (give `axes:` or `cases:`)");
  if (m.base.empty() && !root.find("base"))
    for (const auto& c : cases) {
      bool has = false;
      for (const auto& o : c.overrides) has = has || o.key == "base";
      if (!has) {
        d.error(c.mark, "base", "no base scenario for this case (give `base:` or a `base` axis)");
        break;
      }
    }

  // Ids: short key names (last path part) unless two keys share one; values as slugs. A `base`
  // value is named by its file stem unless two bases share a stem.
  std::set<std::string> keys;
  std::set<std::string> base_texts;
  for (const auto& c : cases)
    for (const auto& o : c.overrides) {
      keys.insert(o.key);
      if (o.key == "base") base_texts.insert(o.value.text());
    }
  std::map<std::string, std::string> short_count_key;
  std::map<std::string, int> short_count;
  auto short_of = [](const std::string& k) { return split_key_path(k).back(); };
  for (const auto& k : keys) ++short_count[short_of(k)];
  std::map<std::string, int> stem_count;
  for (const auto& b : base_texts) ++stem_count[fs::path(b).stem().string()];
  auto key_name = [&](const std::string& k) {
    const std::string s = short_of(k);
    return slug((short_count[s] > 1 || all_digits(s)) ? k : s);
  };
  std::map<std::string, std::size_t> id_at;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    MatrixCase& c = cases[i];
    std::string id = explicit_ids[i];
    if (id.empty()) {
      for (const auto& o : c.overrides) {
        std::string val;
        if (o.key == "base") {
          const std::string stem = fs::path(o.value.text()).stem().string();
          val = slug(stem_count[stem] > 1 ? o.value.text() : stem);
        } else {
          val = slug(o.value.is_scalar() ? o.value.text() : o.text);
        }
        id += (id.empty() ? "" : "__") + key_name(o.key) + "-" + val;
      }
      if (id.empty()) id = "base";
    }
    c.id = id;
    c.base = m.base;
    for (const auto& o : c.overrides)
      if (o.key == "base") c.base = resolve_path(o.value.text(), dir);
    auto ins = id_at.emplace(id, i);
    if (!ins.second)
      d.error(c.mark, "cases", "case id '" + id + "' is also the id of the case at " + cases[ins.first->second].mark.str() +
                                   " (the overrides are the same; give one an `id:` or drop it)");
  }

  // Metrics and tolerances.
  if (const Value* ms = root.find("metrics")) {
    if (!ms->is_sequence()) d.error(ms->mark(), "metrics", "expected a list of summary key paths (got " + ms->describe() + ")");
    else
      for (const auto& it : ms->items()) {
        if (!it.is_scalar() || it.text().empty()) d.error(it.mark(), "metrics", "expected a summary key path like cycle.distance_km (got " + it.describe() + ")");
        else if (std::find(m.metrics.begin(), m.metrics.end(), it.text()) != m.metrics.end()) d.error(it.mark(), "metrics", "listed twice (got " + it.text() + ")");
        else m.metrics.push_back(it.text());
      }
  }
  if (const Value* ts = root.find("tolerances")) {
    if (!ts->is_map()) d.error(ts->mark(), "tolerances", "expected a map metric -> {abs: x, rel: y} (got " + ts->describe() + ")");
    else
      for (const auto& e : ts->entries()) {
        const std::string path = "tolerances." + e.key;
        if (e.key != "default" && std::find(m.metrics.begin(), m.metrics.end(), e.key) == m.metrics.end()) {
          const std::string dym = did_you_mean(e.key, m.metrics);
          d.error(e.key_mark, path, "not one of `metrics:`" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
          continue;
        }
        if (!e.value.is_map()) {
          d.error(e.value.mark(), path, "expected {abs: x, rel: y} (got " + e.value.describe() + ")");
          continue;
        }
        Tolerance t;
        for (const auto& te : e.value.entries()) {
          double x = 0;
          if (te.key != "abs" && te.key != "rel") d.error(te.key_mark, path + "." + te.key, "unknown key (expected abs or rel)");
          else if (!te.value.parse_double(x) || !(x >= 0) || !std::isfinite(x))
            d.error(te.value.mark(), path + "." + te.key, "expected a number >= 0 (got " + te.value.describe() + ")");
          else (te.key == "abs" ? t.abs : t.rel) = x;
        }
        if (e.key == "default") m.default_tolerance = t;
        else m.tolerances[e.key] = t;
      }
  }
  d.throw_if_any();
  std::sort(cases.begin(), cases.end(), [](const MatrixCase& a, const MatrixCase& b) { return a.id < b.id; });
  m.cases = std::move(cases);
  return m;
}

Value resolve_case(const MatrixCase& c, Registry& reg, Diagnostics& diags) {
  // Type swaps first: setting a section's type drops the old type's parameters.
  std::vector<const MatrixOverride*> ord;
  for (const auto& o : c.overrides)
    if (o.key != "base" && split_key_path(o.key).back() == "type") ord.push_back(&o);
  for (const auto& o : c.overrides)
    if (o.key != "base" && split_key_path(o.key).back() != "type") ord.push_back(&o);
  std::vector<std::string> sets;
  for (const auto* o : ord) sets.push_back(o->key + "=" + o->text);
  auto remap = [&](const std::vector<Diagnostic>& in) {
    for (Diagnostic x : in) {
      for (std::size_t i = 0; i < sets.size(); ++i)
        if (x.mark.file == "<--set " + sets[i] + ">") x.mark = ord[i]->value.mark();
      x.message += " [case " + c.id + "]";
      diags.add(x);
    }
  };
  Value root;
  try {
    root = load_scenario(c.base, sets);
  } catch (const ConfigError& e) {
    remap(e.diagnostics());
    return Value();
  }
  // The overridden values carry their matrix-file marks (diagnostics and relative paths).
  for (const auto* o : ord) {
    Value* cur = &root;
    for (const auto& p : split_key_path(o->key)) {
      Value* next = nullptr;
      std::int64_t ix = -1;
      if (cur->is_map()) next = cur->find(p);
      else if (cur->is_sequence() && Value::scalar(p, {}).parse_int(ix) && ix >= 0 && static_cast<std::size_t>(ix) < cur->items().size())
        next = &cur->items()[static_cast<std::size_t>(ix)];
      if (!next) { cur = nullptr; break; }
      cur = next;
    }
    if (cur) *cur = o->value;
  }
  for (const auto& dir : scenario_plugin_paths(root)) reg.load_dir(dir, true, c.base + ": plugin_paths");
  Diagnostics local;
  Value resolved = resolve_scenario(root, reg, local);
  remap(local.list());
  return resolved;
}

Json tolerances_json(const Matrix& m) {
  auto one = [](const Tolerance& t) {
    Json j = Json::object();
    j["abs"] = t.abs;
    j["rel"] = t.rel;
    return j;
  };
  Json j = Json::object();
  j["default"] = one(m.default_tolerance);
  Json per = Json::object();
  for (const auto& kv : m.tolerances) per[kv.first] = one(kv.second);
  j["metrics"] = per;
  return j;
}

bool within(double result, double baseline, const Tolerance& t) {
  const double dlt = std::fabs(result - baseline);
  return dlt <= t.abs || dlt <= t.rel * std::fabs(baseline);
}

// ---------------------------------------------------------------------------------------------
// The command line.

namespace {

constexpr int kOk = 0, kFailed = 1, kConfig = 2, kPlugin = 3;

const char* kMatrixUsage =
    "usage: hevsim matrix <subcommand> ...\n"
    "  run MATRIX --out DIR [--jobs N] [--resume] [--shard K/N]\n"
    "                         validate every case, then run them; writes DIR/cases/<id>/, DIR/results.csv\n"
    "                         and DIR/results.json. --shard K/N (0 <= K < N) runs every N-th case of the\n"
    "                         sorted ids starting at K; --resume keeps complete case folders\n"
    "  list MATRIX            print the case ids and their overrides\n"
    "  validate MATRIX        validate every case without running\n"
    "  compare RESULTS BASELINE [--update-baseline]\n"
    "                         compare two results.json (or folders holding one) within the recorded\n"
    "                         tolerances; exit 1 on a regression; --update-baseline rewrites BASELINE\n"
    "  merge OUT DIR...       combine shard outputs into OUT as one unsharded run\n"
    "exit codes: 0 ok, 1 failed cases or a regression, 2 configuration error, 3 plugin load error\n";

struct Opts {
  std::string sub;
  std::vector<std::string> pos;
  std::string out;
  int jobs = 1;
  bool resume = false, update = false, quiet = false;
  int shard_k = 0, shard_n = 1;
  bool sharded = false;
};

int usage(const std::string& msg) {
  std::cerr << "hevsim matrix: error: " << msg << "\n" << kMatrixUsage;
  return kConfig;
}

void print_diags(const std::vector<Diagnostic>& d, const char* what) {
  for (const auto& x : d) std::cerr << x.str() << "\n";
  std::cerr << d.size() << (d.size() == 1 ? " error" : " errors") << "; " << what << "\n";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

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

Json overrides_json(const MatrixCase& c) {
  Json o = Json::object();
  for (const auto& x : c.overrides) o[x.key] = x.text;
  return o;
}

/// One results row (order of keys fixed: compare and merge rely on nothing else).
Json make_row(const MatrixCase& c, const std::vector<std::string>& metrics) {
  Json r = Json::object();
  r["id"] = c.id;
  r["overrides"] = overrides_json(c);
  r["status"] = "failed";
  r["error"] = "";
  Json mj = Json::object();
  for (const auto& k : metrics) mj[k] = Json();
  r["metrics"] = mj;
  r["seconds"] = 0.0;
  return r;
}

/// Fills the row's metrics from a summary; "" or the error for a missing metric.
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
  return err;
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
  std::size_t ok = 0;
  Json arr = Json::array();
  for (const auto& r : rows) {
    ok += r.find("status")->string() == "ok";
    arr.push_back(r);
  }
  Json s = Json::object();
  s["cases"] = rows.size();
  s["ok"] = ok;
  s["failed"] = rows.size() - ok;
  j["counts"] = s;
  j["cases"] = arr;
  j["wall_seconds"] = wall;
  j["run_seconds"] = run;
  return j;
}

std::string results_csv(const std::vector<std::string>& metrics, const std::vector<Json>& rows) {
  std::string s = "id,status";
  for (const auto& k : metrics) s += "," + csv_cell(k);
  s += ",overrides,error,seconds\n";
  for (const auto& r : rows) {
    s += csv_cell(r.find("id")->string()) + "," + r.find("status")->string();
    for (const auto& k : metrics) {
      const Json* v = r.find("metrics")->find(k);
      s += "," + (v ? num_text(*v) : "");
    }
    std::string ov;
    for (const auto& kv : r.find("overrides")->members()) ov += (ov.empty() ? "" : ";") + kv.first + "=" + kv.second.string();
    s += "," + csv_cell(ov) + "," + csv_cell(r.find("error")->string()) + "," + num_text(*r.find("seconds")) + "\n";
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
  void done(const std::string& id, bool ok, double secs, const std::string& err) {
    std::lock_guard<std::mutex> lock(mu_);
    ++n_;
    failed_ += !ok;
    if (quiet_ && ok) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = n_ ? el / static_cast<double>(n_) * static_cast<double>(total_ - n_) : 0;
    if (tty_) {
      if (!ok) std::fprintf(stderr, "\r\033[Kmatrix: FAILED %s: %s\n", id.c_str(), err.c_str());
      if (quiet_) return;
      const int w = 30;
      const int fill = total_ ? static_cast<int>(w * n_ / total_) : w;
      std::string bar(static_cast<std::size_t>(fill), '#');
      bar.append(static_cast<std::size_t>(w - fill), '.');
      std::fprintf(stderr, "\r\033[K[%s] %zu/%zu%s  ETA %s", bar.c_str(), n_, total_,
                   failed_ ? (" (" + std::to_string(failed_) + " failed)").c_str() : "", fmt_s(eta).c_str());
      if (n_ == total_) std::fprintf(stderr, "\n");
    } else {
      if (ok) std::fprintf(stderr, "matrix: [%zu/%zu] ok %s (%.2f s) ETA %s\n", n_, total_, id.c_str(), secs, fmt_s(eta).c_str());
      else std::fprintf(stderr, "matrix: [%zu/%zu] FAILED %s: %s\n", n_, total_, id.c_str(), err.c_str());
    }
    std::fflush(stderr);
  }

private:
  std::mutex mu_;
  std::size_t total_, n_ = 0, failed_ = 0;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
};

/// Validates every case (all problems at once). Returns the resolved scenarios.
std::vector<Value> validate_all(const Matrix& m, Registry& reg) {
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

bool parse_shard(const std::string& s, int& k, int& n) {
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t p1 = 0, p2 = 0;
    k = std::stoi(s.substr(0, slash), &p1);
    n = std::stoi(s.substr(slash + 1), &p2);
    return p1 == slash && p2 == s.size() - slash - 1 && n >= 1 && k >= 0 && k < n;
  } catch (...) {
    return false;
  }
}

int cmd_list(const Opts& o, bool validate) {
  if (o.pos.size() != 1) return usage(std::string(validate ? "validate" : "list") + " takes one MATRIX file");
  const Matrix m = load_matrix(o.pos[0]);
  if (validate) {
    Registry reg;
    reg.load_default();
    validate_all(m, reg);
  }
  for (const auto& c : m.cases) {
    std::string ov;
    for (const auto& x : c.overrides) ov += (ov.empty() ? "" : " ") + x.key + "=" + x.text;
    std::cout << c.id << "\t" << ov << "\n";
  }
  if (validate) std::cout << o.pos[0] << ": ok (" << m.cases.size() << " cases)\n";
  return kOk;
}

bool case_dir_complete(const std::string& dir, const MatrixCase& c) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(dir) / "summary.json", ec) || !fs::is_regular_file(fs::path(dir) / "case.json", ec)) return false;
  try {
    const Json cj = Json::parse(read_text((fs::path(dir) / "case.json").string()));
    const Json* ov = cj.find("overrides");
    const Json* base = cj.find("base");
    return ov && base && ov->dump(0) == overrides_json(c).dump(0) && base->string() == c.base;
  } catch (...) {
    return false;
  }
}

int cmd_run(const Opts& o) {
  if (o.pos.size() != 1) return usage("run takes one MATRIX file");
  if (o.out.empty()) return usage("run needs --out DIR");
  if (o.jobs < 1) return usage("--jobs needs a number >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  const Matrix m = load_matrix(o.pos[0]);
  Registry reg;
  reg.load_default();
  // Validation loads every case's plugin_paths, so the registry is complete (and then read-only).
  const std::vector<Value> resolved = validate_all(m, reg);

  std::error_code ec;
  if (!o.resume && fs::exists(o.out, ec) && !fs::is_empty(o.out, ec)) {
    std::cerr << "hevsim matrix: error: output directory '" << o.out
              << "' exists and is not empty; pass --resume to continue it or choose another\n";
    return kConfig;
  }
  const fs::path cases_dir = fs::path(o.out) / "cases";
  fs::create_directories(cases_dir, ec);
  if (ec) throw std::invalid_argument("cannot create '" + cases_dir.string() + "': " + ec.message());
  // Temporaries of a killed run (the case folders themselves appear only whole).
  for (const auto& e : fs::directory_iterator(cases_dir)) {
    const std::string n = e.path().filename().string();
    if (!n.empty() && n[0] == '.' && (n.find(".tmp-") != std::string::npos || n.find(".old-") != std::string::npos)) fs::remove_all(e.path(), ec);
  }

  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < m.cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(o.shard_n)) == o.shard_k) mine.push_back(i);
  std::vector<Json> rows(mine.size());
  std::vector<std::size_t> pending;
  std::size_t resumed = 0;
  for (std::size_t j = 0; j < mine.size(); ++j) {
    const MatrixCase& c = m.cases[mine[j]];
    rows[j] = make_row(c, m.metrics);
    const std::string dir = (cases_dir / c.id).string();
    if (o.resume && case_dir_complete(dir, c)) {
      try {
        const Json summary = Json::parse(read_text((fs::path(dir) / "summary.json").string()));
        const Json cj = Json::parse(read_text((fs::path(dir) / "case.json").string()));
        const std::string err = fill_metrics(rows[j], summary, m.metrics);
        rows[j]["status"] = err.empty() ? "ok" : "failed";
        rows[j]["error"] = err;
        if (const Json* s = cj.find("seconds")) rows[j]["seconds"] = *s;
        ++resumed;
        continue;
      } catch (const std::exception&) {
        // unreadable: run it again
      }
    }
    pending.push_back(j);
  }

  const auto r0 = std::chrono::steady_clock::now();
  Progress progress(pending.size(), o.quiet);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t p = next.fetch_add(1);
      if (p >= pending.size()) return;
      const std::size_t j = pending[p];
      const MatrixCase& c = m.cases[mine[j]];
      const Value& res = resolved[mine[j]];
      Json& row = rows[j];
      const auto c0 = std::chrono::steady_clock::now();
      std::string err;
      try {
        Plant plant = build_plant(res, reg);
        const Value* nm = res.find("name");
        RunResult r = run_plant(plant, nm ? nm->text() : fs::path(c.base).stem().string());
        r.summary["scenario"]["file"] = c.base;
        err = fill_metrics(row, r.summary, m.metrics);
        if (err.empty()) {
          const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
          AtomicDir out((cases_dir / c.id).string(), true);
          std::string header = "Fully resolved scenario written by hevsim matrix: every default filled in, paths absolute.\n"
                               "Matrix: " + absolute(m.file) + ", case " + c.id + "\nSource: " + c.base +
                               "\nRun it again with: hevsim run scenario.resolved.yaml --out DIR";
          out.write("scenario.resolved.yaml", emit_yaml(res, header));
          out.write("timeseries.csv", timeseries_csv(r.series));
          out.write("summary.json", r.summary.dump(2));
          Json cj = Json::object();
          cj["id"] = c.id;
          cj["base"] = c.base;
          cj["overrides"] = overrides_json(c);
          cj["seconds"] = secs;
          out.write("case.json", cj.dump(2));
          out.commit();
        }
      } catch (const ConfigError& e) {
        for (const auto& x : e.diagnostics()) err += (err.empty() ? "" : "; ") + x.str();
      } catch (const std::exception& e) {
        err = e.what();
      } catch (...) {
        err = "unknown exception";
      }
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
      row["status"] = err.empty() ? "ok" : "failed";
      row["error"] = err;
      row["seconds"] = secs;
      progress.done(c.id, err.empty(), secs, err);
    }
  };
  const std::size_t nthreads = std::min<std::size_t>(static_cast<std::size_t>(o.jobs), std::max<std::size_t>(1, pending.size()));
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
  std::cerr << "matrix: " << rows.size() << " cases (" << resumed << " resumed), " << rows.size() - failed << " ok, " << failed
            << " failed, " << std::to_string(wall).substr(0, std::to_string(wall).find('.') + 3) << " s -> " << o.out << "/results.csv\n";
  return failed ? kFailed : kOk;
}

Json load_results(const std::string& p) {
  std::error_code ec;
  const std::string file = fs::is_directory(p, ec) ? (fs::path(p) / "results.json").string() : p;
  Json j;
  try {
    j = Json::parse(read_text(file));
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(file + ": not a results file: " + e.what());
  }
  if (!j.find("hevsim_matrix_results") || !j.find("cases")) throw std::invalid_argument(file + ": not a hevsim matrix results file");
  return j;
}

/// Without timing: what a baseline keeps.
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

int cmd_compare(const Opts& o) {
  if (o.pos.size() != 2) return usage("compare takes RESULTS and BASELINE");
  const Json res = load_results(o.pos[0]);
  std::error_code ec;
  const bool have_base = fs::exists(o.pos[1], ec) && (!fs::is_directory(o.pos[1], ec) || fs::exists(fs::path(o.pos[1]) / "results.json", ec));
  std::string base_file = o.pos[1];
  if (fs::is_directory(o.pos[1], ec)) base_file = (fs::path(o.pos[1]) / "results.json").string();
  if (!have_base && !o.update) {
    std::cerr << "hevsim matrix: error: baseline '" << o.pos[1] << "' not found; pass --update-baseline to create it\n";
    return kConfig;
  }
  std::size_t regressions = 0, moved = 0, compared = 0;
  if (have_base) {
    const Json base = load_results(o.pos[1]);
    const Json tols = res.find("tolerances") ? *res.find("tolerances") : Json::object();
    std::map<std::string, const Json*> rmap, bmap;
    for (const auto& r : res.find("cases")->elements()) rmap[r.find("id")->string()] = &r;
    for (const auto& r : base.find("cases")->elements()) bmap[r.find("id")->string()] = &r;
    std::printf("%-40s %-42s %14s %14s %12s %9s %s\n", "case", "metric", "baseline", "result", "delta", "rel", "verdict");
    auto line = [](const std::string& c, const std::string& mt, const std::string& b, const std::string& r, const std::string& dl,
                   const std::string& rel, const std::string& v) {
      std::printf("%-40s %-42s %14s %14s %12s %9s %s\n", c.c_str(), mt.c_str(), b.c_str(), r.c_str(), dl.c_str(), rel.c_str(), v.c_str());
    };
    auto g = [](double x) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", x);
      return std::string(b);
    };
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
        line(id, "status", bs, rs, "-", "-", "REGRESSION: status changed" + (rs == "failed" ? " (" + it->second->find("error")->string() + ")" : ""));
        ++regressions;
      }
      const Json* bm = kv.second->find("metrics");
      const Json* rm = it->second->find("metrics");
      for (const auto& mk : bm->members()) {
        const Json* rv = rm ? rm->find(mk.first) : nullptr;
        const bool bnum = mk.second.kind() == Json::Kind::number;
        const bool rnum = rv && rv->kind() == Json::Kind::number;
        if (!bnum && !rnum) continue;
        if (bnum != rnum) {
          line(id, mk.first, bnum ? g(mk.second.number()) : "-", rnum ? g(rv->number()) : "-", "-", "-", "REGRESSION: metric missing");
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
        line(id, mk.first, g(b), g(r), g(r - b), b != 0 ? g(100.0 * (r - b) / std::fabs(b)) + "%" : "-",
             (ok ? "within tolerance " : "REGRESSION: beyond tolerance ") + std::string(lim));
      }
    }
    for (const auto& kv : rmap)
      if (!bmap.count(kv.first)) line(kv.first, "-", "-", "-", "-", "-", "new case (not in the baseline)");
    std::printf("compare: %zu cases compared, %zu metric values moved, %zu regressions\n", compared, moved, regressions);
  }
  if (o.update) {
    const fs::path bp(base_file);
    if (bp.has_parent_path()) fs::create_directories(bp.parent_path(), ec);
    write_file_atomic(base_file, strip_timing(res).dump(2));
    std::printf("compare: baseline written to %s\n", base_file.c_str());
    return kOk;
  }
  return regressions ? kFailed : kOk;
}

void copy_dir_atomic(const fs::path& from, const fs::path& to) {
  const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".tmp-merge-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::copy(from, tmp, fs::copy_options::recursive);
  fs::remove_all(to, ec);
  fs::rename(tmp, to);
}

int cmd_merge(const Opts& o) {
  if (o.pos.size() < 2) return usage("merge takes OUT and at least one shard DIR");
  const std::string out = o.pos[0];
  std::vector<Json> parts;
  for (std::size_t i = 1; i < o.pos.size(); ++i) parts.push_back(load_results(o.pos[i]));
  const Json& first = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i)
    for (const char* k : {"matrix", "case_ids", "metrics", "tolerances"})
      if (parts[i].find(k)->dump(0) != first.find(k)->dump(0))
        throw std::invalid_argument(o.pos[i + 1] + ": '" + k + "' differs from " + o.pos[1] + "'s: not shards of one matrix run");
  std::map<std::string, std::pair<Json, std::size_t>> rows;
  double wall = 0, run = 0;  // timing of the slowest shard
  for (std::size_t i = 0; i < parts.size(); ++i) {
    wall = std::max(wall, parts[i].find("wall_seconds") ? parts[i].find("wall_seconds")->number() : 0.0);
    run = std::max(run, parts[i].find("run_seconds") ? parts[i].find("run_seconds")->number() : 0.0);
    for (const auto& r : parts[i].find("cases")->elements()) {
      const std::string id = r.find("id")->string();
      if (!rows.emplace(id, std::make_pair(r, i + 1)).second)
        throw std::invalid_argument("case '" + id + "' is in more than one of the merged outputs (" + o.pos[rows[id].second] + ", " + o.pos[i + 1] + ")");
    }
  }
  std::vector<std::string> missing;
  std::vector<Json> ordered;
  for (const auto& idj : first.find("case_ids")->elements()) {
    auto it = rows.find(idj.string());
    if (it == rows.end()) missing.push_back(idj.string());
    else ordered.push_back(it->second.first);
  }
  if (!missing.empty()) {
    std::cerr << "hevsim matrix: error: merge is incomplete: " << missing.size() << " of " << first.find("case_ids")->elements().size()
              << " cases are in none of the outputs (first: " << missing[0] << "); is a shard missing?\n";
    return kFailed;
  }
  if (rows.size() != ordered.size()) throw std::invalid_argument("the outputs hold cases that are not in the matrix's case list");
  std::error_code ec;
  fs::create_directories(fs::path(out) / "cases", ec);
  for (const auto& r : ordered) {
    const std::string id = r.find("id")->string();
    const fs::path src = fs::path(o.pos[rows[id].second]) / "cases" / id;
    const fs::path dst = fs::path(out) / "cases" / id;
    if (!fs::exists(src, ec)) continue;
    if (fs::exists(dst, ec) && fs::equivalent(src, dst, ec)) continue;
    copy_dir_atomic(src, dst);
  }
  Json merged = Json::object();
  for (const auto& kv : first.members()) {
    if (kv.first == "shard") merged["shard"] = "all";
    else if (kv.first == "cases") {
      Json arr = Json::array();
      std::size_t ok = 0;
      for (const auto& r : ordered) {
        arr.push_back(r);
        ok += r.find("status")->string() == "ok";
      }
      Json s = Json::object();
      s["cases"] = ordered.size();
      s["ok"] = ok;
      s["failed"] = ordered.size() - ok;
      merged["counts"] = s;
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
  std::cerr << "matrix: merged " << parts.size() << " outputs, " << ordered.size() << " cases (" << failed << " failed) -> " << out << "\n";
  return failed ? kFailed : kOk;
}

}  // namespace

int matrix_command(const std::vector<std::string>& args) {
  Opts o;
  int verbosity = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&](const std::string& opt) -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(opt + " needs a value");
      return args[++i];
    };
    try {
      if (s == "--out" || s == "-o") o.out = value(s);
      else if (s.rfind("--out=", 0) == 0) o.out = s.substr(6);
      else if (s == "--jobs" || s == "-j" || s.rfind("--jobs=", 0) == 0) {
        const std::string v = s.rfind("--jobs=", 0) == 0 ? s.substr(7) : value(s);
        std::size_t p = 0;
        o.jobs = std::stoi(v, &p);
        if (p != v.size() || o.jobs < 1) throw std::invalid_argument("--jobs needs a number >= 1 (got " + v + ")");
      } else if (s == "--shard" || s.rfind("--shard=", 0) == 0) {
        const std::string v = s.rfind("--shard=", 0) == 0 ? s.substr(8) : value(s);
        if (!parse_shard(v, o.shard_k, o.shard_n)) throw std::invalid_argument("--shard needs K/N with 0 <= K < N (got " + v + ")");
        o.sharded = true;
      } else if (s == "--resume") o.resume = true;
      else if (s == "--update-baseline") o.update = true;
      else if (s == "-q") { o.quiet = true; verbosity = -1; }
      else if (s == "-v") verbosity = std::max(verbosity, 1);
      else if (s == "-vv") verbosity = 2;
      else if (s == "-h" || s == "--help") { std::cout << kMatrixUsage; return kOk; }
      else if (!s.empty() && s[0] == '-' && s != "-") return usage("unknown option '" + s + "'");
      else if (o.sub.empty()) o.sub = s;
      else o.pos.push_back(s);
    } catch (const std::invalid_argument& e) {
      return usage(e.what());
    } catch (const std::out_of_range&) {
      return usage("number out of range in '" + s + "'");
    }
  }
  set_log_level(verbosity);
  try {
    if (o.sub == "run") return cmd_run(o);
    if (o.sub == "list") return cmd_list(o, false);
    if (o.sub == "validate") return cmd_list(o, true);
    if (o.sub == "compare") return cmd_compare(o);
    if (o.sub == "merge") return cmd_merge(o);
    if (o.sub.empty()) return usage("no matrix subcommand given");
    return usage("unknown matrix subcommand '" + o.sub + "'");
  } catch (const ConfigError& e) {
    print_diags(e.diagnostics(), "nothing was run");
    return kConfig;
  } catch (const PluginError& e) {
    std::cerr << "hevsim: plugin error: " << e.what() << "\n";
    return kPlugin;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hevsim matrix: error: " << e.what() << "\n";
    return kConfig;
  } catch (const std::exception& e) {
    std::cerr << "hevsim matrix: failed: " << e.what() << "\n";
    return kFailed;
  }
}

}  // namespace hevsim::kernel
