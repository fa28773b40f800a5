// The powertrain role on every architecture: energy balances, one scenario with the powertrain
// swapped, one strategy.dp section on two architectures, DP against enumeration on a small
// parallel problem, DP against the rule-based strategy and ECMS on the parallel example, and the
// parallel model against MODEL.md's equations evaluated here by hand.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <hevsim/components.hpp>
#include <sstream>

#include "plugin_fixture.hpp"

using namespace hevsim;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = HEVSIM_SOURCE_DIR;

using test::num;
using test::str;

/// A folder of scenario files written by the test (removed with the process' temp folder).
fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("hevsim_arch_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}
std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p.string();
}

kernel::RunResult run_file(const std::string& abs, const std::vector<std::string>& sets = {}) {
  Value root = kernel::load_scenario(abs, sets);
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(root, test::registry(), d);
  d.throw_if_any();
  kernel::Plant plant = kernel::build_plant(resolved, test::registry());
  return kernel::run_plant(plant, abs);
}

/// fuel + chemical = wheel + every loss + accessories + OBD, from the time series (all *_loss_kw
/// columns, the battery's included), and the summary's own residual.
void check_balance(const kernel::RunResult& r) {
  const double dt = num(r, "scenario.time_step_s");
  const auto& names = r.series.names();
  const auto* fuel = r.series.column("fuel_kw");
  REQUIRE(fuel != nullptr);
  const auto* batt = r.series.column("battery_kw");
  double lhs = 0, rhs = 0;
  for (std::size_t k = 0; k < fuel->size(); ++k) {
    lhs += (*fuel)[k] * dt;
    if (batt) lhs += ((*batt)[k] + (*r.series.column("battery_loss_kw"))[k]) * dt;
    rhs += ((*r.series.column("wheel_delivered_kw"))[k] + (*r.series.column("accessory_kw"))[k] +
            (*r.series.column("obd_kw"))[k]) *
           dt;
    for (const auto& n : names)
      if (n.size() > 8 && n.compare(n.size() - 8, 8, "_loss_kw") == 0) rhs += (*r.series.column(n))[k] * dt;
  }
  const double through = num(r, "energy.throughput_kwh") * 3600;
  CHECK(through > 0);
  CHECK(std::fabs(lhs - rhs) < 1e-9 * through);
  CHECK(std::fabs(num(r, "energy.balance_residual_kwh")) < 1e-9 * through / 3600);
}

/// One vehicle and cycle; the powertrain section is the only thing that differs.
std::string arch_scenario(const std::string& cycle, const std::string& powertrain) {
  const std::string c = kSrc + "/scenarios/components/";
  std::string extends = "[" + c + "example_vehicle_1800kg.yaml";
  std::string battery;
  if (powertrain == "series" || powertrain == "bev")
    extends += ", " + c + "motor_uqm100_scaled.yaml, " + c + "battery_lfp_18p9kwh.yaml";
  if (powertrain == "series") extends += ", " + c + "genset_ci37_pm63.yaml";
  if (powertrain == "parallel" || powertrain == "conventional") extends += ", " + c + "example_engine_gearbox.yaml";
  extends += "]";
  std::string pt = "powertrain:\n  type: powertrain." + powertrain + "\n";
  if (powertrain == "parallel")
    pt +=
        "  gear_source: schedule\n  machine:\n    type: machine.map\n    efficiency_map: {type: map.csv, file: " +
        kSrc +
        "/data/components/parallel_hev_example/motor_efficiency.csv, quantity: efficiency}\n    torque_limits_file: " +
        kSrc + "/data/components/parallel_hev_example/motor_max_torque.csv\n";
  if (powertrain == "conventional") pt += "  gear_source: schedule\n";
  if (powertrain == "parallel")
    battery = "battery: {type: battery.table, file: " + kSrc +
              "/data/components/parallel_hev_example/battery.csv, capacity_ah: 6, initial_soc_pct: 55}\n";
  if (powertrain == "series" || powertrain == "bev") battery = "battery: {initial_soc_pct: 60}\n";
  std::string strategy;
  if (powertrain == "series")
    strategy =
        "strategy: {type: strategy.rule_based, cs_threshold_pct: 55, soc_low_pct: 50, soc_high_pct: 60, "
        "operating_point_kw: 25}\n";
  if (powertrain == "parallel") strategy = "strategy: {type: strategy.parallel_rules}\n";
  return "hevsim: 1\nextends: " + extends + "\ncycle: " + cycle + "\n" + pt + battery + strategy;
}

}  // namespace

