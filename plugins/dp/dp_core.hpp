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
  std::uint8_t u(std::size_t k, std::size_t i, std::size_t m = 0) const { return policy[(m * stages + k) * grid.n + i]; }
  const double* J0_of(std::size_t m) const { return &J0[m * grid.n]; }
};

/// A DP over (mode m, grid state x): the mode is a small discrete memory such as "the gen-set ran
/// in the last stage". `next(k, m, u, out)` fills out[i] = f_k(m, x_i, u) for every grid point
/// (NaN = infeasible transition); `cost(k, m, u)` is the stage cost (+inf = control not allowed);
/// `next_mode(m, u)` the mode after the stage; `terminal_ok(x)` the terminal constraint (any mode).
inline Solution solve_modes(const Grid& g, std::size_t stages, std::size_t modes, std::size_t controls,
                            const std::function<void(std::size_t, std::size_t, std::size_t, double*)>& next,
                            const std::function<double(std::size_t, std::size_t, std::size_t)>& cost,
                            const std::function<std::size_t(std::size_t, std::size_t)>& next_mode,
                            const std::function<bool(double)>& terminal_ok) {
  if (controls == 0 || controls > 254) throw std::invalid_argument("DP: 1..254 controls");
  if (g.n < 2) throw std::invalid_argument("DP: the state grid needs at least two points");
  if (modes == 0) throw std::invalid_argument("DP: at least one mode");
  Solution s;
  s.grid = g;
  s.stages = stages;
  s.controls = controls;
  s.modes = modes;
  s.policy.assign(modes * stages * g.n, 255);
  s.infeasible_states.assign(stages, 0);
  std::vector<double> Jn(modes * g.n), Jk(modes * g.n), xn(g.n);
  for (std::size_t m = 0; m < modes; ++m)
    for (std::size_t i = 0; i < g.n; ++i) Jn[m * g.n + i] = terminal_ok(g.at(i)) ? 0.0 : kInf;
  const double inv = 1.0 / g.dx, top = static_cast<double>(g.n - 1);
  for (std::size_t k = stages; k-- > 0;) {
    std::fill(Jk.begin(), Jk.end(), kInf);
    for (std::size_t m = 0; m < modes; ++m) {
      std::uint8_t* pol = &s.policy[(m * stages + k) * g.n];
      double* jk = &Jk[m * g.n];
      for (std::size_t u = 0; u < controls; ++u) {
        const double c = cost(k, m, u);
        if (!(c < kInf)) continue;
        next(k, m, u, xn.data());
        const double* jn = &Jn[next_mode(m, u) * g.n];
        for (std::size_t i = 0; i < g.n; ++i) {
          const double sidx = (xn[i] - g.x0) * inv;
          if (!(sidx >= -1e-9 && sidx <= top + 1e-9)) continue;  // NaN or off the grid: infeasible
          std::size_t idx = sidx <= 0 ? 0 : static_cast<std::size_t>(sidx);
          if (idx >= g.n - 1) idx = g.n - 2;
          const double w = sidx - static_cast<double>(idx);
          double j = w <= 1e-9 ? jn[idx] : w >= 1 - 1e-9 ? jn[idx + 1] : (1 - w) * jn[idx] + w * jn[idx + 1];
          j += c;
          if (j < jk[i]) {
            jk[i] = j;
            pol[i] = static_cast<std::uint8_t>(u);
          }
        }
        s.evaluations += g.n;
      }
      for (std::size_t i = 0; i < g.n; ++i) s.infeasible_states[k] += jk[i] < kInf ? 0 : 1;
    }
    std::swap(Jn, Jk);
  }
  s.J0 = Jn;
  return s;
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
