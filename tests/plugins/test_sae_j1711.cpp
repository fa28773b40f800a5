// Tests of report.sae_j1711 on hand-built trips: every expectation is worked out here from the
// definitions (docs/battery_strategy_ec.md) and the SAE J2841 coefficients quoted in
// data/components/sae_j2841_uf.yaml, never by calling the report's own code.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {

// SAE J2841 fleet UF, curves.FUF of data/components/sae_j2841_uf.yaml: ND 399 mi.
double fuf(double miles) {
  const double c[] = {10.52, -7.282, -26.37, 79.08, -77.36, 26.07};
  const double x = std::min(2.0, miles / 399.0);
  double s = 0;
  for (int i = 0; i < 6; ++i) s += c[i] * std::pow(x, i + 1);
  return 1 - std::exp(-s);
}

constexpr double kMile = 1609.344;  // m

/// Runs a report over a series the way the kernel does: open() with the column names, every row
/// through the stream, then compute().
Json run_report(const Report& r, RunRecord rec, const TimeSeries& ts) {
  RunStart start;
  start.trace = rec.trace;
  start.dt_s = rec.dt_s;
  start.intervals = ts.rows();
  start.columns = &ts.names();
  std::unique_ptr<ReportStream> stream = r.open(start);
  std::vector<double> row(ts.names().size());
  for (std::size_t k = 0; k < ts.rows() && stream; ++k) {
    for (std::size_t c = 0; c < row.size(); ++c) row[c] = ts.data(c)[k];
    stream->row(k, row.data());
  }
  rec.stream = stream.get();
  return r.compute(rec);
}

/// A run's record built by hand: one row per interval, dt = 1 s unless set.
struct Trip {
  TimeSeries ts;
  CycleTrace trace;
  RunTotals totals;
  RunRecord rec;
  Trip(const std::vector<double>& mode, const std::vector<double>& v, const std::vector<double>& pb,
       const std::vector<double>& loss, const std::vector<double>& pf, const std::vector<double>& soc) {
    const std::vector<std::pair<const char*, const std::vector<double>*>> cols = {
        {"mode_cs", &mode},         {"speed_mps", &v}, {"battery_kw", &pb},
        {"battery_loss_kw", &loss}, {"fuel_kw", &pf},  {"soc_pct", &soc}};
    for (const auto& c : cols) ts.data(ts.add_column(c.first)) = *c.second;
    rec.dt_s = 1.0;
    rec.totals = &totals;
  }
  void add(const char* name, const std::vector<double>& values) { ts.data(ts.add_column(name)) = values; }
  Json run(const Report& r) const { return run_report(r, rec, ts); }
  /// Cycles starting at the given samples (interval k starts at sample k).
  void parts(const std::vector<std::pair<std::string, std::size_t>>& p) {
    for (const auto& q : p) trace.parts.push_back({q.first, q.second});
    rec.trace = &trace;
  }
};

const Json& at(const Json& j, const std::string& path) {
  const Json* v = j.find_path(path);
  INFO(path);
  REQUIRE(v != nullptr);
  return *v;
}
double num(const Json& j, const std::string& path) {
  const Json& v = at(j, path);
  INFO(path);
  REQUIRE(v.kind() == Json::Kind::number);
  return v.number();
}
bool is_null(const Json& j, const std::string& path) { return at(j, path).kind() == Json::Kind::null; }

Owned<Report> report(const std::string& extra = "") {
  return test::make<Report>("{type: report.sae_j1711" + extra + "}");
}

}  // namespace

TEST_CASE("report.sae_j1711: utility factor against the J2841 check values", "[ec]") {
  // data/components/sae_j2841_uf.yaml check_values_computed_here.
  const double miles[] = {10, 20, 40, 60};
  const double fuf_check[] = {0.2279, 0.3972, 0.6179, 0.7440};
  const double mdiuf_check[] = {0.2709, 0.4561, 0.6767, 0.7912};
  auto rf = report(", method: paper_trip_level, uf_curve: fuf");
  auto rm = report(", method: paper_trip_level, uf_curve: mdiuf");
  CHECK(rf->key() == "ec");
  for (int i = 0; i < 4; ++i) {
    // One CD interval covering the whole distance (dt = 1 s), one CS interval.
    Trip trip({0, 1}, {miles[i] * kMile, 10}, {1, 0}, {0, 0}, {0, 1}, {50, 50});
    trip.add("genset_elec_kw", {0, 0.3});
    const Json a = trip.run(*rf), b = trip.run(*rm);
    CHECK(num(a, "cd_range_km") == Approx(miles[i] * 1.609344));
    CHECK(num(a, "utility_factor") == Approx(fuf_check[i]).margin(1e-4));
    CHECK(num(b, "utility_factor") == Approx(mdiuf_check[i]).margin(1e-4));
    CHECK(num(a, "uf_nd_mi") == 399);
    CHECK(num(b, "uf_nd_mi") == 400);
  }
}