TEST_CASE("every architecture balances its energy on the E&EC, UDDS and JN1015 cycles", "[architecture][balance]") {
  const std::string jn = "{type: cycle.csv, file: " + kSrc + "/data/cycles/jn1015_with_gears.csv, gear_column: gear}";
  const std::vector<std::pair<std::string, std::string>> cycles = {
      {"eec", "{type: cycle.standard, name: eec}"}, {"udds", "{type: cycle.standard, name: udds}"}, {"jn1015", jn}};
  for (const char* arch : {"series", "parallel", "conventional", "bev"})
    for (const auto& c : cycles) {
      INFO(arch << " on " << c.first);
      const auto r = run_file(write(std::string(arch) + "_" + c.first + ".yaml", arch_scenario(c.second, arch)));
      CHECK(r.json().find_path("powertrain.type")->string() == std::string("powertrain.") + arch);
      check_balance(r);
      if (std::string(arch) != "conventional") CHECK(num(r, "energy.battery_unmet_kwh") == 0.0);
    }
}

TEST_CASE("the shipped scenarios balance their energy with unmet power present or not", "[architecture][balance]") {
  for (const char* dir : {"scenarios/paper", "scenarios/examples"})
    for (const auto& e : fs::directory_iterator(kSrc + "/" + dir)) {
      if (e.path().extension() != ".yaml") continue;
      Value root = kernel::load_scenario(e.path().string(), {});
      if (!root.find("powertrain")) continue;
      INFO(e.path());
      check_balance(run_file(e.path().string()));
    }
  // Limits that bind hard: the run misses the trace, unmet stays 0, the balance still closes.
  const auto r =
      test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based.yaml", {"battery.max_discharge_current_a=60"});
  check_balance(r);
  CHECK(num(r, "energy.battery_unmet_kwh") == 0.0);
  CHECK(num(r, "energy.trace_miss_kwh") > 1.0);
}

TEST_CASE("one strategy.dp section runs on the series and the parallel powertrain", "[architecture][dp]") {
  const std::string dp =
      "strategy={type: strategy.dp, scope: whole_trip, soc_min_pct: 40, soc_max_pct: 70, soc_resolution_pct: 0.05, "
      "decision_period_s: 10, terminal: at_least, model_start: false}";
  const auto series =
      test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based.yaml", {dp, "battery.initial_soc_pct=55"});
  const auto parallel = test::run_scenario("scenarios/examples/parallel_hev_jn1015.yaml", {dp});
  for (const auto* r : {&series, &parallel}) {
    CHECK(r->json().find_path("strategy.type")->string() == "strategy.dp");
    CHECK(r->json().find_path("strategy.solved")->boolean());
    CHECK(num(*r, "soc.final_pct") >= 55.0 - 0.05);  // the terminal constraint, to the plan's accuracy
  }
  CHECK(series.json().find_path("strategy.control_variable")->string() == "genset_cmd_kw");
  CHECK(parallel.json().find_path("strategy.control_variable")->string() == "torque_split");
  // The series' candidates: off and the gen-set's five points; the parallel's: its 21 split levels.
  CHECK(series.json().find_path("strategy.controls")->elements().size() == 6);
  CHECK(parallel.json().find_path("strategy.controls")->elements().size() == 21);
}

