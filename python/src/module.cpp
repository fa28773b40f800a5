// hevsim._core: the Python binding of the kernel (one translation unit: run.hpp, simulation.hpp,
// strategy.hpp and convert.hpp are included here only; the pure-Python package hevsim/ wraps it).
// The GIL is released while scenarios are read, plugins built and runs go on; Python strategies
// take it back for each call (strategy.hpp).
#include "kernel/logging.hpp"
#include "kernel/options.hpp"
#include "kernel/schema.hpp"
#include "kernel/yaml_io.hpp"
#include "run.hpp"
#include "sdp/sdp.hpp"
#include "simulation.hpp"
#include "study/gap.hpp"
#include "study/tune.hpp"

using namespace hevsim;
using namespace hevsim::python;

namespace {

// ---------------------------------------------------------------------------------------------
// Matrices: the CLI's runner, after a check that gives Python the diagnostics

/// Every problem of every case (matrix::resolve_case), with the opt-in checked first.
void matrix_check(const std::string& file, bool allow) {
  py::gil_scoped_release nogil;
  const matrix::Matrix m = matrix::load_matrix(file);
  Diagnostics d;
  kernel::ResolveOptions o;
  o.allow_scenario_code = allow;
  for (const auto& c : m.cases) {
    try {
      kernel::ScenarioInput in;
      in.file = c.base;
      const Value root = Session::load(in);
      const Value* st = root.find("strategy");
      const Value* t = st && st->is_map() ? st->find("type") : nullptr;
      if (t && t->is_scalar() && t->text() == "strategy.python") {
        d.error(t->mark(), "strategy.type",
                "strategy.python does not run in matrices (the matrix runner has no Python) [case " + c.id + "]");
        continue;
      }
    } catch (const ConfigError& e) {
      d.merge(e);
      continue;
    }
    matrix::resolve_case(c, session(), o, d);
  }
  d.throw_if_any();
}

/// A Python int (or NumPy integer; not a bool) as an option's whole number; else InputError
/// naming the option. Values too large for 64 bits are reported, not wrapped.
long long whole_number(py::handle o, const std::string& name) {
  if (!PyBool_Check(o.ptr()) && PyIndex_Check(o.ptr())) {
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(o.ptr()));
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (!overflow) return v;
  }
  throw InputError(name + ": a whole number (got " + excerpt(py::repr(o).cast<std::string>(), 40) + ", a Python " +
                   type_name(o) + ")");
}

/// shard= as the CLI's --shard: None, "K/N" or (K, N); checked by kernel::parse_shard.
void set_shard(matrix::RunOptions& o, py::handle shard) {
  if (shard.is_none()) return;
  std::string text;
  if (PyUnicode_Check(shard.ptr())) {
    text = shard.cast<std::string>();
  } else if ((PyTuple_Check(shard.ptr()) || PyList_Check(shard.ptr())) && py::len(shard) == 2) {
    const py::sequence kn = py::reinterpret_borrow<py::sequence>(shard);
    text = std::to_string(whole_number(kn[0], "shard")) + "/" + std::to_string(whole_number(kn[1], "shard"));
  } else {
    throw InputError("shard: 'K/N' or (K, N) (got a Python " + type_name(shard) + ")");
  }
  const kernel::Shard sh = kernel::parse_shard(text, "shard");
  o.shard_k = sh.k;
  o.shard_n = sh.n;
  o.sharded = true;
}

