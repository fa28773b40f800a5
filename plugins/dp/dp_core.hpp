#pragma once
// Deterministic backward dynamic programming over a uniform 1-D state grid (paper eq. 9-13):
//   J_N(x) = 0 where the terminal constraint holds (else infeasible),
//   J_k(x) = min_u { c_k(u) + J_k+1(f_k(x, u)) },  J_k+1 interpolated linearly between grid points.
// Infeasible is +inf and is counted and reported, never replaced by a large penalty.
// Plugin-internal (also compiled into the tests, which compare it with exhaustive enumeration).
#include "dp_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace hevsim_dp {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Grid {
  double x0 = 0, dx = 1;
  std::size_t n = 2;
  double at(std::size_t i) const { return x0 + dx * static_cast<double>(i); }
  double last() const { return at(n - 1); }
};

/// Linear interpolation of J on the grid at x; +inf outside the grid or next to an infeasible node
/// (unless x sits on a feasible node to round-off).
inline double interp(const Grid& g, const double* J, double x) {
  const double s = (x - g.x0) / g.dx;
  if (!(s >= -1e-9) || !(s <= static_cast<double>(g.n - 1) + 1e-9)) return kInf;
  double fl = std::floor(s);
  if (fl < 0) fl = 0;
  std::size_t i = static_cast<std::size_t>(fl);
  if (i >= g.n - 1) i = g.n - 2;
  const double w = s - static_cast<double>(i);
  if (w <= 1e-9) return J[i];
  if (w >= 1 - 1e-9) return J[i + 1];
  return (1 - w) * J[i] + w * J[i + 1];
}

/// The optimal control of every (mode, stage, state), stored as runs: along the SOC grid the
/// optimal control changes only at a few thresholds (about 3 runs per stage on the paper's
/// problems), so a row of n states takes a few bytes instead of n. Why: a dense byte table of the
/// large benchmark is 56 MB whose first touch (page faults, zeroing) cost more than a sixth of the
/// solve; the runs are built from the solver's argmin row in the same pass that counts infeasible
/// states.
class Policy {
public:
  static constexpr std::uint8_t kNone = 255;  ///< no feasible control
  void reset(std::size_t rows) {
    off_.assign(rows, 0);
    len_.assign(rows, 0);
    start_.clear();
    u_.clear();
  }
  /// Row `row` from the argmin values of its states, given in consecutive pieces: begin_row(), then
  /// append(best, from, count) for states from .. from + count - 1 in order (control indices as
  /// doubles, 255 = none), then end_row().
  void begin_row(std::size_t row) {
    row_ = row;
    off_[row] = static_cast<std::uint32_t>(start_.size());
  }
  void append(const double* best, std::size_t from, std::size_t count) {
    if (count == 0) return;
    std::size_t i = 0;
    if (start_.size() == off_[row_]) {
      push(from, best[0]);
      i = 1;
    }
    // Most pieces continue the current run throughout: two vectorised scans say so.
    if (best[0] == static_cast<double>(u_.back()) && kernel::count_changes(best, count) == 0) return;
    for (; i < count; ++i)
      if (best[i] != static_cast<double>(u_.back())) push(from + i, best[i]);
  }
  void end_row() { len_[row_] = static_cast<std::uint32_t>(start_.size() - off_[row_]); }
  /// The whole row at once.
  void set_row(std::size_t row, const double* best, std::size_t n) {
    begin_row(row);
    append(best, 0, n);
    end_row();
  }
  std::uint8_t at(std::size_t row, std::size_t i) const {
    const auto b = start_.begin() + off_[row], e = b + len_[row];
    return u_[static_cast<std::size_t>(std::upper_bound(b, e, static_cast<std::uint32_t>(i)) - start_.begin()) - 1];
  }
  std::size_t runs() const { return start_.size(); }
  std::size_t rows() const { return off_.size(); }
  bool operator==(const Policy& o) const {
    if (rows() != o.rows()) return false;
    for (std::size_t r = 0; r < rows(); ++r) {
      if (len_[r] != o.len_[r]) return false;
      for (std::uint32_t j = 0; j < len_[r]; ++j)
        if (start_[off_[r] + j] != o.start_[o.off_[r] + j] || u_[off_[r] + j] != o.u_[o.off_[r] + j]) return false;
    }
    return true;
  }

private:
  void push(std::size_t i, double u) {
    start_.push_back(static_cast<std::uint32_t>(i));
    u_.push_back(static_cast<std::uint8_t>(u));
  }
  std::vector<std::uint32_t> off_, len_, start_;
  std::vector<std::uint8_t> u_;
  std::size_t row_ = 0;
};