namespace {
/// The parallel example's plant for interval-level checks, on a cycle of its own.
struct ParallelPlant {
  kernel::Plant plant;
  kernel::RunResult run;  // trace and demand of the cycle
  Powertrain* pt = nullptr;
  explicit ParallelPlant(const std::vector<std::string>& sets = {}) {
    const std::string file = kSrc + "/scenarios/examples/parallel_hev_jn1015.yaml";
    Diagnostics d;
    Value resolved = kernel::resolve_scenario(kernel::load_scenario(file, sets), test::registry(), d);
    d.throw_if_any();
    run = kernel::run_plant(*std::make_unique<kernel::Plant>(kernel::build_plant(resolved, test::registry())), "x");
    plant = kernel::build_plant(resolved, test::registry());
    pt = plant.powertrain();
    PowertrainRun pr;
    pr.dt_s = 1;
    pr.trace = &run.trace;
    pr.demand = &run.demand;
    pt->begin(pr);
    pt->reset();
  }
};

/// Linear interpolation on a table written out in the test.
double lerp(const std::vector<double>& x, const std::vector<double>& y, double q, bool extrapolate) {
  std::size_t i = 0;
  while (i + 2 < x.size() && q >= x[i + 1]) ++i;
  if (!extrapolate) q = std::clamp(q, x.front(), x.back());
  return y[i] + (q - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
}
}  // namespace

TEST_CASE("powertrain.parallel against MODEL.md's equations evaluated by hand", "[architecture][parallel]") {
  ParallelPlant pp;
  // MODEL.md's tables (data/components/parallel_hev_example), the rows the chosen intervals use.
  const std::vector<double> ew = {112, 168, 224, 280, 336, 392, 447, 503};
  const std::vector<double> eta = {0.423, 0.420, 0.446, 0.445, 0.446, 0.445, 0.440, 0.423};
  const std::vector<double> drag = {22.24, 22.24, 22.47, 23.37, 24.65, 27.27, 29.85, 29.77};
  const std::vector<double> mw = {0, 50, 100, 150, 200, 250, 300, 350, 400, 450, 500, 550, 600};
  const std::vector<double> mt = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160};
  const std::vector<std::vector<double>> me = {
      {0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 0.50},
      {0.68, 0.70, 0.71, 0.71, 0.71, 0.71, 0.70, 0.70, 0.69, 0.69, 0.69, 0.68, 0.67, 0.67, 0.67, 0.67, 0.67},
      {0.68, 0.75, 0.80, 0.81, 0.81, 0.81, 0.81, 0.81, 0.81, 0.81, 0.80, 0.80, 0.79, 0.78, 0.77, 0.76, 0.76},
      {0.68, 0.77, 0.81, 0.85, 0.85, 0.85, 0.85, 0.85, 0.85, 0.84, 0.84, 0.83, 0.83, 0.82, 0.82, 0.80, 0.79},
      {0.68, 0.78, 0.82, 0.87, 0.88, 0.88, 0.88, 0.88, 0.88, 0.87, 0.87, 0.86, 0.86, 0.85, 0.84, 0.83, 0.83},
      {0.68, 0.78, 0.82, 0.88, 0.88, 0.89, 0.89, 0.89, 0.88, 0.88, 0.87, 0.85, 0.85, 0.84, 0.84, 0.84, 0.83},
      {0.69, 0.78, 0.83, 0.87, 0.88, 0.89, 0.89, 0.88, 0.87, 0.85, 0.85, 0.84, 0.84, 0.84, 0.84, 0.84, 0.83},
      {0.69, 0.73, 0.82, 0.86, 0.87, 0.88, 0.87, 0.86, 0.85, 0.84, 0.84, 0.84, 0.84, 0.84, 0.84, 0.84, 0.83},
      {0.69, 0.71, 0.80, 0.83, 0.85, 0.86, 0.85, 0.85, 0.84, 0.84, 0.84, 0.84, 0.84, 0.84, 0.83, 0.83, 0.83},
      {0.69, 0.69, 0.79, 0.82, 0.84, 0.84, 0.84, 0.84, 0.83, 0.83, 0.83, 0.83, 0.83, 0.83, 0.83, 0.82, 0.82},
      {0.69, 0.68, 0.75, 0.81, 0.82, 0.81, 0.81, 0.81, 0.81, 0.81, 0.81, 0.80, 0.80, 0.80, 0.80, 0.80, 0.80},
      {0.69, 0.68, 0.73, 0.80, 0.81, 0.80, 0.76, 0.76, 0.76, 0.76, 0.76, 0.76, 0.76, 0.76, 0.75, 0.75, 0.75},
      {0.69, 0.68, 0.71, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.74, 0.74, 0.74, 0.74, 0.74}};
  auto motor_eta = [&](double w, double t) {
    std::size_t i = 0, j = 0;
    while (i + 2 < mw.size() && w >= mw[i + 1]) ++i;
    while (j + 2 < mt.size() && t >= mt[j + 1]) ++j;
    const double a = (w - mw[i]) / (mw[i + 1] - mw[i]), b = (t - mt[j]) / (mt[j + 1] - mt[j]);
    return (1 - a) * (1 - b) * me[i][j] + a * (1 - b) * me[i + 1][j] + (1 - a) * b * me[i][j + 1] +
           a * b * me[i + 1][j + 1];
  };
  const std::vector<double> ratios = {17, 9.6, 6.3, 4.6, 3.7, 3.5};
  const auto& d = pp.run.demand;
  int checked = 0;
  for (std::size_t k = 0; k + 1 < d.speed_mps.size() && checked < 6; ++k) {
    const double v = d.speed_mps[k], a = d.accel_mps2[k];
    if (!(v > 3 && a > 0.1)) continue;  // accelerating at speed: engine and machine both work
    const int g = static_cast<int>(d.channel("gear")->values[k]);
    // MODEL.md, from the cycle's two samples: v = mean, a = difference over 1 s.
    const double v0 = pp.run.trace.speed_mps[k], v1 = pp.run.trace.speed_mps[k + 1];
    REQUIRE(v == Approx(0.5 * (v0 + v1)).epsilon(1e-12));
    REQUIRE(a == Approx(v1 - v0).epsilon(1e-12));
    const double F = 144.0 + 0.48 * v * v + 1800.0 * a;
    const double i = ratios[static_cast<std::size_t>(g - 1)], wv = v / 0.3, Tv = 0.3 * F;
    const double w = i * wv, dw = i * a / 0.3, Tg = Tv / i / 0.95;
    for (double u : {0.5, 0.0, -0.3}) {
      INFO("interval " << k << ", gear " << g << ", u = " << u);
      const double T = Tg + 0.03 * dw + (lerp(ew, drag, w, false) + 0.14 * dw);
      const double Tm = u * T, Te = (1 - u) * T;
      const double fuel_kw = Te * w / lerp(ew, eta, w, true) / 1000.0;
      const double em = motor_eta(w, std::fabs(Tm));
      const double pm_kw = (Tm >= 0 ? Tm * w / em : Tm * w * em) / 1000.0;
      Control c;
      c.value[0] = u;
      pp.pt->plan_controls({c});
      Flows f;
      pp.pt->evaluate(k, 0, c, f);
      if (w < 100 || Te > lerp(ew, {129, 163, 190, 194, 197, 199, 198, 196}, w, true)) {
        CHECK_FALSE(f.feasible);
        continue;
      }
      REQUIRE(f.feasible);
      CHECK(f.fuel_kw == Approx(fuel_kw).epsilon(1e-10));
      CHECK(f.battery_kw == Approx(pm_kw).epsilon(1e-10));
      // The battery's current and SOC change for that power (battery.csv at SOC 55 %, c = 1 or 0.9).
      const double Vo = lerp({0.4, 0.6}, {245, 250}, 0.55, false);
      const double R =
          pm_kw > 0 ? lerp({0.4, 0.6}, {0.40, 0.30}, 0.55, false) : lerp({0.4, 0.6}, {0.85, 1.00}, 0.55, false);
      const double cc = pm_kw > 0 ? 1.0 : 0.9;
      const double I = cc * (Vo - std::sqrt(Vo * Vo - 4 * R * pm_kw * 1000)) / (2 * R);
      const BatteryStep b = pp.plant.battery()->predict_step(55.0, pm_kw, 1.0);
      CHECK(b.current_a * cc == Approx(I).epsilon(1e-9));
      CHECK(b.soc_pct == Approx(55.0 - I / (6 * 3600.0) * 100.0).epsilon(1e-12));
    }
    ++checked;
  }
  CHECK(checked == 6);
}