TEST_CASE("report.sae_j1711: paper_trip_level against a hand-computed trip", "[ec]") {
  // dt = 1 s. CD: 3 intervals, 10+20+30 = 60 m; battery 10+20-5 = 25 kW s at the terminals, losses
  // 1+2+0.5, so 11+22-4.5 = 28.5 kW s chemical. CS: 2 intervals, 20 m; battery 5-15 = -10 kW s,
  // losses 0.5+1.5: chemical 5.5-13.5 = -8 kW s; fuel 60 kW s, gen-set 20 kW s (efficiency 1/3).
  Trip trip({0, 0, 0, 1, 1}, {10, 20, 30, 10, 10}, {10, 20, -5, 5, -15}, {1, 2, 0.5, 0.5, 1.5}, {0, 0, 0, 0, 60},
            {50, 49, 48.5, 48.4, 48.6});
  trip.add("genset_elec_kw", {0, 0, 0, 0, 20});
  trip.totals.battery = true;
  trip.totals.soc_initial_pct = 51.0;
  auto r = report(", method: paper_trip_level");
  const Json j = trip.run(*r);
  const double cd_dc_wh = 25.0 / 3.6, cd_chem_wh = 28.5 / 3.6, cs_chem_wh = -8.0 / 3.6, cs_fuel_wh = 60.0 / 3.6;
  CHECK(at(j, "method").string() == "paper_trip_level");
  CHECK(num(j, "cd_range_km") == Approx(0.06));
  CHECK(num(j, "cs_distance_km") == Approx(0.02));
  CHECK(num(j, "cd_dc_wh_per_km") == Approx(cd_dc_wh / 0.06));           // 115.741
  CHECK(num(j, "cd_ac_wh_per_km") == Approx(cd_chem_wh / 0.83 / 0.06));  // 158.969: chemical, not DC
  CHECK(num(j, "cs_fuel_wh_per_km") == Approx(cs_fuel_wh / 0.02));       // 833.333
  CHECK(num(j, "genset_average_efficiency") == Approx(1.0 / 3.0));
  const double corr = (cs_fuel_wh + cs_chem_wh * 3.0) / 0.02;  // 500.000 (DC basis: 416.667)
  CHECK(num(j, "cs_fuel_corrected_wh_per_km") == Approx(corr));
  CHECK(num(j, "paper_trip_level.cs_battery_chemical_kwh") == Approx(-8.0 / 3600));
  CHECK(num(j, "paper_trip_level.cs_battery_dc_kwh") == Approx(-10.0 / 3600));
  CHECK(num(j, "paper_trip_level.cs_entry_soc_pct") == 48.5);
  CHECK(num(j, "paper_trip_level.cs_final_soc_pct") == 48.6);
  const double uf = fuf(0.06 / 1.609344);
  CHECK(num(j, "utility_factor") == Approx(uf).epsilon(1e-12));
  CHECK(num(j, "uf_weighted_fuel_wh_per_km") == Approx(corr * (1 - uf)));
  CHECK(num(j, "uf_weighted_ac_wh_per_km") == Approx(cd_chem_wh / 0.83 / 0.06 * uf));
  CHECK(num(j, "uf_weighted_total_wh_per_km") == Approx(corr * (1 - uf) + cd_chem_wh / 0.83 / 0.06 * uf));

  SECTION("CS from the first interval takes the run's initial SOC") {
    Trip cs({1, 1}, {10, 10}, {1, 1}, {0, 0}, {3, 3}, {40, 39.9});
    cs.add("genset_elec_kw", {1, 1});
    cs.totals.battery = true;
    cs.totals.soc_initial_pct = 40.05;
    const Json k = cs.run(*r);
    CHECK(num(k, "paper_trip_level.cs_entry_soc_pct") == 40.05);
    CHECK(num(k, "utility_factor") == 0.0);
    CHECK(num(k, "cd_range_km") == 0.0);
  }
  SECTION("no CS: the weighted values are null") {
    Trip cd({0, 0}, {10, 10}, {1, 1}, {0, 0}, {0, 0}, {40, 39.9});
    const Json k = cd.run(*r);
    CHECK(is_null(k, "uf_weighted_total_wh_per_km"));
    CHECK(is_null(k, "paper_trip_level.cs_entry_soc_pct"));
    CHECK(is_null(k, "genset_average_efficiency"));
  }
  SECTION("a series without the powertrain columns is a RuntimeError, not a crash") {
    TimeSeries ts;
    ts.data(ts.add_column("speed_mps")) = {1.0};
    CHECK_THROWS_AS(run_report(*r, RunRecord(), ts), RuntimeError);
  }
}

