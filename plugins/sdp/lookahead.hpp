#pragma once
// strategy.sdp's `decision: lookahead` (docs/sdp.md#strategysdp): a one-step lookahead on the
// policy's value function. Instead of the trained decision, which prices the step with the mean
// flows of the driving state's training intervals, it prices the step with the interval's own
// flows (the powertrain's evaluate() at this interval: its requested load, nothing later) and the
// battery's own prediction, and adds the policy's expected value of where that leads:
//   Q(u) = c(P_fuel(u), x, x'(u), unmet(u)) + gamma E(s, m'(u), x'(u)),
//   E(s, m', y) = sum_s' P(s -> s') V(s', m', y)
// with c the trainer's step cost (sdp/model.hpp's Costs), P the chain's estimate (counts / visits)
// and V the value the trainer solved (relative values for the average criterion; the gain is the
// same for every u and does not change the minimiser), interpolated linearly in SOC and clamped
// to the grid. Ties go to the lowest control index; no feasible control: the trained decision.
#include <algorithm>
#include <cstddef>
#include <hevsim/roles.hpp>
#include <limits>
#include <vector>

#include "policy_file.hpp"

namespace hevsim_sdp {

class Lookahead {
 public:
  /// E per (s, m', i) from the policy's chain and value function.
  explicit Lookahead(const Policy& p) : p_(p) {
    const std::size_t n = p.soc_points, M = p.modes;
    expected_.assign(p.states * M * n, 0.0);
    for (std::size_t s = 0; s < p.states; ++s) {
      const double visits = static_cast<double>(p.visits[s]);
      for (std::size_t j = p.transition_row[s]; j < p.transition_row[s + 1]; ++j) {
        const double pr = static_cast<double>(p.transition_count[j]) / visits;
        const double* v = &p.value_kwh[p.transition_col[j] * M * n];
        double* e = &expected_[s * M * n];
        for (std::size_t k = 0; k < M * n; ++k) e[k] += pr * v[k];
      }
    }
  }

  /// E(s, m, x), linear in SOC between grid points, x clamped to the grid.
  double expected(std::size_t s, std::size_t m, double x) const {
    const std::size_t n = p_.soc_points;
    const double dx = (p_.soc_max_pct - p_.soc_min_pct) / static_cast<double>(n - 1);
    const double f = std::min(std::max((x - p_.soc_min_pct) / dx, 0.0), static_cast<double>(n - 1));
    const std::size_t i = std::min(static_cast<std::size_t>(f), n - 2);
    const double t = f - static_cast<double>(i);
    const double* e = &expected_[(s * p_.modes + m) * n];
    return (1 - t) * e[i] + t * e[i + 1];
  }

  /// The trainer's cost of a step (kWh): fuel, unmet traction, the electricity price, the window.
  double cost(double fuel_kw, double x, double x_next, double unmet_kw, double dt_s) const {
    const double h = dt_s / 3600.0;
    double c = fuel_kw * h + p_.unmet_cost * std::max(0.0, unmet_kw) * h;
    c += p_.electricity_price * (x - x_next) / 100.0 * p_.battery_capacity_kwh;
    c += p_.window_penalty * (std::max(0.0, p_.window_low_pct - x_next) + std::max(0.0, x_next - p_.window_high_pct));
    return c;
  }

  /// The index of the control minimising Q at interval k from mode m and SOC x in driving state s;
  /// `fallback` when none is feasible.
  std::size_t decide(const hevsim::Powertrain& pt, const hevsim::Battery& bat, const std::vector<hevsim::Control>& u,
                     std::size_t k, std::size_t m, std::size_t s, double x, double dt_s, std::size_t fallback) const {
    double best = std::numeric_limits<double>::infinity();
    std::size_t arg = fallback;
    hevsim::Flows f;
    for (std::size_t j = 0; j < u.size(); ++j) {
      pt.evaluate(k, m, u[j], f);
      if (!f.feasible || f.mode_after >= p_.modes) continue;
      const hevsim::BatteryStep b = bat.predict_step(x, f.battery_kw, dt_s);
      const double q =
          cost(f.fuel_kw, x, b.soc_pct, b.unmet_kw, dt_s) + p_.discount_factor * expected(s, f.mode_after, b.soc_pct);
      if (q < best) best = q, arg = j;
    }
    return arg;
  }

 private:
  const Policy& p_;
  std::vector<double> expected_;
};

}  // namespace hevsim_sdp
