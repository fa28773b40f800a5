#pragma once
// Pieces the series rule families share (plugin-internal): the CD/CS latch, the gen-set's minimum
// on/off timer, the bus demand a controller measures, and the optional known-trip end of CS.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <limits>
#include <string>
#include <vector>

namespace series_rules {

/// Index of the series powertrain's gen-set command in the control space, or -1.
inline long genset_control(const std::vector<hevsim::ControlVariable>& vars) {
  for (std::size_t i = 0; i < vars.size(); ++i)
    if (vars[i].name == "genset_cmd_kw") return static_cast<long>(i);
  return -1;
}

/// The plant check every series family makes: the powertrain must offer genset_cmd_kw.
inline void check_genset_control(const hevsim::Plan& plan, hevsim::PlantReport& report, const std::string& type) {
  if (genset_control(plan.controls) >= 0) return;
  std::string have;
  for (const auto& v : plan.controls) have += (have.empty() ? "" : ", ") + v.name;
  report.error("type", type + " commands a gen-set (control 'genset_cmd_kw', a series powertrain); powertrain '" +
                           plan.powertrain_type + "' offers " + (have.empty() ? std::string("no controls") : have));
}

/// The bus demand of each interval with the gen-set off: the traction drive's electrical power plus
/// the accessories, as the powertrain evaluates it. A controller reads interval k's value at
/// interval k only: what it measures on the bus then.
inline std::vector<double> bus_demand(const hevsim::Plan& plan) {
  std::vector<double> d(plan.intervals, 0.0);
  if (!plan.powertrain) return d;
  const hevsim::Control off{};
  plan.powertrain->plan_controls({off});
  hevsim::Flows f;
  for (std::size_t k = 0; k < plan.intervals; ++k) {
    plan.powertrain->evaluate(k, 0, off, f);
    d[k] = f.battery_kw;
  }
  return d;
}

/// Charge depleting until the SOC first falls below the threshold, then charge sustaining.
struct CdCs {
  bool cs = false;
  double entry_time_s = 0, entry_soc_pct = 0;
  void update(double t, double soc, double threshold) {
    if (!cs && soc < threshold) {
      cs = true;
      entry_time_s = t;
      entry_soc_pct = soc;
    }
  }
};

/// The gen-set's on/off state under a minimum on time and a minimum off time: no state-change
/// command within that time of the last one.
struct OnOff {
  bool on = false;
  double last_change_s = -std::numeric_limits<double>::infinity();  // no change yet: no timer blocks
  long starts = 0, stops = 0;
  void command(bool want, double t, double min_on_s, double min_off_s) {
    const double since = t - last_change_s;
    if (want && !on && since >= min_off_s) {
      on = true;
      last_change_s = t;
      ++starts;
    } else if (!want && on && since >= min_on_s) {
      on = false;
      last_change_s = t;
      ++stops;
    }
  }
};

/// Known-trip end of CS (the study's "if the trip information ... is known"): once the energy
/// stored above the SOC floor covers the rest of the trip at the recent consumption, with a margin,
/// the gen-set is not run any more.
///   stored   = (SOC - floor) / 100 * C_batt                      [kWh]
///   needed   = (1 + margin) * remaining distance * consumption     [kWh]
///   consumption = bus demand energy / distance over the last `window_km` driven (kWh/km)
struct KnownTripParams {
  bool enabled = false;
  double margin_pct = 10, window_km = 5;
};

/// The known-trip parameters every series family declares (the fields are named as its keys).
template <class P>
KnownTripParams known_trip_of(const P& p) {
  return {p.known_trip_end, p.known_trip_margin_pct, p.known_trip_window_km};
}

template <class P>
void declare_known_trip(hevsim::Spec<P>& s) {
  s.boolean("known_trip_end", &P::known_trip_end,
            "Stop charging once the energy stored above soc_low_pct covers the remaining distance of the trip at "
            "the recent consumption (needs the trip's length: the plan's).")
      .def(false)
      .reason(
          "Off as in the paper's vehicle, which does not know the trip; the study names it as the way to end "
          "a trip without the extra stored charge.");
  s.number("known_trip_margin_pct", &P::known_trip_margin_pct, "%",
           "Margin on the energy the rest of the trip needs before charging stops.")
      .def(10.0)
      .ge(0)
      .le(200)
      .reason("Consumption varies along a trip; 10 % covers the spread of the shipped cycles' segments.");
  s.number("known_trip_window_km", &P::known_trip_window_km, "km",
           "Distance over which the recent consumption is averaged.")
      .def(5.0)
      .gt(0)
      .le(1000)
      .reason("About one urban segment: long enough to average stops, short enough to follow the road type.");
}

class KnownTripEnd {
 public:
  void prepare(const hevsim::Plan& plan, const std::vector<double>& demand_kw, const KnownTripParams& p,
               double soc_floor_pct) {
    p_ = p;
    floor_ = soc_floor_pct;
    j_ = 0;
    capacity_ = plan.battery ? plan.battery->capacity_kwh() : 0.0;
    dist_.assign(plan.intervals + 1, 0.0);
    energy_.assign(plan.intervals + 1, 0.0);
    for (std::size_t k = 0; k < plan.intervals; ++k) {
      dist_[k + 1] = dist_[k] + plan.demand->speed_mps[k] * plan.dt_s / 1000.0;
      energy_[k + 1] = energy_[k] + demand_kw[k] * plan.dt_s / 3600.0;
    }
  }
  /// Whether charging may stop at interval k (called with k = 0, 1, ... in order) with this SOC.
  bool covered(std::size_t k, double soc_pct) {
    if (!p_.enabled || capacity_ <= 0 || k >= dist_.size()) return false;
    const double driven = dist_[k];
    if (driven <= 0) return false;
    // The window's first interval: the last `window_km` driven before k (it only moves forward).
    if (k < j_) j_ = 0;
    while (j_ < k && driven - dist_[j_] > p_.window_km) ++j_;
    const std::size_t j = j_;
    const double km = driven - dist_[j];
    if (km <= 0) return false;
    const double per_km = std::max(0.0, (energy_[k] - energy_[j]) / km);
    const double remaining = dist_.back() - driven;
    const double stored = (soc_pct - floor_) / 100.0 * capacity_;
    return stored >= (1.0 + p_.margin_pct / 100.0) * remaining * per_km;
  }

 private:
  KnownTripParams p_;
  double floor_ = 0, capacity_ = 0;
  std::vector<double> dist_, energy_;  // cumulative km and demand kWh at each interval start
  std::size_t j_ = 0;
};

}  // namespace series_rules