TEST_CASE("report.sae_j1711: a CS run that ends at its start SOC gets no SOC correction", "[ec]") {
  // C = 10 kWh, SOC 50 %. Interval 1 discharges 20 kW at the terminals with 2 kW of R I^2 loss
  // (22 kW chemical: dSOC = -22/3600/10 100 %); interval 2 charges -24 kW with 2 kW loss (-22 kW
  // chemical): back at 50 %. Net terminal energy -4 kW s, net chemical energy 0. The terminal (DC)
  // definition would credit 4/3600 kWh / 0.325 of fuel; the chemical one credits nothing.
  const double soc1 = 50.0 - 22.0 / 3600.0 / 10.0 * 100.0;
  Trip trip({1, 1}, {10, 10}, {20, -24}, {2, 2}, {0, 80}, {soc1, 50.0});
  trip.add("genset_elec_kw", {0, 26});  // efficiency 26/80 = 0.325
  trip.totals.battery = true;
  trip.totals.soc_initial_pct = 50.0;
  for (const char* m : {"paper_trip_level", "cycle_by_cycle"}) {
    INFO(m);
    const Json j = trip.run(*report(std::string(", method: ") + m));
    const double raw = 80.0 / 3.6 / 0.02;  // Wh / km
    CHECK(num(j, "cs_fuel_wh_per_km") == Approx(raw).epsilon(1e-12));
    CHECK(num(j, "cs_fuel_corrected_wh_per_km") == Approx(raw).epsilon(1e-12));
    CHECK(num(j, "uf_weighted_total_wh_per_km") == Approx(raw).epsilon(1e-12));
  }
}

TEST_CASE("battery.rint: terminal power + loss is the chemical power -dSOC/100 C / dt the report uses",
          "[ec][battery]") {
  auto b = test::make<Battery>(
      "{type: battery.rint, ocv_file: data/components/battery_lfp_sony_us26650_ocv.csv, "
      "rint_charge_file: data/components/battery_lfp_sony_us26650_rint_charge_ohm.csv, "
      "rint_discharge_file: data/components/battery_lfp_sony_us26650_rint_discharge_ohm.csv, "
      "cells_series: 98, cells_parallel: 20, cell_capacity_ah: 3.0, capacity_kwh: 18.9, "
      "max_discharge_current_a: 400, max_charge_current_a: 200, initial_soc_pct: 60}");
  double soc = b->soc_pct();
  for (double p : {80.0, -40.0, 15.0, -5.0}) {
    const BatteryStep s = b->step(p, 1.0);
    const double chem_kw = -(s.soc_pct - soc) / 100.0 * 18.9 * 3600.0;  // per 1 s
    CHECK(s.power_kw + s.loss_kw == Approx(chem_kw).epsilon(1e-9));
    CHECK(s.loss_kw > 0);
    soc = s.soc_pct;
  }
}

