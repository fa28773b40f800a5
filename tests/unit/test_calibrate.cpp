// The calibration fit (framework/calibrate/src/*.cpp) on logs generated here from the road-load
// equation F = i m a + A + B v + C v^2, P = F v, with known parameters and Gaussian noise.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "calibrate/calibrate.hpp"

using namespace hevsim;
using namespace hevsim::kernel;

namespace {

constexpr double kMass = 1800, kA = 160, kB = 1.2, kC = 0.42, kI = 1.03, kRho = 1.2, kG = 9.81;

/// A drive of accelerations, cruises and decelerations (mean speed per 1 s interval, and a),
/// the power from the equation above plus N(0, noise_w) (seeded).
std::vector<RoadLoadSample> synthetic_log(unsigned seed, double noise_w, double a_n = kA, double b = kB, double c = kC,
                                          bool with_accel = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_w);
  std::vector<RoadLoadSample> out;
  double v = 0;
  const double plan[][2] = {{1.5, 10}, {0, 20}, {0.8, 15}, {0, 30}, {-1.2, 10},
                            {0.5, 20}, {0, 25}, {-2, 12},  {1, 18}, {-1.5, 15}};
  for (int rep = 0; rep < 4; ++rep)
    for (const auto& seg : plan)
      for (int s = 0; s < static_cast<int>(seg[1]); ++s) {
        const double a = with_accel ? seg[0] : 0.0;
        const double v1 = std::max(0.0, v + a);
        RoadLoadSample x;
        x.speed_mps = 0.5 * (v + v1);
        x.accel_mps2 = v1 - v;
        const double f =
            kI * kMass * x.accel_mps2 + (x.speed_mps > 0 ? a_n : 0) + b * x.speed_mps + c * x.speed_mps * x.speed_mps;
        x.power_w = f * x.speed_mps + noise(rng);
        out.push_back(x);
        v = v1;
        if (!with_accel) v = 5.0 + 3.0 * static_cast<double>(out.size() % 7);  // steady points at 7 speeds
      }
  return out;
}

RoadLoadValues model_guess() {
  RoadLoadValues m;
  m.mass_kg = kMass;
  m.rotating_inertia_factor = kI;
  m.air_density_kg_m3 = kRho;
  m.gravity_m_s2 = kG;
  m.cd_a_crr_form = false;
  m.a_n = 100;
  m.b_n_per_mps = 0;
  m.c_n_per_mps2 = 0.3;
  return m;
}

const FittedParameter& param(const FitReport& r, const std::string& n) {
  for (const auto& p : r.params)
    if (p.name == n) return p;
  FAIL("no parameter " << n);
  throw 0;
}

