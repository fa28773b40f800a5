// The DP's relaxation kernel (plugins/dp/dp_kernel.*): the vector variants against the scalar one
// bit for bit, the scalar one against the interpolation rule written out independently, and the
// solver's tiling and root finder.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "dp/dp_core.hpp"

using namespace hevsim_dp;
using namespace hevsim_dp::kernel;

namespace {

struct Case {
  std::size_t n = 0, first = 0, count = 0;
  std::vector<double> x, jn, jk, best;
  Relax r;
};

// Successors of every kind the DP produces: inside cells, on nodes and within the 1e-9 snap of
// them, just off the grid, NaN, below the boundary, in the deferred cell; cost-to-go with
// infeasible (inf) runs; counts that are not multiples of the vector width; fresh chunks.
Case make_case(std::mt19937& rng, bool with_defer, bool with_boundary) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Case c;
  c.n = 2 + rng() % 300;
  c.first = rng() % c.n;
  c.count = 1 + rng() % (c.n - c.first);
  const double x0 = 12.0, dx = 0.0137;
  c.jn.resize(c.n);
  for (std::size_t i = 0; i < c.n; ++i) c.jn[i] = U(rng) < 0.15 ? kInf : 5.0 + 3.0 * U(rng);
  const double shift = (U(rng) - 0.5) * 8.0;  // cells
  c.x.resize(c.count);
  for (std::size_t t = 0; t < c.count; ++t) {
    const double i = static_cast<double>(c.first + t);
    double s = i + shift + 0.3 * std::sin(0.05 * i);  // mostly consecutive cells
    const double k = U(rng);
    if (k < 0.05)
      s = std::round(s);  // on a node
    else if (k < 0.10)
      s = std::round(s) + (U(rng) - 0.5) * 4e-9;  // within the snap
    else if (k < 0.13)
      s = -2e-9 * U(rng);  // at or just below the bottom
    else if (k < 0.16)
      s = static_cast<double>(c.n - 1) + (U(rng) - 0.5) * 4e-9;  // at the top
    else if (k < 0.19)
      s = U(rng) * static_cast<double>(c.n - 1);  // anywhere
    c.x[t] = k > 0.97 ? std::nan("") : x0 + s * dx;
  }
  c.jk.resize(c.count);
  c.best.resize(c.count);
  for (std::size_t t = 0; t < c.count; ++t) {
    c.jk[t] = U(rng) < 0.3 ? kInf : 6.0 + 3.0 * U(rng);
    c.best[t] = static_cast<double>(rng() % 8);
  }
  Relax& r = c.r;
  r.n = c.n;
  r.first = c.first;
  r.count = c.count;
  r.x0 = x0;
  r.inv_dx = 1.0 / dx;
  r.x_min = with_boundary ? x0 + U(rng) * static_cast<double>(c.n - 1) * dx * 0.5 : -kInf;
  if (with_defer) {
    const std::size_t cell = rng() % (c.n - 1);
    r.defer_lo = cell == 0 ? -kInf : static_cast<double>(cell);
    r.defer_hi = cell == c.n - 2 ? kInf : static_cast<double>(cell + 1);
  }
  r.cost = U(rng);
  r.u = static_cast<double>(rng() % 8);
  // A fresh chunk (the first control): what jk and best hold must not matter. They hold a cost
  // below every successor's, which a kernel that read them would keep.
  r.fresh = rng() % 4 == 0;
  r.none = 255;
  if (r.fresh) {
    std::fill(c.jk.begin(), c.jk.end(), -1.0);
    std::fill(c.best.begin(), c.best.end(), 3.0);
  }
  return c;
}

