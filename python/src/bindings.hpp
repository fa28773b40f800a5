// The module definition of hevsim._core (included at the end of module.cpp): one function per
// group of bindings.
#pragma once

namespace hevsim::python {

/// The module's functions and the exception classes it raises.
void bind_functions(py::module_& m) {
  m.doc() = "hevsim kernel binding (use the hevsim package, not this module)";

  m.def("_init", &init, py::arg("prefix"));
  m.def("_set_classes", [](py::object config, py::object plugin, py::object run, py::object input, py::object diag) {
    classes().config_error = config;
    classes().plugin_error = plugin;
    classes().run_error = run;
    classes().input_error = input;
    classes().diagnostic = diag;
  });
  m.def("plugin_dir", [] { return kernel::builtin_plugin_dir(); });
  m.def("data_dir", [] { return kernel::data_dir(); });
  m.def("abi_version", [] { return kAbiVersion; });
  m.def("scenario_code_allowed_by_env", &kernel::scenario_code_allowed_by_env);
  m.def("set_log_level", &kernel::set_log_level, py::arg("verbosity"));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      set_config_error(e);
    } catch (const PluginError& e) {
      PyErr_SetObject(classes().plugin_error.ptr(), classes().plugin_error(e.what()).ptr());
    } catch (const RuntimeError& e) {
      PyErr_SetObject(classes().run_error.ptr(), classes().run_error(e.what()).ptr());
    } catch (const InputError& e) {
      PyErr_SetObject(classes().input_error.ptr(), classes().input_error(e.what()).ptr());
    }
  });

  m.def("run", &run, py::arg("scenario"), py::arg("sets"), py::arg("out"), py::arg("force"), py::arg("strategy"),
        py::arg("allow"));
  m.def("validate", &validate, py::arg("scenario"), py::arg("sets"), py::arg("allow"), py::arg("fragment"));
  m.def("plugins", &plugins);
  m.def("describe", &describe, py::arg("type"));
  m.def("sdp_train", &sdp_train, py::arg("file"), py::arg("out"), py::arg("threads"), py::arg("allow"));
  m.def("sdp_describe", &sdp_describe, py::arg("policy"));
  m.def("matrix_check", &matrix_check, py::arg("file"), py::arg("allow"));
  m.def("matrix_run", &matrix_run, py::arg("matrix"), py::arg("out"), py::arg("jobs"), py::arg("resume"),
        py::arg("shard"), py::arg("allow"));
  m.def("gap", &gap, py::arg("base"), py::arg("other"), py::arg("correction_efficiency"), py::arg("bin_kw"));
  m.def("tune", &tune, py::arg("tuning"), py::arg("cwd"), py::arg("out"), py::arg("jobs"), py::arg("resume"),
        py::arg("allow"), py::arg("check"));
}

/// A run's result (summary, resolved scenario, time series).
void bind_run(py::module_& m) {
  py::class_<RunPy>(m, "_Run")
      .def_property_readonly("summary_json", [](const RunPy& r) { return r.summary_json; })
      .def("resolved", [](const RunPy& r) { return to_python(r.resolved); })
      .def("resolved_yaml", [](const RunPy& r) { return kernel::emit_yaml(r.resolved); })
      .def_property_readonly("column_names",
                             [](const RunPy& r) {
                               py::list l;
                               for (const auto& n : r.r->series.names()) l.append(n);
                               return l;
                             })
      .def_property_readonly("rows", [](const RunPy& r) { return r.r->series.rows(); })
      .def("column", [](py::object self, const std::string& name) {
        const RunPy& r = self.cast<const RunPy&>();
        const std::vector<double>* c = r.r->series.column(name);
        if (!c) throw py::key_error(name);
        return view(c->data(), c->size(), self);
      });
}

