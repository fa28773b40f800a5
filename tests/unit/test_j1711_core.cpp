// Unit tests of the SAE J1711 arithmetic behind report.sae_j1711 (plugins/reports/j1711_core.cpp),
// fed directly: cycle splitting, the end-of-CD rule, and a CS test from a separate run, which the
// kernel cannot hand to the plugin yet. Expectations are worked out here from the definitions.
#include <catch2/catch.hpp>
#include <cmath>
#include <hevsim/diagnostics.hpp>
#include <vector>

#include "reports/j1711_core.hpp"

using namespace hevsim;

namespace {

double fuf(double miles) {  // SAE J2841 FUF, data/components/sae_j2841_uf.yaml (ND 399 mi)
  const double c[] = {10.52, -7.282, -26.37, 79.08, -77.36, 26.07};
  double s = 0;
  for (int i = 0; i < 6; ++i) s += c[i] * std::pow(std::min(2.0, miles / 399.0), i + 1);
  return 1 - std::exp(-s);
}

/// Owns the channels a TripView points into; one interval per cycle unless parts say otherwise.
struct Channels {
  std::vector<double> v, mode, fuel, batt, loss, soc, gen;
  j1711::TripView view(const std::vector<std::pair<std::string, std::size_t>>& parts) const {
    j1711::TripView t;
    t.n = v.size();
    t.speed_mps = v.data();
    t.mode_cs = mode.data();
    t.fuel_kw = fuel.data();
    t.battery_kw = batt.data();
    t.battery_loss_kw = loss.data();
    t.soc_pct = soc.data();
    t.genset_elec_kw = gen.empty() ? nullptr : gen.data();
    t.cycles = j1711::cycles_from_parts(parts, t.n);
    return t;
  }
};

const Json& at(const Json& j, const std::string& path) {
  const Json* v = j.find_path(path);
  INFO(path);
  REQUIRE(v != nullptr);
  return *v;
}

}  // namespace

TEST_CASE("j1711: cycles from trace parts", "[ec][j1711]") {
  using P = std::vector<std::pair<std::string, std::size_t>>;
  auto c = j1711::cycles_from_parts(P{}, 5);
  REQUIRE(c.size() == 1);
  CHECK((c[0].first == 0 && c[0].end == 5));
  c = j1711::cycles_from_parts(P{{"a", 2}, {"b", 4}}, 6);  // intervals 0-1 precede the first part
  REQUIRE(c.size() == 3);
  CHECK(c[0].label == "before a");
  CHECK((c[1].first == 2 && c[1].end == 4 && c[2].first == 4 && c[2].end == 6));
  c = j1711::cycles_from_parts(P{{"a", 0}, {"b", 3}, {"c", 3}, {"d", 9}}, 6);  // empty parts dropped
  REQUIRE(c.size() == 2);
  CHECK((c[0].label == "a" && c[1].label == "c" && c[1].end == 6));
  CHECK(j1711::cycles_from_parts(P{{"a", 0}}, 0).empty());
}

