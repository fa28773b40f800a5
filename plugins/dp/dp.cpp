// strategy.dp: deterministic dynamic programming over SOC (paper eq. 9-16) on any powertrain.
//
// State x_k = SOC at the start of decision period k (eq. 10), on a uniform grid from soc_min_pct to
// soc_max_pct, plus the powertrain's discrete memory (its mode: gen-set warming up, ...) where the
// start transient is modelled; decision u_k (eq. 11) from a finite set of the powertrain's
// controls, held over the period. Everything about a decision comes from the powertrain's own
// evaluation (Powertrain::evaluate): per time step its fuel power, the battery power it asks and
// its next mode. Cost (eq. 12): the period's fuel energy. Transition: the battery plugin's own
// prediction, step by step, with that power plus the OBD scheduler's planned energy in periods
// in which the engine does not run. The SOC window (eq. 13) is a hard constraint at period
// boundaries; the terminal SOC a constraint. Infeasible states are +inf, counted and reported
// with their time, never penalised. After the backward pass the policy drives the ordinary
// forward simulation.
// Controls (dp_controls.hpp): the powertrain's joint points where it declares them (engine off or
// on at a (speed, torque) grid point), each point's feasibility per interval from evaluate();
// otherwise `controls` gives the values of the powertrain's first control variable (in its own
// unit, as gen-set powers in kW, or as the paper's dSOC per period in % of C_batt, eq. 14-16);
// empty takes the powertrain's candidates, or `control_levels` evenly spaced values over the
// variable's range. Further control variables (a gear) take all their candidates (product).
// Without a battery (a conventional car) the state is the powertrain's mode alone (dp_modes.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <hevsim/limits.hpp>
#include <hevsim/plugin.hpp>
#include <map>
#include <sstream>
#include <unordered_map>

#include "dp_controls.hpp"
#include "dp_core.hpp"
#include "dp_limits.hpp"
#include "dp_modes.hpp"

