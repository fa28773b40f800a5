// procedure.sae_j1711 and report.sae_j1711 over a procedure's runs, and the charge-sustaining
// hybrid's test: every expectation is worked out here from the runs' time series (each run's
// timeseries_NN_<label>.csv) by the definitions of docs/procedures.md and the SAE J2841 fleet UF
// coefficients of data/components/sae_j2841_uf.yaml, never by calling the code under test.
#include <catch2/catch.hpp>

#include "procedure_fixture.hpp"

using namespace hevsim;
using namespace hevsim::test;

namespace {

// SAE J2841 fleet UF, curves.FUF of data/components/sae_j2841_uf.yaml: ND 399 mi.
double fuf(double metres) {
  const double c[] = {10.52, -7.282, -26.37, 79.08, -77.36, 26.07};
  const double x = std::min(2.0, metres / 1609.344 / 399.0);
  double s = 0;
  for (int i = 0; i < 6; ++i) s += c[i] * std::pow(x, i + 1);
  return 1 - std::exp(-s);
}

/// A small series PHEV (the paper's parts) on the 505 cycle from 24 % SOC, the DP in CS.
std::string small_phev(const std::string& procedure) {
  return "hevsim: 1\nname: j1711_small\nextends: " + std::string(HEVSIM_SOURCE_DIR) +
         "/scenarios/paper/eec_3lap_dp_cs.yaml\n"
         "cycle: {type: cycle.standard, name: \"505\"}\n"
         "battery: {initial_soc_pct: 24}\n"
         "strategy: {soc_resolution_pct: 0.01}\n"
         "procedure: " +
         procedure +
         "\n"
         "reports: [{type: report.sae_j1711, method: cycle_by_cycle}]\n";
}

/// |NEC| in % of the fuel energy (of the positive tractive energy without fuel): J1711's end of CD.
double nec_pct(const RunSums& s) { return -100.0 * s.chem / (s.fuel > 0 ? s.fuel : s.tractive); }

std::string series_file(const std::string& out, int i, const std::string& label) {
  char n[8];
  std::snprintf(n, sizeof n, "%02d", i);
  return out + "/timeseries_" + n + "_" + label + ".csv";
}

}  // namespace

