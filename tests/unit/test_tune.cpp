// hevsim tune (framework/study/, docs/tuning.md) and Session::reconfigure, the tuner's way of
// running one scenario many times: expectations come from runs this test makes itself (a fine
// sweep, fresh prepares) and from the SOC-corrected fuel written out here from the summary.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <hevsim/diagnostics.hpp>
#include <sstream>

#include "kernel/session.hpp"
#include "study/tune.hpp"

using namespace hevsim;
namespace fs = std::filesystem;

namespace {

const std::string kBase = std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_1lap_cs_rule_based.yaml";

fs::path tune_dir(const std::string& name) {
  const fs::path d = fs::path(HEVSIM_BINARY_DIR) / "tests" / "tune" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(HEVSIM_BINARY_DIR) / "tests" / "tune" / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p.string();
}

Json run_summary(kernel::Session& s, const std::vector<std::string>& sets) {
  kernel::ScenarioInput in;
  in.file = kBase;
  in.sets = sets;
  kernel::Prepared p = s.prepare(in, {});
  return s.run(p, kernel::RunOutputs()).json();
}

double at(const Json& j, const char* path) {
  const Json* v = j.find_path(path);
  REQUIRE(v != nullptr);
  return v->number();
}

/// SOC-corrected fuel per km with the battery's net chemical energy priced at eta (Wh/km):
/// 1000 (E_fuel + E_chem / eta) / d.
double corrected_wh_per_km(const Json& s, double eta) {
  return 1000.0 * (at(s, "energy.fuel_kwh") + at(s, "energy.battery_chemical_net_kwh") / eta) /
         at(s, "cycle.distance_km");
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

}  // namespace

TEST_CASE("Session::reconfigure gives the run a fresh prepare with the same --set gives", "[tune][session]") {
  kernel::Session s;
  kernel::ScenarioInput in;
  in.file = kBase;
  kernel::Prepared p = s.prepare(in, {});
  const std::string before = s.run(p, kernel::RunOutputs()).json().dump(2);
  std::vector<std::string> all;
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"strategy.operating_point_kw=21.5"},
        std::vector<std::string>{"strategy.soc_high_pct=16", "strategy.min_on_time_s=40"},
        std::vector<std::string>{"battery.initial_soc_pct=15"}}) {
    // Assignments accumulate on the prepared scenario, as --set options do on one command line.
    s.reconfigure(p, sets);
    all.insert(all.end(), sets.begin(), sets.end());
    const std::string again = s.run(p, kernel::RunOutputs()).json().dump(2);
    const std::string fresh = run_summary(s, all).dump(2);
    INFO(sets.front());
    CHECK(again == fresh);
    CHECK(again != before);
  }
  // A bad assignment is refused and leaves the prepared scenario as it was.
  kernel::Prepared q = s.prepare(in, {});
  CHECK_THROWS_AS(s.reconfigure(q, {"strategy.operating_point_kw=-5"}), ConfigError);
  CHECK(s.run(q, kernel::RunOutputs()).json().dump(2) == before);
}

TEST_CASE("tune: one parameter reaches the optimum of a fine sweep; the best is what a fresh run gives", "[tune]") {
  const std::string file = write_file("one_param.tune.yaml", "hevsim_tune: 1\nbase: " + kBase +
                                                                 "\n"
                                                                 "parameters:\n"
                                                                 "  - {key: strategy.operating_point_kw, min: 15, "
                                                                 "max: 27.5}\n"
                                                                 "objective: soc_corrected_fuel_wh_per_km\n"
                                                                 "correction_efficiency: 0.25\n"
                                                                 "algorithm: {global: GN_DIRECT_L, global_evaluations: "
                                                                 "120, local: LN_BOBYQA, local_evaluations: 40}\n");
  kernel::Session s;
  const study::TuneSpec spec = study::load_tune(s, file);
  study::TuneOptions o;
  o.out = tune_dir("one_param").string();
  o.jobs = 2;
  const Json r = study::tune(s, spec, o);
  const double best_x = r.find_path("best.x")->find("strategy.operating_point_kw")->number();
  const double best_f = r.find_path("best.objective")->number();
  // The sweep: 0.05 kW steps over the bounds (251 runs), each a fresh prepare.
  double sweep_f = INFINITY, sweep_x = 0;
  for (int i = 0; i <= 250; ++i) {
    const double x = 15.0 + 0.05 * i;
    const double f = corrected_wh_per_km(run_summary(s, {"strategy.operating_point_kw=" + num(x)}), 0.25);
    if (f < sweep_f) {
      sweep_f = f;
      sweep_x = x;
    }
  }
  INFO("tuned " << best_x << " kW -> " << best_f << " Wh/km; sweep " << sweep_x << " kW -> " << sweep_f);
  CHECK(best_f <= sweep_f * (1 + 1e-3));  // within 0.1 % of the sweep's best (or better, between its points)
  CHECK(best_f >= sweep_f * (1 - 5e-3));  // and no better than the landscape allows near it
  const double fresh = corrected_wh_per_km(run_summary(s, {"strategy.operating_point_kw=" + num(best_x)}), 0.25);
  CHECK(best_f == Approx(fresh).epsilon(1e-12));
  CHECK(fs::exists(fs::path(o.out) / "tuned.yaml"));
  CHECK(fs::exists(fs::path(o.out) / "table.txt"));
}

