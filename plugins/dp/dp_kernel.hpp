#pragma once
// The DP's inner loop: for one control, relax the cost-to-go of every grid state through its
// successor. Plugin-internal (also compiled into the unit tests, which compare every variant with
// the scalar one bit for bit).
//
// For state i with successor x_i (NaN = infeasible) and s = (x_i - x0) / dx:
//   skip when s is off the grid (beyond 1e-9 of a cell) or x_i < x_min (below the boundary line);
//   defer (leave to the caller) when defer_lo <= s < defer_hi (the cell that holds the boundary);
//   else j = J(s) + cost with J interpolated linearly between nodes, snapped to a node within 1e-9
//   of a cell; where j < jk[i]: jk[i] = j, best[i] = u (ties keep the earlier control).
// Why a dedicated kernel: this runs stages x states x controls times (4.5e8 for the large
// benchmark). Successors of neighbouring states usually fall in neighbouring cells (the SOC step
// varies slowly with SOC), so the vector variants load the cost-to-go contiguously and gather only
// when that does not hold.
#include <cstddef>
#include <cstdint>

namespace hevsim_dp {
namespace kernel {

struct Relax {
  std::size_t n = 0;                  ///< grid nodes (>= 2)
  std::size_t first = 0;              ///< grid index of the first state relaxed here
  std::size_t count = 0;              ///< states relaxed here: first .. first + count - 1
  const double* x = nullptr;          ///< successor of each of those states, count values
  const double* jn = nullptr;         ///< cost-to-go at the next stage's nodes, n values
  double x0 = 0, inv_dx = 1;          ///< grid origin and 1 / spacing
  double x_min = 0;                   ///< lowest admissible successor
  double defer_lo = 1, defer_hi = 0;  ///< grid-coordinate range left to the caller (empty: lo > hi)
  double cost = 0;                    ///< stage cost of this control
  const double* cost_i = nullptr;     ///< extra cost per state (count values), or none; relax_scalar only
  double u = 0;                       ///< this control's index, stored in best[]
  double* jk = nullptr;               ///< running minimum, count values
  double* best = nullptr;             ///< running argmin, count values
  /// jk and best hold nothing yet (the first control of a chunk): every state is written, as if
  /// jk held +inf and best `none`. Why: it spares the solver a fill of both before each chunk.
  bool fresh = false;
  double none = 0;  ///< with fresh: best[] of a state no control reaches
};

/// Each returns the number of deferred states and writes their grid indices to deferred[0..].
std::size_t relax_scalar(const Relax& r, std::uint32_t* deferred);
std::size_t relax_avx2(const Relax& r, std::uint32_t* deferred);    ///< needs cpu_has("avx2")
std::size_t relax_avx512(const Relax& r, std::uint32_t* deferred);  ///< needs cpu_has("avx512")

/// True when the variant was compiled in and this CPU runs it ("scalar", "avx2", "avx512").
bool cpu_has(const char* variant);

/// Entries of p[0..n) equal to +inf (infeasible states of a stage).
std::size_t count_infinite(const double* p, std::size_t n);
/// Places i in 1..n-1 where p[i] != p[i-1] (changes of control along a row of states).
std::size_t count_changes(const double* p, std::size_t n);

using RelaxFn = std::size_t (*)(const Relax&, std::uint32_t*);
/// The fastest variant this CPU runs, and its name.
RelaxFn relax_best(const char** name = nullptr);

}  // namespace kernel
}  // namespace hevsim_dp