namespace {

using hevsim::RuntimeError;
using namespace hevsim_dp;

using hevsim::format_number;

class DpStrategy final : public hevsim::Strategy {
 public:
  struct Params {
    std::string scope, control_unit, terminal, terminal_reference, controls_reading, battery_limits, forward;
    double cs_threshold_pct, soc_min_pct, soc_max_pct, soc_resolution_pct, decision_period_s, terminal_soc_pct,
        terminal_tolerance_pct, top_rule_margin_pct;
    std::vector<double> controls;
    int control_levels;
    double unmet_cost;
    bool top_rule, model_start;
    int threads;  // (issue 15) threads for the backward pass
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("scope", &Params::scope, {"cs_only", "whole_trip"},
             "cs_only: charge-deplete (the least-fuel control) until SOC < cs_threshold_pct, then optimise; "
             "whole_trip: optimise from the start.")
        .def("cs_only")
        .reason("The paper optimises the CS part only (section 2.4).");
    s.number("cs_threshold_pct", &Params::cs_threshold_pct, "%", "SOC below which CD ends (scope cs_only).")
        .def(14.0)
        .gt(0)
        .lt(100)
        .reason("Paper: CS kicked in below 14.00 %.");
    s.number("soc_min_pct", &Params::soc_min_pct, "%", "SOC_min of constraint (13): lower grid bound.")
        .def(12.0)
        .ge(0)
        .lt(100)
        .reason("Paper: SOC_low = 12 %.");
    s.number("soc_max_pct", &Params::soc_max_pct, "%", "SOC_max of constraint (13): upper grid bound.")
        .def(17.0)
        .gt(0)
        .le(100)
        .reason("Paper: SOC_high = 17 %.");
    s.number("soc_resolution_pct", &Params::soc_resolution_pct, "%", "SOC grid step.")
        .def(0.0025)
        .gt(0)
        .le(5)
        .reason(
            "0.0025 % (2001 points on 12-17 %) puts every paper scenario's fuel within 0.05 % of the converged optimum "
            "(0.0005 %); 0.01 % was 0.06-0.07 % above it on two of them (docs/dp.md, grid convergence).");
    s.number("decision_period_s", &Params::decision_period_s, "s",
             "Time between decisions (a whole number of time steps).")
        .def(10.0)
        .gt(0)
        .le(3600)
        .reason("Paper: decisions per 10 s.");
    s.choice(
         "control_unit", &Params::control_unit, {"native", "dsoc_pct", "power_kw"},
         "Meaning of `controls`: the first control variable's own unit (native), SOC gained per period in % of C_batt "
         "(paper eq. 14-16, for a control in kW), or kW (a control in kW).")
        .def("native");
    s.numbers("controls", &Params::controls, "",
              "Values of the first control variable to decide among; empty = the powertrain's candidates.")
        .def_empty()
        .reason(
            "The powertrain's own candidates (a series gen-set: off and its operating points). The paper's set is "
            "0 + MATLAB 0.294:0.051:0.567 in dsoc_pct (six values and the 0: 'seven operating points'), which the "
            "paper scenarios give. Controls outside the variable's range are dropped and reported.");
    s.integer(
         "control_levels", &Params::control_levels, "",
         "When > 0 and `controls` is empty: this many evenly spaced values over the first control variable's range.")
        .def(0)
        .ge(0)
        .le(250)
        .reason("0 = the powertrain's candidates; a torque split is usually searched on 21, 41 or 81 levels.");
    s.string("controls_reading", &Params::controls_reading,
             "Free text: which reading of the paper's control set this is.")
        .def("");
    s.boolean("top_rule", &Params::top_rule,
              "Eq. (14): only a zero control when SOC_k + top_rule_margin_pct >= SOC_max.")
        .def(false)
        .reason("The paper's rule for its gen-set dSOC controls; off for other control variables.");
    s.number("top_rule_margin_pct", &Params::top_rule_margin_pct, "%", "The 0.567 of eq. (14).")
        .def(0.567)
        .ge(0)
        .le(100);
    s.choice("terminal", &Params::terminal, {"at_least", "equal", "free"},
             "Terminal SOC constraint: at_least (SOC_N >= target), equal (|SOC_N - target| <= tolerance), free.")
        .def("at_least")
        .reason("The paper's DP ends at the CS entry SOC (14.00 %): charge sustained, nothing extra stored.");
    s.number("terminal_soc_pct", &Params::terminal_soc_pct, "%",
             "Terminal target; -1 = the SOC that terminal_reference names.")
        .def(-1.0)
        .ge(-1)
        .le(100);
    s.choice(
         "terminal_reference", &Params::terminal_reference, {"cs_entry", "dp_start"},
         "With terminal_soc_pct -1: the target is the SOC at CS entry (the first step below cs_threshold_pct, as the "
         "rule-based and ECMS strategies report it) or where the DP starts (the next decision-period boundary).")
        .def("cs_entry")
        .reason(
            "One reference for every strategy compared: the CS entry SOC, which the rule-based strategy reports and "
            "ECMS "
            "steers back to; the DP start lies up to a decision period later and lower.");
    s.number("terminal_tolerance_pct", &Params::terminal_tolerance_pct, "%", "Tolerance of terminal: equal.")
        .def(0.05)
        .ge(0)
        .le(100);
    s.choice(
         "battery_limits", &Params::battery_limits, {"penalty", "infeasible", "clamp"},
         "A decision that asks the battery beyond its limits: penalty (the battery delivers what it can and each kWh "
         "it "
         "cannot give costs unmet_cost kWh of fuel: the run misses the trace by it), infeasible (MODEL.md's problem "
         "statement for the parallel example), or clamp (no cost: free energy, the old behaviour).")
        .def("penalty")
        .reason(
            "The run keeps within the limits by missing the trace; a plan that could avoid that must see its cost.");
    s.number("unmet_cost", &Params::unmet_cost, "kWh/kWh",
             "Fuel energy charged per kWh of traction the battery cannot give (battery_limits penalty).")
        .def(100.0)
        .ge(0)
        .le(1e6)
        .reason(
            "Far above any gen-set's fuel per electric kWh (about 4 at 26 % efficiency): the plan keeps the trace "
            "wherever "
            "some decision can; finite, so a trip with peaks nothing can carry still has a plan.");
    s.choice("forward", &Params::forward, {"lookahead", "policy"},
             "The run's decisions: lookahead (each control's cost plus the next stage's cost-to-go at the run's own "
             "SOC) or "
             "policy (the stored decision of the nearest grid state).")
        .def("lookahead")
        .reason(
            "The nearest grid state's decision drifts from the plan on coarse grids; looking a stage ahead from the "
            "true SOC follows it (falls back to policy when keeping every stage's cost-to-go would exceed 160 MB).");
    s.boolean("model_start", &Params::model_start,
              "Plan with the powertrain's modes (a gen-set's start transient, warm-up): adds the mode to the state.")
        .def(true)
        .reason(
            "The forward simulation warms the gen-set up after every start; ignoring it makes the plan optimistic.");
    // (issue 15, threads) Kept apart so it carries over into a rewritten plugin as it is.
    s.integer("threads", &Params::threads, "",
              "Threads for the backward pass (0 = the run's share of the cores: HEVSIM_THREADS when set, else every "
              "core, or cores / jobs in a matrix).")
        .def(0)
        .ge(0)
        .le(1024)
        .reason(
            "The solution is bit-identical for any count (tests/unit/test_dp_core.cpp), so the default uses what the "
            "run "
            "may use; a matrix divides the cores among its jobs itself.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_min_pct < p.soc_max_pct))
        out.error("soc_min_pct", "must be below soc_max_pct = " + format_number(p.soc_max_pct) + " (got " +
                                     format_number(p.soc_min_pct) + ")");
      if (p.controls.size() > 250)
        out.error("controls", "at most 250 controls (got " + std::to_string(p.controls.size()) + ")");
      // Grid size before anything is allocated (the stages are checked in check_plant()).
      if (p.soc_min_pct < p.soc_max_pct &&
          (p.soc_max_pct - p.soc_min_pct) / p.soc_resolution_pct + 1 > hevsim::limits::kDpSocPoints)
        out.error("soc_resolution_pct",
                  "gives " + format_number(std::floor((p.soc_max_pct - p.soc_min_pct) / p.soc_resolution_pct) + 1) +
                      " SOC points on " + format_number(p.soc_min_pct) + " .. " + format_number(p.soc_max_pct) +
                      " %, more than the limit of " + std::to_string(hevsim::limits::kDpSocPoints) + " (got " +
                      format_number(p.soc_resolution_pct) + ")");
      if (p.terminal_soc_pct >= 0 && (p.terminal_soc_pct < p.soc_min_pct || p.terminal_soc_pct > p.soc_max_pct))
        out.error("terminal_soc_pct", "must lie in the SOC window " + format_number(p.soc_min_pct) + " .. " +
                                          format_number(p.soc_max_pct) + " (got " + format_number(p.terminal_soc_pct) +
                                          ")");
      if (p.control_unit != "native")
        for (std::size_t i = 0; i < p.controls.size(); ++i)
          if (!(p.controls[i] >= 0))
            out.error("controls[" + std::to_string(i) + "]", "must be >= 0 (got " + format_number(p.controls[i]) + ")");
      if (p.control_unit == "dsoc_pct" && p.controls.empty())
        out.error("controls", "control_unit dsoc_pct needs the dSOC values in `controls` (got an empty list)");
    });
    return s;
  }