TEST_CASE("procedure.sae_j1711: the CD test stops at the first cycle within 1 %, UF weights and figures by hand",
          "[procedure][j1711]") {
  TempDir tmp("j1711_proc");
  const std::string out = (tmp.dir / "run").string();
  const Json j = run_to_folder(tmp.write("s.yaml", small_phev("{type: procedure.sae_j1711, max_cd_cycles: 8}")), out);
  // The runs as the procedure named them; every CD-test run before the last has |NEC| > 1 %.
  const Json& runs = at(j, "procedure.runs");
  REQUIRE(runs.elements().size() >= 3);
  std::vector<RunSums> cd;
  std::size_t i = 0;
  for (; i + 1 < runs.elements().size(); ++i) {
    const std::string label = "cd_" + std::to_string(i + 1);
    CHECK(at(runs.elements()[i], "label").string() == label);
    cd.push_back(sums(read_csv(series_file(out, static_cast<int>(i + 1), label))));
  }
  REQUIRE(at(runs.elements()[i], "phase").string() == "cs");
  const std::size_t n_test = cd.size();
  for (std::size_t c = 0; c + 1 < n_test; ++c) CHECK(std::fabs(nec_pct(cd[c])) > 1.0);
  CHECK(std::fabs(nec_pct(cd.back())) <= 1.0);  // the criterion stopped the CD test here
  CHECK(number(j, "procedure.first_cs_cycle_index") == static_cast<double>(n_test - 1));
  CHECK(at(j, "procedure.cd_test_end").string() == "criterion met");

  // The CS test starts where the last CD cycle ended: the last row of run n_test - 1.
  const RunSums cs = sums(read_csv(series_file(out, static_cast<int>(n_test + 1), "cs")));
  const double cd_end_soc = cd[n_test - 2].last_soc;
  CHECK(number(runs.elements()[n_test], "summary.soc.initial_pct") == cd_end_soc);

  // UF_i = UF(D_i) - UF(D_i-1) over the CD cycles (the cycle meeting the criterion is not one).
  double d = 0, uf_prev = 0, w_fuel = 0, w_ac = 0;
  const std::size_t n_cd = n_test - 1;
  for (std::size_t c = 0; c < n_cd; ++c) {
    d += cd[c].m;
    const double uf_i = fuf(d) - uf_prev;
    uf_prev = fuf(d);
    const Json& row = at(j, "ec.cycle_by_cycle.cycles").elements().at(c);
    CHECK(number(row, "uf_weight") == Approx(uf_i).epsilon(1e-12));
    w_fuel += uf_i * cd[c].fuel * 1e6 / cd[c].m;  // Wh/km: kWh * 1000 / (m / 1000)
    w_ac += uf_i * cd[c].chem / 0.83 * 1e6 / cd[c].m;
  }
  const double uf_n = fuf(d);
  CHECK(number(j, "ec.cd_range_km") == Approx(d / 1000.0).epsilon(1e-12));
  CHECK(number(j, "ec.utility_factor") == Approx(uf_n).epsilon(1e-12));
  // The CD figures: UF-weighted means over the CD cycles, sum_i UF_i EC_i / UF(D_n).
  CHECK(number(j, "ec.cd_fuel_wh_per_km") == Approx(w_fuel / uf_n).epsilon(1e-9));
  CHECK(number(j, "ec.cd_ac_wh_per_km") == Approx(w_ac / uf_n).epsilon(1e-9));
  // The CS test: SOC-corrected to zero NEC at its gen-set's average efficiency.
  const double eta = cs.gen_with_fuel / cs.fuel_with_gen;
  const double cs_wpk = (cs.fuel + cs.chem / eta) * 1e6 / cs.m;
  CHECK(number(j, "ec.cs_fuel_corrected_wh_per_km") == Approx(cs_wpk).epsilon(1e-9));
  CHECK(number(j, "ec.uf_weighted_fuel_wh_per_km") == Approx(w_fuel + (1 - uf_n) * cs_wpk).epsilon(1e-9));
  CHECK(number(j, "ec.uf_weighted_ac_wh_per_km") == Approx(w_ac).epsilon(1e-9));
  CHECK(at(j, "ec.cycle_by_cycle.status").string() == "ok");
  CHECK(at(j, "ec.cycle_by_cycle.cs_test.source").string() == "separate_run");
}

TEST_CASE("procedure.sae_j1711: a stated CS start SOC, and the declared bound on CD cycles", "[procedure][j1711]") {
  TempDir tmp("j1711_stated");
  SECTION("cs_start: stated") {
    const std::string out = (tmp.dir / "a").string();
    const Json j = run_to_folder(
        tmp.write(
            "a.yaml",
            small_phev("{type: procedure.sae_j1711, max_cd_cycles: 8, cs_start: stated, cs_initial_soc_pct: 16}")),
        out);
    const std::vector<Json>& runs = at(j, "procedure.runs").elements();
    const Json& cs = runs.back();
    CHECK(at(cs, "phase").string() == "cs");
    CHECK(number(cs, "summary.soc.initial_pct") == 16.0);
    // The first row's SOC is 16 % less that interval's chemical energy (eq. 8: dSOC = -E_chem / C).
    const Csv c = read_csv(series_file(out, static_cast<int>(runs.size()), "cs"));
    const double e0 = (c.at("battery_kw")[0] + c.at("battery_loss_kw")[0]) / 3600.0;
    CHECK(c.at("soc_pct")[0] == Approx(16.0 - 100.0 * e0 / 18.9).epsilon(1e-9));
  }
  SECTION("max_cd_cycles: 1 ends the CD test after one cycle, says so, and starts the CS test where it stopped") {
    const std::string out = (tmp.dir / "b").string();
    const Json j = run_to_folder(tmp.write("b.yaml", small_phev("{type: procedure.sae_j1711, max_cd_cycles: 1}")), out);
    const std::vector<Json>& runs = at(j, "procedure.runs").elements();
    REQUIRE(runs.size() == 2);
    CHECK(at(j, "procedure.cd_test_end").string() == "max_cd_cycles reached");
    const RunSums cd1 = sums(read_csv(series_file(out, 1, "cd_1")));
    CHECK(number(runs[1], "summary.soc.initial_pct") == cd1.last_soc);
    bool warned = false;
    for (const Json& w : at(j, "warnings").elements())
      warned = warned || at(w, "message").string().find("max_cd_cycles") != std::string::npos;
    CHECK(warned);
  }
}

