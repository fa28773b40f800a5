// Scenarios from Python: the session, strategy.python, sources (files and dicts), run and validate.
// Included once, by module.cpp (one translation unit).
#pragma once
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/plugin.hpp>
#include <optional>

#include "convert.hpp"
#include "kernel/limits.hpp"
#include "kernel/paths.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/scenario.hpp"
#include "kernel/session.hpp"
#include "matrix/matrix.hpp"
#include "strategy.hpp"

namespace hevsim::python {

namespace fs = std::filesystem;
using kernel::Plant;
using kernel::RunResult;
using kernel::Session;

std::unique_ptr<Session>& session_slot() {
  static auto* s = new std::unique_ptr<Session>();  // Why leaked: plugin libraries stay loaded to the end
  return *s;
}
Session& session() {
  if (!session_slot()) throw std::logic_error("hevsim._core._init() was not called");
  return *session_slot();
}

// ---------------------------------------------------------------------------------------------
// strategy.python: a scenario names a Python class (needs the opt-in: Session::add_code_type)

struct PyStrategyParams {
  std::string module, cls;
  struct Free {};
  std::optional<Free> params;
};

Spec<PyStrategyParams> py_strategy_spec() {
  Spec<PyStrategyParams> s;
  s.string("module", &PyStrategyParams::module,
           "Python module to import (the scenario's folder is searched first), e.g. my_strategies.");
  s.string("class", &PyStrategyParams::cls, "Class in that module (a hevsim.Strategy), e.g. Thermostat.");
  s.group("params", &PyStrategyParams::params, Spec<PyStrategyParams::Free>(),
          "Keyword arguments for the class, passed through as they are (not checked by hevsim).");
  return s;
}

/// Runs `f` with the folder of `scenario_file` first on sys.path (when it is a file).
template <class F>
py::object with_scenario_path(const std::string& scenario_file, F&& f) {
  py::list path = py::module_::import("sys").attr("path");
  const bool add = !scenario_file.empty() && scenario_file[0] == '/';
  const std::string dir = add ? fs::path(scenario_file).parent_path().string() : "";
  if (add) path.insert(0, dir);
  try {
    py::object r = f();
    if (add && py::len(path) > 0 && py::str(path[0]).cast<std::string>() == dir) path.attr("pop")(0);
    return r;
  } catch (...) {
    if (add && py::len(path) > 0 && py::str(path[0]).cast<std::string>() == dir) path.attr("pop")(0);
    throw;
  }
}

std::unique_ptr<PluginBase> create_py_strategy(const Value& sec, Context&) {
  py::gil_scoped_acquire g;
  const Value& mod = *sec.find("module");
  const Value& cls = *sec.find("class");
  const Value* params = sec.find("params");
  std::string stage = "module", label = mod.text() + "." + cls.text();
  const Value* at = &mod;
  try {
    py::object obj = with_scenario_path(mod.mark().file, [&] {
      py::object c = py::module_::import(mod.text().c_str());
      stage = "class";
      at = &cls;
      for (const auto& part : kernel::split_key_path(cls.text())) c = c.attr(part.c_str());
      stage = params ? "params" : "class";
      at = params ? params : &cls;
      py::dict kw = params ? py::dict(to_python(*params)) : py::dict();
      return c(**kw);
    });
    return std::make_unique<PyStrategy>(obj, label);
  } catch (py::error_already_set& e) {
    const std::string what = stage == "module"  ? "cannot import module '" + mod.text() + "': "
                             : stage == "class" ? "cannot make '" + label + "': "
                                                : "'" + label + "' refused its params: ";
    throw ConfigError(at->mark(), stage, what + e.what());
  } catch (const std::exception& e) {
    throw ConfigError(at->mark(), "class", "'" + label + "': " + e.what());
  }
}

// strategy.python's `params:` are the class's keyword arguments: free-form, so they are taken out
// before validation and put back as they were after it.
std::optional<Value::Entry> take_free_params(Value& root) {
  Value* s = root.is_map() ? root.find("strategy") : nullptr;
  const Value* t = s && s->is_map() ? s->find("type") : nullptr;
  if (!t || !t->is_scalar() || t->text() != "strategy.python") return std::nullopt;
  const Value::Entry* e = s->find_entry("params");
  if (!e) return std::nullopt;
  if (!e->value.is_map() && !e->value.is_null())
    throw ConfigError(e->value.mark(), "strategy.params",
                      "expected a map of keyword arguments (got " + e->value.describe() + ")");
  Value::Entry out = *e;
  s->erase("params");
  return out;
}
void put_free_params(Value& resolved, const std::optional<Value::Entry>& e) {
  if (!e) return;
  if (Value* s = resolved.find("strategy"))
    s->set("params", e->value.is_null() ? Value::map(e->value.mark()) : e->value, e->key_mark);
}

// ---------------------------------------------------------------------------------------------
// Scenarios from Python

struct Source {
  Value root;
  std::string file;  // "" for a dict
};

/// `set=` as --set assignments: a dict {key.path: value} (each value converted as a scenario's
/// are, all of them one tree against the value-tree limits) or a list of "key.path=value"
/// strings (each within the --set value limit, all of them within the tree's size limit).
std::vector<std::string> set_list(py::handle sets) {
  std::vector<std::string> out;
  if (sets.is_none()) return out;
  const bool mapping = py::isinstance(sets, py::module_::import("collections.abc").attr("Mapping"));
  if (!mapping && (py::isinstance<py::str>(sets) || !(PyList_Check(sets.ptr()) || PyTuple_Check(sets.ptr()))))
    throw InputError("set: takes a dict {key.path: value} or a list of 'key.path=value' strings (got a Python " +
                     type_name(sets) + ")");
  kernel::TreeBudget budget(kernel::TreeSource::python());
  const Mark m{"<set=>", 0, 0};
  check_items(sets, m, "set", budget, mapping);
  Diagnostics d;
  if (mapping) {
    for (auto kv : sets.attr("items")()) {
      py::tuple t = py::reinterpret_borrow<py::tuple>(kv);
      if (!PyUnicode_Check(t[0].ptr()))
        throw InputError("set: keys are key paths, strings (got a Python " + type_name(t[0]) + ")");
      const std::string key = checked_text(t[0], m, "set", budget, true);
      out.push_back(key + "=" + kernel::flow_yaml(to_value(t[1], key, d, budget, 1, key.size())));
    }
  } else {
    for (auto it : sets) {
      if (!PyUnicode_Check(it.ptr()))
        throw InputError("set: list items are 'key.path=value' strings (got a Python " + type_name(it) + ")");
      Py_ssize_t n = 0;
      const char* utf8 = PyUnicode_AsUTF8AndSize(it.ptr(), &n);
      if (!utf8) throw py::error_already_set();
      if (static_cast<std::size_t>(n) > limits::kYamlFileBytes)
        throw InputError("set: an assignment of " + format_bytes(static_cast<double>(n)) + ", more than the limit of " +
                         format_bytes(static_cast<double>(limits::kYamlFileBytes)) + " for a --set value");
      budget.node(m, "set", 1, static_cast<std::size_t>(n));
      out.emplace_back(utf8, static_cast<std::size_t>(n));
    }
  }
  d.throw_if_any();
  return out;
}

Source load_source(py::handle scenario, py::handle sets) {
  Source s;
  const std::vector<std::string> sl = set_list(sets);
  if (py::isinstance<py::str>(scenario) || py::hasattr(scenario, "__fspath__")) {
    py::object f = py::module_::import("os").attr("fspath")(scenario);
    if (!PyUnicode_Check(f.ptr())) throw InputError("scenario: a file path as str (got a Python " + type_name(f) + ")");
    kernel::TreeBudget path_budget(kernel::TreeSource::python());
    s.file = checked_text(f, Mark{"<scenario=>", 0, 0}, "scenario", path_budget, false);
    py::gil_scoped_release nogil;
    kernel::ScenarioInput in;
    in.file = s.file;
    in.sets = sl;
    s.root = Session::load(in);
    return s;
  }
  if (!py::isinstance(scenario, py::module_::import("collections.abc").attr("Mapping")))
    throw InputError("scenario: a file path or a dict (got a Python " + type_name(scenario) + ")");
  Diagnostics d;
  kernel::TreeBudget budget(kernel::TreeSource::python());
  Value root = to_value(scenario, "", d, budget);
  d.throw_if_any();
  py::gil_scoped_release nogil;
  kernel::ScenarioInput in;
  in.tree = std::move(root);
  in.sets = sl;
  s.root = Session::load(in);
  return s;
}

/// Resolves (opt-in, plugin_paths, strategy.python's params) and builds the plant; `replace`
/// drops the scenario's strategy for an object given from Python. GIL released.
Value resolve_source(Source& src, bool allow, bool fragment, bool replace_strategy) {
  py::gil_scoped_release nogil;
  if (replace_strategy) src.root.erase("strategy");
  std::optional<Value::Entry> free = take_free_params(src.root);
  kernel::ResolveOptions o;
  o.allow_scenario_code = allow;
  o.fragment = fragment;
  Value resolved = session().resolve(src.root, o, src.file.empty() ? "<dict>" : src.file);
  put_free_params(resolved, free);
  return resolved;
}

PyStrategy* py_strategy_of(const Plant& p) { return dynamic_cast<PyStrategy*>(p.strategy()); }

/// Puts a Python strategy object in the plant in place of the scenario's strategy, checked as
/// build_plant checks one; the resolved scenario then names its class.
void install_strategy(Plant& plant, Value& resolved, py::object obj) {
  py::object cls = py::reinterpret_borrow<py::object>(py::type::handle_of(obj));
  const std::string mod = py::str(cls.attr("__module__")).cast<std::string>();
  const std::string qual = py::str(cls.attr("__qualname__")).cast<std::string>();
  auto strat = std::make_unique<PyStrategy>(obj, mod + "." + qual);
  if (!plant.powertrain())
    throw ConfigError(resolved.mark(), "strategy",
                      "a strategy needs a 'powertrain' section (the architecture it commands)");
  Plan plan;
  plan.dt_s = plant.sim.time_step_s;
  plan.powertrain = plant.powertrain();
  plan.powertrain_type = plant.type(RoleId::powertrain);
  plan.controls = plant.powertrain()->control_space();
  plan.battery = plant.battery();
  plan.obd = plant.obd();
  // Its plant check, reported as the kernel reports a section's (at the object, under `strategy`).
  struct Collect final : PlantReport {
    Diagnostics errors;
    Mark at;
    void error(const std::string& key, const std::string& message) override {
      errors.error(at, join_path("strategy", key), message);
    }
    void warning(const std::string&, const std::string&) override {}
  } report;
  report.at = Mark{"<strategy=" + mod + "." + qual + ">", 0, 0};
  strat->check_plant(plan, report);
  report.errors.throw_if_any();
  auto& parts = plant.parts[static_cast<std::size_t>(RoleId::strategy)];
  parts.clear();
  Plant::Part part;
  part.object = Owned<PluginBase>(strat.release(), PluginDeleter{});
  part.type = "strategy.python";
  parts.push_back(std::move(part));
  const Mark m{"<strategy=" + mod + "." + qual + ">", 0, 0};
  Value sec = Value::map(m);
  sec.set("type", Value::scalar("strategy.python", m), m);
  sec.set("module", Value::scalar(mod, m, true), m);
  sec.set("class", Value::scalar(qual, m, true), m);
  // Keep the canonical section order: the strategy goes where a scenario would have it.
  Value ordered = Value::map(resolved.mark());
  bool placed = false;
  for (const auto& e : resolved.entries()) {
    if (!placed && (e.key == "obd" || e.key == "reports")) {
      ordered.set("strategy", sec, m);
      placed = true;
    }
    ordered.entries().push_back(e);
  }
  if (!placed) ordered.set("strategy", sec, m);
  resolved = ordered;
}

// ---------------------------------------------------------------------------------------------
// Results

struct RunPy {
  std::shared_ptr<const RunResult> r;
  Value resolved;
  std::string summary_json;
};

RunPy make_run(std::shared_ptr<RunResult> r, Value resolved, const std::string& file) {
  if (!file.empty()) r->summary.scenario.file = kernel::absolute(file);
  RunPy out;
  out.summary_json = r->json().dump(2);
  out.r = std::move(r);
  out.resolved = std::move(resolved);
  return out;
}

[[noreturn]] void rethrow_run_error(const RuntimeError& e, PyStrategy* s) {
  py::object cause = s ? s->pending : py::object();
  if (s) s->pending = py::object();
  raise_run_error(e.what(), cause);
}

/// The run folder of `out=` (FileExistsError where hevsim run would refuse the folder).
std::unique_ptr<kernel::RunFolder> open_folder(const std::string& out, bool force) {
  try {
    py::gil_scoped_release nogil;
    return std::make_unique<kernel::RunFolder>(out, force);
  } catch (const InputError& e) {
    PyErr_SetString(PyExc_FileExistsError, e.what());
    throw py::error_already_set();
  }
}

RunPy run(py::handle scenario, py::handle sets, const std::string& out, bool force, py::object strategy, bool allow) {
  Source src = load_source(scenario, sets);
  kernel::Prepared p;
  p.file = src.file.empty() ? std::string() : kernel::absolute(src.file);
  p.origin = strategy.is_none() ? "a Python dict (hevsim.run)" : "hevsim.run with a Python strategy object";
  p.resolved = resolve_source(src, allow, false, !strategy.is_none());
  p.allow_scenario_code = allow;
  p.threads = kernel::run_threads();
  {
    py::gil_scoped_release nogil;
    p.plant = session().build(p.resolved, p.threads);
  }
  if (!strategy.is_none()) install_strategy(p.plant, p.resolved, strategy);
  {
    py::gil_scoped_release nogil;
    p.warnings = session().check(p.plant, p.resolved, false);
  }
  p.name = kernel::run_name(p.resolved, src.file);
  std::unique_ptr<kernel::RunFolder> folder = out.empty() ? nullptr : open_folder(out, force);
  kernel::RunOutputs outs;
  outs.folder = folder.get();
  outs.keep_series = true;
  auto r = std::make_shared<RunResult>();
  PyStrategy* ps = py_strategy_of(p.plant);
  try {
    py::gil_scoped_release nogil;
    *r = session().run(p, outs);
    if (folder) folder->commit();
  } catch (const RuntimeError& e) {
    if (ps) ps->end_run();
    rethrow_run_error(e, ps);
  }
  if (ps) ps->end_run();
  RunPy res;
  res.summary_json = r->json().dump(2);
  res.r = std::move(r);
  res.resolved = std::move(p.resolved);
  return res;
}

py::object validate(py::handle scenario, py::handle sets, bool allow, bool fragment) {
  Source src = load_source(scenario, sets);
  Value resolved = resolve_source(src, allow, fragment, false);
  if (!fragment) {
    py::gil_scoped_release nogil;
    Plant plant = session().build(resolved);
    session().check(plant, resolved, true);
  }
  return to_python(resolved);
}

}  // namespace hevsim::python