TEST_CASE("report.sae_j1711: cycle_by_cycle on a 3-cycle trip with hand-computed UF_i", "[ec]") {
  // dt = 1 s, two intervals per cycle. Distances 10, 10 and 20 mi (D = 10, 20, 40 mi).
  //  cycle 1 (EV): battery 10+10 kW s, losses 1+1 -> chemical 22; no fuel; wheel 15+5 = 20 kW s
  //                -> NEC = -22 = -110 % of tractive energy: CD.
  //  cycle 2:      the strategy enters CS in its second interval. battery 8-2, losses 0.5+0.5 ->
  //                chemical 7; fuel 100 kW s -> NEC -7 % of fuel: CD, the transition cycle.
  //  cycle 3:      battery 3-3.6, losses 0.25+0.25 -> chemical -0.1; fuel 50+50 -> NEC +0.1 %:
  //                within 1 %: charge sustaining, the CS test (same trip).
  //  gen-set 30 kW s in cycle 2, 15+15 in cycle 3: efficiency 60/200 = 0.3.
  const double v1 = 10 * kMile / 2, v3 = 20 * kMile / 2;
  Trip trip({0, 0, 0, 1, 1, 1}, {v1, v1, v1, v1, v3, v3}, {10, 10, 8, -2, 3, -3.6}, {1, 1, 0.5, 0.5, 0.25, 0.25},
            {0, 0, 0, 100, 50, 50}, {49, 48, 47, 46.9, 46.91, 46.9});
  trip.add("genset_elec_kw", {0, 0, 0, 30, 15, 15});
  trip.add("wheel_power_kw", {15, 5, 12, 3, 20, -5});
  trip.parts({{"lap1", 0}, {"lap2", 2}, {"lap3", 4}});
  const double km10 = 10 * 1.609344, km20 = 20 * 1.609344;
  // Hand-computed weights: UF_1 = UF(10 mi) = 0.2279, UF_2 = UF(20) - UF(10) = 0.3972 - 0.2279.
  const double uf1 = fuf(10), uf2 = fuf(20) - fuf(10), ufn = fuf(20);
  CHECK(uf1 == Approx(0.2279).margin(1e-4));
  CHECK(uf2 == Approx(0.3972 - 0.2279).margin(2e-4));
  const double e1_ac = 22.0 / 3.6 / 0.83 / km10, e2_ac = 7.0 / 3.6 / 0.83 / km10;  // Wh/km
  const double e2_fuel = 100.0 / 3.6 / km10;
  const double cs_corr = (100.0 + (-0.1) / 0.3) / 3.6 / km20;
  const double fuel_uf = uf2 * e2_fuel + (1 - ufn) * cs_corr, ac_uf = uf1 * e1_ac + uf2 * e2_ac;

  const Json j = trip.run(*report());
  CHECK(at(j, "method").string() == "cycle_by_cycle");
  const Json& c = at(j, "cycle_by_cycle");
  CHECK(at(c, "status").string() == "ok");
  const auto& rows = at(c, "cycles").elements();
  REQUIRE(rows.size() == 3);
  const char* phase[] = {"cd", "transition", "cs"};
  const double nec_pct[] = {-110.0, -7.0, 0.1};
  for (int i = 0; i < 3; ++i) {
    INFO("cycle " << i + 1);
    CHECK(at(rows[i], "phase").string() == phase[i]);
    CHECK(num(rows[i], "nec_pct") == Approx(nec_pct[i]).epsilon(1e-9));
  }
  CHECK(at(rows[0], "nec_basis").string() == "tractive");
  CHECK(at(rows[1], "nec_basis").string() == "fuel");
  CHECK(num(rows[0], "uf_weight") == Approx(uf1).epsilon(1e-12));
  CHECK(num(rows[1], "uf_weight") == Approx(uf2).epsilon(1e-12));
  CHECK(is_null(rows[2], "uf_weight"));
  CHECK(num(rows[1], "fuel_kwh") == Approx(100.0 / 3600));  // the transition cycle keeps its fuel
  CHECK(num(rows[0], "ac_wh_per_km") == Approx(e1_ac));
  CHECK(num(rows[2], "distance_km") == Approx(km20));
  CHECK(num(c, "transition_cycle") == 2);
  CHECK(num(j, "cd_range_km") == Approx(2 * km10));
  CHECK(num(j, "utility_factor") == Approx(ufn).epsilon(1e-12));
  CHECK(num(j, "cd_fuel_wh_per_km") == Approx(uf2 * e2_fuel / ufn));
  CHECK(num(j, "cd_ac_wh_per_km") == Approx(ac_uf / ufn));
  CHECK(num(j, "cs_distance_km") == Approx(km20));
  CHECK(num(j, "cs_fuel_wh_per_km") == Approx(100.0 / 3.6 / km20));
  CHECK(num(j, "cs_fuel_corrected_wh_per_km") == Approx(cs_corr));
  CHECK(at(c, "cs_test.source").string() == "same_trip");
  CHECK(num(c, "cs_test.soc_correction_efficiency") == Approx(0.3));
  CHECK(num(j, "uf_weighted_fuel_wh_per_km") == Approx(fuel_uf).epsilon(1e-12));
  CHECK(num(j, "uf_weighted_ac_wh_per_km") == Approx(ac_uf).epsilon(1e-12));
  CHECK(num(j, "uf_weighted_total_wh_per_km") == Approx(fuel_uf + ac_uf).epsilon(1e-12));
  // The trip-level reading is reported beside it: CD = the 3 intervals before mode_cs, one UF.
  CHECK(num(j, "paper_trip_level.cd_range_km") == Approx(1.5 * km10));
  CHECK(num(j, "paper_trip_level.utility_factor") == Approx(fuf(15)).epsilon(1e-12));

  SECTION("paper_trip_level fills the headline keys when chosen") {
    const Json k = trip.run(*report(", method: paper_trip_level"));
    for (const char* key :
         {"cd_range_km", "utility_factor", "cs_fuel_corrected_wh_per_km", "uf_weighted_total_wh_per_km"})
      CHECK(num(k, key) == num(k, std::string("paper_trip_level.") + key));
    CHECK(num(k, "cycle_by_cycle.uf_weighted_total_wh_per_km") == Approx(fuel_uf + ac_uf).epsilon(1e-12));
  }
  SECTION("a tighter end-of-CD criterion keeps cycle 3 in CD: no CS test, no weighted figures") {
    const Json k = trip.run(*report(", cd_end_nec_pct: 0.05"));
    CHECK(at(k, "cycle_by_cycle.status").string() == "no_cs_test");
    CHECK(at(k, "cycle_by_cycle.cycles").elements()[2].find("phase")->string() == "transition");
    CHECK(num(k, "utility_factor") == Approx(fuf(40)).epsilon(1e-12));
    CHECK(is_null(k, "uf_weighted_total_wh_per_km"));
  }
  SECTION("a CS test outside the NEC tolerance is not used") {
    const Json k = trip.run(*report(", cs_nec_tolerance_pct: 0.05"));
    CHECK(at(k, "cycle_by_cycle.status").string() == "cs_test_not_charge_balanced");
    CHECK(at(k, "cycle_by_cycle.cs_test.nec_within_tolerance").boolean() == false);
    CHECK(is_null(k, "uf_weighted_total_wh_per_km"));
    CHECK(num(k, "cs_fuel_corrected_wh_per_km") == Approx(cs_corr));
  }
  SECTION("cycles_from: whole_trip judges the trip as one cycle") {
    const Json k = trip.run(*report(", cycles_from: whole_trip"));
    const auto& one = at(k, "cycle_by_cycle.cycles").elements();
    REQUIRE(one.size() == 1);
    CHECK(num(one[0], "nec_pct") == Approx(-100.0 * (22 + 7 - 0.1) / 200).epsilon(1e-9));
    CHECK(at(one[0], "phase").string() == "transition");
  }
  SECTION("without parts the whole trip is one cycle") {
    trip.rec.trace = nullptr;
    CHECK(at(trip.run(*report()), "cycle_by_cycle.cycles").elements().size() == 1);
  }
}