TEST_CASE("strategy.dp equals enumeration on a small parallel problem (6 stages x 5 split levels)",
          "[architecture][dp]") {
  // A short trace: 7 samples at 1 s, second gear, accelerating and cruising.
  const std::string cyc =
      write("short.csv", "time_s,speed_mps,gear\n0,2,2\n1,3,2\n2,4,2\n3,5,2\n4,5.5,2\n5,6,2\n6,6,2\n");
  const std::string scen =
      write("short.yaml", "hevsim: 1\nextends: " + kSrc +
                              "/scenarios/examples/parallel_hev_jn1015.yaml\ncycle: {type: cycle.csv, file: " + cyc +
                              ", gear_column: gear}\n");
  const double res = 0.0005;
  const std::vector<std::string> sets = {
      "strategy={type: strategy.dp, scope: whole_trip, soc_min_pct: 54.5, soc_max_pct: 55.5, "
      "soc_resolution_pct: " +
      str(res) +
      ", decision_period_s: 1, control_levels: 5, "
      "terminal: at_least, terminal_soc_pct: 54.99, battery_limits: infeasible, model_start: false}"};
  const auto r = run_file(scen, sets);
  const double dp = num(r, "strategy.predicted_fuel_kwh");
  // Enumeration with the same plant: every sequence of the five levels, SOC window at every stage.
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(kernel::load_scenario(scen, sets), test::registry(), d);
  d.throw_if_any();
  kernel::Plant plant = kernel::build_plant(resolved, test::registry());
  PowertrainRun pr;
  pr.dt_s = 1;
  pr.trace = &r.trace;
  pr.demand = &r.demand;
  plant.powertrain()->begin(pr);
  std::vector<Control> set(5);
  for (int i = 0; i < 5; ++i) set[static_cast<std::size_t>(i)].value[0] = -1.0 + 0.5 * i;
  plant.powertrain()->plan_controls(set);
  double best = 1e300;
  int feasible = 0;
  std::function<void(std::size_t, double, double)> go = [&](std::size_t k, double soc, double fuel) {
    if (k == 6) {
      if (soc >= 54.99 - 1e-12) {
        best = std::min(best, fuel);
        ++feasible;
      }
      return;
    }
    for (const auto& c : set) {
      Flows f;
      plant.powertrain()->evaluate(k, 0, c, f);
      if (!f.feasible) continue;
      const BatteryStep b = plant.battery()->predict_step(soc, f.battery_kw, 1.0);
      if (b.unmet_kw != 0.0 || b.soc_pct < 54.5 || b.soc_pct > 55.5) continue;
      go(k + 1, b.soc_pct, fuel + f.fuel_kw / 3600.0);
    }
  };
  go(0, 55.0, 0.0);
  REQUIRE(feasible > 0);
  // The DP interpolates its cost-to-go between grid points: equal to the enumeration up to that.
  CHECK(dp == Approx(best).epsilon(2e-4));
  CHECK(dp >= best * (1 - 2e-4));
}

