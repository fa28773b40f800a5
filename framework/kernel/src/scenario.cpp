#include "kernel/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <sstream>
#include <unordered_map>

#include "kernel/limits.hpp"
#include "kernel/paths.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {

const std::vector<TopKey>& top_level_keys() {
  static const std::vector<TopKey> keys = [] {
    std::vector<TopKey> k = {
        {"hevsim", "", false, true, "Scenario format version; must be 1."},
        {"name", "", false, false, "Scenario name (reports and plots)."},
        {"description", "", false, false, "Free text."},
        {"extends", "", false, false, "Scenario file(s) this one deep-merges over (relative to this file)."},
        {"plugin_paths", "", false, false,
         "Extra plugin folders (relative to this file), searched after HEVSIM_PLUGIN_PATH."},
        {"simulation", "", false, false, "Kernel settings: time step and accessory load."},
        {"output", "", false, false, "What a run writes: the time series in full, thinned or not at all."},
        {"fuel", "", false, false,
         "The fuel: lower heating value and density every report uses (default: the engine's heating value)."},
    };
    // The sections: one per kernel role, from the one role list.
    for (const RoleInfo& r : kKernelRoles) k.push_back({r.key, r.name, r.list, r.required, r.help});
    return k;
  }();
  return keys;
}

const Spec<SimulationParams>& simulation_spec() {
  static const Spec<SimulationParams> spec = [] {
    Spec<SimulationParams> s;
    s.number("time_step_s", &SimulationParams::time_step_s, "s", "Simulation step; the cycle is resampled to it.")
        .def(1.0)
        .gt(0)
        .le(60);
    s.number("accessory_load_kw", &SimulationParams::accessory_load_kw, "kW",
             "Constant accessory (12 V DC/DC, HVAC) load on the HV bus.")
        .def(0.0)
        .ge(0)
        .le(50)
        .reason("Not given by the paper; 0 unless a scenario states a value.");
    return s;
  }();
  return spec;
}

const Spec<OutputParams>& output_spec() {
  static const Spec<OutputParams> spec = [] {
    Spec<OutputParams> s;
    s.choice("timeseries", &OutputParams::timeseries, {"full", "every_n", "none"},
             "timeseries.csv: every interval (full), every every_n-th interval and the last (every_n), or the "
             "header alone (none). The summary and every report always use every interval.")
        .def("full");
    s.integer("every_n", &OutputParams::every_n, "",
              "With timeseries: every_n, the rows kept: intervals 0, n, 2n, ... and the last.")
        .def(10)
        .ge(1)
        .le(1000000000)
        .only_with("timeseries", {"every_n"})
        .reason("Used only with timeseries: every_n; 10 thins a 1 s run to 10 s rows, the paper's DP stage length.");
    return s;
  }();
  return spec;
}

const Spec<FuelParams>& fuel_spec() {
  static const Spec<FuelParams> spec = [] {
    Spec<FuelParams> s;
    s.optional_number("lhv_mj_per_kg", &FuelParams::lhv_mj_per_kg, "MJ/kg",
                      "Lower heating value (= kJ/g); must equal the engine's where the engine states one.")
        .gt(0)
        .le(150);
    s.optional_number("density_kg_per_l", &FuelParams::density_kg_per_l, "kg/L", "Density, for volumes (L, mpg).")
        .gt(0)
        .le(2);
    return s;
  }();
  return spec;
}

const std::vector<KernelSettings>& kernel_settings() {
  static const std::vector<KernelSettings> k = {{"simulation", simulation_spec()}, {"output", output_spec()}};
  return k;
}

// ---------------------------------------------------------------------------------------------
// Loading, extends, --set