namespace {

/// The parallel example (a charge-sustaining hybrid: no charger) on JN1015 with the rule-based split.
std::string hev(const std::string& extra) {
  return "hevsim: 1\nname: hev\nextends: " + std::string(HEVSIM_SOURCE_DIR) +
         "/scenarios/examples/parallel_hev_jn1015_rule_based.yaml\n" + extra;
}

}  // namespace

TEST_CASE("report.sae_j1711 on a hybrid without a charger: no CD phase; the HEV test within and beyond its tolerance",
          "[procedure][hev]") {
  TempDir tmp("j1711_hev");
  // The run's net energy change by hand, from its time series.
  const std::string out0 = (tmp.dir / "single").string();
  const Json single =
      run_to_folder(tmp.write("single.yaml", hev("reports: [{type: report.sae_j1711, method: paper_trip_level, "
                                                 "soc_correction_efficiency: 0.3}]\n")),
                    out0);
  const RunSums s = sums(read_csv(out0 + "/timeseries.csv"));
  const double nec = -100.0 * s.chem / s.fuel;
  INFO("NEC " << nec << " % of the fuel energy");
  REQUIRE(std::fabs(nec) > 0.01);
  // No charger: nothing is CD, whatever the strategy's mode flag says.
  CHECK(number(single, "ec.cd_range_km") == 0.0);
  CHECK(number(single, "ec.utility_factor") == 0.0);
  CHECK(number(single, "ec.cycle_by_cycle.cd_cycles") == 0.0);
  CHECK(number(single, "ec.cs_distance_km") == Approx(s.m / 1000.0).epsilon(1e-12));

  for (const double factor : {2.0, 0.5}) {
    const double tol = std::fabs(nec) * factor;
    const std::string name = factor > 1 ? "within" : "beyond";
    const std::string out = (tmp.dir / name).string();
    const Json j =
        run_to_folder(tmp.write(name + ".yaml", hev("procedure: sae_j1711\nreports: [{type: report.sae_j1711, "
                                                    "soc_correction_efficiency: 0.3, cs_nec_tolerance_pct: " +
                                                    str(tol) + "}]\n")),
                      out);
    const std::vector<Json>& runs = at(j, "procedure.runs").elements();
    REQUIRE(runs.size() == 1);  // the HEV test alone: no CD test
    CHECK(at(runs[0], "phase").string() == "cs");
    CHECK(at(j, "procedure.vehicle").string() == "charge_sustaining");
    const RunSums r = sums(read_csv(series_file(out, 1, "cs")));
    CHECK(number(j, "ec.hev.nec_pct") == Approx(-100.0 * r.chem / r.fuel).epsilon(1e-9));
    if (factor > 1) {
      // Within the tolerance: the fuel as it is (no correction), in Wh/km, L/100 km and mpg.
      CHECK(at(j, "ec.hev.status").string() == "ok");
      CHECK(number(j, "ec.hev.fuel_wh_per_km") == Approx(r.fuel * 1e6 / r.m).epsilon(1e-12));
      const double litres = r.fuel * 3.6 / 42.5 / 0.745;  // MJ / (MJ/kg) / (kg/L): the engine's LHV, fuel: density
      CHECK(number(j, "ec.hev.l_per_100km") == Approx(100.0 * litres / (r.m / 1000.0)).epsilon(1e-12));
      CHECK(number(j, "ec.hev.mpg_us") == Approx((r.m / 1609.344) / (litres / 3.785411784)).epsilon(1e-12));
    } else {
      // Beyond it: J1711-2010 takes no figure from a test that is not charge balanced.
      CHECK(at(j, "ec.hev.status").string() == "not_charge_balanced");
      CHECK(at(j, "ec.hev.fuel_wh_per_km").kind() == Json::Kind::null);
      CHECK(at(j, "ec.hev.l_per_100km").kind() == Json::Kind::null);
    }
  }
}

