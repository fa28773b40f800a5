// vehicle.road_load with A/B/C coefficients (SI and EPA units) against hand calculations, the
// equivalence with the CdA/Crr form, the exclusivity rule and the reported equivalents.
#include <catch2/catch.hpp>
#include <cmath>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {
CycleTrace trace_of(std::vector<double> v) {
  CycleTrace t;
  for (std::size_t k = 0; k < v.size(); ++k) t.time_s.push_back(static_cast<double>(k));
  t.speed_mps = std::move(v);
  t.grade_rad.assign(t.time_s.size(), 0.0);
  return t;
}
std::string config_error(const std::string& yaml) {
  try {
    test::resolve(yaml, "vehicle");
  } catch (const ConfigError& e) {
    std::string s;
    for (const auto& d : e.diagnostics()) s += d.path + ": " + d.message + "\n";
    return s;
  }
  return "";
}
}  // namespace

TEST_CASE("road load: EPA A/B/C in lbf, lbf/mph, lbf/mph^2 against a hand conversion", "[road_load]") {
  auto v = test::make<Vehicle>(
      "{type: vehicle.road_load, mass_kg: 1928, coefficients: {units: epa_lbf_mph, a_lbf: 45.0, b_lbf_per_mph: 0.075, "
      "c_lbf_per_mph2: 0.01735}}");
  // Hand: at 20 m/s = 44.7387 mph, F = 45 + 0.075 * 44.7387 + 0.01735 * 44.7387^2 lbf = 83.0816 lbf.
  const double mph = 20.0 / 0.44704;
  const double f_lbf = 45.0 + 0.075 * mph + 0.01735 * mph * mph;
  const double hand_w = f_lbf * 4.4482216152605 * 20.0;
  CHECK(f_lbf == Approx(83.0816).epsilon(1e-5));
  const Demand d = v->demand(trace_of({20, 20}), 1.0);
  CHECK(std::fabs(d.wheel_power_kw[0] * 1000 - hand_w) <= 1e-12 * hand_w);
  // Standstill: A applies only while moving, so no force at v = 0.
  CHECK(v->demand(trace_of({0, 0}), 1.0).wheel_power_kw[0] == 0.0);
}

TEST_CASE("road load: SI coefficients a_n, b_n_per_mps, c_n_per_mps2 with inertia", "[road_load]") {
  auto v = test::make<Vehicle>(
      "{type: vehicle.road_load, mass_kg: 1500, rotating_inertia_factor: 1.04, coefficients: {a_n: 150, b_n_per_mps: "
      "2.5, c_n_per_mps2: 0.42}}");
  const Demand d = v->demand(trace_of({10, 12}), 1.0);  // v = 11, a = 2
  const double hand = (1500 * 1.04 * 2 + 150 + 2.5 * 11 + 0.42 * 121) * 11;
  CHECK(std::fabs(d.wheel_power_kw[0] * 1000 - hand) <= 1e-12 * hand);
}

TEST_CASE("road load: A/B/C and CdA/Crr describing the same force give the same wheel power", "[road_load]") {
  const double m = 2800, cda = 0.75, crr = 0.009, rho = 1.2, g = 9.81;
  const double a = m * g * crr, c = 0.5 * rho * cda;  // B = 0 for the CdA/Crr form
  auto phys = test::make<Vehicle>(
      "{type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009, rotating_inertia_factor: 1.05}");
  char yaml[300];
  std::snprintf(yaml, sizeof yaml,
                "{type: vehicle.road_load, mass_kg: 2800, rotating_inertia_factor: 1.05, coefficients: {a_n: %.17g, "
                "b_n_per_mps: 0, c_n_per_mps2: %.17g}}",
                a, c);
  auto abc = test::make<Vehicle>(yaml);
  const CycleTrace t = trace_of({0, 3, 8, 15, 22, 27, 27, 25, 18, 9, 2, 0, 0});
  const Demand dp = phys->demand(t, 1.0), da = abc->demand(t, 1.0);
  REQUIRE(dp.wheel_power_kw.size() == da.wheel_power_kw.size());
  for (std::size_t k = 0; k < dp.wheel_power_kw.size(); ++k)
    CHECK(std::fabs(dp.wheel_power_kw[k] - da.wheel_power_kw[k]) <=
          1e-12 * std::max(1.0, std::fabs(dp.wheel_power_kw[k])));
}

TEST_CASE("road load: equivalent CdA and Crr are reported for A/B/C input", "[road_load]") {
  auto v = test::make<Vehicle>(
      "{type: vehicle.road_load, mass_kg: 2000, coefficients: {a_n: 196.2, b_n_per_mps: 1, c_n_per_mps2: 0.39}}");
  const Json s = v->summary();
  // Hand: CdA = 2 C / rho = 0.78 / 1.2 = 0.65 m^2; Crr = A / (m g) = 196.2 / 19620 = 0.01.
  CHECK(s.find("equivalent_cd_a_m2")->number() == Approx(0.65).epsilon(1e-14));
  CHECK(s.find("equivalent_crr")->number() == Approx(0.01).epsilon(1e-14));
  CHECK(s.find("road_load_form")->string() == "coefficients");
  CHECK(s.find("a_lbf")->number() == Approx(196.2 / 4.4482216152605).epsilon(1e-14));
}

TEST_CASE("road load: coefficients and cd_a_m2/crr together are a config error naming both", "[road_load]") {
  const std::string e = config_error(
      "{type: vehicle.road_load, mass_kg: 1500, cd_a_m2: 0.7, crr: 0.01, coefficients: {a_n: 1, b_n_per_mps: 0, "
      "c_n_per_mps2: 0.4}}");
  CHECK_THAT(e, Catch::Contains("vehicle.coefficients: give either coefficients") && Catch::Contains("not both") &&
                    Catch::Contains("cd_a_m2, crr"));
  CHECK_THAT(config_error("{type: vehicle.road_load, mass_kg: 1500}"), Catch::Contains("missing road load"));
  CHECK_THAT(config_error("{type: vehicle.road_load, mass_kg: 1500, cd_a_m2: 0.7}"),
             Catch::Contains("vehicle.crr: missing required key 'crr'"));
  CHECK_THAT(config_error("{type: vehicle.road_load, mass_kg: 1500, coefficients: {units: epa_lbf_mph, a_n: 1, "
                          "b_lbf_per_mph: 0, c_lbf_per_mph2: 0.02}}"),
             Catch::Contains("vehicle.coefficients.a_n: 'a_n' is not in units: epa_lbf_mph; give a_lbf") &&
                 Catch::Contains("missing required key 'a_lbf'"));
  // B < 0 is allowed (EPA targets carry it) while the force stays positive, not beyond.
  CHECK(config_error(
            "{type: vehicle.road_load, mass_kg: 1500, coefficients: {a_n: 100, b_n_per_mps: -1, c_n_per_mps2: 0.4}}")
            .empty());
  CHECK_THAT(
      config_error(
          "{type: vehicle.road_load, mass_kg: 1500, coefficients: {a_n: 100, b_n_per_mps: -20, c_n_per_mps2: 0.4}}"),
      Catch::Contains("would be negative at some speed"));
}