std::size_t run(RelaxFn f, Case& c, std::vector<std::uint32_t>& deferred) {
  deferred.assign(c.count, 0);
  Relax r = c.r;
  r.x = c.x.data();
  r.jn = c.jn.data();
  r.jk = c.jk.data();
  r.best = c.best.data();
  return f(r, deferred.data());
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("every DP kernel variant this CPU runs equals the scalar kernel bit for bit", "[dp][kernel]") {
  std::vector<std::pair<const char*, RelaxFn>> variants{{"avx2", relax_avx2}, {"avx512", relax_avx512}};
  std::mt19937 rng(20261214);
  std::size_t tested = 0;
  for (auto [name, fn] : variants) {
    if (!cpu_has(name)) {
      WARN("this CPU lacks " << name << "; that variant is not tested here");
      continue;
    }
    for (int trial = 0; trial < 400; ++trial) {
      const Case base = make_case(rng, trial % 2 == 0, trial % 3 != 0);
      Case a = base, b = base;
      std::vector<std::uint32_t> da, db;
      const std::size_t na = run(relax_scalar, a, da), nb = run(fn, b, db);
      INFO(name << " trial " << trial << " n " << base.n << " first " << base.first << " count " << base.count);
      REQUIRE(na == nb);
      CHECK(std::equal(da.begin(), da.begin() + static_cast<long>(na), db.begin()));
      CHECK(same_bits(a.jk, b.jk));
      CHECK(same_bits(a.best, b.best));
    }
    ++tested;
  }
  const char* name = nullptr;
  relax_best(&name);
  INFO("the solver uses " << name);
  CHECK((std::strcmp(name, "scalar") == 0 || cpu_has(name)));
  (void)tested;
}

TEST_CASE("the scalar DP kernel follows the interpolation rule", "[dp][kernel]") {
  // Independent statement of the rule: skip off-grid (beyond 1e-9 of a cell), NaN and sub-boundary
  // successors; defer the given cell; else the linear interpolant, or the node value within 1e-9 of
  // a node; keep the smaller cost, ties to the earlier control.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    Case c = make_case(rng, trial % 2 == 0, trial % 3 == 0);
    std::vector<double> jk = c.jk, best = c.best;
    if (c.r.fresh) {  // as if the chunk held no cost yet: +inf, and "none" for the control
      std::fill(jk.begin(), jk.end(), kInf);
      std::fill(best.begin(), best.end(), 255.0);
    }
    std::vector<std::uint32_t> expect_deferred;
    for (std::size_t t = 0; t < c.count; ++t) {
      const double x = c.x[t], s = (x - c.r.x0) * c.r.inv_dx;
      if (std::isnan(x) || s < -1e-9 || s > static_cast<double>(c.n - 1) + 1e-9 || x < c.r.x_min) continue;
      if (s >= c.r.defer_lo && s < c.r.defer_hi) {
        expect_deferred.push_back(static_cast<std::uint32_t>(c.first + t));
        continue;
      }
      const double node = std::round(s);
      double j;
      if (std::fabs(s - node) <= 1e-9 * (1 + 1e-6)) {
        j = c.jn[static_cast<std::size_t>(std::clamp(node, 0.0, static_cast<double>(c.n - 1)))];
      } else {
        const std::size_t i = static_cast<std::size_t>(std::floor(s));
        const double w = s - std::floor(s);
        j = (1 - w) * c.jn[i] + w * c.jn[i + 1];
        if (std::isinf(c.jn[i]) || std::isinf(c.jn[i + 1])) j = kInf;
      }
      j += c.r.cost;
      if (j < jk[t]) {
        jk[t] = j;
        best[t] = c.r.u;
      }
    }
    std::vector<std::uint32_t> deferred;
    const std::size_t nd = run(relax_scalar, c, deferred);
    INFO("trial " << trial);
    REQUIRE(nd == expect_deferred.size());
    CHECK(std::equal(expect_deferred.begin(), expect_deferred.end(), deferred.begin()));
    for (std::size_t t = 0; t < c.count; ++t) {
      INFO("state " << c.first + t << " x " << c.x[t]);
      if (std::isinf(jk[t])) {
        CHECK(std::isinf(c.jk[t]));
      } else {
        CHECK(c.jk[t] == Approx(jk[t]).epsilon(1e-12));
      }
      CHECK(c.best[t] == best[t]);
    }
  }
}

