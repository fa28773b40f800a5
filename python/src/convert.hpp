// Conversions between Python objects and the kernel's value types, and the Python error classes.
// Included once, by module.cpp (one translation unit for the whole binding: compile time).
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <hevsim/diagnostics.hpp>
#include <hevsim/json.hpp>
#include <hevsim/roles.hpp>
#include <hevsim/value.hpp>
#include <memory>
#include <string>
#include <vector>

#include "kernel/tree_limits.hpp"

namespace py = pybind11;

namespace hevsim::python {

/// The pure-Python classes the binding raises and builds (hevsim/errors.py), set once at import.
struct PyClasses {
  py::object config_error, plugin_error, run_error, input_error, diagnostic;
};
// Why never freed: the handles must not be released after the interpreter is gone.
inline PyClasses& classes() {
  static PyClasses* c = new PyClasses();
  return *c;
}

inline py::object diagnostics_list(const std::vector<Diagnostic>& diags) {
  py::list out;
  for (const auto& d : diags) {
    py::object line = d.mark.line > 0 ? py::object(py::int_(d.mark.line)) : py::object(py::none());
    py::object col = d.mark.col > 0 ? py::object(py::int_(d.mark.col)) : py::object(py::none());
    out.append(classes().diagnostic(d.mark.file, line, col, d.path, d.message));
  }
  return std::move(out);
}

/// Sets the Python error for a ConfigError (hevsim.ConfigError with .diagnostics).
inline void set_config_error(const ConfigError& e) {
  py::object err = classes().config_error(diagnostics_list(e.diagnostics()));
  PyErr_SetObject(classes().config_error.ptr(), err.ptr());
}

/// Raises hevsim.RunError(message), chained to `cause` (the Python exception behind it) when given;
/// a KeyboardInterrupt or SystemExit behind it is raised as it is (Ctrl-C stops a run with a Python strategy).
[[noreturn]] inline void raise_run_error(const std::string& message, const py::object& cause) {
  if (cause && !PyObject_IsInstance(cause.ptr(), PyExc_Exception) &&
      PyObject_IsInstance(cause.ptr(), PyExc_BaseException)) {
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(cause.ptr())), cause.ptr());
    throw py::error_already_set();
  }
  py::object err = classes().run_error(message);
  if (cause && !cause.is_none()) err.attr("__cause__") = cause;
  PyErr_SetObject(classes().run_error.ptr(), err.ptr());
  throw py::error_already_set();
}

// ---------------------------------------------------------------------------------------------
// Python -> Value (scenarios given as dicts)

/// Where a node of a Python scenario came from: "<dict>" for the root, "<dict:battery.capacity_kwh>".
/// Why shortened: every node carries its mark, and a path is as long as all the keys above it.
inline Mark dict_mark(const std::string& path) {
  if (path.empty()) return Mark{"<dict>", 0, 0};
  return Mark{"<dict:" + (path.size() > 120 ? path.substr(0, 60) + "..." + path.substr(path.size() - 57) : path) + ">",
              0, 0};
}

inline std::string type_name(py::handle o) {
  return py::str(py::type::handle_of(o).attr("__name__")).cast<std::string>();
}

/// A Python str as UTF-8, its size checked against the value-tree limits before it is encoded.
inline std::string checked_text(py::handle o, const Mark& m, const std::string& path, kernel::TreeBudget& budget,
                                bool key) {
  // Why the code points first: encoding a huge string would allocate its UTF-8 copy.
  budget.string(m, path, static_cast<std::size_t>(PyUnicode_GET_LENGTH(o.ptr())), key, true);
  Py_ssize_t n = 0;
  const char* utf8 = PyUnicode_AsUTF8AndSize(o.ptr(), &n);
  if (!utf8) {
    // Why not Python's UnicodeEncodeError: the key path names where the bad text is.
    PyErr_Clear();
    throw ConfigError(m, path,
                      std::string(key ? "a key" : "a string") +
                          " that is not Unicode text: it holds a lone surrogate (as a file name decoded with "
                          "surrogateescape does)");
  }
  budget.string(m, path, static_cast<std::size_t>(n), key);
  // Why values only: a key's bytes are counted with the node it names (to_value's key_bytes).
  if (!key) budget.text(m, path, static_cast<std::size_t>(n));
  return std::string(utf8, static_cast<std::size_t>(n));
}

/// The number of items of a container, checked against the limits before it is iterated.
inline void check_items(py::handle o, const Mark& m, const std::string& path, kernel::TreeBudget& budget, bool map) {
  const Py_ssize_t n = PyObject_Length(o.ptr());
  if (n < 0) {
    PyErr_Clear();  // no len(): the nodes limit stops it while it is iterated
    return;
  }
  budget.items(m, path, static_cast<std::size_t>(n), map);
}

Value to_value(py::handle o, const std::string& path, Diagnostics& diags, kernel::TreeBudget& budget, std::size_t depth,
               std::size_t key_bytes);

