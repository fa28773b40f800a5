// Reading a fuel calibration set file (docs/calibration.md#fuel): declared once through the SDK's
// parameter specs, so every problem is reported at its file:line:col with the key path, unknown keys
// get "did you mean", and relative paths resolve against the file.
#include <hevsim/diagnostics.hpp>
#include <hevsim/params.hpp>
#include <optional>

#include "calibrate/fuel.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

namespace hevsim::kernel {
namespace {

struct TopParams {
  std::int64_t hevsim_calibration = 0;
  std::string model, objective;
  int max_evaluations = 400;
};
Spec<TopParams> top_spec() {
  Spec<TopParams> s;
  s.integer("hevsim_calibration", &TopParams::hevsim_calibration, "", "Format version of the calibration set: 1.")
      .ge(1)
      .le(1);
  s.path("model", &TopParams::model, "The model scenario (relative to this file).");
  s.choice("objective", &TopParams::objective, {"cumulative", "per_interval", "total"},
           "cumulative: the cumulative fuel over each segment, as a share of the segment's measured fuel; "
           "per_interval: each interval's fuel power over the segment's mean; total: each segment's fuel.")
      .def("cumulative")
      .reason(
          "FASTSim's calibration demo fits the cumulative fuel energy: it weighs where fuel is burned without "
          "the noise and timing of single intervals.");
  s.integer("max_evaluations", &TopParams::max_evaluations, "", "Most model evaluations (each runs every test).")
      .def(400)
      .ge(10)
      .le(100000);
  return s;
}

struct FitParams {
  std::string key;
  double min = 0, max = 0;
};
Spec<FitParams> fit_spec() {
  Spec<FitParams> s;
  s.string("key", &FitParams::key, "Scenario key path of a number to fit, e.g. powertrain.engine.idle_fuel_kw.");
  s.number("min", &FitParams::min, "", "Lower bound (a physical limit: the fit never leaves [min, max]).");
  s.number("max", &FitParams::max, "", "Upper bound.");
  s.rule([](const FitParams& p, SpecChecker& out) {
    if (!(p.min < p.max))
      out.error("max", "must be above min = " + format_number(p.min) + " (got " + format_number(p.max) + ")");
  });
  return s;
}

struct TestParams {
  std::string name, log, time_column, speed_column, speed_unit, fuel_column, fuel_unit, sample_meaning, use;
  double fuel_density_kg_per_l = 0, fuel_lhv_mj_per_kg = 0;
  std::vector<std::string> set;
};
Spec<TestParams> test_spec() {
  Spec<TestParams> s;
  s.string("name", &TestParams::name, "Name of the test (reported; --hold-out names it).");
  s.path("log", &TestParams::log, "The test's log CSV (relative to this file).");
  s.string("time_column", &TestParams::time_column, "Time column [s].").def("time_s");
  s.string("speed_column", &TestParams::speed_column, "Speed column (the model drives it).").def("speed_mps");
  s.choice("speed_unit", &TestParams::speed_unit, {"mps", "kmh", "mph"}, "Unit of the speed column.").def("mps");
  s.string("fuel_column", &TestParams::fuel_column, "Measured fuel-flow column.");
  s.choice("fuel_unit", &TestParams::fuel_unit, {"cm3_per_s", "g_per_s", "kw"},
           "Unit of the fuel column: volume flow (needs fuel_density_kg_per_l), mass flow, or fuel power (LHV).");
  s.number("fuel_density_kg_per_l", &TestParams::fuel_density_kg_per_l, "kg/L",
           "Fuel density (= g/cm^3), for fuel_unit cm3_per_s.")
      .def(0.0)
      .ge(0)
      .le(2);
  s.number("fuel_lhv_mj_per_kg", &TestParams::fuel_lhv_mj_per_kg, "MJ/kg",
           "Lower heating value of the logged fuel (0: the model engine's).")
      .def(0.0)
      .ge(0)
      .le(150);
  s.choice("sample_meaning", &TestParams::sample_meaning, {"interval_mean", "instant"},
           "interval_mean: a row is the mean flow until the next row; instant: a sample, interpolated linearly.")
      .def("interval_mean")
      .reason("As vehicle.measured: data loggers record averages over their sample period.");
  s.choice("use", &TestParams::use, {"calibration", "validation"}, "The set this test's segments belong to.")
      .def("calibration");
  s.strings("set", &TestParams::set, "Overrides of the model for this test (key.path=value), e.g. its start state.")
      .def_empty();
  s.rule([](const TestParams& p, SpecChecker& out) {
    if (p.fuel_unit == "cm3_per_s" && !(p.fuel_density_kg_per_l > 0))
      out.error("fuel_density_kg_per_l", "fuel_unit cm3_per_s needs the fuel's density (got 0)");
  });
  return s;
}

struct SegmentParams {
  std::string name, use;
  std::optional<double> from_s, to_s;
};
Spec<SegmentParams> segment_spec() {
  Spec<SegmentParams> s;
  s.string("name", &SegmentParams::name, "Name of the segment (reported; --hold-out names it).");
  s.optional_number("from_s", &SegmentParams::from_s, "s", "Start (log time; default: the log's start).");
  s.optional_number("to_s", &SegmentParams::to_s, "s", "End (log time; default: the log's end).");
  s.choice("use", &SegmentParams::use, {"calibration", "validation", "test"},
           "The set this segment belongs to (test: the test's own `use`).")
      .def("test");
  return s;
}

/// Reports a spec's cross-parameter rules at the key's mark in `in`.
class AtKey : public SpecChecker {
 public:
  AtKey(const Value& in, std::string path, Diagnostics& d) : in_(in), path_(std::move(path)), d_(d) {}
  void error(const std::string& key, const std::string& message) override {
    const Value::Entry* e = in_.is_map() ? in_.find_entry(key) : nullptr;
    d_.error(e ? e->value.mark() : in_.mark(), path_ + "." + key, message);
  }