struct Solution {
  Grid grid;
  std::size_t stages = 0, controls = 0, modes = 1;
  Policy policy;  ///< rows m * stages + k, states 0 .. n-1; Policy::kNone = infeasible
  std::vector<double> J0;            ///< cost-to-go at stage 0, modes x n
  std::vector<std::size_t> infeasible_states;  ///< per stage, summed over modes
  std::size_t evaluations = 0;
  const char* kernel = "scalar";    ///< the relaxation kernel variant that ran (dp_kernel.hpp)
  std::vector<double> boundary;     ///< (stages + 1) x modes: lowest feasible state per stage (+inf: none)
  std::vector<double> J0_boundary;  ///< boundary at stage 0 per mode
  std::vector<double> J0b;          ///< cost-to-go on the stage-0 boundary per mode
  std::uint8_t u(std::size_t k, std::size_t i, std::size_t m = 0) const { return policy.at(m * stages + k, i); }
  const double* J0_of(std::size_t m) const { return &J0[m * grid.n]; }
};

/// A DP over (mode m, grid state x): the mode is a small discrete memory such as "the gen-set ran
/// in the last stage". `next(k, m, u, out)` fills out[i] = f_k(m, x_i, u) for every grid point
/// (NaN = infeasible transition), or `next_range` the same for a tile of them (preferred: the
/// solver then runs every control over one cache-sized tile of states at a time); `cost(k, m, u)`
/// is the stage cost (+inf = control not allowed); `next_mode(k, m, u)` the mode after stage k; `terminal_low` the lowest terminal state (states
/// below it are infeasible; -inf for none).
///
/// Why a boundary line: with plain interpolation a state whose successor falls between an
/// infeasible and a feasible node counts as infeasible, so the feasible set erodes by up to a grid
/// cell per stage and the optimum is biased (badly, with many stages). When `next_one(k, m, u, x)`
/// (the single-state transition, increasing in x) is given, the lowest feasible state b_k(m) is
/// found exactly by a root search (lowest_reaching) each stage (boundary-line method, Sundstrom
/// et al. 2010) and the cost-to-go between b_k(m) and the first node above it is interpolated from
/// the boundary's own cost-to-go.
struct Problem {
  Grid grid;
  std::size_t stages = 0, modes = 1, controls = 1;
  std::function<void(std::size_t, std::size_t, std::size_t, double*)> next;
  /// Optional, preferred: out[j] = f_k(m, x_(first+j), u) for j < count (the states in tiles).
  std::function<void(std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, double*)> next_range;
  std::size_t tile = 512;  ///< states per tile with next_range
  std::function<double(std::size_t, std::size_t, std::size_t, double)> next_one;  // optional
  std::function<double(std::size_t, std::size_t, std::size_t)> cost;
  std::function<std::size_t(std::size_t, std::size_t, std::size_t)> next_mode;
  double terminal_low = -kInf;
  double terminal_high = kInf;
};

namespace detail {
/// Cost-to-go at x given nodes J and the boundary (b, Jb): +inf below b or off the grid.
inline double cost_to_go(const Grid& g, const double* J, double b, double Jb, double x) {
  const double sidx = (x - g.x0) / g.dx;
  if (!(sidx >= -1e-9 && sidx <= static_cast<double>(g.n - 1) + 1e-9)) return kInf;
  if (x < b - 1e-12 * std::max(1.0, std::fabs(b))) return kInf;
  std::size_t idx = sidx <= 0 ? 0 : static_cast<std::size_t>(sidx);
  if (idx >= g.n - 1) idx = g.n - 2;
  const double w = sidx - static_cast<double>(idx);
  const double xl = g.at(idx);
  if (xl < b && std::isfinite(Jb) && b < g.at(idx + 1)) {
    // Between the boundary point and the next node.
    if (!(J[idx + 1] < kInf)) return x <= b + 1e-12 ? Jb : kInf;
    const double wb = (x - b) / (g.at(idx + 1) - b);
    return (1 - wb) * Jb + wb * J[idx + 1];
  }
  if (w <= 1e-9) return J[idx];
  if (w >= 1 - 1e-9) return J[idx + 1];
  return (1 - w) * J[idx] + w * J[idx + 1];
}
}  // namespace detail

/// The lowest x in [lo, hi] with f(x) >= target, for f nondecreasing with f(lo) < target <= f(hi),
/// to about 1e-13 relative: the returned x always satisfies f(x) >= target. Why not plain
/// bisection: f is nearly linear (a SOC step), so false position (Illinois variant) needs a handful
/// of evaluations where bisection needs 50; after 12 steps bisection takes over (flat or kinked f
/// converge slowly otherwise).
template <class F>
double lowest_reaching(F&& f, double lo, double hi, double flo, double fhi, double target) {
  double a = lo, b = hi, fa = flo - target, fb = fhi - target;  // fa < 0 <= fb
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    if (b - a <= 0x1p-44 * std::max(1.0, std::fabs(b))) break;
    double x = it < 12 && fb - fa > 0 ? b - fb * ((b - a) / (fb - fa)) : 0.5 * (a + b);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    if (!(x > a && x < b)) break;  // no double between a and b
    const double fx = f(x) - target;
    if (fx >= 0) {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    } else {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    }
  }
  return b;
}