TEST_CASE(
    "on the parallel example the DP is no worse than the rule-based strategy and ECMS, converges, and its run agrees "
    "with its plan",
    "[architecture][dp]") {
  const std::string base = "scenarios/examples/parallel_hev_jn1015_dp.yaml";
  for (const char* other :
       {"scenarios/examples/parallel_hev_jn1015_rule_based.yaml", "scenarios/examples/parallel_hev_jn1015_ecms.yaml"}) {
    INFO(other);
    const auto o = test::run_scenario(other);
    const double lo = std::floor(num(o, "soc.min_pct")) - 1, hi = std::ceil(num(o, "soc.max_pct")) + 1;
    const auto dp = test::run_scenario(
        base, {"strategy.soc_min_pct=" + str(lo), "strategy.soc_max_pct=" + str(hi), "strategy.soc_resolution_pct=0.01",
               "strategy.terminal=at_least", "strategy.terminal_soc_pct=" + str(num(o, "soc.final_pct"))});
    CHECK(num(dp, "soc.final_pct") >= num(o, "soc.final_pct") - 0.02);
    CHECK(num(dp, "energy.fuel_kwh") <= num(o, "energy.fuel_kwh"));
  }
  // Refining the SOC grid converges; the fine plan's forward run agrees with its prediction.
  std::vector<double> fuel;
  for (const char* res : {"0.08", "0.04", "0.02", "0.01"}) {
    const auto r = test::run_scenario(base, {std::string("strategy.soc_resolution_pct=") + res});
    fuel.push_back(num(r, "strategy.predicted_cost_kwh"));  // the optimum (infeasible limits: no unmet price in it)
    if (std::string(res) == "0.01") {
      CHECK(num(r, "energy.fuel_kwh") == Approx(num(r, "strategy.predicted_fuel_kwh")).epsilon(0.005));
      CHECK(num(r, "energy.fuel_kwh") == Approx(fuel.back()).epsilon(0.005));
      CHECK(num(r, "soc.final_pct") >= 55.0 - 0.01);
      CHECK(num(r, "soc.final_pct") <= 56.0 + 0.01);
    }
  }
  CHECK(std::fabs(fuel[3] - fuel[2]) < std::fabs(fuel[3] - fuel[0]));
  CHECK(std::fabs(fuel[3] - fuel[2]) < 1e-3 * fuel[3]);
}

