// The DP solver against exhaustive enumeration of every control sequence.
#include "dp/dp_core.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

using namespace hevsim_dp;

namespace {
struct Small {
  // 6 stages x 3 controls on a 0..10 grid; transitions land on grid points so interpolation is exact.
  std::vector<double> load{1, 2, 0, 2, 1, 1};
  bool obd = false;  // OBD variant: an extra unit drawn in every stage without generation
  double next(std::size_t k, std::size_t u, double x) const { return x + static_cast<double>(u) - load[k] - (obd && u == 0 ? 1.0 : 0.0); }
  double cost(std::size_t k, std::size_t u) const { return u == 0 ? 0.0 : u * (1.0 + 0.1 * k) + (u == 2 ? 0.35 : 0.0); }
};

double brute(const Small& p, double x0, double lo, double hi, double terminal, int stages) {
  double best = kInf;
  std::function<void(int, double, double)> rec = [&](int k, double x, double c) {
    if (k == stages) {
      if (x >= terminal - 1e-12) best = std::min(best, c);
      return;
    }
    for (std::size_t u = 0; u < 3; ++u) {
      const double xn = p.next(static_cast<std::size_t>(k), u, x);
      if (xn < lo - 1e-12 || xn > hi + 1e-12) continue;
      rec(k + 1, xn, c + p.cost(static_cast<std::size_t>(k), u));
    }
  };
  rec(0, x0, 0.0);
  return best;
}

Solution solve_small(const Small& p, double terminal) {
  Grid g{0.0, 1.0, 11};
  return solve(
      g, 6, 3,
      [&](std::size_t k, std::size_t u, double* out) {
        for (std::size_t i = 0; i < g.n; ++i) out[i] = p.next(k, u, g.at(i));
      },
      [&](std::size_t k, std::size_t u) { return p.cost(k, u); }, [&](double x) { return x >= terminal - 1e-12; });
}
}  // namespace

TEST_CASE("DP equals exhaustive enumeration on 6 stages x 3 controls, with and without OBD", "[dp]") {
  for (bool obd : {false, true}) {
    Small p;
    p.obd = obd;
    for (double terminal : {0.0, 3.0, 5.0}) {
      const Solution s = solve_small(p, terminal);
      for (std::size_t i = 0; i <= 10; ++i) {
        const double b = brute(p, static_cast<double>(i), 0, 10, terminal, 6);
        INFO("obd " << obd << " terminal " << terminal << " x0 " << i);
        if (std::isinf(b)) {
          CHECK(std::isinf(s.J0[i]));
        } else {
          CHECK(s.J0[i] == Approx(b).epsilon(1e-12));
          // Rolling the policy out reproduces the optimal cost and satisfies the constraints.
          double x = static_cast<double>(i), c = 0;
          for (std::size_t k = 0; k < 6; ++k) {
            const std::size_t u = s.u(k, static_cast<std::size_t>(std::lround(x)));
            REQUIRE(u < 3);
            c += p.cost(k, u);
            x = p.next(k, u, x);
            CHECK(x >= 0);
            CHECK(x <= 10);
          }
          CHECK(x >= terminal);
          CHECK(c == Approx(b).epsilon(1e-12));
        }
      }
    }
  }
}

TEST_CASE("DP with OBD never costs less than without", "[dp]") {
  Small a, b;
  b.obd = true;
  const Solution sa = solve_small(a, 5.0), sb = solve_small(b, 5.0);
  for (std::size_t i = 0; i <= 10; ++i)
    if (std::isfinite(sb.J0[i])) CHECK(sb.J0[i] >= sa.J0[i] - 1e-12);
}

TEST_CASE("DP reports infeasible states instead of penalising them", "[dp]") {
  Small p;
  p.load = {3, 3, 3, 3, 3, 3};  // more than the largest control can make up
  const Solution s = solve_small(p, 5.0);
  for (double j : s.J0) CHECK(std::isinf(j));
  CHECK(s.infeasible_states[0] == 11);
}

