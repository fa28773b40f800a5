// Scenario matrices, part 2: the cases of a matrix file (the axes' product with zip groups and
// exclusions, explicit cases), their ids, and each case's scenario (base + overrides).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <set>

#include "kernel/paths.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"
#include "matrix/limits.hpp"
#include "matrix_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::uint32_t fnv1a(const std::string& s) {
  std::uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

std::string hex8(std::uint32_t h) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", h);
  return b;
}

/// The number of cases the axes make (before exclusions), as a double: it may not fit a size_t.
double product_size(const MatrixFile& mf, std::string& shape) {
  double n = 1;
  for (const auto& g : mf.dims) {
    const std::size_t len = mf.axes[static_cast<std::size_t>(g.front())].values.size();
    n *= static_cast<double>(len);
    shape += (shape.empty() ? "" : " x ") + std::to_string(len);
  }
  return mf.dims.empty() ? 0 : n;
}

/// The axes' product in file order (the last dimension turns fastest), minus excluded cases.
std::vector<MatrixCase> expand(const MatrixFile& mf, Diagnostics& d) {
  const auto& axes = mf.axes;
  std::vector<MatrixCase> cases;
  std::vector<std::size_t> hits(mf.rules.size(), 0);
  std::vector<std::size_t> idx(mf.dims.size(), 0), at(axes.size());
  for (;;) {
    for (std::size_t i = 0; i < axes.size(); ++i) at[i] = idx[static_cast<std::size_t>(axes[i].dim)];
    bool excluded = false;
    for (std::size_t ri = 0; ri < mf.rules.size(); ++ri) {
      bool all = true;
      for (const auto& mt : mf.rules[ri].match) all = all && axes[mt.first].texts[at[mt.first]] == mt.second;
      if (all) {
        excluded = true;
        ++hits[ri];
      }
    }
    if (!excluded) {
      MatrixCase c;
      c.mark = axes[0].values[at[0]].mark();
      for (std::size_t i = 0; i < axes.size(); ++i)
        c.overrides.push_back({axes[i].key, axes[i].values[at[i]], axes[i].texts[at[i]]});
      cases.push_back(std::move(c));
    }
    int k = static_cast<int>(mf.dim_order.size()) - 1;
    for (; k >= 0; --k) {
      const int dm = mf.dim_order[static_cast<std::size_t>(k)];
      if (++idx[static_cast<std::size_t>(dm)] <
          axes[static_cast<std::size_t>(mf.dims[static_cast<std::size_t>(dm)].front())].values.size())
        break;
      idx[static_cast<std::size_t>(dm)] = 0;
    }
    if (k < 0) break;
  }
  for (std::size_t ri = 0; ri < mf.rules.size(); ++ri)
    if (hits[ri] == 0) d.error(mf.rules[ri].mark, "exclude." + std::to_string(ri), "rule matches no case");
  return cases;
}

/// The explicit `cases:` (appended to `cases`, their `id:` values to `ids`).
void explicit_cases(const MatrixFile& mf, Diagnostics& d, std::vector<MatrixCase>& cases,
                    std::vector<std::string>& ids) {
  const Value* cs = mf.root.find("cases");
  if (!cs) return;
  if (!cs->is_sequence()) {
    d.error(cs->mark(), "cases", "expected a list of maps of overrides (got " + cs->describe() + ")");
    return;
  }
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
        if (!e.value.is_scalar() || !valid_case_id(e.value.text()))
          d.error(
              e.value.mark(), path + ".id",
              "an id is letters, digits and . _ - +, starting with a letter or digit, at most 200 characters (got " +
                  e.value.describe() + ")");
        id = e.value.text();
        continue;
      }
      if (e.value.is_sequence() || e.value.is_null())
        d.error(e.value.mark(), path + "." + e.key,
                "override values are scalars or flow maps (got " + e.value.describe() + ")");
      if (e.key == "base") matrix_scenario_file(e.value, mf.dir, path + ".base", d);
      c.overrides.push_back({e.key, e.value, flow_yaml(e.value)});
    }
    cases.push_back(std::move(c));
    ids.push_back(id);
  }
}

