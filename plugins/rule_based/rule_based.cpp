// strategy.rule_based: the reference study's rule-based CD/CS strategy (section 2.4).
//  - CD: gen-set off until SOC < cs_threshold_pct; then CS for the rest of the run.
//  - CS: gen-set commanded on (at one fixed operating point) while SOC is below the threshold,
//    kept on until SOC >= soc_high_pct, then off until SOC falls below the threshold again.
//  - min_on_time_s / min_off_time_s (paper: 10 s "ramp down"): no state-change command within
//    that time of the last state-change command.
//  - soc_low_pct is the window's floor: not enforced (the timing rule is absolute) but every
//    crossing below it is counted and the first one timed in summary().
//  - known_trip_end (off by default): no charging once the stored energy covers the rest of the
//    trip (series_rules.hpp).
// The gen-set handles crank and warm-up; this strategy only commands its power (control
// genset_cmd_kw of a series powertrain; 0 = off).
#include <hevsim/plugin.hpp>
#include <limits>
#include <sstream>

#include "series_rules.hpp"

namespace {

using hevsim::format_number;

class RuleBased final : public hevsim::Strategy {
 public:
  struct Params {
    double cs_threshold_pct, soc_high_pct, soc_low_pct, min_on_time_s, min_off_time_s, operating_point_kw;
    bool known_trip_end = false;
    double known_trip_margin_pct = 10, known_trip_window_km = 5;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%",
             "CS starts when SOC falls below this; in CS the gen-set starts below it.")
        .def(14.0)
        .gt(0)
        .lt(100)
        .reason("Paper section 3.2: CS kicked in once SOC fell below 14.00 %.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%", "SOC_high: the gen-set is commanded off at or above it.")
        .def(17.0)
        .gt(0)
        .le(100)
        .reason("Paper section 3.2: SOC_high = 17 %.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%", "SOC_low: floor of the CS window; crossings are reported.")
        .def(12.0)
        .ge(0)
        .lt(100)
        .reason("Paper section 3.2: SOC_low = 12 %.");
    s.number("min_on_time_s", &Params::min_on_time_s, "s", "No off command within this time of the last on command.")
        .def(10.0)
        .ge(0)
        .le(3600)
        .reason("Paper section 2.4: the gen-set is not turned off within 10 s of turning on.");
    s.number("min_off_time_s", &Params::min_off_time_s, "s", "No on command within this time of the last off command.")
        .def(10.0)
        .ge(0)
        .le(3600)
        .reason("Paper section 2.4: '... and vice versa' (10 s).");
    s.number("operating_point_kw", &Params::operating_point_kw, "kW",
             "Electrical power requested from the gen-set while on.")
        .def(20.0)
        .gt(0)
        .le(1000)
        .reason(
            "The paper only says the point was chosen conservatively; 20 kW is the lowest point of its DP set "
            "(0.294 % per 10 s of 18.9 kWh), which it keeps at the rule-based gen-set speed.");
    series_rules::declare_known_trip(s);
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.cs_threshold_pct))
        out.error("soc_low_pct", "must be below cs_threshold_pct = " + format_number(p.cs_threshold_pct) + " (got " +
                                     format_number(p.soc_low_pct) + ")");
      if (!(p.cs_threshold_pct < p.soc_high_pct))
        out.error("cs_threshold_pct", "must be below soc_high_pct = " + format_number(p.soc_high_pct) + " (got " +
                                          format_number(p.cs_threshold_pct) + ")");
    });
    return s;
  }
  RuleBased(const Params& p, hevsim::Context&) : p_(p) { reset(); }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    series_rules::check_genset_control(plan, report, "strategy.rule_based");
  }
  void prepare(const hevsim::Plan& plan) override {
    reset();
    const long i = series_rules::genset_control(plan.controls);
    if (i < 0)
      throw hevsim::RuntimeError("strategy.rule_based: powertrain '" + plan.powertrain_type +
                                 "' has no control 'genset_cmd_kw'");
    index_ = static_cast<std::size_t>(i);
    if (p_.known_trip_end)
      trip_.prepare(plan, series_rules::bus_demand(plan), series_rules::known_trip_of(p_), p_.soc_low_pct);
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    const double t = in.time_s, soc = in.soc_pct;
    // Floor crossings: SOC going from >= soc_low to < soc_low (or starting below it).
    const bool below = soc < p_.soc_low_pct;
    if (below && !below_floor_) {
      ++floor_crossings_;
      if (floor_crossings_ == 1) first_floor_time_ = t;
    }
    below_floor_ = below;
    if (soc < min_soc_) min_soc_ = soc;
    cdcs_.update(t, soc, p_.cs_threshold_pct);
    if (cdcs_.cs) {
      bool want = gen_.on ? soc < p_.soc_high_pct : soc < p_.cs_threshold_pct;
      if (want && p_.known_trip_end && trip_.covered(in.step, soc)) {
        want = false;
        ++trip_covered_steps_;
      }
      gen_.command(want, t, p_.min_on_time_s, p_.min_off_time_s);
    }
    hevsim::StrategyOutput o;
    o.mode = cdcs_.cs ? 1 : 0;
    o.control.value[index_] = gen_.on ? p_.operating_point_kw : 0.0;
    return o;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["cs_entered"] = cdcs_.cs;
    j["cs_entry_time_s"] = cdcs_.cs ? hevsim::Json(cdcs_.entry_time_s) : hevsim::Json();
    j["cs_entry_soc_pct"] = cdcs_.cs ? hevsim::Json(cdcs_.entry_soc_pct) : hevsim::Json();
    j["genset_starts_commanded"] = gen_.starts;
    j["genset_stops_commanded"] = gen_.stops;
    j["soc_floor_pct"] = p_.soc_low_pct;
    j["soc_floor_crossings"] = floor_crossings_;
    j["first_floor_crossing_time_s"] = floor_crossings_ ? hevsim::Json(first_floor_time_) : hevsim::Json();
    j["min_soc_seen_pct"] = min_soc_;
    j["operating_point_kw"] = p_.operating_point_kw;
    if (p_.known_trip_end) j["known_trip_covered_steps"] = trip_covered_steps_;
    return j;
  }

 private:
  void reset() {
    cdcs_ = series_rules::CdCs();
    gen_ = series_rules::OnOff();
    below_floor_ = false;
    first_floor_time_ = 0;
    min_soc_ = std::numeric_limits<double>::infinity();
    floor_crossings_ = trip_covered_steps_ = 0;
  }
  Params p_;
  std::size_t index_ = 0;
  series_rules::CdCs cdcs_;
  series_rules::OnOff gen_;
  series_rules::KnownTripEnd trip_;
  bool below_floor_ = false;
  double first_floor_time_ = 0, min_soc_ = 0;
  long floor_crossings_ = 0, trip_covered_steps_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, RuleBased, "strategy.rule_based",
              "Rule-based CD/CS (paper section 2.4): SOC window, 10 s min on/off, one operating point")
