// Strategies written in Python: the trampoline the kernel's loop calls (PyStrategy), and the views
// of the plan (powertrain, battery, OBD) a Python planner gets. Included once, by module.cpp.
#pragma once
#include <hevsim/roles.hpp>
#include <memory>
#include <string>
#include <vector>

#include "convert.hpp"

namespace hevsim::python {

/// What a Python plan refers to. The plugins live as long as the plant, not the Python objects
/// that may keep a plan: `alive` goes false when the run ends, and every use checks it.
struct PlanState {
  double dt_s = 1;
  std::size_t intervals = 0;
  std::vector<double> time_s;
  const Demand* demand = nullptr;
  const Powertrain* powertrain = nullptr;
  std::string powertrain_type;
  std::vector<ControlVariable> controls;
  std::vector<std::string> names;
  const Battery* battery = nullptr;
  const ObdScheduler* obd = nullptr;
  bool alive = true;

  void check() const {
    if (!alive)
      throw py::value_error("this plan belongs to a run that has ended; keep what you need of it during the run");
  }
};
using PlanPtr = std::shared_ptr<PlanState>;

inline PlanPtr make_plan_state(const Plan& plan) {
  auto s = std::make_shared<PlanState>();
  s->dt_s = plan.dt_s;
  s->intervals = plan.intervals;
  s->time_s = plan.time_s;
  s->demand = plan.demand;
  s->powertrain = plan.powertrain;
  s->powertrain_type = plan.powertrain_type;
  s->controls = plan.controls;
  s->names = names_of(plan.controls);
  s->battery = plan.battery;
  s->obd = plan.obd;
  return s;
}

/// Flows of one interval with the powertrain's loss and channel counts (Python sees only those).
struct FlowsView {
  Flows f;
  std::size_t losses = 0, channels = 0;
};

struct PowertrainView {
  PlanPtr s;
  const Powertrain& pt() const {
    s->check();
    return *s->powertrain;
  }
  void check_k_mode(std::size_t k, std::size_t mode) const {
    if (k >= s->intervals)
      throw py::index_error("interval " + std::to_string(k) + " out of range (the trip has " +
                            std::to_string(s->intervals) + ")");
    if (mode >= pt().modes())
      throw py::index_error("mode " + std::to_string(mode) + " out of range (the powertrain has " +
                            std::to_string(pt().modes()) + ")");
  }
  FlowsView evaluate(std::size_t k, std::size_t mode, py::handle control) const {
    const Powertrain& p = pt();
    check_k_mode(k, mode);
    FlowsView v;
    v.losses = p.loss_names().size();
    v.channels = p.channel_names().size();
    p.evaluate(k, mode, to_control(control, s->names), v.f);
    return v;
  }
  /// evaluate() for many intervals: a dict of arrays (fuel_kw, battery_kw, wheel_kw, trace_miss_kw,
  /// friction_brake_kw, other_loads_kw, engine, feasible, mode_after).
  py::dict evaluate_many(py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> ks, std::size_t mode,
                         py::handle control) const {
    const Powertrain& p = pt();
    const Control c = to_control(control, s->names);
    const std::size_t n = static_cast<std::size_t>(ks.size());
    const std::int64_t* kp = ks.data();
    for (std::size_t i = 0; i < n; ++i) {
      if (kp[i] < 0) throw py::index_error("negative interval index");
      check_k_mode(static_cast<std::size_t>(kp[i]), mode);
    }
    py::array_t<double> fuel(n), batt(n), wheel(n), miss(n), fric(n), other(n);
    py::array_t<std::int64_t> engine(n), after(n);
    py::array_t<bool> feasible(n);
    {
      py::gil_scoped_release nogil;
      for (std::size_t i = 0; i < n; ++i) {
        Flows f;
        p.evaluate(static_cast<std::size_t>(kp[i]), mode, c, f);
        fuel.mutable_data()[i] = f.fuel_kw;
        batt.mutable_data()[i] = f.battery_kw;
        wheel.mutable_data()[i] = f.wheel_kw;
        miss.mutable_data()[i] = f.trace_miss_kw;
        fric.mutable_data()[i] = f.friction_brake_kw;
        other.mutable_data()[i] = f.other_loads_kw;
        engine.mutable_data()[i] = static_cast<int>(f.engine);
        after.mutable_data()[i] = static_cast<std::int64_t>(f.mode_after);
        feasible.mutable_data()[i] = f.feasible;
      }
    }
    py::dict d;
    d["fuel_kw"] = fuel;
    d["battery_kw"] = batt;
    d["wheel_kw"] = wheel;
    d["trace_miss_kw"] = miss;
    d["friction_brake_kw"] = fric;
    d["other_loads_kw"] = other;
    d["engine"] = engine;
    d["feasible"] = feasible;
    d["mode_after"] = after;
    return d;
  }
  void plan_controls(py::iterable controls) const {
    const Powertrain& p = pt();
    std::vector<Control> cs;
    for (auto c : controls) cs.push_back(to_control(c, s->names));
    p.plan_controls(cs);
  }
};

struct BatteryView {
  PlanPtr s;
  const Battery& b() const {
    s->check();
    return *s->battery;
  }
};

struct ObdView {
  PlanPtr s;
  const ObdScheduler& o() const {
    s->check();
    return *s->obd;
  }
};

/// A plan as Python sees it (prepare(plan), check(plan)).
struct PlanView {
  PlanPtr s;
  py::dict demand() const {
    py::dict d;
    if (!s->demand) return d;
    const Demand& m = *s->demand;
    d["load_point"] = m.at == LoadPoint::wheel ? "wheel" : m.at == LoadPoint::bus ? "bus" : "traction_electrical";
    d["speed_mps"] = copy_array(m.speed_mps);
    d["accel_mps2"] = copy_array(m.accel_mps2);
    d["wheel_force_n"] = copy_array(m.wheel_force_n);
    d["wheel_power_kw"] = copy_array(m.wheel_power_kw);
    d["power_kw"] = copy_array(m.power_kw);
    py::dict channels;  // the cycle's named channels per interval ("gear" where it prescribes gears)
    for (const Channel& c : m.channels) channels[py::str(c.name)] = copy_array(c.values);
    d["channels"] = channels;
    return d;
  }
};

/// The kernel calls this like any strategy; it calls the Python object with the GIL held.
class PyStrategy final : public Strategy {
 public:
  PyStrategy(py::object obj, std::string label) : obj_(std::move(obj)), label_(std::move(label)) {
    if (!py::hasattr(obj_, "decide"))
      throw py::type_error("a strategy needs a decide(inp) method (subclass hevsim.Strategy)");
    decide_ = obj_.attr("decide");
    prepare_ = py::getattr(obj_, "prepare", py::none());
    check_ = py::getattr(obj_, "check", py::none());
    summary_ = py::getattr(obj_, "summary", py::none());
  }
  ~PyStrategy() override {
    end_run();
    if (!Py_IsInitialized()) return;
    py::gil_scoped_acquire g;
    obj_ = decide_ = prepare_ = check_ = summary_ = pending = py::object();
  }
  const std::string& label() const { return label_; }