std::string fit_error(const std::vector<RoadLoadSample>& s, const RoadLoadValues& m,
                      const std::vector<std::string>& names, bool coast = false) {
  try {
    fit_road_load(s, m, names, coast, 1.0);
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("calibrate: A, B, C recovered from a noisy synthetic wheel-power log within their standard errors",
          "[calibrate]") {
  const auto log = synthetic_log(16, 300.0);
  const FitReport r = fit_road_load(log, model_guess(), {"a_n", "b_n_per_mps", "c_n_per_mps2"}, false, 1.0);
  const double truth[] = {kA, kB, kC};
  for (std::size_t j = 0; j < 3; ++j) {
    const auto& p = r.params[j];
    INFO(p.name << " = " << p.value << " +- " << p.standard_error << " (true " << truth[j] << ")");
    CHECK_FALSE(p.at_bound);
    CHECK(std::fabs(p.value - truth[j]) <= 3 * p.standard_error);
  }
  CHECK(param(r, "c_n_per_mps2").standard_error < 0.1 * kC);  // the log identifies C (to about 6 %)
  // The residual is the noise: RMS close to 0.3 kW (the fit removes 3 of about 2000 degrees of freedom).
  CHECK(r.rms_after == Approx(0.3).epsilon(0.05));
  CHECK(r.rms_before > 3 * r.rms_after);
}

TEST_CASE("calibrate: the stated standard errors cover the truth as often as a normal error should", "[calibrate]") {
  // 200 logs with fresh noise: |fit - truth| <= 1 SE for about 68 % of them, <= 2 SE for about 95 %.
  int within1 = 0, within2 = 0;
  const int runs = 200;
  RoadLoadValues m = model_guess();
  m.b_n_per_mps = kB;  // B held at its true value; A and C fitted
  for (int s = 0; s < runs; ++s) {
    const FitReport r =
        fit_road_load(synthetic_log(1000u + static_cast<unsigned>(s), 300.0), m, {"a_n", "c_n_per_mps2"}, false, 1.0);
    const auto& a = r.params[0];
    const double dev = std::fabs(a.value - kA) / a.standard_error;
    within1 += dev <= 1.0;
    within2 += dev <= 2.0;
  }
  CHECK(within1 >= 0.58 * runs);
  CHECK(within1 <= 0.78 * runs);
  CHECK(within2 >= 0.90 * runs);
}

TEST_CASE("calibrate: mass factor, CdA and Crr recovered with the inertia term fitted", "[calibrate]") {
  // CdA/Crr form: A = m g Crr, B = 0, C = rho CdA / 2.
  const double crr = 0.0095, cda = 0.68;
  const auto log = synthetic_log(7, 200.0, kMass * kG * crr, 0.0, 0.5 * kRho * cda);
  RoadLoadValues m = model_guess();
  m.cd_a_crr_form = true;
  m.b_n_per_mps = 0;
  m.rotating_inertia_factor = 1.0;
  const FitReport r = fit_road_load(log, m, {"rotating_inertia_factor", "cd_a_m2", "crr"}, false, 1.0);
  const double truth[] = {kI, cda, crr};
  for (std::size_t j = 0; j < 3; ++j) {
    INFO(r.params[j].name << " = " << r.params[j].value << " +- " << r.params[j].standard_error);
    CHECK(std::fabs(r.params[j].value - truth[j]) <= 3 * r.params[j].standard_error);
  }
}

TEST_CASE("calibrate: a log without accelerations says the mass is not identifiable", "[calibrate]") {
  const auto steady = synthetic_log(3, 100.0, kA, kB, kC, false);
  for (const auto& s : steady) REQUIRE(s.accel_mps2 == 0.0);
  const std::string e =
      fit_error(steady, model_guess(), {"rotating_inertia_factor", "a_n", "b_n_per_mps", "c_n_per_mps2"});
  CHECK_THAT(e, Catch::Contains("rotating_inertia_factor (the mass factor) is not identifiable") &&
                    Catch::Contains("no accelerations"));
  // Without the mass factor the same log identifies A, B, C (it holds 7 speeds).
  const FitReport r = fit_road_load(steady, model_guess(), {"a_n", "b_n_per_mps", "c_n_per_mps2"}, false, 1.0);
  CHECK(std::fabs(r.params[2].value - kC) <= 3 * r.params[2].standard_error);
}

TEST_CASE("calibrate: collinear parameters are named (one speed only)", "[calibrate]") {
  std::vector<RoadLoadSample> one_speed;
  for (int k = 0; k < 50; ++k) one_speed.push_back({20.0, 0.0, 0.0, (kA + kB * 20 + kC * 400) * 20 + 10.0 * (k % 3)});
  CHECK_THAT(fit_error(one_speed, model_guess(), {"a_n", "b_n_per_mps", "c_n_per_mps2"}),
             Catch::Contains("a_n, b_n_per_mps, c_n_per_mps2 are not identifiable together") &&
                 Catch::Contains("1 distinct speed"));
  CHECK_THAT(fit_error(one_speed, model_guess(), {"rotating_inertia_factor", "cd_a_m2"}, true),
             Catch::Contains("not identifiable from a coast-down"));
}

TEST_CASE("calibrate: bounds hold, and the bounded optimum satisfies Kuhn-Tucker", "[calibrate]") {
  // A hand-solved case: X = [1 0; 0 1; 1 1], y = (1, -1, 0). Unbounded: x = (1, -1); with x >= 0
  // the optimum is x2 = 0 and x1 minimising (x1 - 1)^2 + 1 + x1^2, i.e. x1 = 1/2.
  LinearDesign d{{"x1", "x2"}, {{1, 0, 1}, {0, 1, 1}}, {1, -1, 0}, {0, 0}};
  LinearFit f = bounded_least_squares(d);
  CHECK(f.x[0] == Approx(0.5).margin(1e-14));
  CHECK(f.x[1] == 0.0);
  CHECK(f.at_bound[1]);
  CHECK(std::isnan(f.standard_error[1]));
  // Logs whose best unbounded B is negative (B = -3 N/(m/s) in truth): B ends exactly at 0, the
  // others stay >= 0, and the gradient X^T (y - X x) is <= 0 on the bound and ~0 where free.
  for (unsigned seed = 0; seed < 20; ++seed) {
    const auto log = synthetic_log(seed, 400.0, 120.0, -3.0, 0.45);
    const FitReport r = fit_road_load(log, model_guess(), {"a_n", "b_n_per_mps", "c_n_per_mps2"}, false, 1.0);
    for (const auto& p : r.params) CHECK(p.value >= 0.0);
    CHECK(param(r, "b_n_per_mps").value == 0.0);
    CHECK(param(r, "b_n_per_mps").at_bound);
  }
  // Kuhn-Tucker, on a design built by hand: y = 2 x1 - 1 x2 + noise-free, x >= 0.
  LinearDesign k{{"p", "q"}, {{1, 2, 3, 4, 5}, {1, 0, 1, 0, 2}}, {}, {0, 0}};
  for (std::size_t i = 0; i < 5; ++i) k.y.push_back(2 * k.columns[0][i] - 1 * k.columns[1][i]);
  f = bounded_least_squares(k);
  REQUIRE(f.x[1] == 0.0);
  double g0 = 0, g1 = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    const double r = k.y[i] - k.columns[0][i] * f.x[0] - k.columns[1][i] * f.x[1];
    g0 += k.columns[0][i] * r;
    g1 += k.columns[1][i] * r;
  }
  CHECK(std::fabs(g0) <= 1e-9);
  CHECK(g1 <= 1e-12);
  // The mass factor's bound is 1 (no less inertia than the mass itself).
  const auto log = synthetic_log(5, 50.0);
  RoadLoadValues m = model_guess();
  m.mass_kg = 3000;  // far too heavy: the data ask for i < 1
  const FitReport r =
      fit_road_load(log, m, {"rotating_inertia_factor", "a_n", "b_n_per_mps", "c_n_per_mps2"}, false, 1.0);
  CHECK(param(r, "rotating_inertia_factor").value == 1.0);
  CHECK(param(r, "rotating_inertia_factor").at_bound);
}

TEST_CASE("calibrate: a log that asks for negative resistance is infeasible", "[calibrate]") {
  auto log = synthetic_log(11, 100.0);
  for (auto& s : log) s.power_w = -s.power_w;  // the power's sign reversed
  CHECK_THAT(fit_error(log, model_guess(), {"a_n", "b_n_per_mps", "c_n_per_mps2"}),
             Catch::Contains("no physical road load fits this log"));
  CHECK_THAT(
      fit_error(std::vector<RoadLoadSample>(2, RoadLoadSample{10, 0, 0, 1000}), model_guess(), {"a_n", "c_n_per_mps2"}),
      Catch::Contains("only 2 usable intervals"));
}

TEST_CASE("calibrate: a coast-down (no tractive force) recovers A, B, C from the decelerations", "[calibrate]") {
  // 0 = m a + A + B v + C v^2 integrated from 30 m/s in 1 s steps; the logged speed carries noise.
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<RoadLoadSample> log;
  double v = 30;
  while (v > 3) {
    double v1 = v;
    for (int sub = 0; sub < 1000; ++sub) v1 -= (kA + kB * v1 + kC * v1 * v1) / kMass * 1e-3;  // fine Euler over 1 s
    RoadLoadSample s;
    s.speed_mps = 0.5 * (v + v1);
    s.accel_mps2 = v1 - v + noise(rng);
    log.push_back(s);
    v = v1;
  }
  RoadLoadValues m = model_guess();
  m.rotating_inertia_factor = 1.0;
  const FitReport r = fit_road_load(log, m, {"a_n", "b_n_per_mps", "c_n_per_mps2"}, true, 1.0);
  CHECK(r.method == "coastdown");
  // A drive cycle is no coast-down: refused rather than fitted.
  CHECK_THAT(fit_error(synthetic_log(4, 10.0), m, {"a_n", "b_n_per_mps", "c_n_per_mps2"}, true),
             Catch::Contains("not a coast-down"));
  CHECK(r.residual_unit == "N");
  const double truth[] = {kA, kB, kC};
  for (std::size_t j = 0; j < 3; ++j) {
    INFO(r.params[j].name << " = " << r.params[j].value << " +- " << r.params[j].standard_error);
    // Why 1 % besides the SE: the mean-speed discretisation differs slightly from the exact curve.
    CHECK(std::fabs(r.params[j].value - truth[j]) <= 3 * r.params[j].standard_error + 0.01 * truth[j] + 0.05);
  }
}
