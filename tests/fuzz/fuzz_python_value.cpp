// libFuzzer target: Python objects -> configuration value tree, through the Python binding's own
// converter (python/src/convert.hpp: python::to_value with the value-tree budget) in an embedded
// interpreter, then scenario validation against the built-in plugins. The input is a small program
// that builds the object on a stack, so that lists and dicts that contain themselves, deep nests,
// huge repetitions, long and odd strings and any mix of them are reached:
//   op % 12: 0 int, 1 float (8 bytes), 2 str (length byte, bytes decoded with surrogateescape),
//   3 None, 4 True, 5 list of the top n, 6 tuple of the top n, 7 dict of the top n (key, value)
//   pairs, 8 append the top to itself (a list) or insert it into itself (a dict), 9 [top] * n**3,
//   10 nest the top n levels deep in lists, 11 {'hevsim': 1, 'vehicle': top, 'cycle': top}.
// ConfigError is an expected outcome; a crash, a sanitizer report, a runaway allocation
// (-rss_limit_mb), a hang or another exception escaping is a finding.
#include <pybind11/embed.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "convert.hpp"
#include "kernel/registry.hpp"
#include "kernel/scenario.hpp"

using namespace hevsim;

namespace {

/// The program's object: the top of the stack at the end (None for an empty program).
py::object build(const std::uint8_t* data, std::size_t size) {
  std::vector<py::object> st;
  std::size_t i = 0;
  const auto byte = [&]() -> std::uint8_t { return i < size ? data[i++] : 0; };
  const auto take = [&](std::size_t n) {
    n = std::min(n, st.size());
    std::vector<py::object> out(st.end() - static_cast<std::ptrdiff_t>(n), st.end());
    st.resize(st.size() - n);
    return out;
  };
  while (i < size && st.size() < 4096) {
    const std::uint8_t op = byte() % 12;
    if (op == 0) {
      const long long sign = static_cast<std::int8_t>(byte());
      st.push_back(py::int_(sign * (1LL << (byte() % 56))));  // within 64 bits: 127 * 2^55
    } else if (op == 1) {
      double d = 0;
      std::uint8_t b[8];
      for (auto& x : b) x = byte();
      std::memcpy(&d, b, 8);
      st.push_back(py::float_(d));
    } else if (op == 2) {
      const std::size_t n = std::min<std::size_t>(byte(), size - std::min(i, size));
      PyObject* s =
          PyUnicode_DecodeUTF8(reinterpret_cast<const char*>(data + i), static_cast<Py_ssize_t>(n), "surrogateescape");
      i += n;
      if (!s) throw py::error_already_set();
      st.push_back(py::reinterpret_steal<py::object>(s));
    } else if (op == 3) {
      st.push_back(py::none());
    } else if (op == 4) {
      st.push_back(py::bool_(true));
    } else if (op == 5 || op == 6) {
      py::list l;
      for (auto& o : take(byte() % 16)) l.append(o);
      st.push_back(op == 5 ? py::object(l) : py::object(py::tuple(l)));
    } else if (op == 7) {
      py::dict d;
      auto kv = take(2 * (byte() % 8));
      for (std::size_t k = 0; k + 1 < kv.size(); k += 2)
        if (PyObject_Hash(kv[k].ptr()) != -1) d[kv[k]] = kv[k + 1];
      PyErr_Clear();  // an unhashable key is left out
      st.push_back(d);
    } else if (op == 8 && !st.empty()) {
      if (PyList_Check(st.back().ptr())) st.back().cast<py::list>().append(st.back());
      if (PyDict_Check(st.back().ptr())) st.back()[py::str("self")] = st.back();
    } else if (op == 9 && !st.empty()) {
      const std::size_t n = byte() % 129;
      py::list l;
      l.append(st.back());
      st.back() = l.attr("__mul__")(n * n * n);
    } else if (op == 10 && !st.empty()) {
      const std::size_t n = static_cast<std::size_t>(byte()) * 400;
      for (std::size_t k = 0; k < n; ++k) {
        py::list l;
        l.append(st.back());
        st.back() = l;
      }
    } else if (op == 11 && !st.empty()) {
      py::dict d;
      d["hevsim"] = 1;
      d["vehicle"] = st.back();
      d["cycle"] = st.back();
      st.back() = d;
    }
  }
  return st.empty() ? py::none() : st.back();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static py::scoped_interpreter* interpreter = new py::scoped_interpreter();  // never finalized
  static kernel::Registry* reg = [] {
    auto* r = new kernel::Registry;
    r->load_default();
    return r;
  }();
  (void)interpreter;
  py::object root = build(data, size);
  try {
    Diagnostics d;
    kernel::TreeBudget budget(kernel::TreeSource::python());
    Value v = python::to_value(root, "", d, budget);
    d.throw_if_any();
    if (v.is_map()) (void)kernel::resolve_scenario(v, *reg, d);
  } catch (const ConfigError&) {
  }
  // Why: objects that contain themselves are freed only by the cycle collector.
  py::module_::import("gc").attr("collect")();
  return 0;
}
