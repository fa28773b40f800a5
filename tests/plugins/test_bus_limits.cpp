// The bus's limits: the series powertrain keeps within the battery's present headroom (this step's
// gen-set output and OBD draw included), planners see the cost of power the battery cannot give,
// and the strategies compared share one terminal reference.
#include <catch2/catch.hpp>
#include <cmath>
#include <hevsim/components.hpp>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {
using test::num;

/// A bus with fixed limits and loads, counting the calls.
class FixedBus final : public Bus {
 public:
  FixedBus(double dis, double chg, double other) : dis_(dis), chg_(chg), other_(other) {}
  double max_discharge_kw() override { return dis_; }
  double max_charge_kw() override { return chg_; }
  double battery_voc_v() override { return 300; }
  double other_loads_kw(EngineState e) override {
    ++calls;
    engine = e;
    return other_;
  }
  int calls = 0;
  EngineState engine = EngineState::off;

 private:
  double dis_, chg_, other_;
};
}  // namespace

TEST_CASE("powertrain.series gives the motor the bus's present headroom, OBD and gen-set of this step included",
          "[bus]") {
  // The paper's series plant on a made-up trace: braking at 15 m/s, then driving hard.
  const auto base = test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based.yaml");
  Value root =
      kernel::load_scenario(std::string(HEVSIM_SOURCE_DIR) + "/scenarios/paper/eec_1lap_cs_rule_based.yaml", {});
  Diagnostics d;
  Value resolved = kernel::resolve_scenario(root, test::registry(), d);
  d.throw_if_any();
  kernel::Plant plant = kernel::build_plant(resolved, test::registry());
  Powertrain& pt = *plant.powertrain();
  CycleTrace trace;
  trace.time_s = {0, 1, 2};
  trace.speed_mps = {15, 15, 15};
  trace.grade_rad = {0, 0, 0};
  Demand dem;
  dem.speed_mps = {15, 15};
  dem.accel_mps2 = {0, 0};
  dem.wheel_force_n = {-4000, 8000};
  dem.wheel_power_kw = {-60, 120};
  PowertrainRun run;
  run.trace = &trace;
  run.demand = &dem;
  for (double gen : {0.0, 10.0}) {
    INFO("gen-set command " << gen << " kW (no warm-up in the interval when it is already generating)");
    pt.begin(run);
    pt.reset();
    Control c;
    c.value[0] = gen;
    Flows f0;
    FixedBus warm(1e9, 1e9, 0);
    if (gen > 0)
      for (int i = 0; i < 12; ++i) pt.step(0, c, warm, f0);  // past the 10 s warm-up: generating
    // Braking: the battery takes at most 12 kW, the bus's other loads take 3 kW, the gen-set gives
    // `gen`: regeneration may put at most 12 + 3 - gen kW on the bus.
    FixedBus bus(50, 12, 3);
    Flows f;
    pt.step(0, c, bus, f);
    CHECK(bus.calls == 1);
    const double gen_elec = f.channel[5];
    CHECK(gen_elec == Approx(gen));
    const double motor_elec = f.channel[0];
    CHECK(motor_elec == Approx(-std::max(0.0, 12 + 3 - gen)).epsilon(1e-9));
    CHECK(f.battery_kw >= -12 - 1e-9);
    CHECK(f.friction_brake_kw > 0);
    // Driving at 120 kW at the wheels: at most 50 + gen - 3 kW into the motor, the rest trace miss.
    FixedBus bus2(50, 12, 3);
    Flows g;
    pt.step(1, c, bus2, g);
    CHECK(g.channel[0] == Approx(50 + gen - 3).epsilon(1e-9));
    CHECK(g.battery_kw == Approx(50).epsilon(1e-9));
    CHECK(g.trace_miss_kw > 0);
    // The per-interval balance: fuel + battery = wheel + losses + other loads.
    double losses = 0;
    for (int i = 0; i < 4; ++i) losses += g.loss_kw[i];
    CHECK(g.fuel_kw + g.battery_kw == Approx(g.wheel_kw + losses + 3).epsilon(1e-12));
  }
  (void)base;
}