  DpStrategy(const Params& p, hevsim::Context& ctx) : p_(p), log_(ctx.log()), run_threads_(ctx.threads()) {
    const double dt = ctx.time_step_s();
    const double spp = p.decision_period_s / dt;
    if (std::fabs(spp - std::round(spp)) > 1e-9)
      throw hevsim::ConfigError(hevsim::Mark{}, "strategy.decision_period_s",
                                "must be a whole number of time steps of " + format_number(dt) + " s (got " +
                                    format_number(p.decision_period_s) + ")");
    spp_ = static_cast<std::size_t>(std::llround(spp));
  }

  /// Before the run: a battery and a usable control set are needed; each control outside the
  /// control variable's range (prepare() drops it) is reported with its reason; a grid of SOC
  /// points x stages x modes beyond limits::kDpGridPoints is refused.
  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    const ControlSet cs = control_set(plan);
    if (!cs.error.empty()) {
      report.error(p_.controls.empty() ? "type" : "controls", cs.error);
      return;
    }
    // Why a warning, not an error: the paper's set is meant to be cut to what the gen-set delivers.
    const std::string unit = plan.controls.front().unit;
    for (const auto& d : cs.dropped.elements()) {
      const double u = d.find("control")->number(), x = d.find("value")->number();
      std::size_t i = 0;
      while (i < p_.controls.size() && p_.controls[i] != u) ++i;
      const std::string what = p_.control_unit == "dsoc_pct"
                                   ? format_number(u) + " % of " + format_number(plan.battery->capacity_kwh()) +
                                         " kWh per " + format_number(p_.decision_period_s) +
                                         " s = " + format_number(std::round(x * 100) / 100) + " " + unit
                                   : format_number(x) + " " + unit;
      report.warning(i < p_.controls.size() ? "controls[" + std::to_string(i) + "]" : "controls",
                     "control " + what + " is dropped: " + d.find("reason")->string());
    }
    bool any_on = false;
    for (const auto& c : cs.set) any_on = any_on || c.value[0] != 0.0;
    if (!any_on && !cs.dropped.elements().empty())
      report.warning("controls", "every control but 0 is dropped, so the DP can only choose 0" +
                                     std::string(p_.control_unit == "dsoc_pct"
                                                     ? " (dsoc_pct controls scale with 1 / decision_period_s)"
                                                     : ""));
    // Without a battery the state is the mode alone (dp_modes.hpp): no SOC grid to bound.
    const double points =
        plan.battery ? std::floor((p_.soc_max_pct - p_.soc_min_pct) / p_.soc_resolution_pct + 1e-9) + 1 : 1.0;
    const double stages = std::ceil(static_cast<double>(plan.intervals) * plan.dt_s / p_.decision_period_s);
    const double modes = p_.model_start && plan.powertrain ? static_cast<double>(plan.powertrain->modes()) : 1.0;
    if (points * stages * modes > static_cast<double>(hevsim::limits::kDpGridPoints))
      report.error("soc_resolution_pct",
                   format_number(points) + " SOC points x " + format_number(stages) + " stages x up to " +
                       format_number(modes) + " modes = " + format_number(points * stages * modes) +
                       " grid points, more than the limit of " + std::to_string(hevsim::limits::kDpGridPoints) +
                       " (a coarser soc_resolution_pct or a longer decision_period_s)");
    // The stage table: every (stage, mode, control) keeps its cost and its steps' battery powers.
    const double table = stages * modes * static_cast<double>(cs.set.size());
    if (table > static_cast<double>(hevsim::limits::kDpStageControls))
      report.error(p_.controls.empty() ? "type" : "controls",
                   format_number(stages) + " stages x up to " + format_number(modes) + " modes x " +
                       std::to_string(cs.set.size()) + " controls = " + format_number(table) +
                       " stage evaluations, more than the limit of " +
                       std::to_string(hevsim::limits::kDpStageControls) +
                       " (fewer controls or a longer decision_period_s)");
  }

  void prepare(const hevsim::Plan& plan) override {
    const auto t0 = std::chrono::steady_clock::now();
    modes_only_ = !plan.battery;
    if (modes_only_) {
      prepare_modes_only(plan);
      solve_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    pt_ = plan.powertrain;
    obd_ = plan.obd;
    const hevsim::Battery& batt = *plan.battery;
    dt_ = plan.dt_s;
    const std::size_t n = plan.intervals;
    build_controls(plan);
    pt_->plan_controls(set_);
    const double obd_kw = plan.obd ? plan.obd->planned_energy_kwh(p_.decision_period_s) * 3600.0 / dt_ : 0.0;
    obd_kw_ = obd_kw;

    // CD phase (scope cs_only): predicted with the least-fuel control, up to the next period
    // boundary after SOC falls below the threshold, so stages align with OBD intervals.
    double soc = batt.soc_pct();
    std::size_t k = 0, mode = 0;
    cs_entry_ = n;
    if (p_.scope == "cs_only") {
      bool ran = false;
      auto cd_step = [&](std::size_t kk) {
        hevsim::Flows f;
        pt_->evaluate(kk, mode, set_[cd_control(kk, mode)], f);
        ran = ran || runs(f.engine);
        const bool period_end = (kk + 1) % spp_ == 0;
        double next = soc;
        // Limits apply as in the run (an unmet peak is recorded there, not an error).
        batt.predict(soc, f.battery_kw + (period_end && !ran ? obd_kw : 0.0), dt_, next);
        if (period_end) ran = false;
        soc = next;
        mode = p_.model_start ? f.mode_after : 0;
      };
      for (; k < n; ++k) {
        if (soc < p_.cs_threshold_pct) break;
        cd_step(k);
      }
      cs_entry_ = k;
      cs_entry_soc_ = soc;
      for (; k < n && k % spp_ != 0; ++k) cd_step(k);
    } else {
      cs_entry_ = 0;
      cs_entry_soc_ = soc;
    }
    k0_ = k;
    start_soc_ = soc;
    // Each control's fuel at the first planned interval, in the mode it runs in steadily: for a
    // series gen-set its steady fuel (the summary reports it, so a plan can be checked by hand:
    // bench/dp_numpy.py solves the same problem from it).
    first_fuel_kw_.assign(set_.size(), std::nan(""));
    if (k0_ < n)
      for (std::size_t u = 0; u < set_.size(); ++u) {
        hevsim::Flows f;
        pt_->evaluate(k0_, pt_->running_mode(set_[u]), set_[u], f);
        if (f.feasible) first_fuel_kw_[u] = f.fuel_kw;
      }
    stages_ = (n - k0_ + spp_ - 1) / spp_;
    solved_ = false;
    if (stages_ == 0 || cs_entry_ >= n) {
      log_.info("strategy.dp: the trip never leaves CD; nothing to optimise");
      return;
    }
    if (start_soc_ < p_.soc_min_pct - 1e-9 || start_soc_ > p_.soc_max_pct + 1e-9)
      throw RuntimeError("strategy.dp: the DP starts at t = " + format_number(plan.time_s[k0_]) + " s with SOC " +
                         format_number(start_soc_) + " %, outside the window " + format_number(p_.soc_min_pct) +
                         " .. " + format_number(p_.soc_max_pct) + " %");
    build_stages(n, mode);

    Grid g;
    g.x0 = p_.soc_min_pct;
    g.dx = p_.soc_resolution_pct;
    g.n = static_cast<std::size_t>(std::floor((p_.soc_max_pct - p_.soc_min_pct) / g.dx + 1e-9)) + 1;
    const double target = p_.terminal_soc_pct >= 0              ? p_.terminal_soc_pct
                          : p_.terminal_reference == "cs_entry" ? cs_entry_soc_
                                                                : start_soc_;
    target_ = target;
    std::vector<double> grid_x(g.n);
    for (std::size_t i = 0; i < g.n; ++i) grid_x[i] = g.at(i);
    // The grid states' OCV, resistance and limits are computed once, in the prepared table.
    batt_ = &batt;
    strict_limits_ = p_.battery_limits == "infeasible";  // once: advance() runs for every tile and control
    penalty_limits_ = p_.battery_limits == "penalty";
    from_grid_ = batt.prepare_states(grid_x.data(), g.n);
    // Eq. (14): grid states from top_from on may only use a zero control.
    top_from_ = g.n;
    if (p_.top_rule)
      for (std::size_t i = 0; i < g.n && top_from_ == g.n; ++i)
        if (grid_x[i] + p_.top_rule_margin_pct >= p_.soc_max_pct - 1e-12) top_from_ = i;
    // The highest battery power every grid state gives: below it no step can be beyond the limits.
    safe_kw_ = kInf;
    for (double x : grid_x) safe_kw_ = std::min(safe_kw_, batt.predict_step(x, 1e18, dt_).power_kw);
    const std::size_t M = modes_;
    auto at = [this](std::size_t s, std::size_t m, std::size_t u) -> const StageControl& { return stage(s, m, u); };
    auto next_range_extra = [this](std::size_t s, std::size_t m, std::size_t u, std::size_t first, std::size_t count,
                                   double* out, double* extra) {
      return advance(stage(s, m, u), out, count, from_grid_.get(), first, extra);
    };
    auto next_one = [this](std::size_t s, std::size_t m, std::size_t u, double x) {
      double extra = 0;
      advance(stage(s, m, u), &x, 1, nullptr, 0, &extra);
      return x;
    };
    auto cost = [&](std::size_t s, std::size_t m, std::size_t u) { return at(s, m, u).cost; };
    auto next_mode = [&](std::size_t s, std::size_t m, std::size_t u) { return at(s, m, u).next_mode; };
    Problem P;
    P.grid = g;
    P.stages = stages_;
    P.modes = M;
    P.controls = set_.size();
    P.next_range_extra = next_range_extra;
    // Eq. (14): generating controls are not admissible from top_from_ on.
    P.admissible_below = [this, n = g.n](std::size_t, std::size_t, std::size_t u) {
      return set_[u].value[0] > 0 ? top_from_ : n;
    };
    P.transition = [this](std::size_t s, std::size_t m, std::size_t u) {
      return transition_[(s * modes_ + m) * set_.size() + u];
    };
    P.next_one = next_one;
    // Why a limit: the forward pass that looks a stage ahead keeps every stage's cost-to-go.
    lookahead_ = p_.forward == "lookahead" &&
                 static_cast<double>(stages_ + 1) * static_cast<double>(M) * static_cast<double>(g.n) <= kKeepLimit;
    P.keep_cost_to_go = lookahead_;
    P.cost = cost;
    P.next_mode = next_mode;
    // (issue 15, threads) The scenario's count, else the run's share of the cores (Context::threads).
    P.threads = static_cast<std::size_t>(p_.threads > 0 ? static_cast<unsigned>(p_.threads) : run_threads_);
    // Shared with other solves running at once, unless the count was asked for (threads:, HEVSIM_THREADS).
    P.share_cores = p_.threads == 0 && std::getenv("HEVSIM_THREADS") == nullptr;
    if (p_.terminal == "at_least") P.terminal_low = target;
    if (p_.terminal == "equal") {
      P.terminal_low = target - p_.terminal_tolerance_pct;
      P.terminal_high = target + p_.terminal_tolerance_pct;
    }
    sol_ = solve_problem(P);
    // Predicted cost from the actual start SOC and mode (fuel plus any unmet-energy price), and the
    // plan's own path from there: its fuel, the traction energy it leaves unmet, its final SOC.
    predicted_cost_kwh_ = value_at(sol_, start_mode_, start_soc_);
    rollout();
    infeasible_total_ = 0;
    first_all_infeasible_ = -1;
    // The root of an infeasible problem is the latest stage from which no state works (everything
    // before it is infeasible because of it).
    for (std::size_t s = 0; s < stages_; ++s) {
      infeasible_total_ += sol_.infeasible_states[s];
      if (sol_.infeasible_states[s] == g.n * sol_.modes) first_all_infeasible_ = static_cast<long>(s);
    }
    solve_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!(predicted_cost_kwh_ < kInf)) {
      std::string where;
      if (first_all_infeasible_ >= 0) {
        const std::size_t a = k0_ + static_cast<std::size_t>(first_all_infeasible_) * spp_;
        where = "; from t = " + format_number(plan.time_s[a]) + " s on, no SOC in " + format_number(p_.soc_min_pct) +
                " .. " + format_number(p_.soc_max_pct) +
                " % can stay in the window and meet the terminal constraint (first infeasible time)";
      }
      throw RuntimeError("strategy.dp: no feasible schedule from SOC " + format_number(start_soc_) +
                         " % at t = " + format_number(plan.time_s[k0_]) + " s: the SOC window " +
                         format_number(p_.soc_min_pct) + " .. " + format_number(p_.soc_max_pct) +
                         " % is too tight for the load with these controls" + where);
    }
    solved_ = true;
    fallbacks_ = 0;
    std::ostringstream os;
    os << "strategy.dp: " << stages_ << " stages x " << g.n << " SOC points x " << set_.size() << " controls x " << M
       << " modes solved in " << solve_seconds_ << " s (" << sol_.kernel << " kernel); predicted fuel "
       << predicted_fuel_kwh_ << " kWh";
    log_.info(os.str());
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    hevsim::StrategyOutput out;
    const std::size_t k = in.step;
    if (k == 0) {
      cs_actual_ = -1;
      u_ = 0;
    }
    // Mode: CS from the first step below the threshold (or from the start for whole_trip).
    if (cs_actual_ < 0 && (p_.scope == "whole_trip" || in.soc_pct < p_.cs_threshold_pct))
      cs_actual_ = static_cast<long>(k);
    out.mode = cs_actual_ >= 0 ? 1 : 0;
    if (!solved_ || k < k0_) {
      out.control = set_.empty() ? hevsim::Control{} : set_[cd_control(k, p_.model_start ? in.powertrain_mode : 0)];
      return out;
    }
    if (modes_only_) {
      if (k % spp_ == 0) {
        const auto it = dense_.find(p_.model_start ? in.powertrain_mode : 0);
        const std::uint8_t u = it == dense_.end() ? 255 : mode_policy_.u[(k / spp_) * modes_ + it->second];
        fallbacks_ += u == 255 ? 1 : 0;
        u_ = u == 255 ? 0 : u;
      }
      out.control = set_[u_];
      return out;
    }
    if ((k - k0_) % spp_ == 0) {
      const std::size_t s = (k - k0_) / spp_;
      const Grid& g = sol_.grid;
      const double idx = std::clamp((in.soc_pct - g.x0) / g.dx, 0.0, static_cast<double>(g.n - 1));
      const std::size_t i0 = static_cast<std::size_t>(std::llround(idx));
      std::size_t m = 0;
      if (p_.model_start) {
        const auto it = dense_.find(in.powertrain_mode);
        if (it != dense_.end())
          m = it->second;
        else
          ++fallbacks_;
      }
      Policy::Index u = lookahead_ ? best_ahead(s, m, in.soc_pct) : Policy::kNone;
      if (u == Policy::kNone) u = sol_.u(s, i0, m);
      if (u == Policy::kNone) {
        // Nearest grid state with a feasible decision (the simulated SOC drifted off the plan).
        ++fallbacks_;
        for (std::size_t d = 1; d < g.n && u == Policy::kNone; ++d) {
          if (i0 + d < g.n) u = sol_.u(s, i0 + d, m);
          if (u == Policy::kNone && i0 >= d) u = sol_.u(s, i0 - d, m);
        }
        if (u == Policy::kNone) u = 0;
      }
      u_ = u;
    }
    out.control = set_[u_];
    return out;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["scope"] = p_.scope;
    j["controls_reading"] = p_.controls_reading;
    j["control_variable"] = var_name_;
    hevsim::Json c = hevsim::Json::array();
    for (std::size_t u = 0; u < set_.size(); ++u) {
      hevsim::Json cj = hevsim::Json::object();
      cj["control"] = control_value_[u];
      cj["value"] = set_[u].value[0];
      if (joint_vars_ > 0) {
        hevsim::Json v = hevsim::Json::array();
        for (std::size_t i = 0; i < joint_vars_; ++i) v.push_back(set_[u].value[i]);
        cj["values"] = v;
      }
      if (var_unit_ == "kW") cj["power_kw"] = set_[u].value[0];
      if (u < first_fuel_kw_.size() && first_fuel_kw_[u] == first_fuel_kw_[u])
        cj["fuel_kw_at_start"] = first_fuel_kw_[u];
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
    j["terminal_reference"] = p_.terminal_soc_pct >= 0 ? std::string("terminal_soc_pct") : p_.terminal_reference;
    j["terminal_target_pct"] = target_;
    j["predicted_cs_entry_soc_pct"] = cs_entry_soc_;
    j["stages"] = static_cast<unsigned long>(stages_);
    j["soc_points"] = static_cast<unsigned long>(sol_.grid.n);
    j["modes"] = static_cast<unsigned long>(modes_);
    j["evaluations"] = static_cast<unsigned long>(sol_.evaluations);
    j["threads"] = static_cast<unsigned long>(sol_.threads);  // the backward pass's (results do not depend on it)
    j["infeasible_states"] = static_cast<unsigned long>(infeasible_total_);
    if (first_all_infeasible_ >= 0) j["first_all_infeasible_stage"] = first_all_infeasible_;
    j["policy_fallbacks"] = static_cast<unsigned long>(fallbacks_);
    j["forward"] = lookahead_ ? "lookahead" : "policy";
    j["predicted_cost_kwh"] = solved_ ? predicted_cost_kwh_ : 0.0;
    j["predicted_fuel_kwh"] = solved_ ? predicted_fuel_kwh_ : 0.0;
    j["predicted_unmet_kwh"] = solved_ ? predicted_unmet_kwh_ : 0.0;
    j["predicted_final_soc_pct"] = solved_ ? predicted_final_soc_ : 0.0;
    return j;
  }

 private:
  /// One (stage, mode, control): its steps' battery powers, fuel cost and the mode after it.
  struct StageControl {
    std::size_t first_power = 0, steps = 0, next_mode = 0;
    double cost = 0;  ///< kWh of fuel; +inf when the control is not admissible in this stage
  };

  static constexpr double kKeepLimit = 2e7;  // doubles of kept cost-to-go (160 MB)
  const StageControl& stage(std::size_t s, std::size_t m, std::size_t u) const {
    return stage_[(s * modes_ + m) * set_.size() + u];
  }

  /// Runs `count` states through a stage under one control: the battery plugin's own prediction,
  /// step by step. With `table`, the states are grid states first .. first + count - 1 and their
  /// first step uses the prepared table; the stage's later steps (off the grid) use
  /// predict_many(). Power beyond the battery's limits: under `clamp` the battery delivers what it
  /// can; under `infeasible` the transition is infeasible (NaN); under `penalty` (discharge side:
  /// the run misses the trace by it) extra[i] gets unmet_cost x the energy. Returns whether any
  /// extra is not 0. Thread-safe (strategy.dp's backward pass calls it from several threads).
  bool advance(const StageControl& sc, double* x, std::size_t count, const hevsim::BatteryStepTable* table,
               std::size_t first, double* extra) const {
    const double* pw = &powers_[sc.first_power];
    const bool strict = strict_limits_, penalty = penalty_limits_;
    thread_local std::vector<double> unmet;
    bool any = false;  // extra[] is written (zeroed first) once a state has a price: most tiles have none
    for (std::size_t j = 0; j < sc.steps; ++j) {
      // Why the bound: within it no state can be beyond its limits, and the fast paths apply.
      const bool maybe = strict || (penalty && pw[j] > safe_kw_);
      if (!maybe) {
        if (j == 0 && table)
          table->step(pw[0], dt_, first, count, x);
        else
          batt_->predict_many(x, count, pw[j], dt_, x);
        continue;
      }
      unmet.resize(count);
      if (j == 0 && table) {
        table->step(pw[0], dt_, first, count, x, unmet.data());
      } else {
        for (std::size_t i = 0; i < count; ++i) {
          unmet[i] = 0;
          if (!(x[i] == x[i])) continue;
          const hevsim::BatteryStep b = batt_->predict_step(x[i], pw[j], dt_);
          x[i] = b.soc_pct;
          unmet[i] = b.unmet_kw;
        }
      }
      for (std::size_t i = 0; i < count; ++i) {
        if (unmet[i] == 0.0) continue;
        if (strict)
          x[i] = std::nan("");
        else if (unmet[i] > 0 && extra) {
          if (!any) std::fill(extra, extra + count, 0.0);
          any = true;
          extra[i] += p_.unmet_cost * unmet[i] * dt_ / 3600.0;
        }
      }
    }
    return any;
  }

  /// The forward pass's decision at the start of stage s from mode m at the run's own SOC: every
  /// admissible control's cost, plus the next stage's cost-to-go at where it leads (first of
  /// equals); Policy::kNone when none is finite.
  Policy::Index best_ahead(std::size_t s, std::size_t m, double soc) const {
    Policy::Index best = Policy::kNone;
    double jbest = kInf;
    for (std::size_t u = 0; u < set_.size(); ++u) {
      const StageControl& sc = stage(s, m, u);
      if (!(sc.cost < kInf)) continue;
      if (p_.top_rule && set_[u].value[0] > 0 && soc + p_.top_rule_margin_pct >= p_.soc_max_pct - 1e-12)
        continue;  // eq. (14)
      double x = soc, extra = 0;
      advance(sc, &x, 1, nullptr, 0, &extra);
      if (!(x >= p_.soc_min_pct - 1e-9 && x <= p_.soc_max_pct + 1e-9)) continue;
      const double j = sc.cost + extra + value_at_stage(sol_, s + 1, sc.next_mode, x);
      if (j < jbest) {
        jbest = j;
        best = static_cast<Policy::Index>(u);
      }
    }
    return best;
  }

  /// The plan's path from the start: the decisions the run would take on the plan's own SOC.
  void rollout() {
    predicted_fuel_kwh_ = predicted_unmet_kwh_ = 0;
    double x = start_soc_;
    std::size_t m = start_mode_;
    const Grid& g = sol_.grid;
    for (std::size_t s = 0; s < stages_ && predicted_cost_kwh_ < kInf; ++s) {
      Policy::Index u = lookahead_ ? best_ahead(s, m, x) : Policy::kNone;
      if (u == Policy::kNone) {
        const double idx = std::clamp((x - g.x0) / g.dx, 0.0, static_cast<double>(g.n - 1));
        u = sol_.u(s, static_cast<std::size_t>(std::llround(idx)), m);
      }
      if (u == Policy::kNone) break;
      const StageControl& sc = stage(s, m, u);
      double extra = 0;
      advance(sc, &x, 1, nullptr, 0, &extra);
      predicted_fuel_kwh_ += sc.cost;
      predicted_unmet_kwh_ += p_.unmet_cost > 0 ? extra / p_.unmet_cost : 0.0;
      m = sc.next_mode;
    }
    predicted_final_soc_ = x;
  }

  bool runs(hevsim::EngineState e) const {
    return obd_ ? obd_->counts_as_running(e) : e == hevsim::EngineState::delivering;
  }

  ControlSet control_set(const hevsim::Plan& plan) const {
    ControlRequest req;
    req.control_unit = p_.control_unit;
    req.controls = p_.controls;
    req.control_levels = p_.control_levels;
    req.decision_period_s = p_.decision_period_s;
    return hevsim_dp::control_set(req, plan);
  }

  void build_controls(const hevsim::Plan& plan) {
    ControlSet cs = control_set(plan);
    if (!cs.error.empty()) throw RuntimeError("strategy.dp: " + cs.error);
    set_ = std::move(cs.set);
    control_value_ = std::move(cs.given);
    dropped_ = cs.dropped;
    const hevsim::ControlVariable& v0 = plan.controls.front();
    var_name_ = v0.name;
    var_unit_ = v0.unit;
    joint_vars_ = cs.joint ? plan.controls.size() : 0;
    for (std::size_t i = 1; i < joint_vars_; ++i) var_name_ += "," + plan.controls[i].name;  // "speed,torque"
  }

  /// No battery (a conventional car): the whole trip, the state is the mode alone (dp_modes.hpp).
  void prepare_modes_only(const hevsim::Plan& plan) {
    pt_ = plan.powertrain;
    obd_ = plan.obd;
    dt_ = plan.dt_s;
    build_controls(plan);
    pt_->plan_controls(set_);
    obd_kw_ = 0;  // Why: OBD spins draw from an HV battery; without one the engine's own drag covers it
    k0_ = cs_entry_ = 0;
    stages_ = (plan.intervals + spp_ - 1) / spp_;
    solved_ = false;
    if (stages_ == 0) return;
    build_stages(plan.intervals, 0);
    mode_policy_ = hevsim_dp::solve_modes(
        stages_, modes_, set_.size(), [&](std::size_t s, std::size_t m, std::size_t u) { return stage(s, m, u).cost; },
        [&](std::size_t s, std::size_t m, std::size_t u) { return stage(s, m, u).next_mode; });
    predicted_cost_kwh_ = predicted_fuel_kwh_ = mode_policy_.cost_to_go[start_mode_];
    if (!(predicted_cost_kwh_ < kInf))
      throw RuntimeError("strategy.dp: no admissible control sequence for powertrain '" + plan.powertrain_type +
                         "' over the trip (some interval admits none of the controls)");
    solved_ = true;
    fallbacks_ = 0;
    log_.info("strategy.dp: " + std::to_string(stages_) + " stages x " + std::to_string(set_.size()) + " controls x " +
              std::to_string(modes_) + " modes, no battery: predicted fuel " + format_number(predicted_fuel_kwh_) +
              " kWh");
  }

  /// The charge-depleting choice at interval k from mode m: the admissible control with the least
  /// fuel power (the first of equals).
  std::size_t cd_control(std::size_t k, std::size_t m) const {
    std::size_t best = 0;
    double fbest = kInf;
    for (std::size_t u = 0; u < set_.size(); ++u) {
      hevsim::Flows f;
      pt_->evaluate(k, m, set_[u], f);
      if (f.feasible && f.fuel_kw < fbest) {
        fbest = f.fuel_kw;
        best = u;
      }
    }
    return best;
  }

  /// The powertrain's evaluation of every (stage, mode, control), with the modes reachable at
  /// stage boundaries from the mode at the DP's start numbered densely.
  void build_stages(std::size_t n, std::size_t start_mode) {
    dense_.clear();
    std::vector<std::size_t> modes_of;  // dense -> powertrain mode
    auto dense = [&](std::size_t m) {
      const auto it = dense_.find(m);
      if (it != dense_.end()) return it->second;
      const std::size_t d = modes_of.size();
      dense_[m] = d;
      modes_of.push_back(m);
      return d;
    };
    start_mode_ = dense(p_.model_start ? start_mode : 0);
    // Reachability: every stage is evaluated from every mode seen so far, so that one table serves
    // all stages (a mode first reached late adds its rows for all stages below).
    struct Raw {
      std::vector<double> powers;
      double cost = 0;
      std::size_t next = 0;
      bool feasible = true;
    };
    std::vector<std::vector<Raw>> raw;  // per dense mode: stages * controls
    const std::size_t C = set_.size();
    auto eval_mode = [&](std::size_t dm) {
      std::vector<Raw> rows(stages_ * C);
      const std::size_t pm = modes_of[dm];
      for (std::size_t s = 0; s < stages_; ++s) {
        const std::size_t a = k0_ + s * spp_, b = std::min(n, a + spp_);
        for (std::size_t u = 0; u < C; ++u) {
          Raw& r = rows[s * C + u];
          std::size_t m = p_.model_start ? pm : pt_->running_mode(set_[u]);
          bool ran = false;
          // Fuel in runs of equal power (count x dt x power), as a stage of whole steps sums it.
          double run_kw = 0, run_s = 0, fuel_kj = 0;
          for (std::size_t kk = a; kk < b; ++kk) {
            hevsim::Flows f;
            pt_->evaluate(kk, m, set_[u], f);
            if (!f.feasible) r.feasible = false;
            ran = ran || runs(f.engine);
            r.powers.push_back(f.battery_kw);
            if (f.fuel_kw != run_kw) {
              fuel_kj += run_s * run_kw;
              run_kw = f.fuel_kw;
              run_s = 0;
            }
            run_s += dt_;
            m = p_.model_start ? f.mode_after : pt_->running_mode(set_[u]);
          }
          fuel_kj += run_s * run_kw;
          if (!ran && (b - k0_) % spp_ == 0) r.powers.back() += obd_kw_;
          r.cost = r.feasible ? fuel_kj / 3600.0 : kInf;
          r.next = p_.model_start ? m : 0;
        }
      }
      return rows;
    };
    for (std::size_t dm = 0; dm < modes_of.size(); ++dm) {
      raw.push_back(eval_mode(dm));
      // May append modes: the loop then covers them. Why the last stage apart: after it only the
      // terminal constraint counts, the same in every mode, so its modes need no rows of their own.
      std::vector<Raw>& rows = raw.back();
      for (std::size_t i = 0; i < rows.size(); ++i) rows[i].next = i / C + 1 < stages_ ? dense(rows[i].next) : 0;
    }
    modes_ = modes_of.size();
    stage_.assign(stages_ * modes_ * C, StageControl{});
    powers_.clear();
    for (std::size_t s = 0; s < stages_; ++s)
      for (std::size_t m = 0; m < modes_; ++m)
        for (std::size_t u = 0; u < C; ++u) {
          const Raw& r = raw[m][s * C + u];
          StageControl& sc = stage_[(s * modes_ + m) * C + u];
          sc.first_power = powers_.size();
          sc.steps = r.powers.size();
          sc.cost = r.cost;
          sc.next_mode = r.next;
          powers_.insert(powers_.end(), r.powers.begin(), r.powers.end());
        }
    // Equal transitions within a stage (the same battery powers; eq. 14's top rule is apart, in
    // Problem::admissible_below), e.g. a start from off that spends the stage warming up draws
    // what staying off draws: the solver computes each once (Problem::transition).
    transition_.assign(stage_.size(), 0);
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> seen;  // powers' hash -> first uses
    for (std::size_t s = 0; s < stages_; ++s) {
      seen.clear();
      for (std::size_t i = s * modes_ * C; i < (s + 1) * modes_ * C; ++i) {
        const StageControl& a = stage_[i];
        const auto p0 = powers_.begin() + static_cast<long>(a.first_power), p1 = p0 + static_cast<long>(a.steps);
        std::uint64_t h = 1469598103934665603ull ^ a.steps;  // FNV-1a over the powers' bits
        for (auto p = p0; p != p1; ++p) {
          std::uint64_t bits;
          std::memcpy(&bits, &*p, sizeof bits);
          h = (h ^ bits) * 1099511628211ull;
        }
        transition_[i] = i;
        std::vector<std::size_t>& same_hash = seen[h];
        for (std::size_t j : same_hash) {
          const StageControl& b = stage_[j];
          if (a.steps == b.steps && std::equal(p0, p1, powers_.begin() + static_cast<long>(b.first_power))) {
            transition_[i] = j;
            break;
          }
        }
        if (transition_[i] == i) same_hash.push_back(i);
      }
    }
  }

  Params p_;
  hevsim::Logger& log_;
  unsigned run_threads_;
  std::vector<double> first_fuel_kw_;  // per control: its fuel at the first planned interval (running mode)
  const hevsim::Powertrain* pt_ = nullptr;
  const hevsim::ObdScheduler* obd_ = nullptr;
  std::size_t spp_ = 1, k0_ = 0, stages_ = 0, cs_entry_ = 0, modes_ = 1, infeasible_total_ = 0, fallbacks_ = 0,
              start_mode_ = 0;
  long first_all_infeasible_ = -1, cs_actual_ = -1;
  double dt_ = 1, start_soc_ = 0, cs_entry_soc_ = 0, predicted_cost_kwh_ = 0, predicted_unmet_kwh_ = 0,
         predicted_final_soc_ = 0, target_ = 0, predicted_fuel_kwh_ = 0, solve_seconds_ = 0, obd_kw_ = 0;
  std::vector<hevsim::Control> set_;
  std::vector<double> control_value_;
  std::string var_name_, var_unit_;
  std::size_t joint_vars_ = 0;  // the variables of declared joint points (0: none declared)
  hevsim::Json dropped_ = hevsim::Json::array();
  std::vector<StageControl> stage_;
  std::vector<double> powers_;
  std::vector<std::size_t> transition_;       // per (stage, mode, control): the first with the same transition
  std::map<std::size_t, std::size_t> dense_;  // powertrain mode -> DP mode
  const hevsim::Battery* batt_ = nullptr;
  std::unique_ptr<hevsim::BatteryStepTable> from_grid_;  // the grid's prepared states (this run)
  std::size_t top_from_ = 0;
  double safe_kw_ = kInf;
  bool strict_limits_ = false, penalty_limits_ = false;  // battery_limits: infeasible, penalty
  bool lookahead_ = false;
  Solution sol_;
  hevsim_dp::ModePolicy mode_policy_;  // the plan without a battery
  bool solved_ = false, modes_only_ = false;
  Policy::Index u_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(
    hevsim::Strategy, DpStrategy, "strategy.dp",
    "Dynamic programming over SOC (paper eq. 9-16) on any powertrain's controls, then a forward run of its policy")