void deep_merge(Value& base, const Value& over) {
  if (!base.is_map() || !over.is_map()) {
    base = over;
    return;
  }
  const Value* bt = base.find("type");
  const Value* ot = over.find("type");
  if (bt && ot && bt->is_scalar() && ot->is_scalar() && bt->text() != ot->text()) {
    base = over;
    return;
  }
  // Why an index: a key lookup per key of `over` made merging two maps of 100k keys quadratic.
  std::unordered_map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < base.entries().size(); ++i) at.emplace(base.entries()[i].key, i);
  for (const auto& e : over.entries()) {
    auto it = at.find(e.key);
    if (it == at.end()) {
      at.emplace(e.key, base.entries().size());
      Mark km = e.key_mark;
      if (km.file.empty() && km.line == 0) km = e.value.mark();
      base.entries().push_back(Value::Entry{e.key, std::move(km), e.value});
      continue;
    }
    Value::Entry& b = base.entries()[it->second];
    if (b.value.is_map() && e.value.is_map()) {
      deep_merge(b.value, e.value);
    } else {
      b.value = e.value;
      if (e.key_mark.line > 0) b.key_mark = e.key_mark;
    }
  }
}

namespace {

struct ExtendsState {
  std::vector<std::string> stack;  ///< the chain being read (absolute files)
  std::size_t files_read = 0;      ///< every file read, for the fan-out limit
  TreeBudget* budget = nullptr;    ///< every file's nodes, counted together
};

// Why the recursion is safe: its depth is the extends chain, at most limits::kExtendsDepth.
Value load_recursive(const std::string& file, ExtendsState& st, const Mark& from) {
  const std::string abs = absolute(file);
  std::vector<std::string>& stack = st.stack;
  if (std::find(stack.begin(), stack.end(), abs) != stack.end()) {
    std::string chain;
    for (const auto& s : stack) chain += s + " -> ";
    throw ConfigError(from, "extends", "extends cycle: " + chain + abs);
  }
  if (stack.size() >= limits::kExtendsDepth)
    throw ConfigError(
        from, "extends",
        "extends chain longer than " + std::to_string(limits::kExtendsDepth) + " files (from " + stack.front() + ")");
  if (++st.files_read > limits::kExtendsFiles)
    throw ConfigError(from, "extends",
                      "more than " + std::to_string(limits::kExtendsFiles) +
                          " files read through extends (a file counts each time it is extended)");
  Value root;
  try {
    root = load_yaml_file(abs, st.budget);
  } catch (const ConfigError& e) {
    // A missing base file is reported where it is named.
    if (!stack.empty() && e.diagnostics().size() == 1 && e.diagnostics()[0].mark.line == 0)
      throw ConfigError(from, "extends", "cannot read '" + abs + "': " + e.diagnostics()[0].message);
    throw;
  }
  if (!root.is_map()) throw ConfigError(root.mark(), "", "a scenario must be a YAML map (got " + root.describe() + ")");
  const Value* ext = root.find("extends");
  if (!ext) return root;
  stack.push_back(abs);
  std::vector<const Value*> bases;
  if (ext->is_scalar())
    bases.push_back(ext);
  else if (ext->is_sequence())
    for (const auto& it : ext->items()) bases.push_back(&it);
  else
    throw ConfigError(ext->mark(), "extends",
                      "expected a file name or a list of file names (got " + ext->describe() + ")");
  Value merged = Value::map(root.mark());
  for (const Value* b : bases) {
    if (!b->is_scalar()) throw ConfigError(b->mark(), "extends", "expected a file name (got " + b->describe() + ")");
    Value base = load_recursive(resolve_path(b->text(), parent_dir(abs)), st, b->mark());
    deep_merge(merged, base);
  }
  stack.pop_back();
  Value own = root;
  own.erase("extends");
  deep_merge(merged, own);
  merged.set_mark(root.mark());
  return merged;
}

}  // namespace

std::vector<std::string> split_key_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

const Value& value_at_path(const Value& root, const std::string& path) {
  const Value* at = &root;
  if (path.empty()) return root;
  for (const auto& part : split_key_path(path)) {
    const std::size_t br = part.find('[');
    const Value* next = at->is_map() ? at->find(part.substr(0, br)) : nullptr;
    if (!next) break;
    at = next;
    for (std::size_t b = br; b != std::string::npos && at->is_sequence(); b = part.find('[', b + 1)) {
      const std::size_t i = static_cast<std::size_t>(std::strtoull(part.c_str() + b + 1, nullptr, 10));
      if (i >= at->items().size()) return *at;
      at = &at->items()[i];
    }
  }
  return *at;
}

