// strategy.ecms: adaptive equivalent consumption minimisation (Paganelli et al.; Onori et al.) on
// any powertrain. Every decision period it picks, among the powertrain's candidate controls (its
// declared joint points, or the product of its variables' candidates: hevsim::candidate_controls), the
// one that minimises the equivalent power of its steady operation (Powertrain::evaluate in the
// control's running mode)
//     H(u) = P_fuel(u) + s * P_batt(u)   (kW, P_batt + = discharge)
// with the equivalence factor adapted by SOC feedback toward a target (adaptive ECMS):
//     s = s0 + kp (SOC_target - SOC) + ki * integral (SOC_target - SOC) dt.
// s0 = 0 takes the cheapest fuel per battery kW that any candidate offers (a series gen-set: the
// fuel/electric ratio of its most efficient operating point).
// Guards keep the window: below soc_low_pct the candidate that charges most is forced, above
// soc_high_pct the one with the least fuel. Power a candidate would ask beyond the battery's present
// discharge limit (trace miss in the run) costs unmet_cost per kW. Minimum engine on and off times are respected (on:
// the candidate runs the engine). CD (scope cs_only) as in the rule-based strategy: the least-fuel candidate until SOC
// < cs_threshold_pct, then CS for good.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <limits>

namespace {

using hevsim::format_number;

class Ecms final : public hevsim::Strategy {
 public:
  struct Params {
    std::string scope;
    double cs_threshold_pct, soc_target_pct, soc_low_pct, soc_high_pct, s0, kp_per_pct, ki_per_pct_s, decision_period_s,
        min_on_time_s, min_off_time_s, unmet_cost;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("scope", &Params::scope, {"cs_only", "whole_trip"},
             "cs_only: the least-fuel control until SOC < cs_threshold_pct.")
        .def("cs_only")
        .reason("As the paper's strategies: CD first, then CS.");
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%", "SOC below which CS starts.")
        .def(14.0)
        .gt(0)
        .lt(100)
        .reason("Paper: 14 %.");
    s.number("soc_target_pct", &Params::soc_target_pct, "%", "SOC the feedback steers to; -1 = the SOC at CS entry.")
        .def(-1.0)
        .ge(-1)
        .le(100)
        .reason("Charge sustaining: end where CS began, as the DP's terminal constraint does.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%",
             "Guard: below it the candidate that charges the battery most is forced.")
        .def(12.0)
        .ge(0)
        .lt(100)
        .reason("Paper SOC_low.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%",
             "Guard: above it the least-fuel candidate is forced (a gen-set: off).")
        .def(17.0)
        .gt(0)
        .le(100)
        .reason("Paper SOC_high.");
    s.number(
         "s0", &Params::s0, "kW/kW",
         "Base equivalence factor (fuel kW per battery kW); 0 = the cheapest fuel per battery kW any candidate offers.")
        .def(0.0)
        .ge(0)
        .le(20)
        .reason("The cheapest way to make battery energy (a gen-set: its best point's fuel/electric ratio) prices it.");
    s.number("kp_per_pct", &Params::kp_per_pct, "1/%", "Proportional SOC feedback on s.")
        .def(0.5)
        .ge(0)
        .le(100)
        .reason("Tuned on the E&EC laps: holds the SOC within about 1 % of the target (docs/ecms.md).");
    s.number("ki_per_pct_s", &Params::ki_per_pct_s, "1/(% s)", "Integral SOC feedback on s.")
        .def(0.0005)
        .ge(0)
        .le(10)
        .reason("Small: removes the steady SOC offset over a lap without oscillating.");
    s.number("decision_period_s", &Params::decision_period_s, "s", "Time between decisions.")
        .def(1.0)
        .gt(0)
        .le(3600)
        .reason("Per step; the minimum on/off times still apply.");
    s.number("min_on_time_s", &Params::min_on_time_s, "s", "No off command within this time of the last on command.")
        .def(10.0)
        .ge(0)
        .reason("Paper: 10 s.");
    s.number("min_off_time_s", &Params::min_off_time_s, "s", "No on command within this time of the last off command.")
        .def(10.0)
        .ge(0)
        .reason("Paper: 10 s.");
    s.number("unmet_cost", &Params::unmet_cost, "kW/kW",
             "Fuel-power equivalent of each kW a candidate would ask beyond the battery's present discharge limit "
             "(then trace miss).")
        .def(100.0)
        .ge(0)
        .le(1e6)
        .reason(
            "Far above any gen-set's fuel per electric kW (about 4 at 26 % efficiency): the candidate that keeps the "
            "trace wins whenever one does; finite, so that a peak no candidate can carry still has a choice.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.soc_high_pct))
        out.error("soc_low_pct", "must be below soc_high_pct = " + format_number(p.soc_high_pct) + " (got " +
                                     format_number(p.soc_low_pct) + ")");
    });
    return s;
  }
  Ecms(const Params& p, hevsim::Context&) : p_(p) {}

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    if (in.step == 0) reset_state();
    if (!pt_ || set_.empty())
      throw hevsim::RuntimeError("strategy.ecms: prepare() was not called or the powertrain offers no control");
    hevsim::StrategyOutput out;
    if (!cs_ && (p_.scope == "whole_trip" || in.soc_pct < p_.cs_threshold_pct)) {
      cs_ = true;
      target_ = p_.soc_target_pct >= 0 ? p_.soc_target_pct : in.soc_pct;
      entry_time_ = in.time_s;
    }
    out.mode = cs_ ? 1 : 0;
    // Without a battery (a conventional car) there is no energy to trade: H is the fuel alone, and
    // the SOC guards (SOC 0 would force "the candidate that charges most") do not apply.
    if (!cs_ || !battery_) {
      out.control = set_[least_fuel(in.step)];
      return out;
    }
    const double err = target_ - in.soc_pct;
    integral_ += err * in.dt_s;
    const double s = s0_ + p_.kp_per_pct * err + p_.ki_per_pct_s * integral_;
    if (in.time_s + 1e-9 >= next_decision_) {
      next_decision_ = in.time_s + p_.decision_period_s;
      // Equivalent power of each admissible candidate in steady operation (ties: the earlier one).
      std::size_t best = set_.size(), most_charge = set_.size();
      double hbest = kInf, pmin = kInf;
      // What the battery can give now: a candidate asking more would miss the trace by the rest.
      const double pmax = battery_ ? battery_->max_discharge_kw() : kInf;
      for (std::size_t u = 0; u < set_.size(); ++u) {
        hevsim::Flows f;
        pt_->evaluate(in.step, pt_->running_mode(set_[u]), set_[u], f);
        if (!f.feasible) continue;
        const double h =
            f.fuel_kw + s * f.battery_kw + (f.battery_kw > pmax ? p_.unmet_cost * (f.battery_kw - pmax) : 0.0);
        if (h < hbest) {
          hbest = h;
          best = u;
        }
        if (f.battery_kw < pmin) {
          pmin = f.battery_kw;
          most_charge = u;
        }
      }
      if (best == set_.size()) best = least_fuel(in.step);
      if (in.soc_pct < p_.soc_low_pct && most_charge < set_.size()) best = most_charge;
      if (in.soc_pct > p_.soc_high_pct) best = least_fuel(in.step);
      const bool want_on = engine_on_[best], is_on = engine_on_[choice_];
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
    out.control = set_[choice_];
    return out;
  }