TEST_CASE("tune: the constraints hold at the result, in a fresh run of tuned.yaml", "[tune]") {
  // Unconstrained, the thermostat stops at soc_high_pct and overshoots it; the cap 16.3 % binds.
  const std::string file =
      write_file("constrained.tune.yaml", "hevsim_tune: 1\nbase: " + kBase +
                                              "\n"
                                              "parameters:\n"
                                              "  - {key: strategy.operating_point_kw, min: 15, max: 27.5}\n"
                                              "  - {key: strategy.soc_high_pct, min: 14.5, max: 17}\n"
                                              "objective: soc_corrected_fuel_wh_per_km\n"
                                              "correction_efficiency: 0.25\n"
                                              "constraints: ['soc.max_pct <= 16.3', 'soc.final_pct >= 14.5']\n"
                                              "algorithm: {global_evaluations: 150, local_evaluations: 60}\n");
  kernel::Session s;
  const study::TuneSpec spec = study::load_tune(s, file);
  study::TuneOptions o;
  o.out = tune_dir("constrained").string();
  o.jobs = 2;
  const Json r = study::tune(s, spec, o);
  REQUIRE(r.find_path("best.feasible")->boolean());
  kernel::ScenarioInput in;
  in.file = (fs::path(o.out) / "tuned.yaml").string();
  kernel::Prepared p = s.prepare(in, {});
  const Json sum = s.run(p, kernel::RunOutputs()).json();
  CHECK(at(sum, "soc.max_pct") <= 16.3);
  CHECK(at(sum, "soc.final_pct") >= 14.5);
  CHECK(corrected_wh_per_km(sum, 0.25) == Approx(r.find_path("best.objective")->number()).epsilon(1e-12));
  // The base scenario itself breaks the cap: the constraint did bind.
  CHECK(at(run_summary(s, {}), "soc.max_pct") > 16.3);
}

TEST_CASE("tune: bad tuning files get every error at its place before anything runs", "[tune][config]") {
  kernel::Session s;
  const std::string file = write_file("bad.tune.yaml",
                                      "hevsim_tune: 1\n"  // 1
                                      "base: " +
                                          kBase +
                                          "\n"                                                    // 2
                                          "parameters:\n"                                         // 3
                                          "  - {key: strategy.soc_hihg_pct, min: 14, max: 17}\n"  // 4 unknown key
                                          "  - {key: strategy.soc_high_pct, min: 17, max: 14}\n"  // 5 inverted
                                          "  - {key: strategy.known_trip_end, min: 0, max: 1}\n"  // 6 not numeric
                                          "  - {key: strategy.operating_point_kw, min: low, max: 27}\n"  // 7
                                          "objective: {metric: energy.fuel_kwh, reduce: median}\n"       // 8
                                          "constraints: ['soc.min_pct > 12']\n"                          // 9
                                          "algoritm: {}\n");                                             // 10
  try {
    study::load_tune(s, file);
    FAIL("accepted");
  } catch (const ConfigError& e) {
    std::map<int, std::string> at_line;
    for (const auto& d : e.diagnostics()) at_line[d.mark.line] += d.path + ": " + d.message + "\n";
    INFO(e.what());
    CHECK_THAT(at_line[4], Catch::Contains("parameters[0].key") && Catch::Contains("soc_high_pct"));
    CHECK_THAT(at_line[5], Catch::Contains("parameters[1].max") && Catch::Contains("above min"));
    CHECK_THAT(at_line[6], Catch::Contains("parameters[2].key") && Catch::Contains("not numeric"));
    CHECK_THAT(at_line[7], Catch::Contains("parameters[3].min"));
    CHECK_THAT(at_line[8], Catch::Contains("objective.reduce"));
    CHECK_THAT(at_line[9], Catch::Contains("constraints[0]"));
    CHECK_THAT(at_line[10], Catch::Contains("algoritm") && Catch::Contains("algorithm"));
  }
  // A metric the summary does not have: found on the baseline's first run, before the output
  // folder exists.
  const std::string metric =
      write_file("bad_metric.tune.yaml", "hevsim_tune: 1\nbase: " + kBase +
                                             "\nparameters: [{key: strategy.operating_point_kw, min: 15, max: 27}]\n"
                                             "objective: energy.fuel_kwhh\n"
                                             "constraints: ['soc.finl_pct >= 14']\n");
  const study::TuneSpec spec = study::load_tune(s, metric);
  study::TuneOptions o;
  o.out = tune_dir("bad_metric").string();
  try {
    study::tune(s, spec, o);
    FAIL("ran");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 2);
    CHECK(e.diagnostics()[0].mark.line == 4);
    CHECK_THAT(e.diagnostics()[0].message, Catch::Contains("did you mean 'energy.fuel_kwh'"));
    CHECK(e.diagnostics()[1].mark.line == 5);
    CHECK_THAT(e.diagnostics()[1].message, Catch::Contains("did you mean 'soc.final_pct'"));
  }
  CHECK_FALSE(fs::exists(o.out));
}

TEST_CASE("tune: the SOC-corrected metrics are fuel plus chemical energy over the stated efficiency", "[tune]") {
  Json s = Json::object();
  Json e = Json::object(), c = Json::object();
  e["fuel_kwh"] = 2.0;
  e["battery_chemical_net_kwh"] = -0.5;  // 0.5 kWh more stored at the end
  c["distance_km"] = 4.0;
  s["energy"] = e;
  s["cycle"] = c;
  // 2 - 0.5 / 0.25 = 0 kWh; per km: 0. With 0.4: 2 - 1.25 = 0.75 kWh, 187.5 Wh/km.
  CHECK(study::metric_value(s, "soc_corrected_fuel_kwh", 0.25) == Approx(0.0).margin(1e-15));
  CHECK(study::metric_value(s, "soc_corrected_fuel_kwh", 0.4) == Approx(0.75));
  CHECK(study::metric_value(s, "soc_corrected_fuel_wh_per_km", 0.4) == Approx(187.5));
  CHECK(study::metric_value(s, "energy.fuel_kwh", 0.4) == 2.0);
  CHECK(std::isnan(study::metric_value(s, "energy.nothing", 0.4)));
}