namespace {

/// Whether an override may set `parts`: within the depth limit, and not `extends`.
bool settable(const std::vector<std::string>& parts, const std::string& path, const Mark& origin, Diagnostics& diags) {
  if (parts.size() > limits::kValueDepth) {
    diags.error(origin, excerpt(path, 60),
                "a key path of " + std::to_string(parts.size()) + " parts, more than the nesting limit of " +
                    std::to_string(limits::kValueDepth));
    return false;
  }
  if (parts.front() == "extends") {
    // Why refused, not ignored: the files extends names are read before any override applies.
    diags.error(origin, "extends",
                "cannot be set by an override (the files it names are read before overrides apply); name the "
                "file in the scenario's extends:, or set the keys you want from it");
    return false;
  }
  return true;
}

}  // namespace

void apply_set(Value& root, const std::string& assignment, Diagnostics& diags, TreeBudget* budget) {
  // Why an excerpt: the assignment is the file name of every mark of its value.
  const std::string name = "<--set " + excerpt(assignment, 200) + ">";
  const Mark origin{name, 1, 1};
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    diags.error(origin, "", "expected key.path=value");
    return;
  }
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const std::vector<std::string> parts = split_key_path(path);
  if (!settable(parts, path, origin, diags)) return;
  Value v;
  try {
    v = parse_yaml_text(text, name, 1, static_cast<int>(eq + 1), budget);
  } catch (const ConfigError& e) {
    diags.merge(e);
    return;
  }
  Value* cur = &root;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (p.empty()) {
      diags.error(origin, path, "empty key in path");
      return;
    }
    walked = join_path(walked, p);
    const bool last = i + 1 == parts.size();
    if (cur->is_sequence()) {
      std::int64_t idx = -1;
      Value iv = Value::scalar(p, {});
      if (!iv.parse_int(idx) || idx < 0 || static_cast<std::size_t>(idx) >= cur->items().size()) {
        diags.error(
            origin, walked,
            "list index out of range (got " + p + ", list has " + std::to_string(cur->items().size()) + " items)");
        return;
      }
      if (last) {
        cur->items()[static_cast<std::size_t>(idx)] = v;
        return;
      }
      cur = &cur->items()[static_cast<std::size_t>(idx)];
      continue;
    }
    if (!cur->is_map()) *cur = Value::map(origin);
    if (last) {
      if (p == "type") {
        const Value* old = cur->find("type");
        if (old && (!v.is_scalar() || old->text() != v.text())) {
          // Changing a section's type drops the parameters of the old type.
          Value fresh = Value::map(origin);
          fresh.set("type", v, origin);
          *cur = fresh;
          return;
        }
      }
      cur->set(p, v, origin);
      return;
    }
    Value* next = cur->find(p);
    if (!next) {
      cur->set(p, Value::map(origin), origin);
      next = cur->find(p);
    }
    cur = next;
  }
}

Value load_scenario(const std::string& file, const std::vector<std::string>& sets, TreeBudget* budget) {
  TreeBudget own(TreeSource::scenario());
  ExtendsState st;
  st.budget = budget ? budget : &own;
  Value root = load_recursive(file, st, Mark{file, 0, 0});
  Diagnostics diags;
  for (const auto& s : sets) apply_set(root, s, diags, st.budget);
  diags.throw_if_any();
  return root;
}

