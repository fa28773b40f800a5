// strategy.ecms: adaptive equivalent consumption minimisation (Paganelli et al.; Onori et al.).
// Every decision period it picks, among "off" and the gen-set's operating points, the one that
// minimises the equivalent power
//     H(P_gen) = P_fuel(P_gen) + s * P_batt,   P_batt = P_load - P_gen   (kW, + = discharge)
// with the equivalence factor adapted by SOC feedback toward a target (adaptive ECMS):
//     s = s0 + kp (SOC_target - SOC) + ki * integral (SOC_target - SOC) dt.
// s0 = 0 takes the fuel-per-electric ratio of the gen-set's most efficient operating point.
// Guards keep the window: below soc_low_pct the largest point is forced, above soc_high_pct off.
// The gen-set's minimum on and off times are respected. CD (scope cs_only) as in the rule-based
// strategy: gen-set off until SOC < cs_threshold_pct, then CS for good.
#include <hevsim/plugin.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace {

using hevsim::format_number;

class Ecms final : public hevsim::Strategy {
public:
  struct Params {
    std::string scope;
    double cs_threshold_pct, soc_target_pct, soc_low_pct, soc_high_pct, s0, kp_per_pct, ki_per_pct_s, decision_period_s,
        min_on_time_s, min_off_time_s;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("scope", &Params::scope, {"cs_only", "whole_trip"}, "cs_only: gen-set off until SOC < cs_threshold_pct.")
        .def("cs_only").reason("As the paper's strategies: CD first, then CS.");
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%", "SOC below which CS starts.").def(14.0).gt(0).lt(100)
        .reason("Paper: 14 %.");
    s.number("soc_target_pct", &Params::soc_target_pct, "%", "SOC the feedback steers to; -1 = the SOC at CS entry.")
        .def(-1.0).ge(-1).le(100).reason("Charge sustaining: end where CS began, as the DP's terminal constraint does.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%", "Guard: the largest operating point is forced below it.").def(12.0).ge(0).lt(100)
        .reason("Paper SOC_low.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%", "Guard: the gen-set is forced off above it.").def(17.0).gt(0).le(100)
        .reason("Paper SOC_high.");
    s.number("s0", &Params::s0, "kW/kW", "Base equivalence factor (fuel kW per battery kW); 0 = from the gen-set's best point.")
        .def(0.0).ge(0).le(20).reason("The best point's fuel/electric ratio is the price of battery energy made by the gen-set.");
    s.number("kp_per_pct", &Params::kp_per_pct, "1/%", "Proportional SOC feedback on s.").def(0.5).ge(0).le(100)
        .reason("Tuned on the E&EC laps: holds the SOC within about 1 % of the target (docs/ecms.md).");
    s.number("ki_per_pct_s", &Params::ki_per_pct_s, "1/(% s)", "Integral SOC feedback on s.").def(0.0005).ge(0).le(10)
        .reason("Small: removes the steady SOC offset over a lap without oscillating.");
    s.number("decision_period_s", &Params::decision_period_s, "s", "Time between decisions.").def(1.0).gt(0).le(3600)
        .reason("Per step; the minimum on/off times still apply.");
    s.number("min_on_time_s", &Params::min_on_time_s, "s", "No off command within this time of the last on command.").def(10.0).ge(0)
        .reason("Paper: 10 s.");
    s.number("min_off_time_s", &Params::min_off_time_s, "s", "No on command within this time of the last off command.").def(10.0).ge(0)
        .reason("Paper: 10 s.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.soc_high_pct))
        out.error("soc_low_pct", "must be below soc_high_pct = " + format_number(p.soc_high_pct) + " (got " + format_number(p.soc_low_pct) + ")");
    });
    return s;
  }
  Ecms(const Params& p, hevsim::Context&) : p_(p) {}

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    if (in.step == 0) reset_state();
    if (points_.empty()) throw hevsim::RuntimeError("strategy.ecms: prepare() was not called or the gen-set offers no operating point");
    hevsim::StrategyOutput out;
    if (!cs_ && (p_.scope == "whole_trip" || in.soc_pct < p_.cs_threshold_pct)) {
      cs_ = true;
      target_ = p_.soc_target_pct >= 0 ? p_.soc_target_pct : in.soc_pct;
      entry_time_ = in.time_s;
    }
    out.mode = cs_ ? 1 : 0;
    if (!cs_) return out;
    const double err = target_ - in.soc_pct;
    integral_ += err * in.dt_s;
    const double s = s0_ + p_.kp_per_pct * err + p_.ki_per_pct_s * integral_;
    if (in.time_s + 1e-9 >= next_decision_) {
      next_decision_ = in.time_s + p_.decision_period_s;
      // Equivalent power of each choice (index 0 = off).
      int best = 0;
      double hbest = s * in.bus_load_kw;
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const double h = points_[i].fuel_kw + s * (in.bus_load_kw - points_[i].elec_kw);
        if (h < hbest) {
          hbest = h;
          best = static_cast<int>(i) + 1;
        }
      }
      if (in.soc_pct < p_.soc_low_pct) best = static_cast<int>(points_.size());
      if (in.soc_pct > p_.soc_high_pct) best = 0;
      const bool want_on = best > 0, is_on = choice_ > 0;
      const double since = in.time_s - last_change_;
      if (want_on != is_on) {
        const double hold = is_on ? p_.min_on_time_s : p_.min_off_time_s;
        if (since + 1e-9 >= hold) {
          choice_ = best;
          last_change_ = in.time_s;
          if (want_on) ++starts_;
        }
      } else {
        choice_ = best;
      }
      s_min_ = std::min(s_min_, s);
      s_max_ = std::max(s_max_, s);
    }
    if (choice_ > 0) {
      out.genset.on = true;
      out.genset.elec_kw = points_[static_cast<std::size_t>(choice_ - 1)].elec_kw;
    }
    return out;
  }

  bool plans_ahead() const override { return true; }  // Why: only to read the gen-set's points; no preview is used.
  void prepare(const hevsim::Plan& plan) override {
    points_ = plan.genset->operating_points();
    if (points_.empty()) throw hevsim::RuntimeError("strategy.ecms: the gen-set offers no operating point");
    s0_ = p_.s0;
    if (s0_ <= 0) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& pt : points_)
        if (pt.elec_kw > 0) best = std::min(best, pt.fuel_kw / pt.elec_kw);
      s0_ = best;
    }
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["s0"] = s0_;
    j["s_min"] = s_min_;
    j["s_max"] = s_max_;
    j["soc_target_pct"] = target_;
    j["cs_entry_time_s"] = entry_time_;
    j["genset_starts_commanded"] = static_cast<unsigned long>(starts_);
    return j;
  }

private:
  void reset_state() {
    cs_ = false;
    integral_ = 0;
    next_decision_ = -1e18;
    last_change_ = -1e18;
    choice_ = 0;
    starts_ = 0;
    s_min_ = std::numeric_limits<double>::infinity();
    s_max_ = -std::numeric_limits<double>::infinity();
    target_ = 0;
    entry_time_ = -1;
  }
  Params p_;
  std::vector<hevsim::GensetPoint> points_;
  double s0_ = 0, integral_ = 0, next_decision_ = -1e18, last_change_ = -1e18, target_ = 0, entry_time_ = -1, s_min_ = 0, s_max_ = 0;
  bool cs_ = false;
  int choice_ = 0;
  std::size_t starts_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, Ecms, "strategy.ecms",
              "Adaptive ECMS: per decision, the gen-set point minimising fuel + s * battery power, s adapted by SOC feedback")
