#pragma once
// The SDP's model of a plant (docs/sdp.md#the-model): the powertrain's flows per (driving state,
// mode, control), estimated from training intervals, and the cost and SOC successor of a step at
// every grid point, from the battery's own prediction.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <hevsim/roles.hpp>
#include <string>
#include <vector>

#include "sdp/chain.hpp"
#include "sdp/solver.hpp"

namespace hevsim::sdp {

/// The cost of one step (kWh of fuel energy; a modelling choice each, declared in the training
/// file with its reason):
///   c = P_fuel dt + price (x - x') C / 100 + unmet max(0, P_unmet) dt
///       + penalty (max(0, low - x') + max(0, x' - high))
/// with x, x' the SOC before and after (percent), C the battery capacity (kWh), P_unmet the
/// traction the battery cannot give (its prediction's unmet power, discharge side).
struct Costs {
  double dt_s = 1;
  double capacity_kwh = 1;
  double electricity_price = 0;  ///< kWh of fuel per kWh of chemical battery energy
  double unmet_cost = 100;       ///< kWh of fuel per kWh the battery cannot give
  double window_low_pct = 0, window_high_pct = 100;
  double window_penalty = 1;  ///< kWh per percent of SOC outside the window, per step
  double operator()(double fuel_kw, double x, double x_next, double unmet_kw) const;
};

/// The powertrain's flows per (state, mode, control), at index (s * modes + m) * controls + u.
struct StageTable {
  std::size_t states = 0, modes = 1, controls = 1;
  std::vector<double> fuel_kw, battery_kw;  ///< means over the intervals where the control is feasible
  std::vector<std::uint8_t> allowed;        ///< feasible at every interval of the state (else at the most)
  std::vector<std::uint32_t> mode_after;
  std::vector<double> wheel_kw;           ///< per state: the mean positive wheel power of its intervals
  std::vector<std::uint8_t> fallback_of;  ///< per (s, m): no control is feasible at any interval
  std::size_t evaluations = 0;
  std::size_t partial = 0;   ///< (s, m) where no control is feasible at every interval
  std::size_t fallback = 0;  ///< (s, m) where none is feasible at any: only the fallback control, SOC kept
};

/// One training trip: the powertrain begun with its run, its demand and the state of each interval.
struct Trip {
  std::string name;  ///< in error messages
  const Powertrain* powertrain = nullptr;
  const Demand* demand = nullptr;
  std::vector<std::uint32_t> state;
};

/// Evaluates each trip's powertrain at every interval's operating point (evaluate_at), in every
/// mode, under every control, on `threads` threads, and averages per state. `fallback` is the
/// index of the powertrain's default control: a (state, mode) where no control is feasible at any
/// of its intervals gets only it (priced as unmet traction by make_problem).
StageTable evaluate_states(const std::vector<Trip>& trips, const std::vector<Control>& controls, std::size_t states,
                           std::size_t modes, std::size_t fallback, unsigned threads);

/// The value-iteration problem of a stage table on a grid: successors from the battery's prepared
/// states (its limits applied, its unmet power priced), costs by `costs`. A fallback (state, mode)
/// keeps its SOC and costs `costs.unmet_cost` x the state's mean positive wheel energy.
Problem make_problem(const StageTable& t, const Chain& chain, const Battery& battery, const SocGrid& grid,
                     const Costs& costs);

}  // namespace hevsim::sdp