std::vector<std::string> scenario_plugin_paths(const Value& root) {
  std::vector<std::string> out;
  const Value* pp = root.is_map() ? root.find("plugin_paths") : nullptr;
  if (!pp || !pp->is_sequence()) return out;
  for (const auto& it : pp->items())
    if (it.is_scalar())
      out.push_back(resolve_path(it.text(), parent_dir(it.mark().file.empty() ? "." : it.mark().file)));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Validation

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void check_range(const ParamInfo& p, double d, const Value& v, const std::string& path, Diagnostics& diags) {
  if (p.min) {
    const bool bad = p.min_exclusive ? !(d > *p.min) : !(d >= *p.min);
    if (bad) {
      diags.error(v.mark(), path,
                  std::string("must be ") + (p.min_exclusive ? "> " : ">= ") + format_number(*p.min, 6) + " (got " +
                      v.describe() + ")");
      return;
    }
  }
  if (p.max) {
    const bool bad = p.max_exclusive ? !(d < *p.max) : !(d <= *p.max);
    if (bad)
      diags.error(v.mark(), path,
                  std::string("must be ") + (p.max_exclusive ? "< " : "<= ") + format_number(*p.max, 6) + " (got " +
                      v.describe() + ")");
  }
}

std::string base_dir_of(const Value& v) {
  const std::string& f = v.mark().file;
  if (f.empty() || f[0] == '<') return absolute(".");
  return parent_dir(f);
}

struct Checker : SpecChecker {
  const Value* section;
  std::string path;
  Diagnostics* diags;
  void error(const std::string& key, const std::string& message) override {
    // A dotted key ("coefficients.a_n") names a key of a group, "key[i]" an item of a list: report
    // at the deepest part found.
    const Value* at = section;
    Mark m = section->mark();
    for (const auto& part : split_key_path(key)) {
      const std::size_t br = part.find('[');
      const Value::Entry* e = at && at->is_map() ? at->find_entry(part.substr(0, br)) : nullptr;
      if (!e) break;
      m = e->value.mark();
      at = &e->value;
      if (br != std::string::npos && at->is_sequence()) {
        const std::size_t i = static_cast<std::size_t>(std::strtoull(part.c_str() + br + 1, nullptr, 10));
        if (i >= at->items().size()) break;
        at = &at->items()[i];
        m = at->mark();
      }
    }
    diags->error(m, join_path(path, key), message);
  }
};

Value resolve_scalar(const ParamInfo& p, const Value& v, const std::string& path, Diagnostics& diags) {
  switch (p.kind) {
    case ParamKind::number: {
      double d = 0;
      if (!v.parse_double(d))
        diags.error(
            v.mark(), path,
            "expected a number" + (p.unit.empty() ? std::string() : " in " + p.unit) + " (got " + v.describe() + ")");
      else
        check_range(p, d, v, path, diags);
      return v;
    }
    case ParamKind::integer: {
      std::int64_t i = 0;
      if (!v.parse_int(i))
        diags.error(v.mark(), path, "expected an integer (got " + v.describe() + ")");
      else
        check_range(p, static_cast<double>(i), v, path, diags);
      return v;
    }
    case ParamKind::boolean: {
      bool b = false;
      if (!v.parse_bool(b)) diags.error(v.mark(), path, "expected true or false (got " + v.describe() + ")");
      return v;
    }
    case ParamKind::string:
      if (!v.is_scalar()) diags.error(v.mark(), path, "expected a string (got " + v.describe() + ")");
      return v;
    case ParamKind::choice: {
      if (!v.is_scalar()) {
        diags.error(v.mark(), path, "expected one of: " + joined(p.choices) + " (got " + v.describe() + ")");
      } else if (std::find(p.choices.begin(), p.choices.end(), v.text()) == p.choices.end()) {
        const std::string dym = did_you_mean(v.text(), p.choices);
        diags.error(v.mark(), path,
                    "unknown value '" + excerpt(v.text()) + "'" +
                        (dym.empty() ? "" : " (did you mean '" + dym + "'?)") +
                        "; expected one of: " + joined(p.choices));
      }
      return v;
    }
    default: {  // ParamKind::path
      if (!v.is_scalar() || v.text().empty()) {
        diags.error(v.mark(), path, "expected a file path (got " + v.describe() + ")");
        return v;
      }
      Value r = Value::scalar(resolve_path(v.text(), base_dir_of(v)), v.mark(), true);
      // Why here: a missing file is reported where the scenario names it, before anything runs.
      // Why not an open(): a FIFO would block it; only regular files within the limit pass.
      const std::string err = check_regular_file(r.text(), limits::kDataFileBytes, "data files");
      if (!err.empty()) diags.error(v.mark(), path, err);
      return r;
    }
  }
}

void check_min_items(const ParamInfo& p, const Value& v, const std::string& path, Diagnostics& diags) {
  if (v.items().size() < p.min_items)
    diags.error(
        v.mark(), path,
        "needs at least " + std::to_string(p.min_items) + " items (got " + std::to_string(v.items().size()) + ")");
}

Value resolve_list(const ParamInfo& p, const Value& v, const std::string& path, Diagnostics& diags) {
  const bool numbers = p.kind == ParamKind::number_list;
  if (!v.is_sequence()) {
    diags.error(v.mark(), path,
                std::string("expected a list of ") + (numbers ? "numbers" : "strings") + " (got " + v.describe() + ")");
    return v;
  }
  check_min_items(p, v, path, diags);
  for (std::size_t i = 0; i < v.items().size(); ++i) {
    const Value& it = v.items()[i];
    const std::string ip = path + "[" + std::to_string(i) + "]";
    if (numbers) {
      double d = 0;
      if (!it.parse_double(d))
        diags.error(it.mark(), ip, "expected a number (got " + it.describe() + ")");
      else
        check_range(p, d, it, ip, diags);
    } else if (!it.is_scalar()) {
      diags.error(it.mark(), ip, "expected a string (got " + it.describe() + ")");
    }
  }
  return v;
}

Value resolve_value(const ParamInfo& p, const Value& v, const std::string& path, const Registry& reg,
                    Diagnostics& diags) {
  switch (p.kind) {
    case ParamKind::number_list:
    case ParamKind::string_list:
      return resolve_list(p, v, path, diags);
    case ParamKind::group: {
      if (!v.is_map()) {
        std::string keys;
        for (const auto& q : p.group->params()) keys += (keys.empty() ? "" : ", ") + q.key;
        diags.error(v.mark(), path, "expected a map {" + keys + "} (got " + v.describe() + ")");
        return v;
      }
      return resolve_map(*p.group, v, path, reg, diags, false);
    }
    case ParamKind::section:
      if (v.is_null()) return v;
      return resolve_section(v, p.role, path, reg, diags);
    case ParamKind::section_list: {
      if (!v.is_sequence()) {
        diags.error(v.mark(), path, "expected a list of " + p.role + " sections (got " + v.describe() + ")");
        return v;
      }
      check_min_items(p, v, path, diags);
      Value out = Value::sequence(v.mark());
      for (std::size_t i = 0; i < v.items().size(); ++i)
        out.push_back(resolve_section(v.items()[i], p.role, path + "[" + std::to_string(i) + "]", reg, diags));
      return out;
    }
    default:
      return resolve_scalar(p, v, path, diags);
  }
}

/// The keys used only with another key's value (ParamInfo::only_with_key) while it holds another:
/// an error where the scenario gives one (it would be ignored), and no default filled in.
void drop_unused(const ParamSpec& spec, const Value& in, Value& out, const std::string& path, Diagnostics& diags) {
  for (const auto& p : spec.params()) {
    if (p.only_with_key.empty()) continue;
    const Value* cond = out.find(p.only_with_key);
    const auto& ok = p.only_with_values;
    if (cond && cond->is_scalar() && std::find(ok.begin(), ok.end(), cond->text()) != ok.end()) continue;
    const Value::Entry* e = in.is_map() ? in.find_entry(p.key) : nullptr;
    if (e && !e->value.is_null())
      diags.error(e->key_mark, join_path(path, p.key),
                  "has no effect unless " + p.only_with_key + " is " + joined(ok) + " (got " + p.only_with_key + ": " +
                      (cond && cond->is_scalar() ? excerpt(cond->text()) : std::string("none")) +
                      "); remove it, or set " + p.only_with_key + ": " + ok.front());
    out.erase(p.key);
  }
}

}  // namespace