TEST_CASE("j1711: the first cycle that meets the criterion ends CD; later cycles are CS whatever their NEC",
          "[ec][j1711]") {
  // Five 1-interval cycles of 1 km (dt 1 s, 1000 m/s). Fuel 10 kW s each from cycle 2 on;
  // chemical energy out 5, 2, 0.05, 3, 0.05 kW s: NEC -50 % (no fuel: basis none here -> CD),
  // -20 %, -0.5 % (CS), -30 % (CS all the same: the CD test ended at cycle 3), -0.5 % (CS).
  Channels ch{
      {1000, 1000, 1000, 1000, 1000}, {0, 1, 1, 1, 1}, {0, 10, 10, 10, 10}, {5, 2, 0.05, 3, 0.05}, {0, 0, 0, 0, 0},
      {50, 49, 49, 48, 48},           {0, 3, 3, 3, 3}};
  const auto t = ch.view({{"1", 0}, {"2", 1}, {"3", 2}, {"4", 3}, {"5", 4}});
  j1711::Settings s;
  const Json j = j1711::cycle_by_cycle(t, nullptr, s);
  const auto& rows = at(j, "cycles").elements();
  REQUIRE(rows.size() == 5);
  CHECK(rows[0].find("nec_pct")->kind() == Json::Kind::null);
  const char* phase[] = {"cd", "transition", "cs", "cs", "cs"};
  for (int i = 0; i < 5; ++i) CHECK(rows[i].find("phase")->string() == phase[i]);
  CHECK(at(j, "cs_test.cycles").number() == 3);
  // The CS test is cycles 3-5 together: chemical 3.1 kW s over 30 kW s of fuel: NEC -10.33 %, not balanced.
  CHECK(at(j, "cs_test.nec_pct").number() == Approx(-310.0 / 30.0));
  CHECK(at(j, "status").string() == "cs_test_not_charge_balanced");
  CHECK(at(j, "cd_range_km").number() == Approx(2.0));
}

TEST_CASE("j1711: a separate CS test run replaces the trip's own CS cycles", "[ec][j1711]") {
  // Trip: cycle 1 EV (2 km, chemical 0.4 kWh = 1440 kW s over 1 interval), cycle 2 with fuel and
  // small NEC (it would be the trip's own CS test). Separate CS run: 3 km, fuel 7200 kW s (2 kWh),
  // chemical -36 kW s (NEC +0.5 %), gen-set 2160 kW s (efficiency 0.3).
  Channels trip{{2000, 1000}, {0, 1}, {0, 3600}, {1400, 1}, {40, 0}, {90, 90}, {0, 1000}};
  Channels cs{{1500, 1500}, {1, 1}, {3600, 3600}, {-10, -30}, {2, 2}, {14, 14}, {1080, 1080}};
  const auto tv = trip.view({{"lap1", 0}, {"lap2", 1}});
  const auto cv = cs.view({});
  j1711::Settings s;
  const Json own = j1711::cycle_by_cycle(tv, nullptr, s);
  CHECK(at(own, "cs_test.source").string() == "same_trip");
  const Json j = j1711::cycle_by_cycle(tv, &cv, s);
  CHECK(at(j, "cs_test.source").string() == "separate_run");
  CHECK(at(j, "status").string() == "ok");
  CHECK(at(j, "cs_test.nec_pct").number() == Approx(0.5));
  CHECK(at(j, "cs_test.soc_correction_efficiency").number() == Approx(0.3));
  const double mi = 2.0 / 1.609344, uf = fuf(mi);
  CHECK(at(j, "utility_factor").number() == Approx(uf).epsilon(1e-12));
  const double cd_ac = 1440.0 / 3.6 / 0.83 / 2.0;               // Wh/km
  const double cs_corr = (7200.0 + (-36.0) / 0.3) / 3.6 / 3.0;  // Wh/km
  CHECK(at(j, "cs_fuel_corrected_wh_per_km").number() == Approx(cs_corr));
  CHECK(at(j, "uf_weighted_ac_wh_per_km").number() == Approx(uf * cd_ac).epsilon(1e-12));
  CHECK(at(j, "uf_weighted_fuel_wh_per_km").number() == Approx((1 - uf) * cs_corr).epsilon(1e-12));

  SECTION("a separate run without gen-set data needs soc_correction_efficiency") {
    Channels bare = cs;
    bare.gen.clear();
    const auto bv = bare.view({});
    CHECK_THROWS_AS(j1711::cycle_by_cycle(tv, &bv, s), RuntimeError);
    s.soc_correction_efficiency = 0.25;
    CHECK(at(j1711::cycle_by_cycle(tv, &bv, s), "cs_fuel_corrected_wh_per_km").number() ==
          Approx((7200.0 - 36.0 / 0.25) / 3.6 / 3.0));
  }
}