inline Solution solve_problem(const Problem& P) {
  const Grid& g = P.grid;
  if (P.controls == 0 || P.controls > 254) throw std::invalid_argument("DP: 1..254 controls");
  if (g.n < 2) throw std::invalid_argument("DP: the state grid needs at least two points");
  if (P.modes == 0) throw std::invalid_argument("DP: at least one mode");
  const std::size_t n = g.n, M = P.modes;
  Solution s;
  s.grid = g;
  s.stages = P.stages;
  s.controls = P.controls;
  s.modes = M;
  s.policy.reset(M * P.stages);
  s.infeasible_states.assign(P.stages, 0);
  s.boundary.assign((P.stages + 1) * M, kInf);
  std::vector<double> Jn(M * n), Jk(M * n), xn(n), bn(M), Jbn(M), bk(M), Jbk(M), best(n);  // best: one tile
  std::vector<std::uint32_t> deferred(n);
  // Per allowed control of a (stage, mode): the kernel's arguments and the mode it leads to.
  struct Allowed {
    kernel::Relax r;
    std::size_t u, mn;
  };
  std::vector<Allowed> allowed;
  const kernel::RelaxFn relax = kernel::relax_best(&s.kernel);
  // Without next_range the successors come for the whole grid at once: one tile.
  const std::size_t tile = P.next_range ? std::max<std::size_t>(8, P.tile) : n;
  const bool exact_boundary = static_cast<bool>(P.next_one);
  for (std::size_t m = 0; m < M; ++m) {
    for (std::size_t i = 0; i < n; ++i) {
      const double x = g.at(i);
      Jn[m * n + i] = (x >= P.terminal_low - 1e-12 && x <= P.terminal_high + 1e-12) ? 0.0 : kInf;
    }
    bn[m] = exact_boundary ? std::max(P.terminal_low, g.x0) : -kInf;
    Jbn[m] = bn[m] <= std::min(P.terminal_high, g.last()) ? 0.0 : kInf;
    if (!(Jbn[m] < kInf)) bn[m] = kInf;
    s.boundary[P.stages * M + m] = bn[m];
  }
  for (std::size_t k = P.stages; k-- > 0;) {
    for (std::size_t m = 0; m < M; ++m) {
      // The lowest state from which some control reaches the next stage's boundary.
      bk[m] = exact_boundary ? kInf : -kInf;
      Jbk[m] = exact_boundary ? kInf : 0.0;
      if (exact_boundary) {
        for (std::size_t u = 0; u < P.controls; ++u) {
          const double c = P.cost(k, m, u);
          if (!(c < kInf)) continue;
          const double target = bn[P.next_mode(k, m, u)];
          if (!(target < kInf)) continue;
          auto f = [&](double x) { return P.next_one(k, m, u, x); };
          const double lo = g.x0, hi = g.last();
          const double fhi = f(hi);
          if (!(fhi >= target)) continue;  // even from the top no way
          const double flo = f(lo);
          const double b = flo >= target ? lo : lowest_reaching(f, lo, hi, flo, fhi, target);
          if (b < bk[m]) bk[m] = b;
        }
        if (bk[m] < kInf) {
          // Cost-to-go at the boundary point itself.
          for (std::size_t u = 0; u < P.controls; ++u) {
            const double c = P.cost(k, m, u);
            if (!(c < kInf)) continue;
            const std::size_t mn = P.next_mode(k, m, u);
            double x = P.next_one(k, m, u, bk[m]);
            if (x < bn[mn] && x > bn[mn] - 1e-7) x = bn[mn];  // root-search round-off onto the boundary
            const double j = c + detail::cost_to_go(g, &Jn[mn * n], bn[mn], Jbn[mn], x);
            Jbk[m] = std::min(Jbk[m], j);
          }
          if (!(Jbk[m] < kInf)) bk[m] = kInf;
        }
      }
      double* jk = &Jk[m * n];
      allowed.clear();
      for (std::size_t u = 0; u < P.controls; ++u) {
        const double c = P.cost(k, m, u);
        if (!(c < kInf)) continue;
        const std::size_t mn = P.next_mode(k, m, u);
        const double b = bn[mn];
        kernel::Relax r;
        r.n = n;
        r.jn = &Jn[mn * n];
        r.x0 = g.x0;
        r.inv_dx = 1.0 / g.dx;
        // No finite boundary (none, or none found): plain interpolation decides.
        r.x_min = std::isfinite(b) ? b - 1e-12 * std::max(1.0, std::fabs(b)) : -kInf;
        // The cell holding the boundary point is interpolated from the boundary's own cost-to-go
        // (detail::cost_to_go), below, for the states the kernel defers.
        const double bs = std::isfinite(b) ? (b - g.x0) * r.inv_dx : -1.0;
        const std::size_t bcell = bs >= 0 && bs < static_cast<double>(n - 1) ? static_cast<std::size_t>(bs) : n;
        if (bcell < n && g.at(bcell) < b) {
          r.defer_lo = bcell == 0 ? -kInf : static_cast<double>(bcell);
          r.defer_hi = bcell == n - 2 ? kInf : static_cast<double>(bcell + 1);
        }
        r.cost = c;
        r.u = static_cast<double>(u);
        allowed.push_back({r, u, mn});
      }
      // Why tiles: all controls of one tile of states run while the tile's battery data, successors
      // and running minimum are in the core's first-level cache.
      s.policy.begin_row(m * P.stages + k);
      std::size_t infeasible = 0;
      for (std::size_t first = 0; first < n; first += tile) {
        const std::size_t count = std::min(tile, n - first);
        std::fill(jk + first, jk + first + count, kInf);
        std::fill(best.begin(), best.begin() + static_cast<long>(count), static_cast<double>(Policy::kNone));
        for (const Allowed& a : allowed) {
          if (P.next_range) P.next_range(k, m, a.u, first, count, xn.data());
          else P.next(k, m, a.u, xn.data());
          kernel::Relax r = a.r;
          r.first = first;
          r.count = count;
          r.x = xn.data();
          r.jk = jk + first;
          r.best = best.data();
          const std::size_t nd = relax(r, deferred.data());
          for (std::size_t d = 0; d < nd; ++d) {
            const std::size_t i = deferred[d];
            const double j = detail::cost_to_go(g, r.jn, bn[a.mn], Jbn[a.mn], xn[i - first]) + r.cost;
            if (j < jk[i]) {
              jk[i] = j;
              best[i - first] = r.u;
            }
          }
          s.evaluations += count;
        }
        s.policy.append(best.data(), first, count);
        infeasible += kernel::count_infinite(jk + first, count);
      }
      s.policy.end_row();
      s.infeasible_states[k] += infeasible;
      s.boundary[k * M + m] = bk[m];
    }
    std::swap(Jn, Jk);
    std::swap(bn, bk);
    std::swap(Jbn, Jbk);
  }
  s.J0 = Jn;
  s.J0_boundary = bn;
  s.J0b = Jbn;
  return s;
}

