// The loader against broken fixture libraries; cycle plugins against the data; road load against
// hand calculations.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "plugin_fixture.hpp"

using namespace hevsim;
namespace fs = std::filesystem;

namespace {
std::string bad(const char* name) { return std::string(HEVSIM_BAD_PLUGIN_DIR) + "/" + name; }

std::string load_error(const char* dir, bool with_builtins = false) {
  kernel::Registry reg;
  if (with_builtins) reg.load_dir(HEVSIM_PLUGIN_DIR, true, "test");
  try {
    reg.load_dir(bad(dir), true, "test");
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

CycleTrace trace_of(std::vector<double> v) {
  CycleTrace t;
  for (std::size_t k = 0; k < v.size(); ++k) t.time_s.push_back(static_cast<double>(k));
  t.speed_mps = std::move(v);
  t.grade_rad.assign(t.time_s.size(), 0.0);
  return t;
}

const char* kVehicle = "{type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}";
constexpr double kAero = 0.5 * 1.2 * 0.75;     // N/(m/s)^2
constexpr double kRoll = 2800 * 9.81 * 0.009;  // N
}  // namespace

TEST_CASE("loader: a library without a manifest", "[loader]") {
  CHECK_THAT(load_error("no_manifest"), Catch::Contains("no hevsim manifest") && Catch::Contains("hevsim_add_plugin"));
}
TEST_CASE("loader: a library built for another ABI", "[loader]") {
  CHECK_THAT(load_error("wrong_abi"),
             Catch::Contains("built for plugin ABI 999, this hevsim uses ABI " + std::to_string(hevsim::kAbiVersion)));
}
TEST_CASE("loader: a library registering one type twice", "[loader]") {
  CHECK_THAT(load_error("twice"), Catch::Contains("registers type 'obd.fixture_twice' twice"));
}
TEST_CASE("loader: a type clashing with a built-in", "[loader]") {
  CHECK_THAT(load_error("duplicate_builtin", true), Catch::Contains("plugin type 'cycle.csv' is registered twice"));
}
TEST_CASE("loader: a plugin that throws in its constructor", "[loader]") {
  kernel::Registry reg;
  reg.load_dir(bad("throws"), true, "test");
  REQUIRE(reg.find("vehicle.fixture_throws"));
  Value root = kernel::parse_yaml_text(
      "hevsim: 1\ncycle: {type: cycle.standard, name: udds}\nvehicle: {type: vehicle.fixture_throws}\n", "t.yaml");
  reg.load_dir(HEVSIM_PLUGIN_DIR, true, "test");
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(root, reg, d);
  REQUIRE(d.empty());
  CHECK_THROWS_WITH(kernel::build_plant(resolved, reg),
                    Catch::Contains("plugin 'vehicle.fixture_throws'") &&
                        Catch::Contains("failed in its constructor: fixture constructor failure"));
}
TEST_CASE("loader: objects keep their library alive", "[loader]") {
  Owned<Vehicle> v;
  {
    kernel::Registry reg;
    reg.load_dir(bad("good"), true, "test");
    Diagnostics d;
    Value sec = kernel::resolve_section(kernel::parse_yaml_text("{type: vehicle.fixture_constant, power_kw: 3}", "x"),
                                        "vehicle", "vehicle", reg, d);
    test::detail::TestContext ctx;
    const kernel::TypeInfo* ti = reg.find("vehicle.fixture_constant");
    v = Owned<Vehicle>(static_cast<Vehicle*>(ti->create(sec, ctx).release()), PluginDeleter{ti->library_handle});
  }  // the registry is gone; the vehicle's deleter still holds the library
  CHECK(v->demand(trace_of({0, 1, 2}), 1.0).wheel_power_kw[1] == 3.0);
}

TEST_CASE("standard cycle distances match the EPA data", "[cycle]") {
  // (cycle, km, margin): the data's own sums to 1 m; EPA's stated distances of LA92 (9.82 mi), NYCC
  // (1.18 mi) and SC03 (3.58 mi) to the 10 m their rounding allows.
  const std::vector<std::tuple<const char*, double, double>> expect = {
      {"udds", 11.990, 0.001}, {"hwfet", 16.507, 0.001}, {"us06", 12.888, 0.001}, {"505", 5.779, 0.001},
      {"la92", 15.80, 0.01},   {"nycc", 1.90, 0.01},     {"sc03", 5.76, 0.01}};
  for (const auto& [name, km, margin] : expect) {
    auto r = test::run_scenario(std::string("scenarios/cycles/") + name + ".yaml");
    INFO(name);
    CHECK(r.json().find_path("cycle.distance_km")->number() == Approx(km).margin(margin));
  }
  auto e = test::run_scenario("scenarios/paper/eec_cycle_analysis.yaml");
  CHECK(e.json().find_path("cycle.distance_km")->number() == Approx(5.779 + 16.507 + 2.852 + 10.035).margin(0.002));
  CHECK(e.json().find_path("cycle.duration_s")->number() == 505 + 765 + 235 + 364);
}

TEST_CASE("cycle.standard speed_scale multiplies every speed on the same time base", "[cycle]") {
  // HWFET: 16.507 km in 765 s, top speed 59.9 mph = 26.778 m/s (the EPA data). Scaled by 1.3 the
  // distance and the top speed are 1.3 times those, the duration the same.
  auto r = test::run_scenario("scenarios/cycles/hwfet.yaml", {"cycle.speed_scale=1.3"});
  CHECK(r.json().find_path("cycle.distance_km")->number() == Approx(1.3 * 16.507).margin(0.002));
  CHECK(r.json().find_path("cycle.duration_s")->number() == 765);
  CHECK(r.json().find_path("cycle.max_speed_kmh")->number() == Approx(1.3 * 59.9 * 1.609344).margin(0.01));
}

TEST_CASE("cycle.csv: units, resampling and rejections point into the file", "[cycle]") {
  const fs::path dir = fs::path(HEVSIM_BINARY_DIR) / "tests" / "cycle_csv";
  fs::create_directories(dir);
  const std::string f = (dir / "kmh.csv").string();
  std::ofstream(f) << "t,v,g\n0,0,0\n2,36,1\n4,36,1\n";
  auto c = test::make<Cycle>("{type: cycle.csv, file: '" + f +
                             "', time_column: t, speed_column: v, speed_unit: kmh, grade_column: g}");
  const CycleTrace tr = c->trace();
  CHECK(tr.speed_mps[1] == Approx(10.0));
  CHECK(tr.grade_rad[1] == Approx(std::atan(0.01)));
  const CycleTrace rs = kernel::resample(tr, 1.0);
  REQUIRE(rs.size() == 5);
  CHECK(rs.speed_mps[1] == Approx(5.0));
  auto bad_file = [&](const char* name, const char* text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    try {
      test::make<Cycle>("{type: cycle.csv, file: '" + p + "'}");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(bad_file("nonmono.csv", "time_s,speed_mps\n0,0\n2,1\n1,1\n"),
             Catch::Contains("nonmono.csv:4:1: error: cycle.file: non-monotonic time"));
  CHECK_THAT(bad_file("dup.csv", "time_s,speed_mps\n0,0\n1,1\n1,1\n"), Catch::Contains("duplicated time"));
  CHECK_THAT(bad_file("neg.csv", "time_s,speed_mps\n0,0\n1,-1\n"),
             Catch::Contains("neg.csv:3:1: error: cycle.file: negative speed"));
  CHECK_THAT(bad_file("empty.csv", ""), Catch::Contains("file is empty"));
  CHECK_THAT(bad_file("ragged.csv", "time_s,speed_mps\n0,0\n1\n"), Catch::Contains("row has 1 cells, header has 2"));
  CHECK_THAT(bad_file("nan.csv", "time_s,speed_mps\n0,0\n1,NaN\n"), Catch::Contains("not a finite number (got 'NaN')"));
  CHECK_THAT(bad_file("nocol.csv", "a,b\n0,0\n1,1\n"), Catch::Contains("no column 'time_s'"));
}

TEST_CASE("road load at constant speed equals aero + rolling resistance times speed", "[road_load]") {
  auto v = test::make<Vehicle>(kVehicle);
  const Demand d = v->demand(trace_of({10, 10, 10}), 1.0);
  const double hand = (kAero * 100 + kRoll) * 10;  // 2922.12 W
  CHECK(std::fabs(d.wheel_power_kw[0] * 1000 - hand) <= 1e-9 * hand);
  CHECK(hand == Approx(2922.12));
}

TEST_CASE("road load under constant acceleration matches the closed-form sum", "[road_load]") {
  auto v = test::make<Vehicle>(kVehicle);
  std::vector<double> sp;
  for (int k = 0; k <= 10; ++k) sp.push_back(k);  // 0..10 m/s at 1 m/s^2
  const Demand d = v->demand(trace_of(sp), 1.0);
  double e = 0;
  for (double p : d.wheel_power_kw) e += p * 1000;
  // Interval speeds k + 1/2: sum = n^2/2 = 50, sum of cubes = n^2 (2 n^2 - 1) / 8 = 2487.5 for n = 10.
  const double hand = 2800 * 1.0 * 50 + kAero * 2487.5 + kRoll * 50;
  CHECK(std::fabs(e - hand) <= 1e-9 * hand);
  CHECK(d.accel_mps2[3] == 1.0);
}

TEST_CASE("road load on a trapezoid: braking energy and standstill", "[road_load]") {
  auto v = test::make<Vehicle>(
      "{type: vehicle.road_load, mass_kg: 1500, cd_a_m2: 0.6, crr: 0.01, rotating_inertia_factor: 1.05}");
  // 0 -> 20 m/s in 4 s, 3 s cruise, 20 -> 0 in 4 s, 2 s standstill.
  const Demand d = v->demand(trace_of({0, 5, 10, 15, 20, 20, 20, 20, 15, 10, 5, 0, 0, 0}), 1.0);
  const double aero = 0.5 * 1.2 * 0.6, roll = 1500 * 9.81 * 0.01, mi = 1500 * 1.05;
  double pos = 0, neg = 0;
  for (double p : d.wheel_power_kw) (p > 0 ? pos : neg) += p * 1000;
  // Acceleration intervals: v = 2.5, 7.5, 12.5, 17.5 at a = 5; cruise 3 x 20; deceleration the
  // same speeds at a = -5 (net force negative at all of them, so all braking); standstill 0.
  const double sv = 2.5 + 7.5 + 12.5 + 17.5,
               sv3 = std::pow(2.5, 3) + std::pow(7.5, 3) + std::pow(12.5, 3) + std::pow(17.5, 3);
  const double acc = mi * 5 * sv + aero * sv3 + roll * sv;
  const double cruise = 3 * (aero * 400 + roll) * 20;
  const double brake = -mi * 5 * sv + aero * sv3 + roll * sv;
  CHECK(std::fabs(pos - (acc + cruise)) <= 1e-9 * (acc + cruise));
  CHECK(std::fabs(neg - brake) <= 1e-9 * std::fabs(brake));
  CHECK(d.wheel_power_kw.back() == 0.0);  // no rolling resistance at standstill
}

TEST_CASE("grade adds m g sin(alpha) v", "[road_load]") {
  auto v = test::make<Vehicle>(kVehicle);
  CycleTrace t = trace_of({10, 10});
  t.grade_rad = {std::atan(0.05), std::atan(0.05)};
  const double p = v->demand(t, 1.0).wheel_power_kw[0] * 1000;
  const double hand = (kAero * 100 + kRoll + 2800 * 9.81 * std::sin(std::atan(0.05))) * 10;
  CHECK(std::fabs(p - hand) <= 1e-9 * hand);
}

TEST_CASE("cycle analysis metrics against a hand calculation", "[cycle]") {
  auto v = test::make<Vehicle>(kVehicle);
  // 2 s idle, 0 -> 10 in 2 s, 2 s cruise, 10 -> 0 in 2 s, 2 s idle: 10 s, 40 m.
  const CycleTrace t = trace_of({0, 0, 0, 5, 10, 10, 10, 5, 0, 0, 0});
  const Demand d = v->demand(t, 1.0);
  const Json j = kernel::to_json(kernel::cycle_analysis(t, d, 1.0));
  CHECK(j.find("distance_km")->number() == Approx(0.040));
  CHECK(j.find("idle_time_pct")->number() == Approx(40.0));
  CHECK(j.find("max_speed_kmh")->number() == Approx(36.0));
  double pos = 0, peak = 0;
  for (double p : d.wheel_power_kw) {
    if (p > 0) pos += p;
    peak = std::max(peak, p);
  }
  CHECK(j.find("positive_propulsion_energy_wh_per_km")->number() == Approx(pos * 1000 / 3600 / 0.040));
  CHECK(j.find("average_positive_power_kw")->number() == Approx(pos / 10));
  CHECK(j.find("peak_power_kw")->number() == Approx(peak));
  // Hand: the peak is the 5 -> 10 interval: (2800*5 + aero*7.5^2 + roll) * 7.5 W.
  CHECK(peak * 1000 == Approx((2800 * 5 + kAero * 56.25 + kRoll) * 7.5));
}

TEST_CASE("cycle channels: declared columns are held between samples and reach the demand per interval", "[cycle]") {
  const fs::path dir = fs::path(HEVSIM_BINARY_DIR) / "tests" / "cycle_channels";
  fs::create_directories(dir);
  const std::string f = (dir / "ch.csv").string();
  // Samples every 2 s; resampled to 1 s, a held channel keeps the value of the sample at or before t.
  std::ofstream(f) << "time_s,speed_mps,gear,load_kw\n0,0,1,5\n2,4,2,7\n4,4,3,9\n";
  auto c = test::make<Cycle>("{type: cycle.csv, file: '" + f + "', gear_column: gear, channels: [load_kw]}");
  const CycleTrace tr = c->trace();
  REQUIRE(tr.channels.size() == 2);
  REQUIRE(tr.channel("gear"));
  REQUIRE(tr.channel("load_kw"));
  const CycleTrace rs = kernel::resample(tr, 1.0);
  REQUIRE(rs.size() == 5);
  CHECK(rs.channel("gear")->values == std::vector<double>{1, 1, 2, 2, 3});
  CHECK(rs.channel("load_kw")->values == std::vector<double>{5, 5, 7, 7, 9});
  // Through a whole run: the demand's channel has one value per interval (its first sample's).
  const std::string s = (dir / "s.yaml").string();
  std::ofstream(s) << "hevsim: 1\ncycle: {type: cycle.csv, file: ch.csv, channels: [load_kw]}\nvehicle: " << kVehicle
                   << "\n";
  kernel::RunResult r = test::run_scenario(fs::relative(s, HEVSIM_SOURCE_DIR).string());
  REQUIRE(r.demand.channel("load_kw"));
  CHECK(r.demand.channel("load_kw")->values == std::vector<double>{5, 5, 7, 7});
  CHECK_FALSE(r.demand.channel("gear"));
  // A column the file lacks is an error at the file; a composite keeps only channels every segment has.
  CHECK_THROWS_WITH(test::make<Cycle>("{type: cycle.csv, file: '" + f + "', channels: [nope]}"),
                    Catch::Contains("no column 'nope'"));
  auto comp = test::make<Cycle>("{type: cycle.composite, segments: [{type: cycle.csv, file: '" + f +
                                "', gear_column: gear, channels: [load_kw]}, {type: cycle.csv, file: '" + f +
                                "', gear_column: gear}]}");
  const CycleTrace ct = comp->trace();
  REQUIRE(ct.channels.size() == 1);
  CHECK(ct.channels[0].name == "gear");
  CHECK(ct.channels[0].values.size() == ct.size());
}
