// Reading and validating a tuning file (study/tune.hpp, docs/tuning.md#the-tuning-file).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/text.hpp>
#include <sstream>

#include "kernel/limits.hpp"
#include "kernel/paths.hpp"
#include "kernel/recording.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"
#include "study/tune.hpp"

namespace fs = std::filesystem;

namespace hevsim::study {
namespace {

using kernel::Registry;

const std::vector<std::string>& tune_keys() {
  static const std::vector<std::string> k = {"hevsim_tune",
                                             "name",
                                             "description",
                                             "base",
                                             "training",
                                             "held_out",
                                             "parameters",
                                             "objective",
                                             "constraints",
                                             "reference",
                                             "baseline",
                                             "algorithm",
                                             "correction_efficiency",
                                             "report"};
  return k;
}

bool number_of(const Value& v, double& out) { return v.is_scalar() && v.parse_double(out) && std::isfinite(out); }

/// The declaration of the parameter a key path names in a resolved scenario (walking nested
/// plugin sections by their types), or why there is none.
const ParamInfo* param_at(const Value& resolved, const std::string& key, const Registry& reg, std::string& why) {
  const std::vector<std::string> parts = kernel::split_key_path(key);
  const Value* cur = resolved.find(parts.front());
  if (!cur || !cur->is_map()) {
    why = "'" + parts.front() + "' is not a plugin section of the base scenario";
    return nullptr;
  }
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const Value* t = cur->find("type");
    const kernel::TypeInfo* ti = t && t->is_scalar() ? reg.find(t->text()) : nullptr;
    if (!ti) {
      why = "no plugin type at '" + parts[i - 1] + "'";
      return nullptr;
    }
    const ParamInfo* p = ti->spec.find(parts[i]);
    if (!p) {
      std::vector<std::string> names;
      for (const auto& q : ti->spec.params()) names.push_back(q.key);
      const std::string dym = did_you_mean(parts[i], names);
      why = "'" + excerpt(parts[i], 60) + "' is not a parameter of " + ti->type +
            (dym.empty() ? "" : " (did you mean '" + dym + "'?)");
      return nullptr;
    }
    if (i + 1 == parts.size()) return p;
    if (p->kind != ParamKind::section) {
      why = "'" + parts[i] + "' of " + ti->type + " is not a section";
      return nullptr;
    }
    cur = cur->find(parts[i]);
    if (!cur || !cur->is_map()) {
      why = "'" + parts[i] + "' is not set in the base scenario";
      return nullptr;
    }
  }
  why = "'" + key + "' names a section, not a parameter";
  return nullptr;
}

/// The number a key path holds in a resolved scenario.
bool value_at(const Value& resolved, const std::string& key, double& out) {
  const Value* cur = &resolved;
  for (const auto& p : kernel::split_key_path(key)) {
    cur = cur->is_map() ? cur->find(p) : nullptr;
    if (!cur) return false;
  }
  return number_of(*cur, out);
}

TuneParameter read_parameter(const Value& v, const std::string& path, const Value& base, const Registry& reg,
                             Diagnostics& d) {
  TuneParameter p;
  p.mark = v.mark();
  if (!v.is_map()) {
    d.error(v.mark(), path, "expected {key: section.parameter, min: a, max: b} (got " + v.describe() + ")");
    return p;
  }
  static const std::vector<std::string> keys = {"key", "min", "max", "start", "integer", "scale"};
  for (const auto& e : v.entries())
    if (std::find(keys.begin(), keys.end(), e.key) == keys.end()) {
      const std::string dym = did_you_mean(e.key, keys);
      d.error(e.key_mark, path + "." + e.key, "unknown key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  const Value* k = v.find("key");
  if (!k || !k->is_scalar() || k->text().empty()) {
    d.error(k ? k->mark() : v.mark(), path + ".key",
            "give the scenario key path of the parameter (e.g. strategy.soc_high_pct)");
    return p;
  }
  p.key = k->text();
  p.mark = k->mark();
  std::string why;
  const ParamInfo* info = param_at(base, p.key, reg, why);
  if (!info) {
    d.error(k->mark(), path + ".key", why + " (got '" + excerpt(p.key, 80) + "')");
    return p;
  }
  if (info->kind != ParamKind::number && info->kind != ParamKind::integer) {
    d.error(k->mark(), path + ".key",
            "'" + p.key + "' is not numeric (a " + std::string(to_string(info->kind)) +
                " parameter); only numbers are tuned");
    return p;
  }
  p.integer = info->kind == ParamKind::integer;
  const Value* mn = v.find("min");
  const Value* mx = v.find("max");
  const bool have_min = mn && number_of(*mn, p.min), have_max = mx && number_of(*mx, p.max);
  if (!have_min)
    d.error(mn ? mn->mark() : v.mark(), path + ".min",
            "expected a number (got " + (mn ? mn->describe() : "nothing") + ")");
  if (!have_max)
    d.error(mx ? mx->mark() : v.mark(), path + ".max",
            "expected a number (got " + (mx ? mx->describe() : "nothing") + ")");
  if (!have_min) mn = nullptr;  // one error per bound
  if (!have_max) mx = nullptr;
  if (mn && mx && !(p.min < p.max))
    d.error(mx->mark(), path + ".max", "must be above min = " + format_number(p.min) + " (got " + mx->describe() + ")");
  const auto outside = [&](double x) {
    return (info->min && (info->min_exclusive ? x <= *info->min : x < *info->min)) ||
           (info->max && (info->max_exclusive ? x >= *info->max : x > *info->max));
  };
  if (mn && outside(p.min))
    d.error(mn->mark(), path + ".min", "outside what " + p.key + " accepts (got " + mn->describe() + ")");
  if (mx && outside(p.max))
    d.error(mx->mark(), path + ".max", "outside what " + p.key + " accepts (got " + mx->describe() + ")");
  if (const Value* sc = v.find("scale")) {
    if (!sc->is_scalar() || (sc->text() != "linear" && sc->text() != "log"))
      d.error(sc->mark(), path + ".scale", "expected linear or log (got " + sc->describe() + ")");
    p.log = sc->is_scalar() && sc->text() == "log";
    if (p.log && !(p.min > 0))
      d.error(sc->mark(), path + ".scale", "a log scale needs min > 0 (got min " + format_number(p.min) + ")");
  }
  if (const Value* it = v.find("integer")) {
    bool b = false;
    if (!it->parse_bool(b))
      d.error(it->mark(), path + ".integer", "expected true or false (got " + it->describe() + ")");
    p.integer = p.integer || b;
  }
  double s = 0;
  if (const Value* st = v.find("start")) {
    if (!number_of(*st, s) || s < p.min || s > p.max)
      d.error(st->mark(), path + ".start", "expected a number within [min, max] (got " + st->describe() + ")");
    else
      p.start = s;
  } else if (value_at(base, p.key, s) && s >= p.min && s <= p.max) {
    p.start = s;
  }
  return p;
}

/// "metric >= 12", "metric <= baseline + 0.01", or {metric, min, max, relative_to: baseline}.
TuneConstraint read_constraint(const Value& v, const std::string& path, Diagnostics& d) {
  TuneConstraint c;
  c.mark = v.mark();
  if (v.is_scalar()) {
    c.text = v.text();
    std::istringstream is(v.text());
    std::string metric, op, rhs, rest;
    is >> metric >> op;
    std::getline(is, rest);
    std::string expr = rest;
    expr.erase(std::remove(expr.begin(), expr.end(), ' '), expr.end());
    double x = 0;
    bool ok = !metric.empty() && (op == ">=" || op == "<=");
    if (ok && expr.rfind("baseline", 0) == 0) {
      c.relative_to_baseline = true;
      const std::string off = expr.substr(8);
      ok = off.empty() || Value::scalar(off, {}).parse_double(x);
    } else if (ok) {
      ok = Value::scalar(expr, {}).parse_double(x);
    }
    if (!ok) {
      d.error(v.mark(), path,
              "expected 'METRIC >= NUMBER', 'METRIC <= NUMBER' or 'METRIC <= baseline [+ NUMBER]' (got '" +
                  excerpt(v.text(), 80) + "')");
      return c;
    }
    c.metric = metric;
    (op == ">=" ? c.min : c.max) = x;
    return c;
  }
  if (!v.is_map()) {
    d.error(v.mark(), path, "expected a constraint text or {metric, min, max} (got " + v.describe() + ")");
    return c;
  }
  const Value* m = v.find("metric");
  if (!m || !m->is_scalar() || m->text().empty())
    d.error(v.mark(), path + ".metric", "give the summary metric it bounds");
  else
    c.metric = m->text();
  for (const auto& e : v.entries()) {
    double x = 0;
    if (e.key == "metric") continue;
    if (e.key == "relative_to") {
      if (!e.value.is_scalar() || e.value.text() != "baseline")
        d.error(e.value.mark(), path + ".relative_to", "expected baseline (got " + e.value.describe() + ")");
      c.relative_to_baseline = true;
    } else if (e.key == "min" || e.key == "max") {
      if (!number_of(e.value, x))
        d.error(e.value.mark(), path + "." + e.key, "expected a number (got " + e.value.describe() + ")");
      (e.key == "min" ? c.min : c.max) = x;
    } else {
      d.error(e.key_mark, path + "." + e.key, "unknown key (expected metric, min, max, relative_to)");
    }
  }
  if (!c.min && !c.max) d.error(v.mark(), path, "give min or max");
  c.text = c.metric +
           (c.min ? " >= " + std::string(c.relative_to_baseline ? "baseline + " : "") + format_number(*c.min) : "") +
           (c.max ? " <= " + std::string(c.relative_to_baseline ? "baseline + " : "") + format_number(*c.max) : "");
  return c;
}

void read_algorithm(const Value& v, TuneAlgorithm& a, Diagnostics& d) {
  if (!v.is_map()) {
    d.error(v.mark(), "algorithm", "expected a map (got " + v.describe() + ")");
    return;
  }
  static const std::vector<std::string> globals = {"GN_DIRECT_L", "GN_CRS2_LM", "none"};
  static const std::vector<std::string> locals = {"auto", "LN_BOBYQA", "LN_COBYLA", "LN_SBPLX", "none"};
  for (const auto& e : v.entries()) {
    const std::string path = "algorithm." + e.key;
    double x = 0;
    auto whole = [&](double lo, double hi) {
      const bool ok = number_of(e.value, x) && x == std::floor(x) && x >= lo && x <= hi;
      if (!ok)
        d.error(e.value.mark(), path,
                "expected a whole number " + format_number(lo) + " .. " + format_number(hi) + " (got " +
                    e.value.describe() + ")");
      return ok;
    };
    if (e.key == "global" || e.key == "local") {
      const auto& known = e.key == "global" ? globals : locals;
      if (!e.value.is_scalar() || std::find(known.begin(), known.end(), e.value.text()) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        d.error(e.value.mark(), path, "expected one of " + list + " (got " + e.value.describe() + ")");
      } else {
        (e.key == "global" ? a.global : a.local) = e.value.text();
      }
    } else if (e.key == "global_evaluations" || e.key == "local_evaluations") {
      if (whole(0, 100000))
        (e.key == "global_evaluations" ? a.global_evaluations : a.local_evaluations) = static_cast<int>(x);
    } else if (e.key == "seed") {
      if (whole(0, 4294967295.0)) a.seed = static_cast<unsigned>(x);
    } else if (e.key == "time_s" || e.key == "penalty") {
      if (!number_of(e.value, x) || x < 0)
        d.error(e.value.mark(), path, "expected a number >= 0 (got " + e.value.describe() + ")");
      else
        (e.key == "time_s" ? a.time_s : a.penalty) = x;
    } else {
      static const std::vector<std::string> keys = {
          "global", "local", "global_evaluations", "local_evaluations", "time_s", "seed", "penalty"};
      const std::string dym = did_you_mean(e.key, keys);
      d.error(e.key_mark, path, "unknown key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  }
}

void read_objective(const Value& v, TuneSpec& s, Diagnostics& d) {
  s.objective_mark = v.mark();
  if (v.is_scalar()) {
    s.objective = v.text();
    return;
  }
  if (!v.is_map()) {
    d.error(v.mark(), "objective", "expected a metric or {metric, reduce} (got " + v.describe() + ")");
    return;
  }
  for (const auto& e : v.entries()) {
    if (e.key == "metric" && e.value.is_scalar() && !e.value.text().empty()) {
      s.objective = e.value.text();
      s.objective_mark = e.value.mark();
    } else if (e.key == "reduce" && e.value.is_scalar() && (e.value.text() == "mean" || e.value.text() == "sum")) {
      s.objective_sum = e.value.text() == "sum";
    } else {
      d.error(e.value.mark(), "objective." + e.key,
              e.key == "metric"   ? "expected a summary metric path (got " + e.value.describe() + ")"
              : e.key == "reduce" ? "expected mean or sum (got " + e.value.describe() + ")"
                                  : std::string("unknown key (expected metric, reduce)"));
    }
  }
}

}  // namespace

TuneEvents::~TuneEvents() = default;

namespace {
std::string hash_text(const std::string& text) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(kernel::fnv1a64(text.data(), text.size())));
  return b;
}
}  // namespace

TuneSpec load_tune(kernel::Session& session, const std::string& file, bool allow_scenario_code) {
  const Value root = kernel::load_yaml_file(file);
  std::string text, err;
  if (!read_regular_file(file, limits::kYamlFileBytes, "YAML files", text, err)) throw InputError(err);
  return load_tune(session, root, kernel::absolute(file), hash_text(text), allow_scenario_code);
}

namespace {

/// Unknown keys, the format version, the name and the base scenario.
void read_header(const Value& root, TuneSpec& s, Diagnostics& d) {
  for (const auto& e : root.entries())
    if (std::find(tune_keys().begin(), tune_keys().end(), e.key) == tune_keys().end()) {
      const std::string dym = did_you_mean(e.key, tune_keys());
      d.error(e.key_mark, e.key, "unknown tuning key" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  std::int64_t ver = 0;
  const Value* vv = root.find("hevsim_tune");
  if (!vv || !vv->parse_int(ver) || ver != kTuneFormatVersion)
    d.error(vv ? vv->mark() : root.mark(), "hevsim_tune", "expected the format version: hevsim_tune: 1");
  const Value* nm = root.find("name");
  s.name = nm && nm->is_scalar() ? nm->text() : fs::path(s.file).stem().string();
  const Value* base = root.find("base");
  if (!base)
    d.error(root.mark(), "base", "give the base scenario whose parameters are tuned");
  else
    s.base = matrix::matrix_scenario_file(*base, kernel::parent_dir(s.file), "base", d);
}

/// The parameters, checked against the resolved base scenario's plugin specs.
void read_parameters(const Value& root, const Value& resolved, const Registry& reg, TuneSpec& s, Diagnostics& d) {
  const Value* ps = root.find("parameters");
  if (ps && ps->is_sequence() && ps->items().size() > kMaxTuneParameters)
    d.error(ps->mark(), "parameters",
            "more than " + std::to_string(kMaxTuneParameters) + " parameters (got " +
                std::to_string(ps->items().size()) + ")");
  else if (!ps || !ps->is_sequence() || ps->items().empty())
    d.error(ps ? ps->mark() : root.mark(), "parameters", "give a list of parameters to tune ({key, min, max})");
  else
    for (std::size_t i = 0; i < ps->items().size(); ++i)
      s.parameters.push_back(read_parameter(ps->items()[i], "parameters[" + std::to_string(i) + "]", resolved, reg, d));
  for (std::size_t i = 0; i < s.parameters.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (!s.parameters[i].key.empty() && s.parameters[i].key == s.parameters[j].key)
        d.error(s.parameters[i].mark, "parameters[" + std::to_string(i) + "].key",
                "'" + s.parameters[i].key + "' is tuned twice");
}

/// The objective and the constraints.
void read_goal(const Value& root, TuneSpec& s, Diagnostics& d) {
  if (const Value* ob = root.find("objective")) read_objective(*ob, s, d);
  const Value* cs = root.find("constraints");
  if (!cs) return;
  if (!cs->is_sequence())
    d.error(cs->mark(), "constraints", "expected a list (got " + cs->describe() + ")");
  else if (cs->items().size() > kMaxTuneConstraints)
    d.error(cs->mark(), "constraints",
            "more than " + std::to_string(kMaxTuneConstraints) + " constraints (got " +
                std::to_string(cs->items().size()) + ")");
  else
    for (std::size_t i = 0; i < cs->items().size(); ++i)
      s.constraints.push_back(read_constraint(cs->items()[i], "constraints[" + std::to_string(i) + "]", d));
}

/// The reference and baseline strategy sections.
void read_strategies(const Value& root, TuneSpec& s, Diagnostics& d) {
  for (const char* key : {"reference", "baseline"})
    if (const Value* sec = root.find(key)) {
      const Value* st = sec->is_map() ? sec->find("strategy") : nullptr;
      if (!st || !st->is_map() || sec->entries().size() != 1)
        d.error(sec->mark(), key,
                std::string("expected {strategy: {type: ..., ...}}: the strategy the ") + key + " runs with");
      else if (std::string(key) == "reference")
        s.reference = *st;
      else
        s.baseline = *st;
    }
}

/// The report metrics.
void read_report(const Value& root, TuneSpec& s, Diagnostics& d) {
  const Value* rp = root.find("report");
  if (!rp) return;
  if (!rp->is_sequence()) {
    d.error(rp->mark(), "report", "expected a list of summary metrics (got " + rp->describe() + ")");
    return;
  }
  if (rp->items().size() > kMaxTuneReport) {
    d.error(
        rp->mark(), "report",
        "more than " + std::to_string(kMaxTuneReport) + " metrics (got " + std::to_string(rp->items().size()) + ")");
    return;
  }
  for (std::size_t i = 0; i < rp->items().size(); ++i) {
    const Value& m = rp->items()[i];
    if (!m.is_scalar() || m.text().empty()) {
      d.error(m.mark(), "report[" + std::to_string(i) + "]", "expected a metric path (got " + m.describe() + ")");
      continue;
    }
    s.report.push_back(m.text());
    s.report_marks.push_back(m.mark());
  }
}

/// The correction efficiency: required when a derived SOC-corrected metric is used.
void read_correction(const Value& root, TuneSpec& s, Diagnostics& d) {
  bool derived = false;
  for (const char* m : kDerivedMetrics) {
    derived = derived || s.objective == m;
    for (const auto& c : s.constraints) derived = derived || c.metric == m;
    for (const auto& r : s.report) derived = derived || r == m;
  }
  if (const Value* ce = root.find("correction_efficiency")) {
    s.correction_mark = ce->mark();
    if (!number_of(*ce, s.correction_efficiency) || !(s.correction_efficiency > 0 && s.correction_efficiency <= 1))
      d.error(ce->mark(), "correction_efficiency", "expected a number in (0, 1] (got " + ce->describe() + ")");
  } else if (derived) {
    d.error(root.mark(), "correction_efficiency",
            "the SOC-corrected metrics need the fuel-to-stored-energy efficiency that prices stored energy (e.g. "
            "correction_efficiency: 0.25)");
  }
}

}  // namespace

TuneSpec load_tune(kernel::Session& session, const Value& root, const std::string& file, const std::string& text_hash,
                   bool allow_scenario_code) {
  TuneSpec s;
  s.file = file;
  s.text_hash = text_hash.empty() ? hash_text(kernel::emit_yaml(root)) : text_hash;
  if (!root.is_map())
    throw ConfigError(root.mark(), "", "a tuning file must be a YAML map (got " + root.describe() + ")");
  Diagnostics d;
  read_header(root, s, d);
  // Without a base scenario nothing else can be checked; the other errors wait for the end.
  if (s.base.empty() ||
      std::any_of(d.list().begin(), d.list().end(), [](const Diagnostic& x) { return x.path == "base"; }))
    d.throw_if_any();
  // The base scenario resolved: what the parameters are checked against.
  kernel::ScenarioInput in;
  in.file = s.base;
  kernel::ResolveOptions ro;
  ro.allow_scenario_code = allow_scenario_code;
  const Value resolved = session.resolve(kernel::Session::load(in), ro, s.base);
  const Value empty = Value::map(root.mark());
  const Value* tr = root.find("training");
  try {
    s.training = matrix::load_case_set(tr ? *tr : empty, s.file, "training", s.base);
    if (const Value* ho = root.find("held_out")) s.held_out = matrix::load_case_set(*ho, s.file, "held_out", s.base);
  } catch (const ConfigError& e) {
    d.merge(e);
  }
  read_parameters(root, resolved, session.registry(), s, d);
  read_goal(root, s, d);
  read_strategies(root, s, d);
  if (const Value* al = root.find("algorithm")) read_algorithm(*al, s.algorithm, d);
  read_report(root, s, d);
  read_correction(root, s, d);
  d.throw_if_any();
  return s;
}

}  // namespace hevsim::study