/// A mapping's entries (keys must be strings), each value converted one level deeper.
inline Value map_value(py::handle o, const std::string& path, const Mark& m, Diagnostics& diags,
                       kernel::TreeBudget& budget, std::size_t depth) {
  check_items(o, m, path, budget, true);
  Value v = Value::map(m);
  for (auto kv : py::reinterpret_borrow<py::object>(o).attr("items")()) {
    py::tuple t = py::reinterpret_borrow<py::tuple>(kv);
    if (!PyUnicode_Check(t[0].ptr())) {
      diags.error(m, path, "keys must be strings (got a Python " + type_name(t[0]) + ")");
      continue;
    }
    const std::string key = checked_text(t[0], m, path, budget, true);
    const std::string kp = join_path(path, key);
    const Mark km = dict_mark(kp);
    v.set(key, to_value(t[1], kp, diags, budget, depth + 1, key.size() + km.file.size()), km);
  }
  return v;
}

/// A Python object as a configuration node, held to the limits of every value tree (depth,
/// nodes, items, string and total size; kernel/tree_limits.hpp) as it is converted: a list that
/// contains itself stops at the depth limit instead of recursing until the stack ends. Strings
/// stay strings (like quoted YAML: "5" is not a number), numbers keep their shortest round-trip
/// text, None is null; problems go to `diags`, a limit throws ConfigError.
inline Value to_value(py::handle obj, const std::string& path, Diagnostics& diags, kernel::TreeBudget& budget,
                      std::size_t depth = 0, std::size_t key_bytes = 0) {
  const Mark m = dict_mark(path);
  budget.node(m, path, depth, key_bytes + m.file.size());
  py::object o = py::reinterpret_borrow<py::object>(obj);
  if (!PyList_Check(o.ptr()) && py::hasattr(o, "dtype") && py::hasattr(o, "item") && py::len(o.attr("shape")) == 0)
    o = o.attr("item")();  // a NumPy scalar
  PyObject* p = o.ptr();
  if (o.is_none()) return Value::null(m);
  if (PyBool_Check(p)) return Value::scalar(p == Py_True ? "true" : "false", m);
  if (PyLong_Check(p)) {
    // Why a bound: str() of a huge integer is a long computation and a long string.
    int overflow = 0;
    PyLong_AsLongLongAndOverflow(p, &overflow);
    if (overflow) diags.error(m, path, "an integer beyond 64 bits (hevsim's numbers are doubles or 64-bit integers)");
    return overflow ? Value::null(m) : Value::scalar(py::str(o).cast<std::string>(), m);
  }
  if (PyFloat_Check(p)) return Value::scalar(py::repr(py::float_(PyFloat_AsDouble(p))).cast<std::string>(), m);
  if (PyUnicode_Check(p)) return Value::scalar(checked_text(o, m, path, budget, false), m, true);
  if (PyDict_Check(p) || py::isinstance(o, py::module_::import("collections.abc").attr("Mapping")))
    return map_value(o, path, m, diags, budget, depth);
  if (py::hasattr(o, "__fspath__")) {
    py::object f = py::module_::import("os").attr("fspath")(o);
    if (PyUnicode_Check(f.ptr())) return Value::scalar(checked_text(f, m, path, budget, false), m, true);
  }
  if (PyList_Check(p) || PyTuple_Check(p) || py::hasattr(o, "__array__")) {
    check_items(o, m, path, budget, false);
    Value v = Value::sequence(m);
    std::size_t i = 0;
    for (auto it : py::iter(o)) {
      v.push_back(to_value(it, path + "[" + std::to_string(i) + "]", diags, budget, depth + 1, 0));
      ++i;
    }
    return v;
  }
  diags.error(m, path, "cannot be used in a scenario (got a Python " + type_name(o) + ")");
  return Value::null(m);
}

// ---------------------------------------------------------------------------------------------
// Value / Json -> Python

/// A resolved scenario as Python data: quoted scalars are strings; others int, float, bool or str.
inline py::object to_python(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::null:
      return py::none();
    case Value::Kind::scalar: {
      if (v.quoted()) return py::str(v.text());
      std::int64_t i = 0;
      double d = 0;
      bool b = false;
      if (v.parse_int(i)) return py::int_(i);
      if (v.parse_double(d)) return py::float_(d);
      if (v.parse_bool(b)) return py::bool_(b);
      return py::str(v.text());
    }
    case Value::Kind::sequence: {
      py::list l;
      for (const auto& it : v.items()) l.append(to_python(it));
      return std::move(l);
    }
    case Value::Kind::map: {
      py::dict d;
      for (const auto& e : v.entries()) d[py::str(e.key)] = to_python(e.value);
      return std::move(d);
    }
  }
  return py::none();
}