TEST_CASE("the DP's result does not depend on how the states are tiled", "[dp][kernel]") {
  // Successors off the grid nodes, a boundary line, two modes with a start penalty, and a window
  // that makes part of the grid infeasible: every code path of the solver's inner loop.
  const Grid g{0.0, 0.37, 97};
  auto f = [](std::size_t k, std::size_t m, std::size_t u, double x) {
    const double load = 0.9 + 0.6 * std::sin(0.7 * static_cast<double>(k));
    return x + 0.02 * x * x / 35.0 + 0.55 * static_cast<double>(u) - load - (m == 0 && u > 0 ? 0.2 : 0.0);
  };
  Problem P;
  P.grid = g;
  P.stages = 12;
  P.modes = 2;
  P.controls = 4;
  P.next = [&](std::size_t k, std::size_t m, std::size_t u, double* out) {
    for (std::size_t i = 0; i < g.n; ++i) out[i] = f(k, m, u, g.at(i));
  };
  P.next_one = f;
  P.cost = [](std::size_t k, std::size_t m, std::size_t u) {
    return u == 0 ? 0.0 : (1.0 + 0.01 * static_cast<double>(k)) * static_cast<double>(u) + (m == 0 ? 0.3 : 0.0);
  };
  P.next_mode = [](std::size_t, std::size_t, std::size_t u) { return u > 0 ? std::size_t{1} : std::size_t{0}; };
  P.terminal_low = 25.3;
  const Solution whole = solve_problem(P);
  REQUIRE(std::isfinite(value_at(whole, 0, 30.0)));
  REQUIRE(whole.infeasible_states[0] > 0);
  P.next_range = [&](std::size_t k, std::size_t m, std::size_t u, std::size_t first, std::size_t count, double* out) {
    for (std::size_t j = 0; j < count; ++j) out[j] = f(k, m, u, g.at(first + j));
  };
  for (std::size_t tile : {8, 13, 32, 96, 512}) {
    P.tile = tile;
    const Solution t = solve_problem(P);
    INFO("tile " << tile);
    CHECK(same_bits(t.J0, whole.J0));
    CHECK(t.policy == whole.policy);
    CHECK(same_bits(t.boundary, whole.boundary));
    CHECK(t.infeasible_states == whole.infeasible_states);
    CHECK(t.evaluations == whole.evaluations);
  }
}

TEST_CASE("lowest_reaching finds the lowest state that reaches a target", "[dp]") {
  auto bisect = [](auto&& f, double lo, double hi, double target) {
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (f(mid) >= target ? hi : lo) = mid;
    }
    return hi;
  };
  struct Fn {
    const char* what;
    std::function<double(double)> f;
  };
  const std::vector<Fn> fns{
      {"nearly linear (a SOC step)", [](double x) { return x - 0.037 - 1e-5 * x * x; }},
      {"flat below a kink (a clamp)", [](double x) { return std::max(40.0, x - 3.0); }},
      {"steep then shallow", [](double x) { return x < 50 ? 3 * x : 150 + 0.01 * (x - 50); }},
      {"exactly on the target at a node", [](double x) { return x - 1.0; }},
      {"staircase", [](double x) { return std::floor(x * 4.0) / 4.0; }},
  };
  for (const Fn& fn : fns) {
    for (double target : {14.0, 40.0, 45.3, 99.0, 150.004}) {
      const double lo = 12, hi = 100, flo = fn.f(lo), fhi = fn.f(hi);
      if (!(flo < target && target <= fhi)) continue;
      const double x = lowest_reaching(fn.f, lo, hi, flo, fhi, target);
      const double ref = bisect(fn.f, lo, hi, target);
      INFO(fn.what << ", target " << target);
      CHECK(fn.f(x) >= target);
      CHECK(x == Approx(ref).epsilon(1e-12));
    }
  }
}

TEST_CASE("the run-length policy returns every state's control", "[dp]") {
  std::mt19937 rng(3);
  Policy p;
  const std::size_t rows = 7, n = 1000;
  p.reset(rows);
  std::vector<std::vector<double>> dense(rows, std::vector<double>(n));
  for (std::size_t r : {3, 0, 6, 1, 5, 2, 4}) {  // filled out of order, as the backward pass does
    double u = static_cast<double>(rng() % 4);
    for (std::size_t i = 0; i < n; ++i) {
      if (rng() % (r == 4 ? 1 : 40) == 0) u = (rng() % 5 == 0) ? 255.0 : static_cast<double>(rng() % 8);
      dense[r][i] = u;
    }
    p.set_row(r, dense[r].data(), n);
  }
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t i = 0; i < n; ++i) REQUIRE(p.at(r, i) == static_cast<std::uint8_t>(dense[r][i]));
  CHECK(p.runs() < rows * n);
}
