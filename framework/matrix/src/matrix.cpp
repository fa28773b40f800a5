// Scenario matrices, part 1: the reader of a matrix file (keys, axes, zip groups, exclusion
// rules, metrics, tolerances). The cases are built in matrix_cases.cpp, run in matrix_run.cpp,
// their results written and read in matrix_results.cpp. Format: docs/matrix.md.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <set>

#include "kernel/limits.hpp"
#include "kernel/paths.hpp"
#include "kernel/yaml_io.hpp"
#include "matrix/limits.hpp"
#include "matrix_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

const std::vector<std::string>& matrix_keys() {
  static const std::vector<std::string> k = {"hevsim_matrix", "name",    "description", "base",    "axes",
                                             "zip",           "exclude", "cases",       "metrics", "tolerances"};
  return k;
}

void read_axes(MatrixFile& mf, Diagnostics& d) {
  const Value* ax = mf.root.find("axes");
  if (!ax) return;
  if (!ax->is_map()) {
    d.error(ax->mark(), "axes", "expected a map of key path -> list of values (got " + ax->describe() + ")");
    return;
  }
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
    MatrixAxis a{e.key, e.key_mark, e.value.items(), {}, -1};
    std::set<std::string> seen;
    for (const auto& v : a.values) {
      a.texts.push_back(flow_yaml(v));
      if (v.is_sequence() || v.is_null())
        d.error(v.mark(), path, "axis values are scalars or flow maps (got " + v.describe() + ")");
      else if (!seen.insert(a.texts.back()).second)
        d.error(v.mark(), path, "value listed twice (got " + excerpt(a.texts.back()) + ")");
      if (e.key == "base") matrix_scenario_file(v, mf.dir, path, d);
    }
    mf.axes.push_back(std::move(a));
  }
}

int axis_index(const MatrixFile& mf, const std::string& k) {
  for (std::size_t i = 0; i < mf.axes.size(); ++i)
    if (mf.axes[i].key == k) return static_cast<int>(i);
  return -1;
}

void unknown_axis(const MatrixFile& mf, Diagnostics& d, const Mark& mk, const std::string& path, const std::string& k) {
  std::vector<std::string> names;
  for (const auto& a : mf.axes) names.push_back(a.key);
  const std::string dym = did_you_mean(k, names);
  d.error(mk, path, "'" + excerpt(k, 64) + "' is not an axis" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
}

/// Zip groups: dimensions that vary together; every other axis is a dimension of its own.
void read_zip(MatrixFile& mf, Diagnostics& d) {
  auto& axes = mf.axes;
  if (const Value* z = mf.root.find("zip")) {
    if (!z->is_sequence())
      d.error(z->mark(), "zip", "expected a list of groups of axis names (got " + z->describe() + ")");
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
          const int ai = k.is_scalar() ? axis_index(mf, k.text()) : -1;
          if (ai < 0) {
            unknown_axis(mf, d, k.mark(), path, k.is_scalar() ? k.text() : k.describe());
            continue;
          }
          if (axes[ai].dim >= 0) {
            d.error(k.mark(), path, "axis '" + k.text() + "' is already in a zip group");
            continue;
          }
          if (!group.empty() && axes[ai].values.size() != axes[group.front()].values.size())
            d.error(k.mark(), path,
                    "zipped axes need equal lengths ('" + axes[group.front()].key + "' has " +
                        std::to_string(axes[group.front()].values.size()) + " values, '" + k.text() + "' has " +
                        std::to_string(axes[ai].values.size()) + ")");
          axes[ai].dim = static_cast<int>(mf.dims.size());
          group.push_back(ai);
        }
        mf.dims.push_back(group);
      }
  }
  for (std::size_t i = 0; i < axes.size(); ++i)
    if (axes[i].dim < 0) {
      axes[i].dim = static_cast<int>(mf.dims.size());
      mf.dims.push_back({static_cast<int>(i)});
    }
  // Dimensions in the order of their first axis, so the expansion order follows the file.
  mf.dim_order.resize(mf.dims.size());
  for (std::size_t i = 0; i < mf.dims.size(); ++i) mf.dim_order[i] = static_cast<int>(i);
  auto first_axis = [&](int dm) {
    const auto& g = mf.dims[static_cast<std::size_t>(dm)];
    return g.empty() ? 1 << 30 : *std::min_element(g.begin(), g.end());
  };
  std::sort(mf.dim_order.begin(), mf.dim_order.end(), [&](int a, int b) { return first_axis(a) < first_axis(b); });
}