TEST_CASE("One heating value: a fuel: section or a report that disagrees with the engine is a located error",
          "[procedure][fuel]") {
  TempDir tmp("fuel_lhv");
  auto diagnostics = [&](const std::string& name, const std::string& extra) {
    kernel::Session s;
    kernel::ScenarioInput in;
    in.file = tmp.write(name, hev(extra));
    try {
      s.prepare(in, {});
    } catch (const ConfigError& e) {
      return e.diagnostics();
    }
    return std::vector<Diagnostic>{};
  };
  // The example engine's heating value is 42.5 MJ/kg (data/components/parallel_hev_example/MODEL.md).
  const auto a = diagnostics("a.yaml", "fuel: {lhv_mj_per_kg: 43.1}\n");
  REQUIRE(a.size() == 1);
  CHECK(a[0].path == "fuel.lhv_mj_per_kg");
  CHECK(a[0].mark.line == 4);  // the line of the value in a.yaml (0-based: the fourth line)
  CHECK_THAT(a[0].message, Catch::Contains("42.5"));
  const auto b = diagnostics("b.yaml", "reports: [{type: report.fuel_economy, fuel_lhv_mj_per_kg: 42.6}]\n");
  REQUIRE(b.size() == 1);
  CHECK(b[0].path == "reports[0].fuel_lhv_mj_per_kg");
  CHECK_THAT(b[0].message, Catch::Contains("42.5"));
  const auto c = diagnostics("c.yaml",
                             "fuel: {lhv_mj_per_kg: 42.5, density_kg_per_l: 0.75}\n"
                             "reports: [{type: report.fuel_economy, fuel_density_kg_per_l: 0.745}]\n");
  REQUIRE(c.size() == 1);
  CHECK(c[0].path == "reports[0].fuel_density_kg_per_l");
  CHECK(diagnostics("d.yaml", "fuel: {lhv_mj_per_kg: 42.5}\n").empty());  // the same value: fine
}

TEST_CASE("procedure.epa_label: derived five-cycle values by the published equations, from the runs' time series",
          "[procedure][label]") {
  TempDir tmp("label");
  const std::string out = (tmp.dir / "conv").string();
  const Json j = run_to_folder(tmp.write("conv.yaml", "hevsim: 1\nextends: " + std::string(HEVSIM_SOURCE_DIR) +
                                                          "/scenarios/examples/conventional_udds.yaml\n"
                                                          "fuel: {density_kg_per_l: 0.745}\nprocedure: epa_label\n"),
                               out);
  CHECK(at(j, "procedure.vehicle").string() == "conventional");
  // Unadjusted mpg by hand: miles over gallons of the run's fuel energy (42.5 MJ/kg, 0.745 kg/L).
  auto mpg = [&](int i, const char* label) {
    const RunSums s = sums(read_csv(series_file(out, i, label)));
    const double gallons = s.fuel * 3.6 / 42.5 / 0.745 / 3.785411784;
    return (s.m / 1609.344) / gallons;
  };
  const double city = mpg(1, "city_cs"), hwy = mpg(2, "highway_cs");
  // 40 CFR 600.210-12 derived five-cycle: 1 / (intercept + slope / mpg), EPA's 2017 coefficients
  // (city 0.004091 + 1.1601 / mpg, highway 0.003191 + 1.2945 / mpg; FASTSim's longparams.json).
  const double city_adj = 1 / (0.004091 + 1.1601 / city), hwy_adj = 1 / (0.003191 + 1.2945 / hwy);
  CHECK(number(j, "procedure.city.unadjusted_mpg") == Approx(city).epsilon(1e-12));
  CHECK(number(j, "procedure.city.mpg") == Approx(city_adj).epsilon(1e-12));
  CHECK(number(j, "procedure.highway.mpg") == Approx(hwy_adj).epsilon(1e-12));
  const double comb = 1 / (0.55 / city_adj + 0.45 / hwy_adj);
  CHECK(number(j, "procedure.combined.mpg") == Approx(comb).epsilon(1e-12));
  CHECK(number(j, "procedure.combined.l_per_100km") == Approx(100 * 3.785411784 / 1.609344 / comb).epsilon(1e-12));

  SECTION("the 2008 coefficients") {
    const std::string out8 = (tmp.dir / "conv8").string();
    const Json k =
        run_to_folder(tmp.write("conv8.yaml", "hevsim: 1\nextends: " + std::string(HEVSIM_SOURCE_DIR) +
                                                  "/scenarios/examples/conventional_udds.yaml\n"
                                                  "fuel: {density_kg_per_l: 0.745}\n"
                                                  "procedure: {type: procedure.epa_label, coefficients: \"2008\"}\n"),
                      out8);
    CHECK(number(k, "procedure.city.mpg") == Approx(1 / (0.003259 + 1.1805 / city)).epsilon(1e-12));
    CHECK(number(k, "procedure.highway.mpg") == Approx(1 / (0.001376 + 1.3466 / hwy)).epsilon(1e-12));
  }
}