TEST_CASE("linear interpolation of the cost-to-go", "[dp]") {
  Grid g{0.0, 0.5, 3};
  const double J[3] = {1.0, 3.0, kInf};
  CHECK(interp(g, J, 0.25) == Approx(2.0));
  CHECK(interp(g, J, 0.5) == 3.0);
  CHECK(std::isinf(interp(g, J, 0.75)));
  CHECK(std::isinf(interp(g, J, -0.1)));
}

TEST_CASE("DP with an on/off memory and start costs equals enumeration; the boundary line changes nothing on grid-exact problems", "[dp]") {
  Small p;
  const double start_cost = 0.7;
  Grid g{0.0, 1.0, 11};
  // Mode 1 = generated in the previous stage; a start (mode 0, u > 0) costs extra and delivers one unit less.
  auto next1 = [&](std::size_t k, std::size_t m, std::size_t u, double x) {
    return p.next(k, u, x) - (u > 0 && m == 0 ? 1.0 : 0.0);
  };
  Problem P;
  P.grid = g;
  P.stages = 6;
  P.modes = 2;
  P.controls = 3;
  P.next = [&](std::size_t k, std::size_t m, std::size_t u, double* out) {
    for (std::size_t i = 0; i < g.n; ++i) out[i] = next1(k, m, u, g.at(i));
  };
  P.cost = [&](std::size_t k, std::size_t m, std::size_t u) { return p.cost(k, u) + (u > 0 && m == 0 ? start_cost : 0.0); };
  P.next_mode = [](std::size_t, std::size_t, std::size_t u) { return u > 0 ? std::size_t{1} : std::size_t{0}; };
  P.terminal_low = 4.0;
  const Solution plain = solve_problem(P);
  P.next_one = next1;
  const Solution exact = solve_problem(P);
  for (std::size_t i = 0; i <= 10; ++i) {
    double best = kInf;
    std::function<void(int, std::size_t, double, double)> rec = [&](int k, std::size_t m, double x, double c) {
      if (k == 6) {
        if (x >= 4.0) best = std::min(best, c);
        return;
      }
      for (std::size_t u = 0; u < 3; ++u) {
        const double xn = next1(static_cast<std::size_t>(k), m, u, x);
        if (xn < 0 || xn > 10) continue;
        rec(k + 1, u > 0 ? 1 : 0, xn, c + P.cost(static_cast<std::size_t>(k), m, u));
      }
    };
    rec(0, 0, static_cast<double>(i), 0.0);
    INFO("x0 " << i);
    if (std::isinf(best)) {
      CHECK(std::isinf(plain.J0_of(0)[i]));
      CHECK(std::isinf(value_at(exact, 0, static_cast<double>(i))));
    } else {
      CHECK(plain.J0_of(0)[i] == Approx(best).epsilon(1e-12));
      CHECK(value_at(exact, 0, static_cast<double>(i)) == Approx(best).epsilon(1e-12));
    }
  }
}

TEST_CASE("the boundary line keeps states whose successors fall between grid nodes", "[dp]") {
  // x' = x - 0.3 every stage, terminal x >= 2.05, 20 stages on a 0..10 grid with unit spacing.
  // Exactly feasible from x >= 8.05; plain interpolation erodes that to the next node (9) or worse.
  Grid g{0.0, 1.0, 11};
  Problem P;
  P.grid = g;
  P.stages = 20;
  P.controls = 1;
  P.next = [&](std::size_t, std::size_t, std::size_t, double* out) {
    for (std::size_t i = 0; i < g.n; ++i) out[i] = g.at(i) - 0.3;
  };
  P.next_one = [](std::size_t, std::size_t, std::size_t, double x) { return x - 0.3; };
  P.cost = [](std::size_t, std::size_t, std::size_t) { return 1.0; };
  P.next_mode = [](std::size_t, std::size_t, std::size_t) { return std::size_t{0}; };
  P.terminal_low = 2.05;
  const Solution s = solve_problem(P);
  CHECK(s.J0_boundary[0] == Approx(8.05).margin(1e-9));
  CHECK(value_at(s, 0, 8.1) == Approx(20.0));
  CHECK(std::isinf(value_at(s, 0, 8.0)));
  CHECK(std::isfinite(s.J0_of(0)[9]));
}
