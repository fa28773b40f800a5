// The SDP's model of a plant (sdp/model.hpp).
#include "sdp/model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <hevsim/diagnostics.hpp>
#include <hevsim/text.hpp>
#include <stdexcept>

#include "dp/dp_threads.hpp"

namespace hevsim::sdp {

double Costs::operator()(double fuel_kw, double x, double x_next, double unmet_kw) const {
  const double h = dt_s / 3600.0;
  double c = fuel_kw * h + unmet_cost * std::max(0.0, unmet_kw) * h;
  c += electricity_price * (x - x_next) / 100.0 * capacity_kwh;
  c += window_penalty * (std::max(0.0, window_low_pct - x_next) + std::max(0.0, x_next - window_high_pct));
  return c;
}

namespace {

struct Sample {
  std::uint32_t trip, k;
};

/// One state's sums over its intervals, per (mode, control).
struct Sums {
  std::vector<double> fuel, battery;
  std::vector<std::size_t> feasible;
  std::vector<std::uint32_t> mode_after;
};

/// Evaluates one state's intervals in their order (so the sums do not depend on the threads).
void evaluate_state(const std::vector<Trip>& trips, const std::vector<Control>& controls, std::size_t modes,
                    const std::vector<Sample>& samples, Sums& out, double& wheel_kw) {
  const std::size_t U = controls.size();
  out.fuel.assign(modes * U, 0.0);
  out.battery.assign(modes * U, 0.0);
  out.feasible.assign(modes * U, 0);
  out.mode_after.assign(modes * U, 0);
  double wheel = 0;
  Flows f;
  for (const Sample& smp : samples) {
    const Trip& t = trips[smp.trip];
    const OperatingPoint p = operating_point(*t.demand, smp.k);
    wheel += std::max(0.0, p.wheel_power_kw);
    for (std::size_t m = 0; m < modes; ++m)
      for (std::size_t u = 0; u < U; ++u) {
        try {
          t.powertrain->evaluate_at(p, m, controls[u], f);
        } catch (const std::exception& e) {
          throw RuntimeError("evaluating the powertrain at interval " + std::to_string(smp.k) + " of training cycle '" +
                             t.name + "' (speed " + format_number(p.speed_mps) + " m/s, wheel power " +
                             format_number(p.wheel_power_kw) + " kW), mode " + std::to_string(m) + ", control " +
                             std::to_string(u) + ": " + e.what());
        }
        if (!f.feasible) continue;
        if (!std::isfinite(f.fuel_kw) || !std::isfinite(f.battery_kw) || f.fuel_kw < 0 || f.mode_after >= modes)
          throw RuntimeError("the powertrain gave fuel " + format_number(f.fuel_kw) + " kW, battery " +
                             format_number(f.battery_kw) + " kW, next mode " + std::to_string(f.mode_after) +
                             " at interval " + std::to_string(smp.k) + " of training cycle '" + t.name + "'");
        const std::size_t j = m * U + u;
        if (out.feasible[j] == 0) out.mode_after[j] = static_cast<std::uint32_t>(f.mode_after);
        out.fuel[j] += f.fuel_kw;
        out.battery[j] += f.battery_kw;
        ++out.feasible[j];
      }
  }
  wheel_kw = samples.empty() ? 0.0 : wheel / static_cast<double>(samples.size());
}

/// The state's rows of the table from its sums: allowed where feasible at every interval, else
/// where feasible at the most; none feasible at all: the fallback control only.
void finish_state(const Sums& sums, std::size_t n, std::size_t s, std::size_t fallback, StageTable& t) {
  const std::size_t U = t.controls;
  for (std::size_t m = 0; m < t.modes; ++m) {
    std::size_t most = 0;
    for (std::size_t u = 0; u < U; ++u) most = std::max(most, sums.feasible[m * U + u]);
    if (most < n) ++t.partial;
    for (std::size_t u = 0; u < U; ++u) {
      const std::size_t j = m * U + u, o = (s * t.modes + m) * U + u;
      const std::size_t k = sums.feasible[j];
      t.allowed[o] = most > 0 && k == most;
      t.fuel_kw[o] = k ? sums.fuel[j] / static_cast<double>(k) : 0.0;
      t.battery_kw[o] = k ? sums.battery[j] / static_cast<double>(k) : 0.0;
      t.mode_after[o] = k ? sums.mode_after[j] : static_cast<std::uint32_t>(m);
    }
    if (most == 0) {
      ++t.fallback;
      t.fallback_of[s * t.modes + m] = 1;
      t.allowed[(s * t.modes + m) * U + fallback] = 1;
    }
  }
}

}  // namespace

StageTable evaluate_states(const std::vector<Trip>& trips, const std::vector<Control>& controls, std::size_t states,
                           std::size_t modes, std::size_t fallback, unsigned threads) {
  if (controls.empty() || fallback >= controls.size()) throw std::invalid_argument("SDP: no controls");
  std::vector<std::vector<Sample>> of(states);
  for (std::size_t t = 0; t < trips.size(); ++t)
    for (std::size_t k = 0; k < trips[t].state.size(); ++k)
      of.at(trips[t].state[k]).push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(k)});
  StageTable out;
  out.states = states;
  out.modes = modes;
  out.controls = controls.size();
  const std::size_t n = states * modes * controls.size();
  out.fuel_kw.assign(n, 0.0);
  out.battery_kw.assign(n, 0.0);
  out.allowed.assign(n, 0);
  out.mode_after.assign(n, 0);
  out.wheel_kw.assign(states, 0.0);
  out.fallback_of.assign(states * modes, 0);
  std::vector<Sums> sums(states);
  std::atomic<std::size_t> next{0};
  hevsim_dp::threads::FirstError error;
  const std::size_t team =
      std::max<std::size_t>(1, std::min<std::size_t>(hevsim_dp::threads::resolve(threads), states));
  hevsim_dp::threads::run_team(team, [&](std::size_t) {
    for (std::size_t s; (s = next.fetch_add(1)) < states && !error.failed();) {
      try {
        evaluate_state(trips, controls, modes, of[s], sums[s], out.wheel_kw[s]);
      } catch (...) {
        error.record(s, std::current_exception());
      }
    }
  });
  error.rethrow_if_any();
  for (std::size_t s = 0; s < states; ++s) {
    finish_state(sums[s], of[s].size(), s, fallback, out);
    out.evaluations += of[s].size() * modes * controls.size();
  }
  return out;
}