  void prepare(const hevsim::Plan& plan) override {
    pt_ = plan.powertrain;
    battery_ = plan.battery;
    set_ = plan.powertrain ? hevsim::candidate_controls(*plan.powertrain) : std::vector<hevsim::Control>{};
    if (set_.empty())
      throw hevsim::RuntimeError("strategy.ecms: powertrain '" + plan.powertrain_type +
                                 "' offers no control to decide");
    pt_->plan_controls(set_);
    // Which candidates run the engine (for the minimum on/off times), and the cheapest fuel per
    // kW of battery power saved against the least-fuel candidate, both in steady operation.
    engine_on_.assign(set_.size(), false);
    double cheapest = kInf;
    std::size_t sampled = 0;
    for (std::size_t k = 0; k < plan.intervals; ++k) {
      const std::size_t ref = least_fuel(k);
      hevsim::Flows fr;
      pt_->evaluate(k, pt_->running_mode(set_[ref]), set_[ref], fr);
      bool any = false;
      for (std::size_t u = 0; u < set_.size(); ++u) {
        hevsim::Flows f;
        pt_->evaluate(k, pt_->running_mode(set_[u]), set_[u], f);
        if (f.engine != hevsim::EngineState::off) engine_on_[u] = true;
        const double saved = fr.battery_kw - f.battery_kw;
        if (f.feasible && f.fuel_kw > 0 && saved > 0) {
          cheapest = std::min(cheapest, f.fuel_kw / saved);
          any = true;
        }
      }
      // Why a few intervals: a series gen-set's ratio is the same in every one; a parallel
      // hybrid's depends on the load, and standstill offers nothing.
      if (any && ++sampled >= 50) break;
    }
    s0_ = p_.s0;
    if (s0_ <= 0 && battery_) {
      if (!(cheapest < kInf))
        throw hevsim::RuntimeError("strategy.ecms: no candidate of powertrain '" + plan.powertrain_type +
                                   "' trades fuel for battery energy; set s0");
      s0_ = cheapest;
    }
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["s0"] = s0_;
    j["s_min"] = s_min_;
    j["s_max"] = s_max_;
    j["soc_target_pct"] = target_;
    j["cs_entry_time_s"] = entry_time_;
    j["engine_starts_commanded"] = static_cast<unsigned long>(starts_);
    return j;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  /// The admissible candidate with the least fuel in steady operation at interval k (first of equals).
  std::size_t least_fuel(std::size_t k) const {
    std::size_t best = 0;
    double fbest = kInf;
    for (std::size_t u = 0; u < set_.size(); ++u) {
      hevsim::Flows f;
      pt_->evaluate(k, pt_->running_mode(set_[u]), set_[u], f);
      if (f.feasible && f.fuel_kw < fbest) {
        fbest = f.fuel_kw;
        best = u;
      }
    }
    return best;
  }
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
  const hevsim::Powertrain* pt_ = nullptr;
  const hevsim::Battery* battery_ = nullptr;
  std::vector<hevsim::Control> set_;
  std::vector<bool> engine_on_;
  double s0_ = 0, integral_ = 0, next_decision_ = -1e18, last_change_ = -1e18, target_ = 0, entry_time_ = -1,
         s_min_ = 0, s_max_ = 0;
  bool cs_ = false;
  std::size_t choice_ = 0, starts_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, Ecms, "strategy.ecms",
              "Adaptive ECMS on any powertrain: per decision, the candidate control minimising fuel + s * battery "
              "power, s adapted by SOC feedback")