Value resolve_map(const ParamSpec& spec, const Value& in, const std::string& path, const Registry& reg,
                  Diagnostics& diags, bool allow_type_key) {
  Value out = Value::map(in.mark());
  if (!in.is_map() && !in.is_null()) {
    diags.error(in.mark(), path, "expected a map (got " + in.describe() + ")");
    return out;
  }
  std::vector<std::string> known;
  for (const auto& p : spec.params()) known.push_back(p.key);
  for (const auto& e : in.entries()) {
    if (allow_type_key && e.key == "type") continue;
    if (!spec.find(e.key)) {
      const std::string dym = did_you_mean(e.key, known);
      std::string msg = "unknown key '" + excerpt(e.key, 64) + "'";
      if (!dym.empty())
        msg += " (did you mean '" + dym + "'?)";
      else if (!known.empty())
        msg += "; known keys: " + joined(known);
      else
        msg += "; this section takes no parameters";
      diags.error(e.key_mark, join_path(path, e.key), msg);
    }
  }
  for (const auto& p : spec.params()) {
    const std::string ppath = join_path(path, p.key);
    const Value::Entry* e = in.is_map() ? in.find_entry(p.key) : nullptr;
    if (!e || (e->value.is_null() && p.kind != ParamKind::section)) {
      if (p.optional) continue;  // left out: absent from the resolved scenario too
      if (!p.has_default) {
        diags.error(e ? e->value.mark() : in.mark(), ppath,
                    std::string(e ? "no value for required key '" : "missing required key '") + p.key + "'" +
                        (p.unit.empty() ? "" : " [" + p.unit + "]") + ": " + p.help);
        continue;
      }
      Value d = p.default_value;
      d.set_mark(in.mark());
      if (p.kind == ParamKind::path) d = resolve_value(p, d, ppath, reg, diags);
      if (p.kind == ParamKind::section && !d.is_null()) d = resolve_section(d, p.role, ppath, reg, diags);
      out.set(p.key, d, in.mark());
      continue;
    }
    out.set(p.key, resolve_value(p, e->value, ppath, reg, diags), e->key_mark);
  }
  drop_unused(spec, in, out, path, diags);
  return out;
}

