// strategy.dp: deterministic dynamic programming of the gen-set schedule (paper eq. 9-16).
//
// State x_k = SOC at the start of decision period k (eq. 10), on a uniform grid from soc_min_pct to
// soc_max_pct; decision u_k (eq. 11) from `controls`: either the paper's dSOC per period (% of
// C_batt, eq. 14-16; gen-set power P = u/100 C_batt 3600 / period) or gen-set electrical powers.
// Cost (eq. 12): fuel energy of the period from the gen-set plugin's steady fuel_for(P); the
// transition runs the battery plugin's predict_many() over every time step of the period with the
// load the kernel planned (the same vehicle/motor plugins the run uses) plus the OBD scheduler's
// planned energy in periods without generation. When the gen-set has a start transient (warm-up),
// the state also remembers whether the gen-set ran in the previous period, so each start pays its
// warm-up. The SOC window (eq. 13) is a hard constraint at period boundaries; the terminal SOC a
// constraint. Infeasible states are +inf, counted and reported with their time, never penalised.
// After the backward pass the policy drives the ordinary forward simulation.
#include "dp_core.hpp"

#include <hevsim/plugin.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace {

using hevsim::RuntimeError;
using namespace hevsim_dp;

using hevsim::format_number;

class DpStrategy final : public hevsim::Strategy {
public:
  struct Params {
    std::string scope, control_unit, terminal, controls_reading;
    double cs_threshold_pct, soc_min_pct, soc_max_pct, soc_resolution_pct, decision_period_s, terminal_soc_pct,
        terminal_tolerance_pct, top_rule_margin_pct;
    std::vector<double> controls;
    bool top_rule, model_start;
    int threads;  // (issue 15) threads for the backward pass
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("scope", &Params::scope, {"cs_only", "whole_trip"},
             "cs_only: charge-deplete (gen-set off) until SOC < cs_threshold_pct, then optimise; whole_trip: optimise from the start.")
        .def("cs_only").reason("The paper optimises the CS part only (section 2.4).");
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%", "SOC below which CD ends (scope cs_only).").def(14.0).gt(0).lt(100)
        .reason("Paper: CS kicked in below 14.00 %.");
    s.number("soc_min_pct", &Params::soc_min_pct, "%", "SOC_min of constraint (13): lower grid bound.").def(12.0).ge(0).lt(100)
        .reason("Paper: SOC_low = 12 %.");
    s.number("soc_max_pct", &Params::soc_max_pct, "%", "SOC_max of constraint (13): upper grid bound.").def(17.0).gt(0).le(100)
        .reason("Paper: SOC_high = 17 %.");
    s.number("soc_resolution_pct", &Params::soc_resolution_pct, "%", "SOC grid step.").def(0.01).gt(0).le(5)
        .reason("0.01 % gives 501 points on 12-17 %; docs/dp.md shows the cost converging with finer grids.");
    s.number("decision_period_s", &Params::decision_period_s, "s", "Time between decisions (a whole number of time steps).")
        .def(10.0).gt(0).le(3600).reason("Paper: decisions per 10 s.");
    s.choice("control_unit", &Params::control_unit, {"dsoc_pct", "power_kw"},
             "Meaning of `controls`: SOC gained per period in % of C_batt (paper eq. 14-16) or gen-set electrical power.")
        .def("dsoc_pct");
    s.numbers("controls", &Params::controls, "", "The decision set u (0 = gen-set off).")
        .def(std::vector<double>{0, 0.294, 0.345, 0.396, 0.447, 0.498, 0.549})
        .ge(0).min_items(1)
        .reason("Paper eq. 15-16: 0, or MATLAB 0.294:0.051:0.567 = six values (0.294 ... 0.549); with the 0 that makes the "
                "'seven operating points'. Controls the gen-set cannot deliver are dropped and reported.");
    s.string("controls_reading", &Params::controls_reading, "Free text: which reading of the paper's control set this is.")
        .def("0 + 0.294:0.051:0.567 (six values) = seven options");
    s.boolean("top_rule", &Params::top_rule, "Eq. (14): only u = 0 when SOC_k + top_rule_margin_pct >= SOC_max.").def(true);
    s.number("top_rule_margin_pct", &Params::top_rule_margin_pct, "%", "The 0.567 of eq. (14).").def(0.567).ge(0).le(100);
    s.choice("terminal", &Params::terminal, {"at_least", "equal", "free"},
             "Terminal SOC constraint: at_least (SOC_N >= target), equal (|SOC_N - target| <= tolerance), free.")
        .def("at_least").reason("The paper's DP ends at the CS entry SOC (14.00 %): charge sustained, nothing extra stored.");
    s.number("terminal_soc_pct", &Params::terminal_soc_pct, "%", "Terminal target; -1 = the SOC where the DP starts.")
        .def(-1.0).ge(-1).le(100);
    s.number("terminal_tolerance_pct", &Params::terminal_tolerance_pct, "%", "Tolerance of terminal: equal.").def(0.05).ge(0).le(100);
    s.boolean("model_start", &Params::model_start,
              "Plan with the gen-set's start transient (warm-up): adds an on/off memory to the state.")
        .def(true).reason("The forward simulation warms the gen-set up after every start; ignoring it makes the plan optimistic.");
    // (issue 15, threads) Kept apart so it carries over into a rewritten plugin as it is.
    s.integer("threads", &Params::threads, "", "Threads for the backward pass (0 = HEVSIM_THREADS when set, else every core).")
        .def(0).ge(0).le(1024)
        .reason("The solution is bit-identical for any count (tests/unit/test_dp_core.cpp), so the default uses every core; "
                "set 1 (or HEVSIM_THREADS=1) where runs already share the cores.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_min_pct < p.soc_max_pct))
        out.error("soc_min_pct", "must be below soc_max_pct = " + format_number(p.soc_max_pct) + " (got " + format_number(p.soc_min_pct) + ")");
      if (p.controls.size() > 250) out.error("controls", "at most 250 controls (got " + std::to_string(p.controls.size()) + ")");
      if (p.terminal_soc_pct >= 0 && (p.terminal_soc_pct < p.soc_min_pct || p.terminal_soc_pct > p.soc_max_pct))
        out.error("terminal_soc_pct", "must lie in the SOC window " + format_number(p.soc_min_pct) + " .. " + format_number(p.soc_max_pct) +
                                          " (got " + format_number(p.terminal_soc_pct) + ")");
    });
    return s;
  }

  DpStrategy(const Params& p, hevsim::Context& ctx) : p_(p), log_(ctx.log()) {
    const double dt = ctx.time_step_s();
    const double spp = p.decision_period_s / dt;
    if (std::fabs(spp - std::round(spp)) > 1e-9)
      throw hevsim::ConfigError(hevsim::Mark{}, "strategy.decision_period_s",
                                "must be a whole number of time steps of " + format_number(dt) + " s (got " + format_number(p.decision_period_s) + ")");
    spp_ = static_cast<std::size_t>(std::llround(spp));
  }

  bool plans_ahead() const override { return true; }

  void prepare(const hevsim::Plan& plan) override {
    const auto t0 = std::chrono::steady_clock::now();
    if (!plan.genset || !plan.battery) throw RuntimeError("strategy.dp needs a gen-set and a battery");
    const hevsim::Battery& batt = *plan.battery;
    const hevsim::Genset& gen = *plan.genset;
    dt_ = plan.dt_s;
    const std::size_t n = plan.bus_load_kw.size();
    const double cap = batt.capacity_kwh();
    const double period_h = p_.decision_period_s / 3600.0;
    // Control powers and their fuel.
    power_.clear();
    fuel_.clear();
    dropped_ = hevsim::Json::array();
    for (double u : p_.controls) {
      const double pw = p_.control_unit == "dsoc_pct" ? u / 100.0 * cap / period_h : u;
      double f = 0;
      if (pw > 0 && !gen.fuel_for(pw, f)) {
        hevsim::Json d = hevsim::Json::object();
        d["control"] = u;
        d["power_kw"] = pw;
        d["reason"] = "above the gen-set's " + format_number(gen.max_elec_kw()) + " kW";
        dropped_.push_back(d);
        continue;
      }
      power_.push_back(pw);
      fuel_.push_back(pw > 0 ? f : 0.0);
      control_value_.push_back(u);
    }
    if (power_.empty()) throw RuntimeError("strategy.dp: no control is feasible for the gen-set");
    const hevsim::GensetStart st = p_.model_start ? gen.start_transient() : hevsim::GensetStart{};
    const bool transient = st.delay_s > 0 || st.fuel_kw > 0 || st.bus_kw > 0;
    // Modes (the gen-set's memory across stages): 0 off; 1..W warming up, j stages of warm-up
    // done; W+1 generating. W = 0 when a stage covers the whole warm-up.
    const double L = p_.decision_period_s;
    const std::size_t W = transient && st.delay_s > L ? static_cast<std::size_t>(std::ceil(st.delay_s / L - 1e-9)) - 1 : 0;
    const std::size_t on_mode = transient ? W + 1 : 0, n_modes = transient ? W + 2 : 1;
    // Warm-up seconds still to run at the start of a stage in mode m (for u > 0).
    auto warm_left = [&](std::size_t m) {
      if (!transient || m == on_mode) return 0.0;
      return std::max(0.0, st.delay_s - static_cast<double>(m) * L);  // m = 0: a start, full delay
    };
    const double obd_kw = plan.obd ? plan.obd->planned_energy_kwh(p_.decision_period_s) * 3600.0 / dt_ : 0.0;

    // CD phase (scope cs_only): predicted with the gen-set off.
    double soc = batt.soc_pct();
    std::size_t k = 0;
    cs_entry_ = n;
    if (p_.scope == "cs_only") {
      for (; k < n; ++k) {
        if (soc < p_.cs_threshold_pct) break;
        const bool period_end = (k + 1) % spp_ == 0;
        double next = soc;
        // Limits apply as in the run (an unmet peak is recorded there, not an error).
        batt.predict(soc, plan.bus_load_kw[k] + (period_end ? obd_kw : 0.0), dt_, next);
        soc = next;
      }
      cs_entry_ = k;
      // Up to the next period boundary with the gen-set off, so stages align with OBD intervals.
      for (; k < n && k % spp_ != 0; ++k) {
        const bool period_end = (k + 1) % spp_ == 0;
        double next = soc;
        batt.predict(soc, plan.bus_load_kw[k] + (period_end ? obd_kw : 0.0), dt_, next);
        soc = next;
      }
    } else {
      cs_entry_ = 0;
    }
    k0_ = k;
    start_soc_ = soc;
    stages_ = (n - k0_ + spp_ - 1) / spp_;
    solved_ = false;
    if (stages_ == 0 || cs_entry_ >= n) {
      log_.info("strategy.dp: the trip never leaves CD; nothing to optimise");
      return;
    }
    if (start_soc_ < p_.soc_min_pct - 1e-9 || start_soc_ > p_.soc_max_pct + 1e-9)
      throw RuntimeError("strategy.dp: the DP starts at t = " + format_number(plan.time_s[k0_]) + " s with SOC " + format_number(start_soc_) +
                         " %, outside the window " + format_number(p_.soc_min_pct) + " .. " + format_number(p_.soc_max_pct) + " %");
    Grid g;
    g.x0 = p_.soc_min_pct;
    g.dx = p_.soc_resolution_pct;
    g.n = static_cast<std::size_t>(std::floor((p_.soc_max_pct - p_.soc_min_pct) / g.dx + 1e-9)) + 1;
    const double target = p_.terminal_soc_pct >= 0 ? p_.terminal_soc_pct : start_soc_;
    target_ = target;
    std::vector<double> grid_x(g.n), tmp(g.n);
    for (std::size_t i = 0; i < g.n; ++i) grid_x[i] = g.at(i);
    const std::vector<double>& load = plan.bus_load_kw;

    auto stage_range = [&](std::size_t s, std::size_t& a, std::size_t& b) {
      a = k0_ + s * spp_;
      b = std::min(n, a + spp_);
    };
    // Runs `count` states through stage s with control u from mode m (the battery plugin's own
    // prediction, step by step, with the planned load, gen-set output, warm-up and OBD). With
    // `table`, the states are grid states first .. first + count - 1 and their first step uses the
    // prepared table; the stage's later steps, off the grid, use predict_many().
    auto advance = [&](std::size_t s, std::size_t m, std::size_t u, double* x, std::size_t count,
                       const hevsim::BatteryStepTable* table, std::size_t first) {
      std::size_t a, b;
      stage_range(s, a, b);
      const double pw = power_[u];
      const double gen_from = pw > 0 ? warm_left(m) : 0.0;  // seconds into the stage generation begins
      const bool start = gen_from > 0;
      const double len = static_cast<double>(b - a) * dt_;
      const bool generates = pw > 0 && gen_from < len - 1e-9;
      for (std::size_t kk = a; kk < b; ++kk) {
        const double t_in = static_cast<double>(kk - a) * dt_;
        double p = load[kk];
        if (pw > 0) {
          const double gen_frac = std::clamp((t_in + dt_ - gen_from) / dt_, 0.0, 1.0);  // share of this step generating
          p -= gen_frac * pw;
          if (start) p += (1.0 - gen_frac) * st.bus_kw;
        }
        if (!generates && kk + 1 == b && (b - k0_) % spp_ == 0) p += obd_kw;
        if (kk == a && table) table->step(p, dt_, first, count, x);
        else batt.predict_many(x, count, p, dt_, x);
      }
    };
    // The grid states' OCV, resistance and limits are computed once, in the prepared table.
    const std::unique_ptr<hevsim::BatteryStepTable> from_grid = batt.prepare_states(grid_x.data(), g.n);
    // Eq. (14): grid states from top_from on may only use u = 0.
    std::size_t top_from = g.n;
    if (p_.top_rule)
      for (std::size_t i = 0; i < g.n && top_from == g.n; ++i)
        if (grid_x[i] + p_.top_rule_margin_pct >= p_.soc_max_pct - 1e-12) top_from = i;
    auto next_range = [&](std::size_t s, std::size_t m, std::size_t u, std::size_t first, std::size_t count, double* out) {
      advance(s, m, u, out, count, from_grid.get(), first);
      if (power_[u] > 0)
        for (std::size_t i = std::max(first, top_from); i < first + count; ++i) out[i - first] = std::nan("");
    };
    auto next_one = [&](std::size_t s, std::size_t m, std::size_t u, double x) {
      advance(s, m, u, &x, 1, nullptr, 0);
      return x;
    };
    auto cost = [&](std::size_t s, std::size_t m, std::size_t u) {
      std::size_t a, b;
      stage_range(s, a, b);
      const double len = static_cast<double>(b - a) * dt_;
      const double pw = power_[u];
      if (pw <= 0) return 0.0;
      const double warm = std::min(warm_left(m), len);
      return (warm * st.fuel_kw + (len - warm) * fuel_[u]) / 3600.0;  // kWh of fuel
    };
    auto next_mode = [&](std::size_t m, std::size_t u) {
      if (!transient || power_[u] <= 0) return std::size_t{0};
      if (m == on_mode || warm_left(m) <= L + 1e-9) return on_mode;
      return m + 1;
    };
    Problem P;
    P.grid = g;
    P.stages = stages_;
    P.modes = n_modes;
    P.controls = power_.size();
    P.next_range = next_range;
    P.next_one = next_one;
    P.cost = cost;
    P.next_mode = next_mode;
    P.threads = static_cast<std::size_t>(p_.threads);  // (issue 15, threads)
    if (p_.terminal == "at_least") P.terminal_low = target;
    if (p_.terminal == "equal") {
      P.terminal_low = target - p_.terminal_tolerance_pct;
      P.terminal_high = target + p_.terminal_tolerance_pct;
    }
    sol_ = solve_problem(P);
    on_mode_ = on_mode;
    transient_ = transient;
    warm_stages_ = W;
    modes_ = sol_.modes;
    // Predicted cost from the actual start SOC (mode off: the gen-set has not run in CD).
    predicted_fuel_kwh_ = value_at(sol_, 0, start_soc_);
    infeasible_total_ = 0;
    first_all_infeasible_ = -1;
    // The root of an infeasible problem is the latest stage from which no state works (everything
    // before it is infeasible because of it).
    for (std::size_t s = 0; s < stages_; ++s) {
      infeasible_total_ += sol_.infeasible_states[s];
      if (sol_.infeasible_states[s] == g.n * sol_.modes) first_all_infeasible_ = static_cast<long>(s);
    }
    solve_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!(predicted_fuel_kwh_ < kInf)) {
      std::string where;
      if (first_all_infeasible_ >= 0) {
        const std::size_t a = k0_ + static_cast<std::size_t>(first_all_infeasible_) * spp_;
        where = "; from t = " + format_number(plan.time_s[a]) + " s on, no SOC in " + format_number(p_.soc_min_pct) + " .. " +
                format_number(p_.soc_max_pct) + " % can stay in the window and meet the terminal constraint (first infeasible time)";
      }
      throw RuntimeError("strategy.dp: no feasible schedule from SOC " + format_number(start_soc_) + " % at t = " + format_number(plan.time_s[k0_]) +
                         " s: the SOC window " + format_number(p_.soc_min_pct) + " .. " + format_number(p_.soc_max_pct) +
                         " % is too tight for the load with these controls" + where);
    }
    solved_ = true;
    fallbacks_ = 0;
    std::ostringstream os;
    os << "strategy.dp: " << stages_ << " stages x " << g.n << " SOC points x " << power_.size() << " controls x " << modes_
       << " modes solved in " << solve_seconds_ << " s (" << sol_.kernel << " kernel); predicted fuel " << predicted_fuel_kwh_ << " kWh";
    log_.info(os.str());
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    hevsim::StrategyOutput out;
    const std::size_t k = in.step;
    if (k == 0) {
      cs_actual_ = -1;
      mode_ = 0;
      u_ = 0;
    }
    // Mode: CS from the first step below the threshold (or from the start for whole_trip).
    if (cs_actual_ < 0 && (p_.scope == "whole_trip" || in.soc_pct < p_.cs_threshold_pct)) cs_actual_ = static_cast<long>(k);
    out.mode = cs_actual_ >= 0 ? 1 : 0;
    if (!solved_ || k < k0_) return out;
    if ((k - k0_) % spp_ == 0) {
      const std::size_t s = (k - k0_) / spp_;
      const Grid& g = sol_.grid;
      const double idx = std::clamp((in.soc_pct - g.x0) / g.dx, 0.0, static_cast<double>(g.n - 1));
      const std::size_t i0 = static_cast<std::size_t>(std::llround(idx));
      const std::size_t m = mode_;
      std::uint8_t u = sol_.u(s, i0, m);
      if (u == 255) {
        // Nearest grid state with a feasible decision (the simulated SOC drifted off the plan).
        ++fallbacks_;
        for (std::size_t d = 1; d < g.n && u == 255; ++d) {
          if (i0 + d < g.n) u = sol_.u(s, i0 + d, m);
          if (u == 255 && i0 >= d) u = sol_.u(s, i0 - d, m);
        }
        if (u == 255) u = 0;
      }
      u_ = u;
      // The gen-set's memory as the plan models it (see prepare()).
      if (!transient_ || power_[u_] <= 0) mode_ = 0;
      else if (mode_ == on_mode_ || mode_ + 1 > warm_stages_) mode_ = on_mode_;
      else mode_ = mode_ + 1;
    }
    out.genset.on = power_[u_] > 0;
    out.genset.elec_kw = power_[u_];
    return out;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["scope"] = p_.scope;
    j["controls_reading"] = p_.controls_reading;
    hevsim::Json c = hevsim::Json::array();
    for (std::size_t u = 0; u < power_.size(); ++u) {
      hevsim::Json cj = hevsim::Json::object();
      cj["control"] = control_value_[u];
      cj["power_kw"] = power_[u];
      cj["fuel_kw"] = fuel_[u];
      c.push_back(cj);
    }
    j["controls"] = c;
    j["controls_dropped"] = dropped_;
    j["solved"] = solved_;
    if (cs_entry_ < static_cast<std::size_t>(-1)) j["predicted_cs_entry_step"] = static_cast<unsigned long>(cs_entry_);
    j["cs_entry_step"] = cs_actual_;
    j["dp_start_step"] = static_cast<unsigned long>(k0_);
    j["dp_start_time_s"] = static_cast<double>(k0_) * dt_;
    j["dp_start_soc_pct"] = start_soc_;
    j["terminal"] = p_.terminal;
    j["terminal_target_pct"] = target_;
    j["stages"] = static_cast<unsigned long>(stages_);
    j["soc_points"] = static_cast<unsigned long>(sol_.grid.n);
    j["modes"] = static_cast<unsigned long>(modes_);
    j["evaluations"] = static_cast<unsigned long>(sol_.evaluations);
    j["infeasible_states"] = static_cast<unsigned long>(infeasible_total_);
    if (first_all_infeasible_ >= 0) j["first_all_infeasible_stage"] = first_all_infeasible_;
    j["policy_fallbacks"] = static_cast<unsigned long>(fallbacks_);
    j["predicted_fuel_kwh"] = solved_ ? predicted_fuel_kwh_ : 0.0;
    return j;
  }

private:
  Params p_;
  hevsim::Logger& log_;
  std::size_t spp_ = 1, k0_ = 0, stages_ = 0, cs_entry_ = 0, modes_ = 1, infeasible_total_ = 0, fallbacks_ = 0;
  long first_all_infeasible_ = -1, cs_actual_ = -1;
  double dt_ = 1, start_soc_ = 0, target_ = 0, predicted_fuel_kwh_ = 0, solve_seconds_ = 0;
  std::vector<double> power_, fuel_, control_value_;
  hevsim::Json dropped_ = hevsim::Json::array();
  Solution sol_;
  bool solved_ = false, transient_ = false;
  std::size_t mode_ = 0, on_mode_ = 0, warm_stages_ = 0;
  std::uint8_t u_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, DpStrategy, "strategy.dp",
              "Dynamic programming of the gen-set schedule over SOC (paper eq. 9-16), then a forward run of its policy")
