#pragma once
// The decisions a policy file holds (docs/sdp.md#decisions): per (driving state, mode), the SOCs at
// which the control minimising Q interpolated linearly in SOC changes,
//   Q(x) = (1 - t) Q(x_i) + t Q(x_i+1),  x = x_i + t dx,
// Q(x_i) = c(s, m, u, x_i) + gamma E(s, m', x'(x_i)) at the grid points. In each cell every
// control's Q is a line in t, so the minimiser is the cell's lower envelope of lines: a few
// entries (SOC from which, control), found exactly, merged across cells. Online a decision is then
// a look-up (strategy.sdp), with no battery prediction and no interpolation left to do.
#include <cstdint>
#include <vector>

#include "sdp/solver.hpp"

namespace hevsim::sdp {

struct Decisions {
  std::vector<std::uint32_t> row;  ///< per (s, m) at s * modes + m: entries row[r] .. row[r + 1] - 1
  std::vector<double> soc;         ///< strictly ascending within a row; a row's first is the grid's first point
  std::vector<std::uint16_t> control;
};

/// The decision tables of a solution (ties: the control lowest just above the tie, then the lowest index).
Decisions decision_tables(const Problem& P, const Solution& S);

/// The control row r gives at SOC x (the first entry below the grid, the last above it).
std::uint16_t decide(const Decisions& d, std::size_t row, double x);

}  // namespace hevsim::sdp
