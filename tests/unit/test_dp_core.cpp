// The DP solver against exhaustive enumeration of every control sequence.
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dp/dp_core.hpp"

using namespace hevsim_dp;

namespace {
struct Small {
  // 6 stages x 3 controls on a 0..10 grid; transitions land on grid points so interpolation is exact.
  std::vector<double> load{1, 2, 0, 2, 1, 1};
  bool obd = false;  // OBD variant: an extra unit drawn in every stage without generation
  double next(std::size_t k, std::size_t u, double x) const {
    return x + static_cast<double>(u) - load[k] - (obd && u == 0 ? 1.0 : 0.0);
  }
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

TEST_CASE(
    "DP with an on/off memory and start costs equals enumeration; the boundary line changes nothing on grid-exact "
    "problems",
    "[dp]") {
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
  P.cost = [&](std::size_t k, std::size_t m, std::size_t u) {
    return p.cost(k, u) + (u > 0 && m == 0 ? start_cost : 0.0);
  };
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

namespace {
// A random problem with everything the solver's threads split: several modes (a start memory),
// an exact boundary, a disallowed control, NaN successors (a top rule), a terminal floor between
// nodes and a grid big enough for 7 threads (at least 64 states each).
Problem random_problem(std::mt19937& rng, std::vector<double>& load, std::vector<double>& price,
                       double* top_out = nullptr) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Problem P;
  const std::size_t n = 450 + rng() % 1500;
  P.grid = Grid{12.0, 5.0 / static_cast<double>(n - 1), n};
  P.stages = 5 + rng() % 20;
  P.modes = 1 + rng() % 3;
  P.controls = 2 + rng() % 5;
  P.tile = std::vector<std::size_t>{8, 37, 64, 512}[rng() % 4];
  load.resize(P.stages);
  for (double& l : load) l = 0.05 + 0.4 * U(rng);
  price.resize(P.stages * P.controls);
  for (double& c : price) c = U(rng) < 0.08 ? kInf : 0.2 + U(rng);
  const double step = 0.6 / static_cast<double>(P.controls), top = 12.0 + 4.0 + U(rng);
  if (top_out) *top_out = top;  // controls above 0 are not admissible at states above it
  const std::size_t M = P.modes;
  auto f = [&load, step, M](std::size_t k, std::size_t m, std::size_t u, double x) {
    const double gain = static_cast<double>(u) * step * (m + 1 == M || u == 0 ? 1.0 : 0.5);  // warming up: half
    return x + 0.05 * std::sin(0.8 * x) * 0.2 - load[k] + gain;                              // increasing in x
  };
  const Grid g = P.grid;
  P.next_range = [f, g, top](std::size_t k, std::size_t m, std::size_t u, std::size_t first, std::size_t count,
                             double* out) {
    for (std::size_t j = 0; j < count; ++j) {
      const double x = g.at(first + j);
      out[j] = u > 0 && x > top ? std::nan("") : f(k, m, u, x);
    }
  };
  P.next_one = f;
  const std::size_t C = P.controls;
  P.cost = [&price, C](std::size_t k, std::size_t m, std::size_t u) {
    if (u == 0) return 0.0;
    return price[k * C + u] * static_cast<double>(u) + (m == 0 ? 0.3 : 0.0);
  };
  P.next_mode = [M](std::size_t, std::size_t m, std::size_t u) {
    return u == 0 ? std::size_t{0} : std::min(m + 1, M - 1);
  };
  P.terminal_low = 13.0 + U(rng);
  return P;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

TEST_CASE("the DP's solution is bit-identical for 1, 2, 3 and 7 threads", "[dp][threads]") {
  std::mt19937 rng(1515);
  std::size_t with_infeasible = 0, with_boundary_cells = 0, with_varied_policy = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<double> load, price;
    Problem P = random_problem(rng, load, price);
    P.threads = 1;
    const Solution one = solve_problem(P);
    REQUIRE(one.threads == 1);
    REQUIRE(std::isfinite(value_at(one, 0, P.grid.last())));
    std::size_t infeasible = 0;
    for (std::size_t c : one.infeasible_states) infeasible += c;
    with_infeasible += infeasible > 0;
    for (double x : one.boundary)
      with_boundary_cells += std::isfinite(x) && std::fmod((x - P.grid.x0) / P.grid.dx, 1.0) > 1e-6;
    with_varied_policy += one.policy.runs() > 2 * one.policy.rows();
    for (std::size_t t : {2, 3, 7}) {
      P.threads = t;
      const Solution s = solve_problem(P);
      INFO("trial " << trial << ", " << t << " threads, n " << P.grid.n << ", modes " << P.modes << ", controls "
                    << P.controls << ", tile " << P.tile << ", infeasible states " << infeasible);
      CHECK(s.threads == std::min(t, P.grid.n / 64));
      CHECK(same_bits(s.J0, one.J0));
      CHECK(s.policy == one.policy);
      CHECK(same_bits(s.boundary, one.boundary));
      CHECK(same_bits(s.J0_boundary, one.J0_boundary));
      CHECK(same_bits(s.J0b, one.J0b));
      CHECK(s.infeasible_states == one.infeasible_states);
      CHECK(s.evaluations == one.evaluations);
    }
  }
  // The trials exercise what they are meant to: infeasible states, boundaries between nodes (the
  // deferred cells), and policies that change along the grid.
  CHECK(with_infeasible >= 10);
  CHECK(with_boundary_cells >= 100);
  CHECK(with_varied_policy >= 10);
}

TEST_CASE("a transition shared by several modes is computed once per tile and changes no bit", "[dp][threads]") {
  std::mt19937 rng(2024);
  std::size_t trials_with_sharing = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<double> load, price;
    Problem P = random_problem(rng, load, price);
    const std::size_t M = P.modes, C = P.controls;
    // random_problem's successors: control 0 and the last mode's are their own; the other modes
    // share each control's (half the gain while warming up).
    P.transition = [M](std::size_t, std::size_t m, std::size_t u) { return 2 * u + (u == 0 || m + 1 == M ? 0 : 1); };
    const auto inner = P.next_range;
    auto calls = std::make_shared<std::atomic<std::size_t>>(0);
    P.next_range = [inner, calls](std::size_t k, std::size_t m, std::size_t u, std::size_t first, std::size_t count,
                                  double* out) {
      ++*calls;
      inner(k, m, u, first, count, out);
    };
    const auto shared = P.transition;
    P.transition = nullptr;
    P.threads = 1;
    const Solution alone = solve_problem(P);
    const std::size_t calls_alone = calls->exchange(0);
    // The count by hand: each stage runs each allowed (mode, control) on each tile, or each distinct
    // transition among them.
    const std::size_t tiles = (P.grid.n + P.tile - 1) / P.tile;
    std::size_t want_alone = 0, want_shared = 0;
    for (std::size_t k = 0; k < P.stages; ++k) {
      std::vector<std::size_t> ids;
      for (std::size_t m = 0; m < M; ++m)
        for (std::size_t u = 0; u < C; ++u)
          if (P.cost(k, m, u) < kInf) {
            ++want_alone;
            const std::size_t id = 2 * u + (u == 0 || m + 1 == M ? 0 : 1);
            if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
          }
      want_shared += ids.size();
    }
    CHECK(calls_alone == want_alone * tiles);
    trials_with_sharing += want_shared < want_alone;
    P.transition = shared;
    for (std::size_t t : {1, 2, 3}) {
      P.threads = t;
      const Solution s = solve_problem(P);
      INFO("trial " << trial << ", " << t << " threads, modes " << M << ", controls " << C << ", tile " << P.tile);
      if (t == 1) CHECK(calls->load() == want_shared * tiles);
      calls->store(0);
      CHECK(same_bits(s.J0, alone.J0));
      CHECK(s.policy == alone.policy);
      CHECK(same_bits(s.boundary, alone.boundary));
      CHECK(same_bits(s.J0b, alone.J0b));
      CHECK(s.infeasible_states == alone.infeasible_states);
      CHECK(s.evaluations == alone.evaluations);
    }
  }
  CHECK(trials_with_sharing >= 5);
}

TEST_CASE("a control not admissible at the top states equals NaN successors there", "[dp][threads]") {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<double> load, price;
    double top = 0;
    Problem P = random_problem(rng, load, price, &top);
    const Grid g = P.grid;
    const auto f = P.next_one;
    const std::size_t C = P.controls;
    // Which controls the top states may not use: those above 0 (eq. 14's rule); all but the last
    // (so the first control of a chunk covers only part of it); none at all (top states with no
    // control, hence infeasible).
    const int pattern = trial % 3;
    auto restricted = [pattern, C](std::size_t u) { return pattern == 0 ? u > 0 : pattern == 1 ? u + 1 != C : true; };
    // The reference: NaN successors above top for the restricted controls.
    P.next_range = [f, g, top, restricted](std::size_t k, std::size_t m, std::size_t u, std::size_t first,
                                           std::size_t count, double* out) {
      for (std::size_t j = 0; j < count; ++j) {
        const double x = g.at(first + j);
        out[j] = restricted(u) && x > top ? std::nan("") : f(k, m, u, x);
      }
    };
    P.threads = 1;
    const Solution nan_successors = solve_problem(P);
    // The same problem with the NaN replaced by admissible_below: successors everywhere
    // (random_problem's next_one, which has no NaN), and the first grid state above top (by hand)
    // as the bound for the restricted controls.
    P.next_range = [f, g](std::size_t k, std::size_t m, std::size_t u, std::size_t first, std::size_t count,
                          double* out) {
      for (std::size_t j = 0; j < count; ++j) out[j] = f(k, m, u, g.at(first + j));
    };
    std::size_t above = 0;
    while (above < g.n && !(g.at(above) > top)) ++above;
    REQUIRE(above < g.n);
    P.admissible_below = [above, g, restricted](std::size_t, std::size_t, std::size_t u) {
      return restricted(u) ? above : g.n;
    };
    for (std::size_t t : {1, 2}) {
      P.threads = t;
      const Solution s = solve_problem(P);
      INFO("trial " << trial << " (pattern " << pattern << "), " << t << " threads, top state " << above << " of "
                    << g.n);
      CHECK(same_bits(s.J0, nan_successors.J0));
      CHECK(s.policy == nan_successors.policy);
      CHECK(same_bits(s.boundary, nan_successors.boundary));
      CHECK(s.infeasible_states == nan_successors.infeasible_states);
    }
  }
}

TEST_CASE("a callback's exception leaves the threaded DP as the first failing item's", "[dp][threads]") {
  std::mt19937 rng(99);
  std::vector<double> load, price;
  Problem P = random_problem(rng, load, price);
  const auto inner = P.next_range;
  const std::size_t bad_stage = P.stages / 2;
  // Every state from 130 up fails in one stage, so several chunks (on several threads) throw, each
  // naming its own lowest failing state; the lowest states' message wins whichever thread gets
  // there first (and however the states are chunked: the threads' ranges move with their timing).
  P.tile = 64;
  P.next_range = [inner, bad_stage](std::size_t k, std::size_t m, std::size_t u, std::size_t first, std::size_t count,
                                    double* out) {
    if (k == bad_stage && first + count > 130)
      throw std::runtime_error("battery failed at state " + std::to_string(std::max<std::size_t>(first, 130)));
    inner(k, m, u, first, count, out);
  };
  for (std::size_t t : {1, 2, 3, 7}) {
    P.threads = t;
    INFO(t << " threads");
    for (int rep = 0; rep < 5; ++rep) CHECK_THROWS_WITH(solve_problem(P), "battery failed at state 130");
  }
}

TEST_CASE("HEVSIM_THREADS sets the DP's automatic thread count; a bad value is an error", "[dp][threads]") {
  const char* old = std::getenv("HEVSIM_THREADS");
  const std::string saved = old ? old : "";
  ::setenv("HEVSIM_THREADS", "3", 1);
  CHECK(threads::resolve(0) == 3);
  CHECK(threads::resolve(5) == 5);  // an explicit count wins
  for (const char* bad : {"0", "x", "2.5", "-1", "1025", ""}) {
    ::setenv("HEVSIM_THREADS", bad, 1);
    INFO("HEVSIM_THREADS='" << bad << "'");
    CHECK_THROWS_WITH(threads::resolve(0),
                      "HEVSIM_THREADS must be a whole number 1 .. 1024 (got '" + std::string(bad) + "')");
  }
  ::unsetenv("HEVSIM_THREADS");
  CHECK(threads::resolve(0) == std::max(1u, std::thread::hardware_concurrency()));
  if (old) ::setenv("HEVSIM_THREADS", saved.c_str(), 1);
}
