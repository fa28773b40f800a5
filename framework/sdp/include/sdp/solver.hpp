#pragma once
// Value iteration for stochastic dynamic programming over a Markov chain of driving (docs/sdp.md):
// the state is (driving state s, powertrain mode m, SOC x on a uniform grid), the control u one of
// the powertrain's candidates. With E_n(s, m', y) = sum_s' P(s -> s') V_n(s', m', y):
//   (T V)(s, m, x_i) = min_u { c(s, m, u, x_i) + gamma E_n(s, m'(s, m, u), x'(s, m, u, x_i)) }
// E_n interpolated linearly in SOC between grid points (x' clamped into the grid). Expectation and
// interpolation commute (both are linear), so E is formed once per iteration on the grid.
//   discounted  V_n+1 = T V_n, 0 < gamma < 1 (Bertsekas, Dynamic Programming and Optimal Control
//               II, ch. 1; Lin, Kang, Grizzle and Peng 2004 for hybrids; Moura et al. 2011 for PHEVs)
//   average     relative value iteration: h_n+1 = T h_n - (T h_n)(ref), gamma = 1 (Puterman,
//               Markov Decision Processes, 1994, sec. 8.5.5); the gain g is the average cost per step
//   finite      exactly `horizon` steps of V_n+1 = T V_n from the terminal values (a DP over time
//               when the chain is deterministic: the state is the time step)
// Stopping rule, from the span of the last update sp = max(T V - V) - min(T V - V) over all states:
//   average     sp <= tolerance: then min(T h - h) <= g* <= max(T h - h) brackets the optimal gain
//               within the tolerance (Puterman, Theorem 8.5.5);
//   discounted  gamma / (1 - gamma) sp <= tolerance: MacQueen's bounds
//               V* in T V + gamma / (1 - gamma) [min(T V - V), max(T V - V)] then bracket the optimal
//               value within the tolerance; the value returned is the bracket's middle.
// Ties go to the lowest control index. Both phases of an iteration run on `threads` threads over
// contiguous ranges of driving states; the result does not depend on the count, bit for bit.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace hevsim::sdp {

/// A uniform SOC grid: n points from x0 in steps of dx (percent).
struct SocGrid {
  double x0 = 0, dx = 1;
  std::size_t n = 2;
  double at(std::size_t i) const { return x0 + dx * static_cast<double>(i); }
  double last() const { return at(n - 1); }
};

enum class Criterion { discounted, average, finite };
const char* to_string(Criterion c);

/// The problem, in flat tables. Indices: a (s, m, u) triple at t = (s * modes + m) * controls + u,
/// a node of it at t * grid.n + i, a value at (s * modes + m) * grid.n + i.
struct Problem {
  SocGrid grid;
  std::size_t states = 0, modes = 1, controls = 1;
  /// The chain in compressed rows: from state s to col[j] with probability prob[j], for j in
  /// row[s] .. row[s + 1] - 1; each row sums to 1.
  std::vector<std::uint32_t> row, col;
  std::vector<double> prob;
  /// Per (s, m, u): whether u may be taken (every (s, m) needs at least one), and the next mode.
  std::vector<std::uint8_t> allowed;
  std::vector<std::uint32_t> mode_after;
  /// Per (s, m, u, i): the SOC after the step from grid point i (percent) and the step's cost (kWh).
  std::vector<double> next, cost;
  Criterion criterion = Criterion::average;
  double discount = 1;  ///< gamma: < 1 for discounted, 1 for average; finite: any in (0, 1]
  double tolerance = 1e-6;
  std::size_t max_iterations = 100000;
  std::size_t horizon = 0;       ///< finite: the number of steps
  std::vector<double> terminal;  ///< finite: the values after the last step (empty: 0)
  std::size_t threads = 0;       ///< 0: HEVSIM_THREADS when set, else every core
};

struct Solution {
  /// Per (s, m, i): discounted, the value (the bracket's middle); average, the relative value
  /// (0 at the reference state: s 0, mode 0, the grid's middle point); finite, V after `horizon`
  /// steps back from the terminal values.
  std::vector<double> value;
  /// Per (s, m, i): the minimising control at the grid point (ties: the lowest index).
  std::vector<std::uint16_t> policy;
  std::size_t iterations = 0;
  double residual = std::numeric_limits<double>::infinity();  ///< sp of the last update (kWh)
  /// The stopping rule's bound: average, the bracket's width on the gain; discounted, on the value.
  double bound = std::numeric_limits<double>::infinity();
  double gain = 0, gain_low = 0, gain_high = 0;  ///< average: the cost per step and its bracket (kWh)
  bool converged = false;
  double seconds = 0;
  std::size_t threads = 1;
};

/// Solves the problem (std::invalid_argument on inconsistent tables).
Solution solve(const Problem& P);

/// The expected next value E(s, m', y) of a solution on the grid, per (s, m', i) (the gain taken
/// off for the average criterion): what the decision tables and the online strategy compare.
std::vector<double> expected_value(const Problem& P, const Solution& S);

/// Q(s, m, u, x_i) = c + gamma E(s, m', x'), per (u, i) for one (s, m); +inf where u is not allowed.
void node_q(const Problem& P, const std::vector<double>& E, std::size_t s, std::size_t m, std::vector<double>& q);

}  // namespace hevsim::sdp