void read_exclude(MatrixFile& mf, Diagnostics& d) {
  const Value* ex = mf.root.find("exclude");
  if (!ex) return;
  if (!ex->is_sequence()) {
    d.error(ex->mark(), "exclude", "expected a list of maps axis -> value (got " + ex->describe() + ")");
    return;
  }
  for (std::size_t ri = 0; ri < ex->items().size(); ++ri) {
    const Value& r = ex->items()[ri];
    const std::string path = "exclude." + std::to_string(ri);
    if (!r.is_map() || r.entries().empty()) {
      d.error(r.mark(), path, "expected a map axis -> value (got " + r.describe() + ")");
      continue;
    }
    MatrixRule rule;
    rule.mark = r.mark();
    for (const auto& e : r.entries()) {
      const int ai = axis_index(mf, e.key);
      if (ai < 0) {
        unknown_axis(mf, d, e.key_mark, path + "." + e.key, e.key);
        continue;
      }
      const std::string t = flow_yaml(e.value);
      const auto& texts = mf.axes[static_cast<std::size_t>(ai)].texts;
      if (std::find(texts.begin(), texts.end(), t) == texts.end())
        d.error(e.value.mark(), path + "." + e.key,
                "not one of the axis values, so the rule never matches (got " + excerpt(t) + ")");
      rule.match.emplace_back(ai, t);
    }
    mf.rules.push_back(rule);
  }
}

void read_metrics(MatrixFile& mf, Diagnostics& d) {
  if (const Value* ms = mf.root.find("metrics")) {
    if (!ms->is_sequence())
      d.error(ms->mark(), "metrics", "expected a list of summary key paths (got " + ms->describe() + ")");
    else
      for (const auto& it : ms->items()) {
        if (!it.is_scalar() || it.text().empty())
          d.error(it.mark(), "metrics",
                  "expected a summary key path like cycle.distance_km (got " + it.describe() + ")");
        else if (std::find(mf.metrics.begin(), mf.metrics.end(), it.text()) != mf.metrics.end())
          d.error(it.mark(), "metrics", "listed twice (got " + it.describe() + ")");
        else {
          mf.metrics.push_back(it.text());
          mf.metric_marks.push_back(it.mark());
        }
      }
  }
  const Value* ts = mf.root.find("tolerances");
  if (!ts) return;
  if (!ts->is_map()) {
    d.error(ts->mark(), "tolerances", "expected a map metric -> {abs: x, rel: y} (got " + ts->describe() + ")");
    return;
  }
  for (const auto& e : ts->entries()) {
    const std::string path = "tolerances." + e.key;
    if (e.key != "default" && std::find(mf.metrics.begin(), mf.metrics.end(), e.key) == mf.metrics.end()) {
      const std::string dym = did_you_mean(e.key, mf.metrics);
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
      if (te.key != "abs" && te.key != "rel")
        d.error(te.key_mark, path + "." + te.key, "unknown key (expected abs or rel)");
      else if (!te.value.parse_double(x) || !(x >= 0) || !std::isfinite(x))
        d.error(te.value.mark(), path + "." + te.key, "expected a number >= 0 (got " + te.value.describe() + ")");
      else
        (te.key == "abs" ? t.abs : t.rel) = x;
    }
    if (e.key == "default")
      mf.default_tolerance = t;
    else
      mf.tolerances[e.key] = t;
  }
}

}  // namespace

std::string matrix_scenario_file(const Value& v, const std::string& dir, const std::string& path, Diagnostics& d) {
  if (!v.is_scalar() || v.text().empty()) {
    d.error(v.mark(), path, "expected a scenario file name (got " + v.describe() + ")");
    return "";
  }
  const std::string abs = resolve_path(v.text(), dir);
  std::error_code ec;
  if (!fs::exists(abs, ec))
    d.error(v.mark(), path, "scenario file not found: " + excerpt(abs, 300));
  else if (const std::string err = check_regular_file(abs, limits::kYamlFileBytes, "YAML files"); !err.empty())
    d.error(v.mark(), path, err);
  return abs;
}

