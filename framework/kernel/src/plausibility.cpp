// Plausibility of a run's inputs and results; see kernel/plausibility.hpp.
#include "kernel/plausibility.hpp"

#include <cmath>
#include <hevsim/diagnostics.hpp>

namespace hevsim::kernel {
namespace {

double number_at(const Json& j, const char* path) {
  const Json* v = j.find_path(path);
  return v && v->kind() == Json::Kind::number ? v->number() : 0.0;
}

std::string pct(double share) { return format_number(std::round(1000.0 * share) / 10.0) + " %"; }

}  // namespace

std::vector<std::pair<std::string, std::string>> trace_warnings(const CycleTrace& tr) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::size_t n = tr.size();
  double vmax = 0, amax = 0, gmax = 0, t_a = 0, t_g = 0;
  for (std::size_t k = 0; k < n; ++k) {
    vmax = std::max(vmax, tr.speed_mps[k]);
    if (k + 1 < n && tr.time_s[k + 1] > tr.time_s[k]) {
      const double a = std::fabs(tr.speed_mps[k + 1] - tr.speed_mps[k]) / (tr.time_s[k + 1] - tr.time_s[k]);
      if (a > amax) {
        amax = a;
        t_a = tr.time_s[k];
      }
    }
    const double g = k < tr.grade_rad.size() ? 100.0 * std::fabs(std::tan(tr.grade_rad[k])) : 0.0;
    if (g > gmax) {
      gmax = g;
      t_g = tr.time_s[k];
    }
  }
  if (vmax * 3.6 > plausible::kMaxSpeedKmh)
    out.emplace_back("max_speed", "cycle '" + tr.name + "': top speed " + format_number(std::round(vmax * 3.6)) +
                                      " km/h is above " + format_number(plausible::kMaxSpeedKmh) +
                                      " km/h; if the trace is in km/h or mph, set speed_unit (the default is m/s)");
  if (amax > plausible::kMaxAccelMps2)
    out.emplace_back("acceleration", "cycle '" + tr.name + "': acceleration of " +
                                         format_number(std::round(amax * 10) / 10) + " m/s2 at t = " +
                                         format_number(t_a) + " s is above " + format_number(plausible::kMaxAccelMps2) +
                                         " m/s2 (0.6 g); check the speed unit and the time column");
  if (gmax > plausible::kMaxGradePct)
    out.emplace_back("grade", "cycle '" + tr.name + "': road grade of " + format_number(std::round(gmax)) +
                                  " % at t = " + format_number(t_g) + " s is above " +
                                  format_number(plausible::kMaxGradePct) + " %; check grade_unit (pct, deg or rad)");
  return out;
}

Json plausibility_warnings(const Json& s, const CycleTrace& trace) {
  std::vector<std::pair<std::string, std::string>> w = trace_warnings(trace);
  const double peak = number_at(s, "cycle.peak_power_kw");
  if (peak > plausible::kMaxWheelPowerKw)
    w.emplace_back("wheel_power", "peak power at the wheels " + format_number(std::round(peak)) + " kW is above " +
                                      format_number(plausible::kMaxWheelPowerKw) +
                                      " kW; check the cycle's speed unit and the vehicle");
  if (s.find("energy")) {
    const double wheel = number_at(s, "energy.wheel_propulsion_kwh"), miss = number_at(s, "energy.trace_miss_kwh");
    const double need = wheel + miss;
    if (miss > 0 && need > 0 && miss / need > plausible::kMaxTraceMissShare)
      w.emplace_back("trace_miss", "the powertrain missed " + format_number(miss) + " kWh of the trace (" +
                                       pct(miss / need) + " of the propulsion energy asked for, more than " +
                                       pct(plausible::kMaxTraceMissShare) +
                                       "): the motor cannot follow this cycle; the results describe a slower trip");
    const double unmet = number_at(s, "energy.battery_unmet_kwh");
    const double load = number_at(s, "energy.traction_electrical_kwh") + number_at(s, "energy.accessory_kwh") +
                        number_at(s, "energy.obd_kwh");
    if (unmet > 0 && load > 0 && unmet / load > plausible::kMaxUnmetShare)
      w.emplace_back("battery_unmet", "the battery could not deliver " + format_number(unmet) + " kWh (" +
                                          pct(unmet / load) + " of the electrical load, more than " +
                                          pct(plausible::kMaxUnmetShare) + "): its power limits cut the loads");
    const double resid = number_at(s, "energy.balance_residual_kwh"), thr = number_at(s, "energy.throughput_kwh");
    if (std::fabs(resid) > plausible::kMaxBalanceResidual * thr + 1e-9)
      w.emplace_back("energy_balance", "the energy balance does not close: residual " + format_number(resid) +
                                           " kWh of " + format_number(thr) +
                                           " kWh throughput; a plugin's energies are inconsistent");
  }
  Json arr = Json::array();
  for (const auto& x : w) {
    Json j = Json::object();
    j["check"] = x.first;
    j["message"] = x.second;
    arr.push_back(j);
  }
  return arr;
}

}  // namespace hevsim::kernel