/// Ids: short key names (last path part) unless two keys share one; values as slugs. A `base`
/// value is named by its file stem unless two bases share a stem. An explicit id wins.
void name_cases(const MatrixFile& mf, Diagnostics& d, std::vector<MatrixCase>& cases,
                const std::vector<std::string>& explicit_ids) {
  std::set<std::string> keys, base_texts;
  for (const auto& c : cases)
    for (const auto& o : c.overrides) {
      keys.insert(o.key);
      if (o.key == "base") base_texts.insert(o.value.text());
    }
  std::map<std::string, int> short_count, stem_count;
  auto short_of = [](const std::string& k) { return split_key_path(k).back(); };
  for (const auto& k : keys) ++short_count[short_of(k)];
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
      // Why: an id names a folder; keep it within valid_case_id's 200 characters.
      if (id.size() > 200) id = id.substr(0, 190) + "-" + hex8(fnv1a(id));
    }
    c.id = id;
    c.base = mf.base;
    for (const auto& o : c.overrides)
      if (o.key == "base") c.base = resolve_path(o.value.text(), mf.dir);
    auto ins = id_at.emplace(id, i);
    if (!ins.second)
      d.error(c.mark, "cases",
              "case id '" + id + "' is also the id of the case at " + cases[ins.first->second].mark.str() +
                  " (the overrides are the same; give one an `id:` or drop it)");
  }
}

}  // namespace

bool valid_case_id(const std::string& id) {
  if (id.empty() || id.size() > 200) return false;
  const unsigned char f = static_cast<unsigned char>(id[0]);
  if (!std::isalnum(f)) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '+';
  });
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
  if (out.size() > 48) out = out.substr(0, 39) + "-" + hex8(fnv1a(text));
  return out;
}

std::vector<MatrixCase> build_cases(const MatrixFile& mf, Diagnostics& d) {
  std::vector<MatrixCase> cases;
  const Value* cs = mf.root.find("cases");
  const double explicit_n = cs && cs->is_sequence() ? static_cast<double>(cs->items().size()) : 0.0;
  std::string shape;
  const double n = product_size(mf, shape) + explicit_n;
  // Why before the expansion: 10 axes of 10 values are 1e10 cases.
  if (n > static_cast<double>(limits::kMatrixCases)) {
    const Value* ax = mf.root.find("axes");
    d.error(ax ? ax->mark() : mf.root.mark(), ax ? "axes" : "cases",
            "the matrix makes " + format_number(n) + " cases (" + (shape.empty() ? "" : "axes " + shape + ", ") +
                format_number(explicit_n) + " explicit), more than the limit of " +
                std::to_string(limits::kMatrixCases));
    return cases;
  }
  if (!mf.axes.empty() && d.empty()) cases = expand(mf, d);
  std::vector<std::string> ids(cases.size());
  explicit_cases(mf, d, cases, ids);
  if (cases.empty() && d.empty()) d.error(mf.root.mark(), "", "the matrix has no cases (give `axes:` or `cases:`)");
  if (mf.base.empty() && !mf.root.find("base"))
    for (const auto& c : cases) {
      bool has = false;
      for (const auto& o : c.overrides) has = has || o.key == "base";
      if (!has) {
        d.error(c.mark, "base", "no base scenario for this case (give `base:` or a `base` axis)");
        break;
      }
    }
  name_cases(mf, d, cases, ids);
  std::sort(cases.begin(), cases.end(), [](const MatrixCase& a, const MatrixCase& b) { return a.id < b.id; });
  return cases;
}

Value resolve_case(const MatrixCase& c, Session& session, const ResolveOptions& opts, Diagnostics& diags) {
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
    kernel::ScenarioInput in;
    in.file = c.base;
    in.sets = sets;
    root = Session::load(in);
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
      if (cur->is_map())
        next = cur->find(p);
      else if (cur->is_sequence() && Value::scalar(p, {}).parse_int(ix) && ix >= 0 &&
               static_cast<std::size_t>(ix) < cur->items().size())
        next = &cur->items()[static_cast<std::size_t>(ix)];
      if (!next) {
        cur = nullptr;
        break;
      }
      cur = next;
    }
    if (cur) *cur = o->value;
  }
  try {
    return session.resolve(root, opts, c.base);
  } catch (const ConfigError& e) {
    remap(e.diagnostics());
    return Value();
  }
}

}  // namespace hevsim::matrix