TEST_CASE("a conventional car reports fuel economy in L/100 km and mpg on UDDS and HWFET",
          "[architecture][conventional]") {
  for (const char* c : {"udds", "hwfet"}) {
    INFO(c);
    const auto r = test::run_scenario(std::string("scenarios/examples/conventional_") + c + ".yaml");
    check_balance(r);
    const double kwh = num(r, "energy.fuel_kwh"), km = num(r, "cycle.distance_km");
    // By hand: grams from the LHV (42.5 kJ/g), litres from 0.745 kg/L, US mpg from 1.609344 km/mi
    // and 3.785411784 L/gal.
    const double litres = kwh * 3600.0 / 42.5 / 1000.0 / 0.745;
    CHECK(num(r, "fuel.fuel_g") == Approx(kwh * 3600.0 / 42.5).epsilon(1e-12));
    CHECK(num(r, "fuel.l_per_100km") == Approx(100.0 * litres / km).epsilon(1e-12));
    CHECK(num(r, "fuel.mpg_us") == Approx(km / 1.609344 / (litres / 3.785411784)).epsilon(1e-12));
    CHECK(num(r, "fuel.l_per_100km") > 2.0);
    CHECK(num(r, "fuel.l_per_100km") < 15.0);
    CHECK(num(r, "fuel.fuel_g") == Approx(num(r, "powertrain.fuel_g")).epsilon(1e-9));
    CHECK(num(r, "energy.trace_miss_kwh") < 1e-6);
  }
}