/// What a Python strategy sees and returns, and the control space.
void bind_strategy_io(py::module_& m) {
  py::class_<StrategyInput>(m, "Input", "What a strategy sees for one interval (read-only).")
      .def_readonly("step", &StrategyInput::step)
      .def_readonly("time_s", &StrategyInput::time_s)
      .def_readonly("dt_s", &StrategyInput::dt_s)
      .def_readonly("soc_pct", &StrategyInput::soc_pct)
      .def_readonly("speed_mps", &StrategyInput::speed_mps)
      .def_readonly("accel_mps2", &StrategyInput::accel_mps2)
      .def_readonly("wheel_power_kw", &StrategyInput::wheel_power_kw)
      .def_readonly("powertrain_mode", &StrategyInput::powertrain_mode)
      .def_property_readonly("engine", [](const StrategyInput& i) { return static_cast<int>(i.engine); })
      .def("__repr__", [](const StrategyInput& i) {
        return "Input(step=" + std::to_string(i.step) + ", time_s=" + format_number(i.time_s) +
               ", soc_pct=" + format_number(i.soc_pct) + ", speed_mps=" + format_number(i.speed_mps) +
               ", wheel_power_kw=" + format_number(i.wheel_power_kw) +
               ", powertrain_mode=" + std::to_string(i.powertrain_mode) +
               ", engine=" + std::to_string(static_cast<int>(i.engine)) + ")";
      });

  py::class_<StrategyOutput>(m, "Output",
                             "A strategy's decision: control values (in control-space order) and mode (0 CD, 1 CS).")
      .def(py::init([](py::handle control, int mode) {
             StrategyOutput o;
             py::list l = py::isinstance<py::float_>(control) || py::isinstance<py::int_>(control)
                              ? py::list(py::make_tuple(control))
                              : py::list(py::module_::import("builtins").attr("list")(control));
             if (l.size() > kMaxControls)
               throw py::value_error("at most " + std::to_string(kMaxControls) + " control values");
             for (std::size_t i = 0; i < l.size(); ++i) o.control.value[i] = l[i].cast<double>();
             o.mode = mode;
             return o;
           }),
           py::arg("control"), py::arg("mode") = 0)
      .def_property_readonly("control", [](const StrategyOutput& o) { return control_list(o.control, kMaxControls); })
      .def_readwrite("mode", &StrategyOutput::mode);

  py::class_<ControlVariable>(m, "ControlVariable")
      .def_readonly("name", &ControlVariable::name)
      .def_readonly("unit", &ControlVariable::unit)
      .def_readonly("min", &ControlVariable::min)
      .def_readonly("max", &ControlVariable::max)
      .def_readonly("integer", &ControlVariable::integer)
      .def_property_readonly("candidates", [](const ControlVariable& v) { return copy_array(v.candidates); })
      .def_readonly("help", &ControlVariable::help)
      .def("__repr__", [](const ControlVariable& v) {
        return "ControlVariable(" + v.name + " [" + v.unit + "] " + format_number(v.min) + ".." + format_number(v.max) +
               ", " + std::to_string(v.candidates.size()) + " candidates)";
      });
}