 private:
  const Value& in_;
  std::string path_;
  Diagnostics& d_;
};

template <class P>
std::optional<P> read_map(const Spec<P>& spec, const Value& in, const std::string& path, const Registry& reg,
                          Diagnostics& diags) {
  const std::size_t before = diags.size();
  const Value r = resolve_map(spec, in, path, reg, diags, false);
  if (diags.size() != before) return std::nullopt;
  P p = spec.bind(r);
  AtKey at(in, path, diags);
  spec.check(&p, at);
  if (diags.size() != before) return std::nullopt;
  return p;
}

/// A list under `key` of `root` (absent: empty); a non-list is an error.
const std::vector<Value>* list_at(const Value& root, const char* key, Diagnostics& diags) {
  const Value* v = root.find(key);
  if (!v) return nullptr;
  if (!v->is_sequence()) {
    diags.error(v->mark(), key, std::string("expected a list (got ") + v->describe() + ")");
    return nullptr;
  }
  return &v->items();
}

FuelTest read_test(const Value& item, const std::string& path, const Registry& reg, Diagnostics& diags) {
  FuelTest t;
  Value plain = item;
  if (plain.is_map()) plain.erase("segments");
  const auto p = read_map(test_spec(), plain, path, reg, diags);
  if (!p) return t;
  t.name = p->name;
  t.log = p->log;
  t.time_column = p->time_column;
  t.speed_column = p->speed_column;
  t.speed_unit = p->speed_unit;
  t.fuel_column = p->fuel_column;
  t.fuel_unit = p->fuel_unit;
  t.sample_meaning = p->sample_meaning;
  t.density_kg_per_l = p->fuel_density_kg_per_l;
  t.lhv_mj_per_kg = p->fuel_lhv_mj_per_kg;
  t.sets = p->set;
  const bool validation = p->use == "validation";
  if (const auto* segs = item.is_map() ? list_at(item, "segments", diags) : nullptr) {
    for (std::size_t i = 0; i < segs->size(); ++i) {
      const std::string sp = path + ".segments[" + std::to_string(i) + "]";
      const auto s = read_map(segment_spec(), (*segs)[i], sp, reg, diags);
      if (!s) continue;
      FuelSegment seg;
      seg.name = s->name;
      if (s->from_s) seg.from_s = *s->from_s;
      if (s->to_s) seg.to_s = *s->to_s;
      if (!(seg.from_s < seg.to_s)) diags.error((*segs)[i].mark(), sp, "from_s must be before to_s");
      seg.validation = s->use == "test" ? validation : s->use == "validation";
      t.segments.push_back(seg);
    }
  }
  if (t.segments.empty()) t.segments.push_back({t.name, -1e300, 1e300, validation});
  return t;
}

}  // namespace

FuelCalibrationSet read_fuel_set(const std::string& file, const Registry& reg) {
  const Value root = load_yaml_file(file);
  Diagnostics diags;
  FuelCalibrationSet set;
  set.file = file;
  Value top = root;
  if (top.is_map()) {
    top.erase("fit");
    top.erase("tests");
  }
  if (const auto t = read_map(top_spec(), top, "", reg, diags)) {
    set.model = t->model;
    set.objective = t->objective;
    set.max_evaluations = t->max_evaluations;
  }
  if (root.is_map()) {
    if (const auto* fit = list_at(root, "fit", diags))
      for (std::size_t i = 0; i < fit->size(); ++i)
        if (const auto f = read_map(fit_spec(), (*fit)[i], "fit[" + std::to_string(i) + "]", reg, diags))
          set.fit.push_back({f->key, f->min, f->max});
    if (const auto* tests = list_at(root, "tests", diags))
      for (std::size_t i = 0; i < tests->size(); ++i)
        set.tests.push_back(read_test((*tests)[i], "tests[" + std::to_string(i) + "]", reg, diags));
    if (set.tests.empty() && diags.empty())
      diags.error(root.mark(), "tests", "a calibration set needs tests (got none)");
  }
  std::vector<std::string> names;
  for (const auto& t : set.tests)
    for (const auto& s : t.segments) {
      for (const auto& n : names)
        if (n == s.name) diags.error(root.mark(), "tests", "the name '" + n + "' is used twice (tests and segments)");
      names.push_back(s.name);
    }
  diags.throw_if_any();
  return set;
}

}  // namespace hevsim::kernel