/// `hevsim matrix run` through the matrix library (what the CLI calls): 0, or 1 when a case failed.
/// jobs and shard are checked as the CLI's --jobs and --shard (kernel/options.hpp).
int matrix_run(const std::string& file, const std::string& out, py::handle jobs, bool resume, py::handle shard,
               bool allow) {
  matrix::RunOptions o;
  o.matrix = file;
  o.out = out;
  o.jobs = kernel::checked_jobs(whole_number(jobs, "jobs"), "jobs");
  o.resume = resume;
  set_shard(o, shard);
  o.allow_scenario_code = allow;
  py::gil_scoped_release nogil;
  return matrix::run_matrix(session(), o).failed ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------
// SDP: the CLI's trainer (framework/sdp), its report as JSON text

std::string sdp_train(const std::string& file, const std::string& out, unsigned threads, bool allow) {
  py::gil_scoped_release nogil;
  const sdp::SdpSpec spec = sdp::load_sdp(session(), file, allow);
  sdp::TrainOptions o;
  o.out = out;
  o.threads = threads;
  o.allow_scenario_code = allow;
  return sdp::report_json(sdp::train(session(), spec, o)).dump(2);
}

std::string sdp_describe(const std::string& policy) {
  py::gil_scoped_release nogil;
  return sdp::describe_policy(policy);
}

// ---------------------------------------------------------------------------------------------
// Studies: gap attribution and tuning (framework/study/), as `hevsim gap` and `hevsim tune`

/// gap.json of two run folders, as text (json.loads in Python).
std::string gap(const std::string& base, const std::string& other, double correction_efficiency, double bin_kw) {
  py::gil_scoped_release nogil;
  study::GapOptions o;
  o.correction_efficiency = correction_efficiency;
  o.bin_kw = bin_kw;
  return study::gap_json(study::gap(base, other, o)).dump(2);
}

/// tune.json of a tuning file or dict, as text. A dict's relative paths are relative to `cwd`.
std::string tune(py::handle file_or_dict, const std::string& cwd, const std::string& out, py::handle jobs, bool resume,
                 bool allow, bool check) {
  study::TuneOptions o;
  o.out = out;
  o.jobs = static_cast<unsigned>(kernel::checked_jobs(whole_number(jobs, "jobs"), "jobs", true));
  o.resume = resume;
  o.allow_scenario_code = allow;
  o.check_only = check;
  if (!check && out.empty()) throw InputError("hevsim.tune needs out= (the output folder), or check=True");
  if (py::isinstance<py::str>(file_or_dict) || py::hasattr(file_or_dict, "__fspath__")) {
    const std::string file = py::str(py::module_::import("os").attr("fspath")(file_or_dict)).cast<std::string>();
    py::gil_scoped_release nogil;
    const study::TuneSpec spec = study::load_tune(session(), file, allow);
    return study::tune(session(), spec, o).dump(2);
  }
  if (!py::isinstance(file_or_dict, py::module_::import("collections.abc").attr("Mapping")))
    throw py::type_error("a tuning file is a path or a dict (got a " + type_name(file_or_dict) + ")");
  Diagnostics d;
  kernel::TreeBudget budget(kernel::TreeSource::python());
  const Value root = to_value(file_or_dict, "", d, budget);
  d.throw_if_any();
  py::gil_scoped_release nogil;
  const study::TuneSpec spec = study::load_tune(session(), root, cwd + "/<dict>", "", allow);
  return study::tune(session(), spec, o).dump(2);
}

// ---------------------------------------------------------------------------------------------
// Plugins

// Why the GIL is released before the lock: a thread building a plant holds the lock and may need
// the GIL (strategy.python), so no thread may wait for the lock while holding the GIL.
py::list plugins() {
  std::vector<std::vector<std::string>> rows;
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> g(session().lock());
    const kernel::Registry& reg = session().registry();
    for (const auto& role : reg.roles())
      for (const auto& t : reg.types(role)) {
        const kernel::TypeInfo* ti = reg.find(t);
        rows.push_back({ti->type, ti->role, ti->help, ti->library});
      }
  }
  py::list out;
  for (const auto& r : rows) {
    py::dict d;
    d["type"] = r[0];
    d["role"] = r[1];
    d["help"] = r[2];
    d["library"] = r[3];
    out.append(d);
  }
  return out;
}

std::string describe(const std::string& type) {
  std::string text, error;
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> g(session().lock());
    const kernel::Registry& reg = session().registry();
    if (const kernel::TypeInfo* ti = reg.find(type)) {
      text = kernel::describe_json(*ti).dump(2);
    } else {
      const std::string dym = did_you_mean(type, reg.types());
      error = "unknown plugin type '" + type + "'" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)");
    }
  }
  if (!error.empty()) throw py::value_error(error);
  return text;
}

void init(const std::string& prefix) {
  if (session_slot()) return;
  kernel::set_prefix(prefix);
  {
    py::gil_scoped_release nogil;
    session_slot() =
        std::make_unique<Session>("pass allow_scenario_code=True (or set HEVSIM_ALLOW_SCENARIO_PLUGINS=1)");
  }
  kernel::TypeInfo ti;
  ti.role = "strategy";
  ti.type = "strategy.python";
  ti.help =
      "A strategy written in Python (module, class, params: its keyword arguments); needs the scenario-code opt-in";
  ti.library = "<hevsim Python module>";
  ti.spec = py_strategy_spec();
  ti.create = &create_py_strategy;
  session().registry().add_builtin(std::move(ti));
  session().add_code_type("strategy.python");
}

}  // namespace

#include "bindings.hpp"
