// Gap attribution (framework/study/, docs/tuning.md#gap-attribution): on hand-made run folders
// whose terms are computed here from the equations, and on shipped pairs whose terms must add up.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kernel/session.hpp"
#include "study/gap.hpp"

using namespace hevsim;
namespace fs = std::filesystem;

namespace {

fs::path gap_dir() {
  const fs::path d = fs::path(HEVSIM_BINARY_DIR) / "tests" / "gap";
  fs::create_directories(d);
  return d;
}

/// One interval of a hand-made run (kW over dt = 1 h, so kW and kWh read the same).
struct Row {
  double wheel_req, wheel, miss, friction, fuel, engine_loss, generator_loss, battery, battery_loss, soc;
  int engine;
};

/// A run folder with the columns and summary keys gap reads.
std::string write_run(const std::string& name, const std::vector<Row>& rows, const std::string& cycle = "cycle.csv") {
  const fs::path d = gap_dir() / name;
  fs::create_directories(d);
  std::ofstream s(d / "summary.json");
  s << "{\"scenario\": {\"name\": \"" << name << "\", \"time_step_s\": 3600, \"intervals\": " << rows.size()
    << ", \"cycle_type\": \"" << cycle << "\", \"vehicle_type\": \"vehicle.road_load\"},"
    << " \"cycle\": {\"distance_km\": 10, \"duration_s\": " << 3600 * rows.size() << "},"
    << " \"soc\": {\"initial_pct\": 50}, \"strategy\": {\"type\": \"strategy.test\"},"
    << " \"output\": {\"timeseries\": \"full\", \"rows\": " << rows.size() << "}}";
  std::ofstream t(d / "timeseries.csv");
  t << "time_s,wheel_power_kw,wheel_delivered_kw,trace_miss_kw,friction_brake_kw,accessory_kw,engine_state,fuel_kw,"
       "obd_kw,engine_loss_kw,generator_loss_kw,battery_kw,battery_loss_kw,soc_pct\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    t << 3600.0 * static_cast<double>(k) << "," << r.wheel_req << "," << r.wheel << "," << r.miss << "," << r.friction
      << ",0," << r.engine << "," << r.fuel << ",0," << r.engine_loss << "," << r.generator_loss << "," << r.battery
      << "," << r.battery_loss << "," << r.soc << "\n";
  }
  return d.string();
}

double term(const study::GapResult& g, const std::string& key) {
  for (const auto& t : g.terms)
    if (t.key == key) return t.fuel_kwh;
  FAIL("no term " << key);
  return 0;
}

}  // namespace

TEST_CASE("gap: a pair that differs only in the energy stored at the end puts it all in that term", "[gap]") {
  // Interval 0 alike: 10 kW at the wheels from the engine (40 kW fuel, 30 kW loss: eta 0.25).
  // Interval 1: B runs the engine at standstill for 8 kW fuel (6 kW loss) and stores its 2 kW.
  const Row drive{10, 10, 0, 0, 40, 30, 0, 0, 0, 50, 2};
  const std::string a = write_run("stored_a", {drive, {0, 0, 0, 0, 0, 0, 0, 0, 0, 50, 0}});
  const std::string b = write_run("stored_b", {drive, {0, 0, 0, 0, 8, 6, 0, -2, 0, 51, 2}});
  const study::GapResult g = study::gap(a, b);
  const double eta = 10.0 / 40.0;  // the base's engine output over its fuel
  CHECK(g.correction_efficiency == Approx(eta));
  CHECK(g.raw_difference_kwh == Approx(8.0));
  CHECK(g.stored_energy_kwh == Approx(2.0 / eta));  // 2 kWh stored, valued at eta: all 8 kWh
  CHECK(g.soc_corrected_difference_kwh == Approx(0.0).margin(1e-12));
  for (const auto& t : g.terms) CHECK(t.fuel_kwh == Approx(0.0).margin(1e-12));
  CHECK(g.residual_kwh == Approx(0.0).margin(1e-12));
}

TEST_CASE("gap: a pair that differs only in the engine's operating point puts it in the efficiency term", "[gap]") {
  // The same 10 kW of engine output: at eta 0.25 (40 kW fuel) in A, at eta 0.30 in B.
  const std::string a = write_run("point_a", {{10, 10, 0, 0, 40, 30, 0, 0, 0, 50, 2}});
  const double fuel_b = 10.0 / 0.30;
  const std::string b = write_run("point_b", {{10, 10, 0, 0, fuel_b, fuel_b - 10, 0, 0, 0, 50, 2}});
  const study::GapResult g = study::gap(a, b);
  const double expect = 10.0 * (1 / 0.30 - 1 / 0.25);  // E_out,B (1/eta_B - 1/eta_A)
  CHECK(g.raw_difference_kwh == Approx(expect));
  CHECK(g.stored_energy_kwh == Approx(0.0).margin(1e-12));
  CHECK(term(g, "converter_efficiency") == Approx(expect));
  for (const auto& t : g.terms)
    if (t.key != "converter_efficiency") CHECK(t.fuel_kwh == Approx(0.0).margin(1e-12));
}