Value resolve_section(const Value& section, const std::string& role, const std::string& path, const Registry& reg,
                      Diagnostics& diags) {
  const std::vector<std::string> known = reg.types(role);
  if (!section.is_map()) {
    diags.error(section.mark(), path,
                "expected a " + role + " section {type: " + role + ".<name>, ...} (got " + section.describe() + ")");
    return section;
  }
  const Value* t = section.find("type");
  if (!t || !t->is_scalar()) {
    diags.error(
        t ? t->mark() : section.mark(), join_path(path, "type"),
        "missing 'type' for the " + role + " section; known: " + (known.empty() ? "(none loaded)" : joined(known)));
    return section;
  }
  const TypeInfo* ti = reg.find(t->text());
  if (!ti || ti->role != role) {
    const std::string dym = did_you_mean(t->text(), known);
    std::string msg = "unknown " + role + " type '" + excerpt(t->text(), 64) + "'";
    if (ti) msg += " (it is a " + ti->role + " type)";
    if (!dym.empty()) msg += " (did you mean '" + dym + "'?)";
    msg += "; known: " + (known.empty() ? std::string("(none loaded)") : joined(known));
    diags.error(t->mark(), join_path(path, "type"), msg);
    return section;
  }
  const std::size_t before = diags.size();
  Value body = resolve_map(ti->spec, section, path, reg, diags, true);
  Value out = Value::map(section.mark());
  out.set("type", *t, section.find_entry("type")->key_mark);
  for (const auto& e : body.entries()) out.entries().push_back(e);
  if (diags.size() == before && ti->check) {
    Checker c;
    c.section = &out;
    c.path = path;
    c.diags = &diags;
    try {
      ti->check(out, c);
    } catch (const std::exception& ex) {
      diags.error(section.mark(), path, std::string("checking parameters failed: ") + ex.what());
    }
  }
  return out;
}

