// strategy.multipoint: a multi-point thermostat for a series gen-set: on and off as the thermostat
// of strategy.rule_based, and while on, one of three points chosen by SOC band and bus demand P_d:
//   high point  when SOC < band_low_pct  or P_d > demand_high_kw
//   low point   when SOC > band_high_pct and P_d < demand_low_kw
//   mid point   otherwise
// A point is held at least min_point_time_s before another is chosen (no chatter at a boundary).
// known_trip_end (off by default): as strategy.rule_based. P_d as in strategy.power_follower.
#include <algorithm>
#include <hevsim/plugin.hpp>
#include <limits>

#include "series_rules.hpp"

namespace {

using hevsim::format_number;

class MultiPoint final : public hevsim::Strategy {
 public:
  struct Params {
    double cs_threshold_pct, soc_high_pct, soc_low_pct, min_on_time_s, min_off_time_s, point_low_kw, point_mid_kw,
        point_high_kw, band_low_pct, band_high_pct, demand_low_kw, demand_high_kw, min_point_time_s;
    bool known_trip_end = false;
    double known_trip_margin_pct = 10, known_trip_window_km = 5;
  };
  static void declare_window(hevsim::Spec<Params>& s) {
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%",
             "CS starts below this; in CS the gen-set starts below it.")
        .def(14.0)
        .gt(0)
        .lt(100)
        .reason("Paper section 3.2: CS below 14 %.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%", "The gen-set stops at or above this SOC.")
        .def(17.0)
        .gt(0)
        .le(100)
        .reason("Paper section 3.2: SOC_high = 17 %.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%", "Floor of the CS window (crossings reported; known-trip floor).")
        .def(12.0)
        .ge(0)
        .lt(100)
        .reason("Paper section 3.2: SOC_low = 12 %.");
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
  }
  static void declare_points(hevsim::Spec<Params>& s) {
    s.number("point_low_kw", &Params::point_low_kw, "kW", "Low point (high SOC, light demand).")
        .def(20.0)
        .gt(0)
        .le(1000)
        .reason("The paper's lowest DP point (0.294 % per 10 s of 18.9 kWh).");
    s.number("point_mid_kw", &Params::point_mid_kw, "kW", "Mid point.")
        .def(23.5)
        .gt(0)
        .le(1000)
        .reason("The paper's second DP point (0.345 % per 10 s).");
    s.number("point_high_kw", &Params::point_high_kw, "kW", "High point (low SOC or heavy demand).")
        .def(27.0)
        .gt(0)
        .le(1000)
        .reason("strategy.rule_based's point: what carries US06 Highway in the window.");
    s.number("band_low_pct", &Params::band_low_pct, "%", "Below this SOC the high point runs.")
        .def(13.0)
        .gt(0)
        .lt(100)
        .reason("One point above the paper's 12 % floor.");
    s.number("band_high_pct", &Params::band_high_pct, "%", "Above this SOC (and light demand) the low point runs.")
        .def(15.5)
        .gt(0)
        .lt(100)
        .reason("The middle of the 14-17 % charging range.");
    s.number("demand_low_kw", &Params::demand_low_kw, "kW", "Below this bus demand (and high SOC) the low point runs.")
        .def(15.0)
        .ge(0)
        .le(1000)
        .reason("Light urban load: the low point covers it with charge to spare.");
    s.number("demand_high_kw", &Params::demand_high_kw, "kW", "Above this bus demand the high point runs.")
        .def(35.0)
        .ge(0)
        .le(1000)
        .reason("Highway load above what the mid point and the battery's window carry for long.");
    s.number("min_point_time_s", &Params::min_point_time_s, "s", "A point is held at least this long.")
        .def(10.0)
        .ge(0)
        .le(3600)
        .reason("As the paper's 10 s minimum on and off times.");
  }
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    declare_window(s);
    declare_points(s);
    series_rules::declare_known_trip(s);
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.cs_threshold_pct && p.cs_threshold_pct < p.soc_high_pct))
        out.error("cs_threshold_pct", "must lie between soc_low_pct = " + format_number(p.soc_low_pct) +
                                          " and soc_high_pct = " + format_number(p.soc_high_pct) + " (got " +
                                          format_number(p.cs_threshold_pct) + ")");
      if (!(p.band_low_pct <= p.band_high_pct))
        out.error("band_low_pct", "must not exceed band_high_pct = " + format_number(p.band_high_pct) + " (got " +
                                      format_number(p.band_low_pct) + ")");
      if (!(p.demand_low_kw <= p.demand_high_kw))
        out.error("demand_low_kw", "must not exceed demand_high_kw = " + format_number(p.demand_high_kw) + " (got " +
                                       format_number(p.demand_low_kw) + ")");
    });
    return s;
  }
  MultiPoint(const Params& p, hevsim::Context&) : p_(p) {}

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    series_rules::check_genset_control(plan, report, "strategy.multipoint");
    const long i = series_rules::genset_control(plan.controls);
    if (i < 0) return;
    const double max = plan.controls[static_cast<std::size_t>(i)].max;
    for (const auto& [key, v] :
         {std::make_pair("point_low_kw", p_.point_low_kw), std::make_pair("point_mid_kw", p_.point_mid_kw),
          std::make_pair("point_high_kw", p_.point_high_kw)})
      if (v > max)
        report.warning(key, format_number(v) + " kW is above the gen-set's maximum of " + format_number(max) +
                                " kW; the gen-set delivers its maximum");
  }
  void prepare(const hevsim::Plan& plan) override {
    const long i = series_rules::genset_control(plan.controls);
    if (i < 0) throw hevsim::RuntimeError("strategy.multipoint: no control 'genset_cmd_kw'");
    index_ = static_cast<std::size_t>(i);
    demand_ = series_rules::bus_demand(plan);
    if (p_.known_trip_end) trip_.prepare(plan, demand_, series_rules::known_trip_of(p_), p_.soc_low_pct);
    cdcs_ = series_rules::CdCs();
    gen_ = series_rules::OnOff();
    point_ = 1;
    point_since_ = -std::numeric_limits<double>::infinity();
    for (auto& s : point_s_) s = 0;
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    const double t = in.time_s, soc = in.soc_pct;
    const double pd = in.step < demand_.size() ? demand_[in.step] : 0.0;
    cdcs_.update(t, soc, p_.cs_threshold_pct);
    if (cdcs_.cs) {
      bool want = gen_.on ? soc < p_.soc_high_pct : soc < p_.cs_threshold_pct;
      if (want && p_.known_trip_end && trip_.covered(in.step, soc)) want = false;
      gen_.command(want, t, p_.min_on_time_s, p_.min_off_time_s);
    }
    if (gen_.on) {
      const int wanted = (soc < p_.band_low_pct || pd > p_.demand_high_kw)   ? 2
                         : (soc > p_.band_high_pct && pd < p_.demand_low_kw) ? 0
                                                                             : 1;
      if (wanted != point_ && t - point_since_ >= p_.min_point_time_s) {
        point_ = wanted;
        point_since_ = t;
      }
      point_s_[point_] += in.dt_s;
    }
    const double pw[3] = {p_.point_low_kw, p_.point_mid_kw, p_.point_high_kw};
    hevsim::StrategyOutput o;
    o.mode = cdcs_.cs ? 1 : 0;
    o.control.value[index_] = gen_.on ? pw[point_] : 0.0;
    return o;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["cs_entered"] = cdcs_.cs;
    j["genset_starts_commanded"] = gen_.starts;
    j["genset_stops_commanded"] = gen_.stops;
    j["time_at_low_point_s"] = point_s_[0];
    j["time_at_mid_point_s"] = point_s_[1];
    j["time_at_high_point_s"] = point_s_[2];
    return j;
  }

 private:
  Params p_;
  std::size_t index_ = 0;
  std::vector<double> demand_;
  series_rules::CdCs cdcs_;
  series_rules::OnOff gen_;
  series_rules::KnownTripEnd trip_;
  int point_ = 1;
  double point_since_ = 0, point_s_[3] = {0, 0, 0};
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, MultiPoint, "strategy.multipoint",
              "Series multi-point thermostat: the rule-based on/off, three gen-set points chosen by SOC band and "
              "demand")
