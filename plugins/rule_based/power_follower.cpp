// strategy.power_follower: ADVISOR's series power follower (the second of its two classic series
// strategies, beside the thermostat of strategy.rule_based), on the same CD/CS latch.
//   CS latch:  as strategy.rule_based (CD until SOC < cs_threshold_pct, then CS).
//   on/off:    off -> on when SOC < cs_threshold_pct or the bus demand P_d >= demand_on_kw;
//              on -> off when SOC >= soc_high_pct and P_d < demand_off_kw;
//              min_on_time_s / min_off_time_s between state changes (the gen-set itself warms up).
//   power:     P* = clamp(P_d + k (SOC_target - SOC), P_min, P_max)     (k: gain_kw_per_pct)
//              P  = P_prev + clamp(P* - P_prev, -r dt, r dt)             (r: rate_kw_per_s)
//              with P_prev = P_min when the gen-set is switched on.
//   known_trip_end (off by default): as strategy.rule_based.
// P_d is the bus demand of the interval with the gen-set off (the traction drive's electrical
// power plus accessories): what a controller measures on the bus (series_rules::bus_demand).
#include <algorithm>
#include <hevsim/plugin.hpp>
#include <limits>

#include "series_rules.hpp"

namespace {

using hevsim::format_number;

class PowerFollower final : public hevsim::Strategy {
 public:
  struct Params {
    double cs_threshold_pct, soc_high_pct, soc_low_pct, soc_target_pct, gain_kw_per_pct, min_power_kw, max_power_kw,
        demand_on_kw, demand_off_kw, rate_kw_per_s, min_on_time_s, min_off_time_s;
    bool known_trip_end = false;
    double known_trip_margin_pct = 10, known_trip_window_km = 5;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%",
             "CS starts below this; in CS the gen-set starts below it.")
        .def(14.0)
        .gt(0)
        .lt(100)
        .reason("Paper section 3.2: CS below 14 %, as strategy.rule_based.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%", "The gen-set stops at or above this SOC (with low demand).")
        .def(17.0)
        .gt(0)
        .le(100)
        .reason("Paper section 3.2: SOC_high = 17 %.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%", "Floor of the CS window (crossings reported; known-trip floor).")
        .def(12.0)
        .ge(0)
        .lt(100)
        .reason("Paper section 3.2: SOC_low = 12 %.");
    s.number("soc_target_pct", &Params::soc_target_pct, "%", "SOC the feedback steers to while the gen-set runs.")
        .def(15.0)
        .gt(0)
        .lt(100)
        .reason("The middle of the paper's 12-17 % window, a little above its 14 % CS entry.");
    s.number("gain_kw_per_pct", &Params::gain_kw_per_pct, "kW/%", "Gen-set power added per % of SOC below the target.")
        .def(5.0)
        .ge(0)
        .le(1000)
        .reason("1 % below the target (189 Wh of 18.9 kWh) is made up in about 2.5 min at 5 kW.");
    s.number("min_power_kw", &Params::min_power_kw, "kW", "Lowest electrical power while the gen-set runs.")
        .def(15.0)
        .gt(0)
        .le(1000)
        .reason("Below about 15 kW the stand-in gen-set's efficiency falls under 0.24 (docs/components.md).");
    s.number("max_power_kw", &Params::max_power_kw, "kW",
             "Highest electrical power (clamped to the gen-set's maximum).")
        .def(27.5)
        .gt(0)
        .le(1000)
        .reason("The stand-in gen-set's maximum at its fixed 4500 rpm (27.52 kW).");
    s.number("demand_on_kw", &Params::demand_on_kw, "kW", "The gen-set starts when the bus demand reaches this.")
        .def(40.0)
        .ge(0)
        .le(1000)
        .reason(
            "A demand the battery would otherwise carry alone at high current (about twice the gen-set's best point).");
    s.number("demand_off_kw", &Params::demand_off_kw, "kW", "With SOC above soc_high_pct it stops below this demand.")
        .def(10.0)
        .ge(0)
        .le(1000)
        .reason("Light load: the battery carries it without a start.");
    s.number("rate_kw_per_s", &Params::rate_kw_per_s, "kW/s", "Largest change of the power command per second.")
        .def(2.0)
        .gt(0)
        .le(1000)
        .reason(
            "ADVISOR's power follower limits the engine's power rate; 2 kW/s takes the gen-set across its range in ~7 "
            "s.");
    s.number("min_on_time_s", &Params::min_on_time_s, "s", "No off command within this time of the last on command.")
        .def(10.0)
        .ge(0)
        .le(3600)
        .reason("Paper section 2.4: 10 s.");
    s.number("min_off_time_s", &Params::min_off_time_s, "s", "No on command within this time of the last off command.")
        .def(10.0)
        .ge(0)
        .le(3600)
        .reason("Paper section 2.4: 10 s.");
    series_rules::declare_known_trip(s);
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.cs_threshold_pct && p.cs_threshold_pct < p.soc_high_pct))
        out.error("cs_threshold_pct", "must lie between soc_low_pct = " + format_number(p.soc_low_pct) +
                                          " and soc_high_pct = " + format_number(p.soc_high_pct) + " (got " +
                                          format_number(p.cs_threshold_pct) + ")");
      if (!(p.min_power_kw <= p.max_power_kw))
        out.error("min_power_kw", "must not exceed max_power_kw = " + format_number(p.max_power_kw) + " (got " +
                                      format_number(p.min_power_kw) + ")");
      if (!(p.demand_off_kw <= p.demand_on_kw))
        out.error("demand_off_kw", "must not exceed demand_on_kw = " + format_number(p.demand_on_kw) + " (got " +
                                       format_number(p.demand_off_kw) + ")");
    });
    return s;
  }
  PowerFollower(const Params& p, hevsim::Context&) : p_(p) {}

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    series_rules::check_genset_control(plan, report, "strategy.power_follower");
  }
  void prepare(const hevsim::Plan& plan) override {
    const long i = series_rules::genset_control(plan.controls);
    if (i < 0) throw hevsim::RuntimeError("strategy.power_follower: no control 'genset_cmd_kw'");
    index_ = static_cast<std::size_t>(i);
    pmax_ = std::min(p_.max_power_kw, plan.controls[index_].max);
    pmin_ = std::min(p_.min_power_kw, pmax_);
    demand_ = series_rules::bus_demand(plan);
    if (p_.known_trip_end) trip_.prepare(plan, demand_, series_rules::known_trip_of(p_), p_.soc_low_pct);
    cdcs_ = series_rules::CdCs();
    gen_ = series_rules::OnOff();
    power_ = pmin_;
    min_soc_ = std::numeric_limits<double>::infinity();
    on_energy_kwh_ = 0;
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    const double t = in.time_s, soc = in.soc_pct;
    const double pd = in.step < demand_.size() ? demand_[in.step] : 0.0;
    min_soc_ = std::min(min_soc_, soc);
    cdcs_.update(t, soc, p_.cs_threshold_pct);
    if (cdcs_.cs) {
      bool want = gen_.on ? !(soc >= p_.soc_high_pct && pd < p_.demand_off_kw)
                          : (soc < p_.cs_threshold_pct || pd >= p_.demand_on_kw);
      if (want && p_.known_trip_end && trip_.covered(in.step, soc)) want = false;
      const bool was_on = gen_.on;
      gen_.command(want, t, p_.min_on_time_s, p_.min_off_time_s);
      if (gen_.on && !was_on) power_ = pmin_;
    }
    if (gen_.on) {
      const double target = std::clamp(pd + p_.gain_kw_per_pct * (p_.soc_target_pct - soc), pmin_, pmax_);
      const double step = p_.rate_kw_per_s * in.dt_s;
      power_ += std::clamp(target - power_, -step, step);
      on_energy_kwh_ += power_ * in.dt_s / 3600.0;
    }
    hevsim::StrategyOutput o;
    o.mode = cdcs_.cs ? 1 : 0;
    o.control.value[index_] = gen_.on ? power_ : 0.0;
    return o;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["cs_entered"] = cdcs_.cs;
    j["cs_entry_time_s"] = cdcs_.cs ? hevsim::Json(cdcs_.entry_time_s) : hevsim::Json();
    j["genset_starts_commanded"] = gen_.starts;
    j["genset_stops_commanded"] = gen_.stops;
    j["commanded_energy_kwh"] = on_energy_kwh_;
    j["min_soc_seen_pct"] = min_soc_;
    j["min_power_kw"] = pmin_;
    j["max_power_kw"] = pmax_;
    return j;
  }

 private:
  Params p_;
  std::size_t index_ = 0;
  double pmin_ = 0, pmax_ = 0, power_ = 0, min_soc_ = 0, on_energy_kwh_ = 0;
  std::vector<double> demand_;
  series_rules::CdCs cdcs_;
  series_rules::OnOff gen_;
  series_rules::KnownTripEnd trip_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, PowerFollower, "strategy.power_follower",
              "Series power follower (ADVISOR): gen-set power = bus demand + SOC feedback, clamped, rate-limited, "
              "min on/off")