/// The plan handed to prepare(plan): the flows and powertrain views.
void bind_plan(py::module_& m) {
  py::class_<FlowsView>(m, "Flows", "The flows of one interval (Powertrain.evaluate / step).")
      .def_property_readonly("fuel_kw", [](const FlowsView& v) { return v.f.fuel_kw; })
      .def_property_readonly("battery_kw", [](const FlowsView& v) { return v.f.battery_kw; })
      .def_property_readonly("wheel_kw", [](const FlowsView& v) { return v.f.wheel_kw; })
      .def_property_readonly("trace_miss_kw", [](const FlowsView& v) { return v.f.trace_miss_kw; })
      .def_property_readonly("friction_brake_kw", [](const FlowsView& v) { return v.f.friction_brake_kw; })
      .def_property_readonly("other_loads_kw", [](const FlowsView& v) { return v.f.other_loads_kw; })
      .def_property_readonly(
          "loss_kw",
          [](const FlowsView& v) { return to_list(std::vector<double>(v.f.loss_kw, v.f.loss_kw + v.losses)); })
      .def_property_readonly(
          "channel",
          [](const FlowsView& v) { return to_list(std::vector<double>(v.f.channel, v.f.channel + v.channels)); })
      .def_property_readonly("engine", [](const FlowsView& v) { return static_cast<int>(v.f.engine); })
      .def_property_readonly("feasible", [](const FlowsView& v) { return v.f.feasible; })
      .def_property_readonly("mode_after", [](const FlowsView& v) { return v.f.mode_after; })
      .def("__repr__", [](const FlowsView& v) {
        return "Flows(fuel_kw=" + format_number(v.f.fuel_kw) + ", battery_kw=" + format_number(v.f.battery_kw) +
               ", wheel_kw=" + format_number(v.f.wheel_kw) + ", feasible=" + (v.f.feasible ? "True" : "False") +
               ", mode_after=" + std::to_string(v.f.mode_after) + ")";
      });

  py::class_<PowertrainView>(m, "Powertrain",
                             "The powertrain of a plan: its control space and evaluate() for planners.")
      .def("control_space", [](const PowertrainView& v) { return to_list(v.pt().control_space()); })
      .def("default_control",
           [](const PowertrainView& v) { return control_list(v.pt().default_control(), v.s->names.size()); })
      .def("control_points",
           [](const PowertrainView& v) {
             // The joint points a powertrain declares (power-split: engine off or at a speed-torque
             // point); empty when its control space is the product of its variables' candidates.
             py::list out;
             for (const Control& c : v.pt().control_points()) out.append(control_list(c, v.s->names.size()));
             return out;
           })
      .def("loss_names", [](const PowertrainView& v) { return to_list(v.pt().loss_names()); })
      .def("channel_names", [](const PowertrainView& v) { return to_list(v.pt().channel_names()); })
      .def("needs_battery", [](const PowertrainView& v) { return v.pt().needs_battery(); })
      .def("modes", [](const PowertrainView& v) { return v.pt().modes(); })
      .def("mode_name", [](const PowertrainView& v, std::size_t i) { return v.pt().mode_name(i); })
      .def("running_mode",
           [](const PowertrainView& v, py::handle c) { return v.pt().running_mode(to_control(c, v.s->names)); })
      .def("mode", [](const PowertrainView& v) { return v.pt().mode(); })
      .def("plan_controls", &PowertrainView::plan_controls, py::arg("controls"))
      .def("evaluate", &PowertrainView::evaluate, py::arg("k"), py::arg("mode"), py::arg("control"))
      .def("evaluate_many", &PowertrainView::evaluate_many, py::arg("k"), py::arg("mode"), py::arg("control"));
}

/// The battery, OBD scheduler and plan views.
void bind_plan_models(py::module_& m) {
  py::class_<BatteryView>(m, "Battery", "The battery of a plan: state and stateless predictions.")
      .def_property_readonly("soc_pct", [](const BatteryView& v) { return v.b().soc_pct(); })
      .def_property_readonly("capacity_kwh", [](const BatteryView& v) { return v.b().capacity_kwh(); })
      .def_property_readonly("max_discharge_kw", [](const BatteryView& v) { return v.b().max_discharge_kw(); })
      .def_property_readonly("max_charge_kw", [](const BatteryView& v) { return v.b().max_charge_kw(); })
      .def_property_readonly("voc_v", [](const BatteryView& v) { return v.b().voc_v(); })
      .def(
          "predict",
          [](const BatteryView& v, double soc, double p, double dt) {
            double next = 0;
            const bool ok = v.b().predict(soc, p, dt, next);
            return py::make_tuple(ok, next);
          },
          py::arg("soc_pct"), py::arg("power_kw"), py::arg("dt_s"))
      .def(
          "predict_many",
          [](const BatteryView& v, py::array_t<double, py::array::c_style | py::array::forcecast> soc, double p,
             double dt) {
            py::array_t<double> out(soc.size());
            const Battery& b = v.b();
            const double* in = soc.data();
            double* o = out.mutable_data();
            const std::size_t n = static_cast<std::size_t>(soc.size());
            py::gil_scoped_release nogil;
            b.predict_many(in, n, p, dt, o);
            return out;
          },
          py::arg("soc_pct"), py::arg("power_kw"), py::arg("dt_s"))
      .def(
          "predict_step",
          [](const BatteryView& v, double soc, double p, double dt) {
            const BatteryStep s = v.b().predict_step(soc, p, dt);
            py::dict d;
            d["power_kw"] = s.power_kw;
            d["current_a"] = s.current_a;
            d["voc_v"] = s.voc_v;
            d["voltage_v"] = s.voltage_v;
            d["loss_kw"] = s.loss_kw;
            d["soc_pct"] = s.soc_pct;
            d["unmet_kw"] = s.unmet_kw;
            return d;
          },
          py::arg("soc_pct"), py::arg("power_kw"), py::arg("dt_s"));

  py::class_<ObdView>(m, "Obd", "The OBD scheduler of a plan.")
      .def(
          "planned_energy_kwh", [](const ObdView& v, double period) { return v.o().planned_energy_kwh(period); },
          py::arg("period_s"))
      .def(
          "counts_as_running",
          [](const ObdView& v, int engine) {
            if (engine < 0 || engine > 2) throw py::value_error("engine state is 0 (off), 1 (fired) or 2 (delivering)");
            return v.o().counts_as_running(static_cast<EngineState>(engine));
          },
          py::arg("engine"));
}

