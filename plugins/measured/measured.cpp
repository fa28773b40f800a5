// vehicle.measured: the load taken from a test log instead of the road-load model, so a scenario
// swaps model and measurement by changing the vehicle's `type` (paper section 2: feeding measured
// vehicle data into the optimisation). The log is a CSV with a time column and one of
//   wheel power            (load_point: wheel; the motor plugin converts it),
//   motor electrical power (load_point: motor_electrical; no motor plugin needed),
//   HV bus voltage and current, or bus power (load_point: bus; accessories included).
// The log is mapped onto the scenario's (resampled) cycle intervals: by default each row is the
// mean load until the next row (sample_meaning: interval_mean), or an instantaneous value
// interpolated linearly (instant: the interval's load is the mean of its two ends).
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <sstream>

namespace {

using hevsim::ConfigError;
using hevsim::Mark;

class MeasuredVehicle final : public hevsim::Vehicle {
 public:
  struct Params {
    std::string file, time_column, load_point, power_column, voltage_column, current_column, current_sign,
        sample_meaning;
    double mass_kg, max_time_mismatch_s;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("file", &Params::file, "Test log CSV (time in s and the measured load).");
    s.string("time_column", &Params::time_column, "Time column [s].").def("time_s");
    s.choice("load_point", &Params::load_point, {"wheel", "motor_electrical", "bus"},
             "Where the logged load was measured.")
        .def("wheel");
    s.string("power_column", &Params::power_column,
             "Power column [kW] (+ = drawn); \"\" to use voltage x current (bus).")
        .def("wheel_power_kw");
    s.string("voltage_column", &Params::voltage_column, "HV bus voltage column [V] (when power_column is \"\").")
        .def("bus_voltage_v");
    s.string("current_column", &Params::current_column, "HV bus current column [A] (when power_column is \"\").")
        .def("bus_current_a");
    s.choice("current_sign", &Params::current_sign, {"discharge_positive", "charge_positive"},
             "Sign of the logged current.")
        .def("discharge_positive");
    s.choice("sample_meaning", &Params::sample_meaning, {"interval_mean", "instant"},
             "interval_mean: a row holds the mean load from its time to the next row's (data-logger averages); "
             "instant: an instantaneous value, interpolated linearly.")
        .def("interval_mean")
        .reason("Vehicle loggers record averages over their sample period.");
    s.number("mass_kg", &Params::mass_kg, "kg", "Test mass of the logged vehicle (reported only).")
        .def(2800.0)
        .gt(0)
        .reason("The paper's test mass.");
    s.number("max_time_mismatch_s", &Params::max_time_mismatch_s, "s",
             "The log must cover the cycle's duration to within this (longer logs are cut).")
        .def(1.0)
        .ge(0)
        .reason("A log that ends early would silently drop load.");
    return s;
  }
  MeasuredVehicle(const Params& p, hevsim::Context&) : p_(p) {
    const hevsim::CsvTable t = hevsim::read_csv_table(p.file, Mark{p.file, 0, 0}, "vehicle.file");
    auto need = [&](const std::string& c) {
      const int i = t.index(c);
      if (i < 0) {
        throw ConfigError(Mark{p.file, 1, 1}, "vehicle.file", t.no_column(c));
      }
      return static_cast<std::size_t>(i);
    };
    time_ = t.columns[need(p.time_column)];
    for (std::size_t r = 1; r < time_.size(); ++r)
      if (!(time_[r] > time_[r - 1]))
        throw ConfigError(Mark{p.file, t.lines[r], 1}, "vehicle.file",
                          "time must be strictly increasing (got " + std::to_string(time_[r]) + " after " +
                              std::to_string(time_[r - 1]) + ")");
    if (!p.power_column.empty()) {
      power_ = t.columns[need(p.power_column)];
    } else {
      if (p.load_point != "bus")
        throw ConfigError(Mark{p.file, 1, 1}, "vehicle.power_column",
                          "voltage x current gives the bus load: set load_point: bus (got " + p.load_point + ")");
      const auto& v = t.columns[need(p.voltage_column)];
      const auto& i = t.columns[need(p.current_column)];
      const double sign = p.current_sign == "charge_positive" ? -1.0 : 1.0;
      power_.resize(v.size());
      for (std::size_t r = 0; r < v.size(); ++r) power_[r] = sign * v[r] * i[r] / 1000.0;
    }
  }

  hevsim::Demand demand(const hevsim::CycleTrace& tr, double) const override {
    const double t_end = tr.time_s.back();
    if (time_.front() > tr.time_s.front() + p_.max_time_mismatch_s || time_.back() < t_end - p_.max_time_mismatch_s)
      throw hevsim::RuntimeError("vehicle.measured: the log covers " + std::to_string(time_.front()) + " .. " +
                                 std::to_string(time_.back()) + " s, the cycle " + std::to_string(tr.time_s.front()) +
                                 " .. " + std::to_string(t_end) + " s");
    hevsim::Demand d;
    d.at = p_.load_point == "wheel" ? hevsim::LoadPoint::wheel
           : p_.load_point == "bus" ? hevsim::LoadPoint::bus
                                    : hevsim::LoadPoint::traction_electrical;
    const std::size_t n = tr.size() - 1;
    d.speed_mps.resize(n);
    d.accel_mps2.resize(n);
    std::vector<double> pw(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double dt = tr.time_s[k + 1] - tr.time_s[k];
      d.speed_mps[k] = 0.5 * (tr.speed_mps[k] + tr.speed_mps[k + 1]);
      d.accel_mps2[k] = (tr.speed_mps[k + 1] - tr.speed_mps[k]) / dt;
      pw[k] =
          p_.sample_meaning == "instant"
              ? 0.5 * (hevsim::interp1(time_, power_, tr.time_s[k]) + hevsim::interp1(time_, power_, tr.time_s[k + 1]))
              : mean_over(tr.time_s[k], tr.time_s[k + 1]);
    }
    if (d.at == hevsim::LoadPoint::wheel) {
      d.wheel_power_kw = pw;
      d.wheel_force_n.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        d.wheel_force_n[k] = d.speed_mps[k] > 0 ? pw[k] * 1000.0 / d.speed_mps[k] : 0.0;
    } else {
      d.power_kw = pw;
    }
    return d;
  }
  double mass_kg() const override { return p_.mass_kg; }
  /// Mean of the piecewise-constant (held) log over [a, b].
  double mean_over(double a, double b) const {
    double e = 0;
    std::size_t r = hevsim::find_interval(time_, a);
    if (time_.size() < 2 || a < time_.front()) r = 0;
    double t = a;
    while (t < b - 1e-12) {
      const double next = r + 1 < time_.size() ? std::min(b, time_[r + 1]) : b;
      e += power_[r] * (next - t);
      t = next;
      if (r + 1 < time_.size()) ++r;
    }
    return b > a ? e / (b - a) : power_[r];
  }
  hevsim::LoadPoint load_point() const override {
    return p_.load_point == "wheel" ? hevsim::LoadPoint::wheel
           : p_.load_point == "bus" ? hevsim::LoadPoint::bus
                                    : hevsim::LoadPoint::traction_electrical;
  }

 private:
  Params p_;
  std::vector<double> time_, power_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Vehicle, MeasuredVehicle, "vehicle.measured",
              "Load from a test log (wheel power, motor electrical power, or HV bus voltage x current)")
