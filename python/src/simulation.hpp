// A steppable run for hevsim.env: one plant, one kernel::Simulation per episode.
// Included once, by module.cpp (one translation unit).
#pragma once
#include "kernel/simulation.hpp"
#include "run.hpp"

namespace hevsim::python {

struct PlantBox {
  Value resolved;
  std::string file, name;
  Plant plant;
  std::vector<ControlVariable> controls;
  std::vector<std::string> names;
};
struct Episode {
  std::shared_ptr<PlantBox> box;
  kernel::Simulation sim;
  std::shared_ptr<RunResult> result;
  explicit Episode(std::shared_ptr<PlantBox> b) : box(std::move(b)), sim(box->plant, box->name) {}
};

class SimPy {
 public:
  SimPy(py::handle scenario, py::handle sets, bool allow, bool external) : external_(external) {
    Source src = load_source(scenario, sets);
    box_ = std::make_shared<PlantBox>();
    box_->resolved = resolve_source(src, allow, false, false);
    {
      py::gil_scoped_release nogil;
      box_->plant = session().build(box_->resolved);
      // Why checked: what hevsim validate refuses (a gear the gearbox lacks) is refused here too.
      session().check(box_->plant, box_->resolved, false);
    }
    if (!box_->plant.powertrain()) throw py::value_error("a steppable simulation needs a scenario with a powertrain");
    box_->file = src.file;
    box_->name = kernel::run_name(box_->resolved, src.file);
    box_->controls = box_->plant.powertrain()->control_space();
    box_->names = names_of(box_->controls);
  }
  void reset() {
    ep_ = std::make_shared<Episode>(box_);
    guarded([&] {
      ep_->sim.begin(external_ ? kernel::Simulation::Decisions::external : kernel::Simulation::Decisions::strategy);
    });
  }
  Episode& ep() const {
    if (!ep_) throw py::value_error("call reset() first");
    return *ep_;
  }
  StrategyInput input() const {
    StrategyInput in;
    guarded([&] { in = ep().sim.input(); });
    return in;
  }
  /// Runs up to `count` intervals with `control` (and `mode`); returns how many ran.
  std::size_t step(py::handle control, std::size_t count, int mode) {
    StrategyOutput so;
    so.control = to_control(control, box_->names);
    so.mode = mode;
    Episode& e = ep();
    std::size_t done = 0;
    guarded([&] {
      py::gil_scoped_release nogil;
      while (done < count && !e.sim.done()) {
        e.sim.step(so);
        ++done;
      }
    });
    return done;
  }
  std::size_t step_strategy(std::size_t count) {
    Episode& e = ep();
    std::size_t done = 0;
    guarded([&] {
      py::gil_scoped_release nogil;
      while (done < count && !e.sim.done()) {
        e.sim.step();
        ++done;
      }
    });
    return done;
  }
  RunPy finish() {
    Episode& e = ep();
    if (!e.result) {
      auto r = std::make_shared<RunResult>();
      guarded([&] {
        py::gil_scoped_release nogil;
        *r = e.sim.finish();
      });
      e.result = r;
    }
    // Why an aliasing pointer: the result keeps its episode (and so every view of it) alive.
    return make_run(std::shared_ptr<RunResult>(ep_, e.result.get()), box_->resolved, box_->file);
  }
  /// A live view of a column of the episode (rows below next_step are filled).
  py::array column(const std::string& name) const {
    Episode& e = ep();
    const TimeSeries& ts = e.result ? e.result->series : e.sim.partial().series;
    const std::vector<double>* c = ts.column(name);
    if (!c) throw py::key_error(name);
    auto* keep = new std::shared_ptr<Episode>(ep_);
    py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<Episode>*>(p); });
    return view(c->data(), c->size(), owner);
  }
  py::list column_names() const {
    Episode& e = ep();
    py::list l;
    for (const auto& n : (e.result ? e.result->series : e.sim.partial().series).names()) l.append(n);
    return l;
  }
  std::size_t next_step() const { return ep().sim.next_step(); }
  std::size_t intervals() const { return ep().sim.intervals(); }
  bool done() const { return ep().sim.done(); }
  const PlantBox& box() const { return *box_; }
  py::dict demand() const {
    PlanState s;
    s.demand = &ep().sim.partial().demand;
    return PlanView{std::make_shared<PlanState>(s)}.demand();
  }
  py::array time_s() const {
    const auto& t = ep().sim.partial().trace.time_s;
    return copy_array(std::vector<double>(t.begin(), t.end() - (t.empty() ? 0 : 1)));
  }
  FlowsView last_flows() const {
    FlowsView v;
    v.f = ep().sim.last_flows();
    v.losses = box_->plant.powertrain()->loss_names().size();
    v.channels = box_->plant.powertrain()->channel_names().size();
    return v;
  }

 private:
  template <class F>
  void guarded(F&& f) const {
    try {
      f();
    } catch (const RuntimeError& e) {
      rethrow_run_error(e, py_strategy_of(box_->plant));
    }
  }
  std::shared_ptr<PlantBox> box_;
  std::shared_ptr<Episode> ep_;
  bool external_ = true;
};

}  // namespace hevsim::python