/// The plan itself.
void bind_plan_view(py::module_& m) {
  py::class_<PlanView>(m, "Plan", "The trip and the plant, given to prepare(plan) and check(plan).")
      .def_property_readonly("dt_s", [](const PlanView& v) { return v.s->dt_s; })
      .def_property_readonly("intervals", [](const PlanView& v) { return v.s->intervals; })
      .def_property_readonly("time_s", [](const PlanView& v) { return copy_array(v.s->time_s); })
      .def_property_readonly("demand", &PlanView::demand)
      .def_property_readonly("powertrain_type", [](const PlanView& v) { return v.s->powertrain_type; })
      .def_property_readonly("controls", [](const PlanView& v) { return to_list(v.s->controls); })
      .def_property_readonly("control_names", [](const PlanView& v) { return to_list(v.s->names); })
      .def_property_readonly("powertrain",
                             [](const PlanView& v) {
                               v.s->check();
                               return PowertrainView{v.s};
                             })
      .def_property_readonly("battery",
                             [](const PlanView& v) -> py::object {
                               v.s->check();
                               return v.s->battery ? py::cast(BatteryView{v.s}) : py::none();
                             })
      .def_property_readonly("obd",
                             [](const PlanView& v) -> py::object {
                               v.s->check();
                               return v.s->obd ? py::cast(ObdView{v.s}) : py::none();
                             })
      .def_property_readonly("alive", [](const PlanView& v) { return v.s->alive; });
}

/// The stepped simulation behind hevsim.env.
void bind_simulation(py::module_& m) {
  py::class_<SimPy>(m, "_Simulation")
      .def(py::init<py::handle, py::handle, bool, bool>(), py::arg("scenario"), py::arg("sets"), py::arg("allow"),
           py::arg("external"))
      .def("reset", &SimPy::reset)
      .def("input", &SimPy::input)
      .def("step", &SimPy::step, py::arg("control"), py::arg("count") = 1, py::arg("mode") = 0)
      .def("step_strategy", &SimPy::step_strategy, py::arg("count") = 1)
      .def("finish", &SimPy::finish)
      .def("column", &SimPy::column)
      .def_property_readonly("column_names", &SimPy::column_names)
      .def_property_readonly("next_step", &SimPy::next_step)
      .def_property_readonly("intervals", &SimPy::intervals)
      .def_property_readonly("done", &SimPy::done)
      .def_property_readonly("controls", [](const SimPy& s) { return to_list(s.box().controls); })
      .def_property_readonly("dt_s", [](const SimPy& s) { return s.box().plant.sim.time_step_s; })
      .def_property_readonly("modes", [](const SimPy& s) { return s.box().plant.powertrain()->modes(); })
      .def_property_readonly("has_battery", [](const SimPy& s) { return s.box().plant.battery() != nullptr; })
      .def_property_readonly(
          "capacity_kwh",
          [](const SimPy& s) { return s.box().plant.battery() ? s.box().plant.battery()->capacity_kwh() : 0.0; })
      .def_property_readonly("name", [](const SimPy& s) { return s.box().name; })
      .def("resolved", [](const SimPy& s) { return to_python(s.box().resolved); })
      .def("demand", &SimPy::demand)
      .def("time_s", &SimPy::time_s)
      .def("last_flows", &SimPy::last_flows);
}

}  // namespace hevsim::python

PYBIND11_MODULE(_core, m) {
  hevsim::python::bind_functions(m);
  hevsim::python::bind_run(m);
  hevsim::python::bind_strategy_io(m);
  hevsim::python::bind_plan(m);
  hevsim::python::bind_plan_models(m);
  hevsim::python::bind_plan_view(m);
  hevsim::python::bind_simulation(m);
}