TEST_CASE("procedure.sae_j1634: range and consumption by hand on a small battery that loses the trace in HWFET1",
          "[procedure][j1634]") {
  TempDir tmp("j1634");
  const std::string out = (tmp.dir / "bev").string();
  const std::string c = std::string(HEVSIM_SOURCE_DIR) + "/scenarios/components/";
  const Json j = run_to_folder(tmp.write("bev.yaml", "hevsim: 1\nextends: [" + c + "vehicle_malibu_test_mass.yaml, " +
                                                         c + "motor_uqm100_scaled.yaml, " + c +
                                                         "battery_lfp_18p9kwh.yaml]\n"
                                                         "powertrain: {type: powertrain.bev}\n"
                                                         "battery: {capacity_kwh: 3, initial_soc_pct: 100}\n"
                                                         "procedure: sae_j1634\n"),
                               out);
  // 3 kWh from full: UDDS1 takes about 1.9 kWh, so the battery empties in HWFET1 and the test ends there.
  const std::vector<Json>& runs = at(j, "procedure.runs").elements();
  REQUIRE(runs.size() == 2);
  const Csv udds = read_csv(series_file(out, 1, "udds_1")), hwfet = read_csv(series_file(out, 2, "hwfet_1"));
  // The end of the test: the first interval whose trace miss exceeds 1 kW; the SOC is at its 0 % floor then.
  std::size_t lost = 0;
  while (lost < hwfet.rows && hwfet.at("trace_miss_kw")[lost] <= 1.0) ++lost;
  REQUIRE(lost < hwfet.rows);
  REQUIRE(lost > 0);
  CHECK(hwfet.at("soc_pct")[lost - 1] < 0.5);
  CHECK(at(j, "procedure.end_of_test").string() == "hwfet_1 at " + format_number(hwfet.at("time_s")[lost]) + " s");
  double m_u = 0, dc_u = 0, chem = 0, m_h = 0, dc_h = 0;
  for (std::size_t k = 0; k < udds.rows; ++k) {
    m_u += udds.at("speed_mps")[k];
    dc_u += udds.at("battery_kw")[k] / 3600.0;
    chem += (udds.at("battery_kw")[k] + udds.at("battery_loss_kw")[k]) / 3600.0;
  }
  for (std::size_t k = 0; k < lost; ++k) {
    m_h += hwfet.at("speed_mps")[k];
    dc_h += hwfet.at("battery_kw")[k] / 3600.0;
    chem += (hwfet.at("battery_kw")[k] + hwfet.at("battery_loss_kw")[k]) / 3600.0;
  }
  const double ube = dc_u + dc_h;
  CHECK(number(j, "procedure.range_km") == Approx((m_u + m_h) / 1000.0).epsilon(1e-12));
  CHECK(number(j, "procedure.ube_kwh") == Approx(ube).epsilon(1e-12));
  CHECK(ube == Approx(3.0).epsilon(0.15));                        // nearly the whole pack at its terminals
  const double ec_u = dc_u * 1e6 / m_u, ec_h = dc_h * 1e6 / m_h;  // Wh/km
  CHECK(number(j, "procedure.udds.dc_wh_per_km") == Approx(ec_u).epsilon(1e-12));
  CHECK(number(j, "procedure.hwfet.dc_wh_per_km") == Approx(ec_h).epsilon(1e-12));
  CHECK(number(j, "procedure.udds.range_km") == Approx(ube * 1000.0 / ec_u).epsilon(1e-12));
  CHECK(number(j, "procedure.udds.ac_wh_per_km") ==
        Approx(chem / 0.83 * 1000.0 / (ube * 1000.0 / ec_u)).epsilon(1e-12));
}