/// Compatibility form of solve_problem() without an exact boundary.
inline Solution solve_modes(const Grid& g, std::size_t stages, std::size_t modes, std::size_t controls,
                            const std::function<void(std::size_t, std::size_t, std::size_t, double*)>& next,
                            const std::function<double(std::size_t, std::size_t, std::size_t)>& cost,
                            const std::function<std::size_t(std::size_t, std::size_t)>& next_mode,
                            const std::function<bool(double)>& terminal_ok) {
  // terminal_ok is sampled on the grid: the lowest and highest accepted nodes bound it.
  Problem P;
  P.grid = g;
  P.stages = stages;
  P.modes = modes;
  P.controls = controls;
  P.next = next;
  P.cost = cost;
  P.next_mode = [next_mode](std::size_t, std::size_t m, std::size_t u) { return next_mode(m, u); };
  double lo = kInf, hi = -kInf;
  for (std::size_t i = 0; i < g.n; ++i)
    if (terminal_ok(g.at(i))) {
      lo = std::min(lo, g.at(i));
      hi = std::max(hi, g.at(i));
    }
  P.terminal_low = lo;
  P.terminal_high = hi;
  return solve_problem(P);
}

/// Cost-to-go of a solution at stage 0, mode m, state x (boundary-aware).
inline double value_at(const Solution& s, std::size_t m, double x) {
  return detail::cost_to_go(s.grid, s.J0_of(m), s.J0_boundary.empty() ? -kInf : s.J0_boundary[m],
                            s.J0b.empty() ? kInf : s.J0b[m], x);
}

/// The one-mode DP.
inline Solution solve(const Grid& g, std::size_t stages, std::size_t controls,
                      const std::function<void(std::size_t, std::size_t, double*)>& next,
                      const std::function<double(std::size_t, std::size_t)>& cost,
                      const std::function<bool(double)>& terminal_ok) {
  return solve_modes(
      g, stages, 1, controls, [&](std::size_t k, std::size_t, std::size_t u, double* out) { next(k, u, out); },
      [&](std::size_t k, std::size_t, std::size_t u) { return cost(k, u); }, [](std::size_t, std::size_t) { return std::size_t{0}; },
      terminal_ok);
}

}  // namespace hevsim_dp