  void check_plant(const Plan& plan, PlantReport& report) const override {
    py::gil_scoped_acquire g;
    if (check_.is_none()) return;
    PlanPtr st = make_plan_state(plan);
    try {
      check_(PlanView{st});
    } catch (py::error_already_set& e) {
      st->alive = false;
      if (e.matches(classes().config_error)) {
        bool any = false;
        for (auto d : e.value().attr("diagnostics")) {
          report.error(py::str(d.attr("path")).cast<std::string>(), py::str(d.attr("message")).cast<std::string>());
          any = true;
        }
        if (any) return;
      }
      report.error("", "check(plan) of " + label_ + " raised " + std::string(e.what()));
      return;
    }
    st->alive = false;
  }

  void prepare(const Plan& plan) override {
    py::gil_scoped_acquire g;
    end_run();
    plan_ = make_plan_state(plan);
    names_ = plan_->names;
    if (prepare_.is_none()) return;
    call([&] { prepare_(PlanView{plan_}); }, "prepare(plan)");
  }

  StrategyOutput decide(const StrategyInput& in) override {
    py::gil_scoped_acquire g;
    StrategyOutput out;
    call(
        [&] {
          py::object r = decide_(in);
          if (py::isinstance<StrategyOutput>(r))
            out = r.cast<StrategyOutput>();
          else
            out.control = to_control(r, names_);
        },
        "decide(inp)");
    return out;
  }

  Json summary() const override {
    py::gil_scoped_acquire g;
    Json j = Json::object();
    if (!summary_.is_none()) {
      try {
        py::object r = summary_();
        kernel::TreeBudget budget(kernel::TreeSource::python());
        if (!r.is_none()) j = to_json(r, budget);
        if (!j.is_object()) {
          Json w = Json::object();
          w["value"] = j;
          j = w;
        }
      } catch (py::error_already_set& e) {
        pending = e.value();
        throw RuntimeError("summary() of " + label_ + " raised " + e.what());
      } catch (const ConfigError& e) {
        throw RuntimeError("summary() of " + label_ + " returned what a summary cannot hold: " + e.what());
      }
    }
    j["class"] = label_;
    return j;
  }

  /// The plan views stop working (the plugins they point to may go away).
  void end_run() {
    if (plan_) plan_->alive = false;
    plan_.reset();
  }

  /// The Python exception that stopped the run (None when none did); taken by the caller.
  mutable py::object pending;

 private:
  template <class F>
  void call(F&& f, const char* what) {
    try {
      f();
    } catch (py::error_already_set& e) {
      pending = e.value();
      throw RuntimeError(std::string(what) + " of " + label_ + " raised " + e.what());
    } catch (const std::exception& e) {
      throw RuntimeError(std::string(what) + " of " + label_ + ": " + e.what());
    }
  }
  py::object obj_, decide_, prepare_, check_, summary_;
  std::string label_;
  std::vector<std::string> names_;
  PlanPtr plan_;
};

}  // namespace hevsim::python