namespace {
Value resolve_scenario_impl(const Value& root, const Registry& reg, Diagnostics& diags, bool fragment);

/// A fragment's section without `type` (parameters for whatever plugin the extending scenario
/// names): the plugin sections nested in it (a motor) are validated by their own types.
Value resolve_partial(const Value& section, const std::string& path, const Registry& reg, Diagnostics& diags) {
  Value out = section;
  for (auto& e : out.entries()) {
    const Value* t = e.value.is_map() ? e.value.find("type") : nullptr;
    const TypeInfo* ti = t && t->is_scalar() ? reg.find(t->text()) : nullptr;
    if (ti)
      e.value = resolve_section(e.value, ti->role, join_path(path, e.key), reg, diags);
    else if (e.value.is_map() && !t)
      e.value = resolve_partial(e.value, join_path(path, e.key), reg, diags);
  }
  return out;
}
}  // namespace

Value resolve_scenario(const Value& root, const Registry& reg, Diagnostics& diags, bool fragment) {
  if (!fragment) return resolve_scenario_impl(root, reg, diags, false);
  // A fragment (a component file scenarios extend) is partial by design: keys it leaves to the
  // scenarios that extend it are not errors.
  Diagnostics all;
  Value out = resolve_scenario_impl(root, reg, all, true);
  for (const auto& d : all.list())
    if (d.message.rfind("missing required key", 0) != 0 && d.message.rfind("no value for required key", 0) != 0)
      diags.add(d);
  return out;
}