/// Python data (a strategy's summary()) as JSON, held to the value-tree limits as a scenario dict
/// is (a list that contains itself, a huge list: ConfigError); anything else becomes its str().
inline Json to_json(py::handle o, kernel::TreeBudget& budget, const std::string& path = "", std::size_t depth = 0) {
  const Mark m{"<summary()>", 0, 0};
  budget.node(m, path, depth, 0);
  PyObject* p = o.ptr();
  if (o.is_none()) return Json();
  if (PyBool_Check(p)) return Json(p == Py_True);
  if (PyLong_Check(p)) {
    const double d = PyLong_AsDouble(p);
    if (d == -1.0 && PyErr_Occurred())
      PyErr_Clear();  // beyond a double: written as its text
    else
      return Json(d);
  }
  if (PyFloat_Check(p)) return Json(PyFloat_AsDouble(p));
  if (PyUnicode_Check(p)) return Json(checked_text(o, m, path, budget, false));
  if (PyDict_Check(p)) {
    check_items(o, m, path, budget, true);
    Json j = Json::object();
    for (auto kv : py::reinterpret_borrow<py::dict>(o)) {
      py::str k(kv.first);
      const std::string key = checked_text(k, m, path, budget, true);
      j[key] = to_json(kv.second, budget, join_path(path, key), depth + 1);
    }
    return j;
  }
  if (PyList_Check(p) || PyTuple_Check(p)) {
    check_items(o, m, path, budget, false);
    Json j = Json::array();
    std::size_t i = 0;
    for (auto it : o) j.push_back(to_json(it, budget, path + "[" + std::to_string(i++) + "]", depth + 1));
    return j;
  }
  if (py::hasattr(o, "dtype") && py::hasattr(o, "tolist")) {  // NumPy
    check_items(o, m, path, budget, false);
    return to_json(o.attr("tolist")(), budget, path, depth);
  }
  py::str text(o);
  return Json(checked_text(text, m, path, budget, false));
}

// ---------------------------------------------------------------------------------------------
// Controls

/// A control from a number (first variable), a sequence of numbers (one per variable) or a dict
/// {name: value}; `n` variables named `names`. Throws py::value_error / type_error.
inline Control to_control(py::handle o, const std::vector<std::string>& names) {
  Control c;
  const std::size_t n = names.size();
  PyObject* p = o.ptr();
  auto number = [](py::handle x, const std::string& what) {
    if (PyFloat_Check(x.ptr())) return PyFloat_AsDouble(x.ptr());
    if (PyBool_Check(x.ptr()) || !(PyLong_Check(x.ptr()) || py::hasattr(x, "__float__")))
      throw py::type_error(what + ": expected a number (got a " + type_name(x) + ")");
    PyObject* f = PyNumber_Float(x.ptr());
    if (!f) throw py::error_already_set();
    const double d = PyFloat_AsDouble(f);
    Py_DECREF(f);
    return d;
  };
  if (PyFloat_Check(p) || (PyLong_Check(p) && !PyBool_Check(p))) {
    if (n != 1)
      throw py::value_error("one number given, the powertrain has " + std::to_string(n) + " control variables");
    c.value[0] = number(o, "control");
    return c;
  }
  if (PyDict_Check(p)) {
    py::dict d = py::reinterpret_borrow<py::dict>(o);
    for (auto kv : d) {
      const std::string k = py::str(kv.first).cast<std::string>();
      std::size_t i = 0;
      while (i < n && names[i] != k) ++i;
      if (i == n) {
        std::string have;
        for (const auto& s : names) have += (have.empty() ? "" : ", ") + s;
        throw py::value_error("unknown control '" + k +
                              "'; the powertrain's controls: " + (have.empty() ? "(none)" : have));
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!d.contains(py::str(names[i]))) throw py::value_error("control '" + names[i] + "' missing from the dict");
      c.value[i] = number(d[py::str(names[i])], names[i]);
    }
    return c;
  }
  if (!PyUnicode_Check(p) && !PyBytes_Check(p) && (PySequence_Check(p) || py::hasattr(o, "__array__"))) {
    py::list l = py::module_::import("builtins").attr("list")(o);
    if (l.size() != n)
      throw py::value_error(std::to_string(l.size()) + " control values given, the powertrain has " +
                            std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) c.value[i] = number(l[i], names[i]);
    return c;
  }
  if (py::hasattr(o, "__float__") && n == 1) {
    c.value[0] = number(o, "control");
    return c;
  }
  throw py::type_error("a control is a number, a sequence of numbers or a dict {name: value} (got a " + type_name(o) +
                       ")");
}

inline py::list control_list(const Control& c, std::size_t n) {
  py::list l;
  for (std::size_t i = 0; i < n; ++i) l.append(c.value[i]);
  return l;
}

inline std::vector<std::string> names_of(const std::vector<ControlVariable>& vars) {
  std::vector<std::string> v;
  for (const auto& x : vars) v.push_back(x.name);
  return v;
}

/// A read-only NumPy view of `n` doubles at `data`, kept alive by `owner`.
inline py::array view(const double* data, std::size_t n, py::handle owner) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(sizeof(double))}, data,
              owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A Python list of the elements (each converted by pybind11: builtins or bound classes).
template <class T>
py::list to_list(const std::vector<T>& v) {
  py::list l;
  for (const auto& x : v) l.append(py::cast(x));
  return l;
}

/// A NumPy copy of a vector.
template <class T>
py::array_t<T> copy_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace hevsim::python