Problem make_problem(const StageTable& t, const Chain& chain, const Battery& battery, const SocGrid& grid,
                     const Costs& costs) {
  Problem P;
  P.grid = grid;
  P.states = t.states;
  P.modes = t.modes;
  P.controls = t.controls;
  P.row = chain.row;
  P.col = chain.col;
  P.prob = chain.probabilities();
  P.allowed = t.allowed;
  P.mode_after = t.mode_after;
  const std::size_t n = grid.n, T = t.states * t.modes * t.controls;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = grid.at(i);
  const std::unique_ptr<BatteryStepTable> table = battery.prepare_states(x.data(), n);
  P.next.assign(T * n, 0.0);
  P.cost.assign(T * n, 0.0);
  std::vector<double> unmet(n);
  for (std::size_t j = 0; j < T; ++j) {
    if (!t.allowed[j]) continue;
    double* next = &P.next[j * n];
    double* cost = &P.cost[j * n];
    const std::size_t sm = j / t.controls;
    if (t.fallback_of[sm]) {
      // No control can carry the state's load: the SOC is kept and the traction priced as unmet.
      for (std::size_t i = 0; i < n; ++i) {
        next[i] = x[i];
        cost[i] = costs(0.0, x[i], x[i], t.wheel_kw[sm / t.modes]);
      }
      continue;
    }
    table->step(t.battery_kw[j], costs.dt_s, 0, n, next, unmet.data());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(next[i]))
        throw RuntimeError("the battery's prediction from SOC " + format_number(x[i]) + " % at " +
                           format_number(t.battery_kw[j]) + " kW is not finite");
      cost[i] = costs(t.fuel_kw[j], x[i], next[i], unmet[i]);
    }
  }
  return P;
}

}  // namespace hevsim::sdp
