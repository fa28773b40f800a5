#pragma once
// Deterministic backward dynamic programming over a uniform 1-D state grid (paper eq. 9-13):
//   J_N(x) = 0 where the terminal constraint holds (else infeasible),
//   J_k(x) = min_u { c_k(u) + J_k+1(f_k(x, u)) },  J_k+1 interpolated linearly between grid points.
// Infeasible is +inf and is counted and reported, never replaced by a large penalty.
// Plugin-internal (also compiled into the tests, which compare it with exhaustive enumeration).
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

struct Solution {
  Grid grid;
  std::size_t stages = 0, controls = 0, modes = 1;
  std::vector<std::uint8_t> policy;  ///< modes x stages x n; 255 = infeasible
  std::vector<double> J0;            ///< cost-to-go at stage 0, modes x n
  std::vector<std::size_t> infeasible_states;  ///< per stage, summed over modes
  std::size_t evaluations = 0;
  std::vector<double> boundary;     ///< (stages + 1) x modes: lowest feasible state per stage (+inf: none)
  std::vector<double> J0_boundary;  ///< boundary at stage 0 per mode
  std::vector<double> J0b;          ///< cost-to-go on the stage-0 boundary per mode
  std::uint8_t u(std::size_t k, std::size_t i, std::size_t m = 0) const { return policy[(m * stages + k) * grid.n + i]; }
  const double* J0_of(std::size_t m) const { return &J0[m * grid.n]; }
};

/// A DP over (mode m, grid state x): the mode is a small discrete memory such as "the gen-set ran
/// in the last stage". `next(k, m, u, out)` fills out[i] = f_k(m, x_i, u) for every grid point
/// (NaN = infeasible transition); `cost(k, m, u)` is the stage cost (+inf = control not allowed);
/// `next_mode(m, u)` the mode after the stage; `terminal_low` the lowest terminal state (states
/// below it are infeasible; -inf for none).
///
/// Why a boundary line: with plain interpolation a state whose successor falls between an
/// infeasible and a feasible node counts as infeasible, so the feasible set erodes by up to a grid
/// cell per stage and the optimum is biased (badly, with many stages). When `next_one(k, m, u, x)`
/// (the single-state transition, increasing in x) is given, the lowest feasible state b_k(m) is
/// found exactly by bisection each stage (boundary-line method, Sundstrom et al. 2010) and the
/// cost-to-go between b_k(m) and the first node above it is interpolated from the boundary's own
/// cost-to-go.
struct Problem {
  Grid grid;
  std::size_t stages = 0, modes = 1, controls = 1;
  std::function<void(std::size_t, std::size_t, std::size_t, double*)> next;
  std::function<double(std::size_t, std::size_t, std::size_t, double)> next_one;  // optional
  std::function<double(std::size_t, std::size_t, std::size_t)> cost;
  std::function<std::size_t(std::size_t, std::size_t)> next_mode;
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
  s.policy.assign(M * P.stages * n, 255);
  s.infeasible_states.assign(P.stages, 0);
  s.boundary.assign((P.stages + 1) * M, kInf);
  std::vector<double> Jn(M * n), Jk(M * n), xn(n), bn(M), Jbn(M), bk(M), Jbk(M);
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
    std::fill(Jk.begin(), Jk.end(), kInf);
    for (std::size_t m = 0; m < M; ++m) {
      // The lowest state from which some control reaches the next stage's boundary.
      bk[m] = exact_boundary ? kInf : -kInf;
      Jbk[m] = exact_boundary ? kInf : 0.0;
      if (exact_boundary) {
        for (std::size_t u = 0; u < P.controls; ++u) {
          const double c = P.cost(k, m, u);
          if (!(c < kInf)) continue;
          const double target = bn[P.next_mode(m, u)];
          if (!(target < kInf)) continue;
          auto f = [&](double x) { return P.next_one(k, m, u, x); };
          double lo = g.x0, hi = g.last();
          const double fhi = f(hi);
          if (!(fhi >= target)) continue;  // even from the top no way
          double b;
          if (f(lo) >= target) {
            b = lo;
          } else {
            for (int it = 0; it < 60; ++it) {
              const double mid = 0.5 * (lo + hi);
              (f(mid) >= target ? hi : lo) = mid;
            }
            b = hi;
          }
          if (b < bk[m]) bk[m] = b;
        }
        if (bk[m] < kInf) {
          // Cost-to-go at the boundary point itself.
          for (std::size_t u = 0; u < P.controls; ++u) {
            const double c = P.cost(k, m, u);
            if (!(c < kInf)) continue;
            const std::size_t mn = P.next_mode(m, u);
            double x = P.next_one(k, m, u, bk[m]);
            if (x < bn[mn] && x > bn[mn] - 1e-7) x = bn[mn];  // bisection round-off onto the boundary
            const double j = c + detail::cost_to_go(g, &Jn[mn * n], bn[mn], Jbn[mn], x);
            Jbk[m] = std::min(Jbk[m], j);
          }
          if (!(Jbk[m] < kInf)) bk[m] = kInf;
        }
      }
      std::uint8_t* pol = &s.policy[(m * P.stages + k) * n];
      double* jk = &Jk[m * n];
      for (std::size_t u = 0; u < P.controls; ++u) {
        const double c = P.cost(k, m, u);
        if (!(c < kInf)) continue;
        P.next(k, m, u, xn.data());
        const std::size_t mn = P.next_mode(m, u);
        const double* jn = &Jn[mn * n];
        const double b = bn[mn], Jb = Jbn[mn];
        // The hot loop: one multiply for the cell, the boundary cell handled apart.
        const double inv = 1.0 / g.dx, top = static_cast<double>(n - 1) + 1e-9;
        const double b_lo = b - 1e-12 * std::max(1.0, std::fabs(b));
        const double bs = std::isfinite(b) ? (b - g.x0) * inv : -1.0;
        const std::size_t bcell = bs >= 0 && bs < static_cast<double>(n - 1) ? static_cast<std::size_t>(bs) : n;
        const double* x = xn.data();
        for (std::size_t i = 0; i < n; ++i) {
          const double sidx = (x[i] - g.x0) * inv;
          if (!(sidx >= -1e-9 && sidx <= top) || x[i] < b_lo) continue;  // NaN, off the grid, below the boundary
          std::size_t idx = sidx <= 0 ? 0 : static_cast<std::size_t>(sidx);
          if (idx > n - 2) idx = n - 2;
          double j;
          if (idx == bcell && g.at(idx) < b) {
            j = detail::cost_to_go(g, jn, b, Jb, x[i]);
          } else {
            const double w = sidx - static_cast<double>(idx);
            j = w <= 1e-9 ? jn[idx] : w >= 1 - 1e-9 ? jn[idx + 1] : jn[idx] + w * (jn[idx + 1] - jn[idx]);
          }
          j += c;
          if (j < jk[i]) {
            jk[i] = j;
            pol[i] = static_cast<std::uint8_t>(u);
          }
        }
        s.evaluations += n;
      }
      for (std::size_t i = 0; i < n; ++i) s.infeasible_states[k] += jk[i] < kInf ? 0 : 1;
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
  P.next_mode = next_mode;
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