TEST_CASE("gap: losses, trace miss and warm-up each priced at the base's converter efficiency", "[gap]") {
  // Each interval balances: F - L_engine = wheel + generator loss + battery loss - chemical drawn.
  // A: engine output 10 (40 fuel, 30 loss) = 9 at the wheels (1 kW missed) + 1 generator loss;
  //    then 2 kWh of fuel fired with no output (a warm-up).
  const std::string a =
      write_run("terms_a", {{10, 9, 1, 0, 40, 30, 1, 0, 0, 50, 2}, {0, 0, 0, 0, 2, 2, 0, 0, 0, 50, 1}});
  // B: the whole 10 kW delivered, 2 kW generator loss, and the battery gives 0.5 kW at its
  //    terminals (0.5 more lost inside: 1 kWh chemical drawn); engine output 10 + 2 - 0.5 = 11.5.
  const std::string b =
      write_run("terms_b", {{10, 10, 0, 0, 48, 36.5, 2, 0.5, 0.5, 49.9, 2}, {0, 0, 0, 0, 0, 0, 0, 0, 0, 49.9, 0}});
  const study::GapResult g = study::gap(a, b);
  const double p = 40.0 / 10.0;  // 1 / eta_base
  CHECK(term(g, "loss_generator") == Approx(p * (2 - 1)));
  CHECK(term(g, "loss_battery") == Approx(p * 0.5));
  CHECK(term(g, "trace_miss") == Approx(-p * (0 - 1)));
  CHECK(term(g, "starts_warmup") == Approx(0.0 - 2.0));  // B fires nothing, A burned 2 kWh so
  CHECK(term(g, "converter_efficiency") == Approx(11.5 * (48.0 / 11.5 - p)));
  CHECK(g.stored_energy_kwh == Approx(-1.0 * p));  // 1 kWh chemical drawn, valued at eta_base
  CHECK(g.raw_difference_kwh == Approx(48.0 - 42.0));
  CHECK(g.residual_kwh == Approx(0.0).margin(1e-12));
  double sum = g.residual_kwh;
  for (const auto& t : g.terms) sum += t.fuel_kwh;
  CHECK(sum == Approx(g.soc_corrected_difference_kwh));
}

TEST_CASE("gap: the terms of shipped pairs add up; runs of different trips are refused", "[gap]") {
  kernel::Session session;
  auto run = [&](const std::string& rel, const std::string& name) {
    kernel::ScenarioInput in;
    in.file = std::string(HEVSIM_SOURCE_DIR) + "/" + rel;
    kernel::Prepared p = session.prepare(in, {});
    const fs::path dir = gap_dir() / name;
    kernel::RunFolder folder(dir.string(), true);
    kernel::RunOutputs o;
    o.folder = &folder;
    session.run(p, o);
    folder.commit();
    return dir.string();
  };
  const std::string rb = run("scenarios/paper/eec_1lap_cs_rule_based.yaml", "ship_rb");
  const std::string dp = run("scenarios/paper/eec_1lap_cs_dp.yaml", "ship_dp");
  const std::string pr = run("scenarios/examples/parallel_hev_jn1015_rule_based.yaml", "ship_pr");
  const std::string pd = run("scenarios/examples/parallel_hev_jn1015_dp.yaml", "ship_pd");
  for (const auto& pair : {std::make_pair(rb, dp), std::make_pair(dp, rb), std::make_pair(pr, pd)}) {
    const study::GapResult g = study::gap(pair.first, pair.second);
    double sum = g.residual_kwh;
    for (const auto& t : g.terms) sum += t.fuel_kwh;
    INFO(pair.first << " vs " << pair.second);
    CHECK(sum == Approx(g.soc_corrected_difference_kwh).margin(1e-12));
    CHECK(std::fabs(g.residual_kwh) < 1e-9 * g.base.fuel_kwh);  // round-off: each ledger closes
    CHECK(g.stored_energy_kwh + g.soc_corrected_difference_kwh == Approx(g.raw_difference_kwh));
  }
  CHECK_THROWS_WITH(study::gap(rb, pr), Catch::Contains("not the same trip"));
  const std::string other_cycle = write_run("other_cycle", {{10, 10, 0, 0, 40, 30, 0, 0, 0, 50, 2}}, "cycle.other");
  const std::string one = write_run("one_cycle", {{10, 10, 0, 0, 40, 30, 0, 0, 0, 50, 2}});
  CHECK_THROWS_WITH(study::gap(one, other_cycle), Catch::Contains("scenario.cycle_type"));
  const std::string wheel = write_run("other_wheel", {{11, 10, 0, 0, 40, 30, 0, 0, 0, 50, 2}});
  CHECK_THROWS_WITH(study::gap(one, wheel), Catch::Contains("wheel_power_kw differs at interval 0"));
}