TEST_CASE("strategy.dp sees the cost of power the battery cannot give, and its run follows its plan", "[bus][dp]") {
  const auto clamp = test::run_scenario("scenarios/paper/eec_1lap_cs_dp.yaml",
                                        {"strategy.battery_limits=clamp", "strategy.forward=policy"});
  const auto pen = test::run_scenario("scenarios/paper/eec_1lap_cs_dp.yaml");
  // Without a price the plan leans on power from nowhere; with it the run misses the trace less.
  CHECK(num(pen, "energy.trace_miss_kwh") < num(clamp, "energy.trace_miss_kwh") - 0.01);
  // Nothing is unmet in the run (the powertrain keeps the limits); the plan's own path, the run's
  // decisions on the plan's SOC, is the run: fuel and final SOC agree to round-off.
  CHECK(num(pen, "energy.battery_unmet_kwh") == 0.0);
  CHECK(num(pen, "strategy.predicted_fuel_kwh") == Approx(num(pen, "energy.fuel_kwh")).epsilon(1e-9));
  CHECK(num(pen, "strategy.predicted_final_soc_pct") == Approx(num(pen, "soc.final_pct")).epsilon(1e-9));
  // The cost the DP minimised is its fuel plus the price of what it leaves unmet: the path's sum
  // against the cost-to-go interpolated on the 0.01 % grid at the start, which differ by the
  // interpolation (0.03 % here).
  CHECK(
      num(pen, "strategy.predicted_cost_kwh") ==
      Approx(num(pen, "strategy.predicted_fuel_kwh") + 100.0 * num(pen, "strategy.predicted_unmet_kwh")).epsilon(1e-3));
  CHECK(num(pen, "strategy.predicted_unmet_kwh") > 0);
}

TEST_CASE("the DP, ECMS and rule-based runs of three laps share one terminal reference: the CS entry SOC",
          "[bus][dp]") {
  const auto rb = test::run_scenario("scenarios/paper/eec_3lap_rule_based.yaml");
  const auto dp = test::run_scenario("scenarios/paper/eec_3lap_dp_cs.yaml");
  const auto ec = test::run_scenario("scenarios/paper/eec_3lap_ecms_cs.yaml");
  const double entry = num(rb, "strategy.cs_entry_soc_pct");
  CHECK(num(dp, "strategy.terminal_target_pct") == Approx(entry).epsilon(1e-12));
  CHECK(num(dp, "strategy.predicted_cs_entry_soc_pct") == Approx(entry).epsilon(1e-12));
  CHECK(num(ec, "strategy.soc_target_pct") == Approx(entry).epsilon(1e-12));
  // The DP ends at or above it (to its grid's accuracy), below where it started optimising.
  CHECK(num(dp, "soc.final_pct") >= entry - 0.05);
  CHECK(num(dp, "strategy.dp_start_soc_pct") < entry);
}

TEST_CASE("obd.periodic_spin: warm-up intervals count as running only when told", "[bus][obd]") {
  const auto lit = test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based_obd.yaml");
  const auto warm =
      test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based_obd.yaml", {"obd.warmup_counts_as_running=true"});
  // The gen-set starts several times; each start's 10 s warm-up overlaps one or two OBD intervals.
  const double starts = num(lit, "powertrain.genset.starts");
  REQUIRE(starts >= 2);
  CHECK(num(warm, "obd.events") < num(lit, "obd.events"));
  CHECK(num(lit, "obd.events") - num(warm, "obd.events") <= 2 * starts);
  CHECK(num(warm, "obd.energy_kwh") == Approx(num(warm, "obd.events") * 0.00497).epsilon(1e-12));
}

TEST_CASE("unmet battery power is warned about without accessories or OBD (share of what was asked)",
          "[bus][plausibility]") {
  // A bus-level load log (the synthetic wheel log read as HV bus power) on a pack limited to 30 A:
  // the battery refuses part of the load. No accessories, no OBD: the warning must not depend on
  // either (it used to be computed against a traction-energy key no run wrote, and stayed silent).
  const std::string log = std::string(HEVSIM_SOURCE_DIR) + "/data/measured/eec_synthetic_wheel_log.csv";
  const auto r = test::run_scenario("scenarios/paper/eec_1lap_cs_rule_based.yaml",
                                    {"vehicle={type: vehicle.measured, file: '" + log +
                                         "', load_point: bus, power_column: wheel_power_kw, mass_kg: 2800}",
                                     "battery.max_discharge_current_a=30", "simulation.accessory_load_kw=0"});
  const double unmet = num(r, "energy.battery_unmet_kwh"), out = num(r, "energy.battery_out_kwh");
  REQUIRE(num(r, "energy.accessory_kwh") == 0.0);
  REQUIRE(num(r, "energy.obd_kwh") == 0.0);
  REQUIRE(unmet > 0.0);
  // docs/reliability.md: warned when the refused energy is more than 5 % of what the bus asked of
  // the battery (delivered + refused).
  const double share = unmet / (out + unmet);
  REQUIRE(share > 0.05);
  bool warned = false;
  for (const auto& w : r.summary.warnings)
    if (w.check == "battery_unmet") {
      warned = true;
      const double pct = std::round(1000.0 * share) / 10.0;
      CHECK_THAT(w.message, Catch::Contains("(" + format_number(pct) + " % of the energy asked of it"));
    }
  CHECK(warned);
}