TEST_CASE("report.sae_j1711: SOC correction efficiency without a genset_elec_kw column", "[ec]") {
  // A CS trip of 0.02 km, fuel 60 kW s, chemical energy out 5.5 - 5.4 = 0.1 kW s (NEC -0.17 %: a
  // valid CS test), and no gen-set column.
  Trip trip({1, 1}, {10, 10}, {5, -5.9}, {0.5, 0.5}, {0, 60}, {50, 50});
  for (const char* m : {"paper_trip_level", "cycle_by_cycle"}) {
    INFO(m);
    try {
      trip.run(*report(std::string(", method: ") + m));
      FAIL("no error without genset_elec_kw and soc_correction_efficiency");
    } catch (const RuntimeError& e) {
      CHECK(std::string(e.what()).find("soc_correction_efficiency") != std::string::npos);
      CHECK(std::string(e.what()).find("genset_elec_kw") != std::string::npos);
    }
    const Json j = trip.run(*report(std::string(", method: ") + m + ", soc_correction_efficiency: 0.4"));
    CHECK(num(j, "cs_fuel_corrected_wh_per_km") == Approx((60.0 + 0.1 / 0.4) / 3.6 / 0.02));
  }
  SECTION("the parameter, when set, wins over the measured gen-set average") {
    trip.add("genset_elec_kw", {0, 20});
    const Json j = trip.run(*report(", method: paper_trip_level, soc_correction_efficiency: 0.4"));
    CHECK(num(j, "paper_trip_level.soc_correction_efficiency") == 0.4);
    CHECK(at(j, "paper_trip_level.soc_correction_efficiency_source").string() == "parameter soc_correction_efficiency");
    CHECK(num(j, "genset_average_efficiency") == Approx(1.0 / 3.0));
  }
}