MatrixFile read_matrix_file(const std::string& file, Diagnostics& d) {
  MatrixFile mf;
  mf.file = file;
  mf.dir = parent_dir(absolute(file));
  mf.root = load_yaml_file(file);
  const Value& root = mf.root;
  if (!root.is_map()) throw ConfigError(root.mark(), "", "a matrix must be a YAML map (got " + root.describe() + ")");
  for (const auto& e : root.entries())
    if (std::find(matrix_keys().begin(), matrix_keys().end(), e.key) == matrix_keys().end()) {
      const std::string dym = did_you_mean(e.key, matrix_keys());
      d.error(e.key_mark, e.key, "unknown matrix key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  const Value* ver = root.find("hevsim_matrix");
  std::int64_t vnum = 0;
  if (!ver)
    d.error(root.mark(), "hevsim_matrix", "missing format version (add `hevsim_matrix: 1`)");
  else if (!ver->parse_int(vnum) || vnum != kMatrixFormatVersion)
    d.error(ver->mark(), "hevsim_matrix",
            "unsupported matrix format version (got " + ver->describe() + ", expected 1)");
  if (const Value* b = root.find("base")) mf.base = matrix_scenario_file(*b, mf.dir, "base", d);
  read_axes(mf, d);
  read_zip(mf, d);
  read_exclude(mf, d);
  read_metrics(mf, d);
  return mf;
}

Matrix load_case_set(const Value& section, const std::string& file, const std::string& path,
                     const std::string& default_base) {
  Diagnostics d;
  if (!section.is_map())
    throw ConfigError(section.mark(), path,
                      "expected a map of base, axes, zip, exclude, cases (got " + section.describe() + ")");
  if (const Value* mfile = section.find("matrix")) {
    for (const auto& e : section.entries())
      if (e.key != "matrix")
        d.error(e.key_mark, path + "." + e.key, "with `matrix:` the cases come from that file alone");
    d.throw_if_any();
    const std::string f = matrix_scenario_file(*mfile, parent_dir(absolute(file)), path + ".matrix", d);
    d.throw_if_any();
    return load_matrix(f);
  }
  MatrixFile mf;
  mf.file = file;
  mf.dir = parent_dir(absolute(file));
  mf.root = section;
  static const std::vector<std::string> keys = {"base", "axes", "zip", "exclude", "cases", "matrix"};
  for (const auto& e : section.entries())
    if (std::find(keys.begin(), keys.end(), e.key) == keys.end()) {
      const std::string dym = did_you_mean(e.key, keys);
      d.error(e.key_mark, e.key, "unknown key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  mf.base = default_base;
  if (const Value* b = section.find("base")) mf.base = matrix_scenario_file(*b, mf.dir, "base", d);
  read_axes(mf, d);
  read_zip(mf, d);
  read_exclude(mf, d);
  // A case set without axes or cases is the base scenario alone.
  std::vector<MatrixCase> cases;
  if (!section.find("axes") && !section.find("cases") && d.empty()) {
    MatrixCase c;
    c.id = "base";
    c.mark = section.mark();
    cases.push_back(c);
  } else {
    cases = build_cases(mf, d);
  }
  for (auto& c : cases)
    if (c.base.empty()) c.base = mf.base;
  Diagnostics out;
  for (Diagnostic x : d.list()) {
    x.path = x.path.empty() ? path : path + "." + x.path;
    out.add(x);
  }
  out.throw_if_any();
  Matrix m;
  m.file = file;
  m.base = mf.base;
  m.cases = std::move(cases);
  return m;
}

Matrix load_matrix(const std::string& file) {
  Diagnostics d;
  const MatrixFile mf = read_matrix_file(file, d);
  std::vector<MatrixCase> cases = build_cases(mf, d);
  d.throw_if_any();
  Matrix m;
  m.file = file;
  m.base = mf.base;
  m.cases = std::move(cases);
  m.metrics = mf.metrics;
  m.metric_marks = mf.metric_marks;
  m.default_tolerance = mf.default_tolerance;
  m.tolerances = mf.tolerances;
  return m;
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

}  // namespace hevsim::matrix