namespace {
const ParamSpec* settings_spec(const std::string& key) {
  for (const auto& ks : kernel_settings())
    if (key == ks.key) return &ks.spec;
  return nullptr;
}

/// Unknown top-level keys, each with "did you mean" and, for a component role, where it belongs.
void check_top_level_keys(const Value& root, const Registry& reg, Diagnostics& diags) {
  std::vector<std::string> known;
  for (const auto& k : top_level_keys()) known.push_back(k.key);
  for (const auto& e : root.entries()) {
    if (std::find(known.begin(), known.end(), e.key) != known.end()) continue;
    const std::string dym = did_you_mean(e.key, known);
    std::string msg = "unknown top-level key '" + excerpt(e.key, 64) + "'" +
                      (dym.empty() ? "" : " (did you mean '" + dym + "'?)") + "; known: " + joined(known);
    // A component role's section (a motor) belongs inside the plugin section that uses it.
    std::vector<std::string> users;
    for (const auto& kv : reg.all())
      for (const auto& prm : kv.second.spec.params())
        if ((prm.kind == ParamKind::section || prm.kind == ParamKind::section_list) && prm.role == e.key)
          users.push_back(kv.first);
    if (!users.empty())
      msg += "; '" + e.key + "' is a component: give it inside the section of the plugin that uses it (" +
             joined(users) + ")";
    diags.error(e.key_mark, e.key, msg);
  }
}

/// `plugin_paths:` with every folder made absolute.
Value resolve_plugin_paths(const Value& v, Diagnostics& diags) {
  Value seq = Value::sequence(v.mark());
  if (!v.is_sequence()) {
    diags.error(v.mark(), "plugin_paths", "expected a list of folders (got " + v.describe() + ")");
    return seq;
  }
  for (const auto& it : v.items()) {
    if (!it.is_scalar())
      diags.error(it.mark(), "plugin_paths", "expected a folder name (got " + it.describe() + ")");
    else
      seq.push_back(Value::scalar(resolve_path(it.text(), base_dir_of(it)), it.mark(), true));
  }
  return seq;
}

/// One top-level key's value, resolved (the kernel's own keys, settings maps and plugin sections).
Value resolve_top_level(const TopKey& k, const Value& v, const Registry& reg, Diagnostics& diags, bool fragment) {
  if (k.key == "hevsim") {
    std::int64_t ver = 0;
    if (!v.parse_int(ver) || ver != kFormatVersion)
      diags.error(v.mark(), "hevsim",
                  "unsupported scenario format version (got " + v.describe() + "); this hevsim reads version 1");
    return Value::scalar("1", v.mark());
  }
  if (k.key == "name" || k.key == "description") {
    if (!v.is_scalar()) diags.error(v.mark(), k.key, "expected a string (got " + v.describe() + ")");
    return Value::scalar(v.text(), v.mark(), true);
  }
  if (k.key == "plugin_paths") return resolve_plugin_paths(v, diags);
  if (k.key == "fuel") return resolve_map(fuel_spec(), v, k.key, reg, diags, false);
  // Why the short form: a procedure is named like the standard it follows (`procedure: sae_j1711`).
  if (k.key == "procedure" && v.is_scalar() && v.text().find('.') == std::string::npos) {
    Value sec = Value::map(v.mark());
    sec.set("type", Value::scalar("procedure." + v.text(), v.mark()), v.mark());
    return resolve_section(sec, k.role, k.key, reg, diags);
  }
  if (const ParamSpec* ks = settings_spec(k.key)) return resolve_map(*ks, v, k.key, reg, diags, false);
  if (k.list) {
    Value seq = Value::sequence(v.mark());
    if (!v.is_sequence()) {
      diags.error(v.mark(), k.key, "expected a list of " + k.role + " sections (got " + v.describe() + ")");
      return seq;
    }
    for (std::size_t i = 0; i < v.items().size(); ++i)
      seq.push_back(resolve_section(v.items()[i], k.role, k.key + "[" + std::to_string(i) + "]", reg, diags));
    return seq;
  }
  if (fragment && v.is_map() && !v.find("type")) return resolve_partial(v, k.key, reg, diags);
  return resolve_section(v, k.role, k.key, reg, diags);
}

/// The keys of `out` in canonical order (as in top_level_keys()).
Value canonical_order(const Value& out) {
  Value ordered = Value::map(out.mark());
  for (const auto& k : top_level_keys())
    if (const Value::Entry* e = out.find_entry(k.key)) ordered.entries().push_back(*e);
  return ordered;
}

Value resolve_scenario_impl(const Value& root, const Registry& reg, Diagnostics& diags, bool fragment) {
  Value out = Value::map(root.mark());
  if (!root.is_map()) {
    diags.error(root.mark(), "", "a scenario must be a YAML map (got " + root.describe() + ")");
    return out;
  }
  check_top_level_keys(root, reg, diags);
  for (const auto& k : top_level_keys()) {
    const Value::Entry* e = root.find_entry(k.key);
    if (k.key == "extends") continue;
    if (!e) {
      // Why: a procedure may bring its own cycles; whether it needs the scenario's is checked once
      // it is built (kernel/plant.cpp).
      const bool procedure_cycle = k.key == "cycle" && root.find("procedure");
      if (k.required && !fragment && !procedure_cycle) {
        std::string extra =
            k.role.empty() ? "" : " {type: " + k.role + ".<name>, ...}; known: " + joined(reg.types(k.role));
        diags.error(root.mark(), k.key, "missing required section '" + k.key + "'" + extra);
      }
      continue;
    }
    const bool skip_bad = (k.key == "plugin_paths" || k.list) && !e->value.is_sequence();
    Value r = resolve_top_level(k, e->value, reg, diags, fragment);
    if (!skip_bad) out.set(k.key, r, e->key_mark);
  }
  for (const auto& ks : kernel_settings())
    if (!out.find(ks.key)) out.set(ks.key, resolve_map(ks.spec, Value::null(root.mark()), ks.key, reg, diags, false));
  if (fragment) return canonical_order(out);
  // Which sections need which (the rest is checked once the plugins exist: kernel/plant.hpp).
  if (!out.find("powertrain"))
    for (const char* key : {"battery", "strategy", "obd"})
      if (const Value* v = out.find(key))
        diags.error(
            v->mark(), key,
            std::string("a '") + key + "' section needs a 'powertrain' section (the architecture it belongs to)");
  return canonical_order(out);
}

}  // namespace

}  // namespace hevsim::kernel
