// Tests of battery.rint / battery.thevenin, strategy.rule_based, obd.* (report.sae_j1711: test_sae_j1711.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {

const std::string kSony =
    "ocv_file: data/components/battery_lfp_sony_us26650_ocv.csv, "
    "rint_charge_file: data/components/battery_lfp_sony_us26650_rint_charge_ohm.csv, "
    "rint_discharge_file: data/components/battery_lfp_sony_us26650_rint_discharge_ohm.csv, "
    "cells_series: 98, cells_parallel: 20, cell_capacity_ah: 3.0, "
    "max_discharge_current_a: 400, max_charge_current_a: 200";

// Flat 3.3 V OCV, R_chg 0.05, R_dis 0.06 ohm per cell; 100s10p: Voc 330 V, R_dis 0.6, R_chg 0.5 ohm.
const std::string kFlat =
    "ocv_file: tests/plugins/data/flat_ocv.csv, "
    "rint_charge_file: tests/plugins/data/flat_rint_charge_ohm.csv, "
    "rint_discharge_file: tests/plugins/data/flat_rint_discharge_ohm.csv, "
    "cells_series: 100, cells_parallel: 10, cell_capacity_ah: 3.0, capacity_kwh: 10";

Owned<Battery> battery(const std::string& type, const std::string& extra) {
  return test::make<Battery>("{type: " + type + ", " + extra + "}");
}

}  // namespace

TEST_CASE("battery.rint: current from power matches the hand-solved quadratic", "[battery]") {
  SECTION("Sony tables at SOC 50 %, 25 degC") {
    auto b = battery("battery.rint", kSony + ", initial_soc_pct: 50");
    const double voc = 98 * 3.29947505072677;    // ocv.csv row soc 0.5
    const double r = 98.0 / 20.0 * 0.047827935;  // rint_discharge row 0.5, 25 degC column
    const double p = 40000.0;                    // W
    const double i = (voc - std::sqrt(voc * voc - 4 * r * p)) / (2 * r);
    const BatteryStep s = b->step(40.0, 1.0);
    CHECK(s.voc_v == Approx(voc).epsilon(1e-12));
    CHECK(s.current_a == Approx(i).epsilon(1e-10));
    CHECK(s.power_kw == Approx(40.0).epsilon(1e-12));
    CHECK(s.unmet_kw == 0.0);
    CHECK(s.voltage_v == Approx(voc - r * i).epsilon(1e-12));
    CHECK(s.loss_kw == Approx(r * i * i / 1000).epsilon(1e-9));
  }
  SECTION("charging uses the charge table; current negative") {
    auto b = battery("battery.rint", kSony + ", initial_soc_pct: 50");
    const double voc = 98 * 3.29947505072677;
    const double r = 98.0 / 20.0 * 0.044767041;  // rint_charge row 0.5, 25 degC
    const double p = -20000.0;
    const double i = (voc - std::sqrt(voc * voc - 4 * r * p)) / (2 * r);
    const BatteryStep s = b->step(-20.0, 1.0);
    CHECK(i < 0);
    CHECK(s.current_a == Approx(i).epsilon(1e-10));
    CHECK(s.power_kw == Approx(-20.0).epsilon(1e-12));
  }
  SECTION("temperature interpolates between the table's columns") {
    auto b = battery("battery.rint", kSony + ", initial_soc_pct: 50, temperature_c: 17.5");
    const double voc = 98 * 3.29947505072677;
    const double r = 98.0 / 20.0 * 0.5 * (0.069390124 + 0.047827935);
    const BatteryStep s = b->step(10.0, 1.0);
    CHECK(s.current_a == Approx((voc - std::sqrt(voc * voc - 4 * r * 10000.0)) / (2 * r)).epsilon(1e-10));
  }
  SECTION("flat tables: 30 kW from 330 V, 0.6 ohm") {
    auto b = battery("battery.rint",
                     kFlat + ", initial_soc_pct: 50, max_discharge_current_a: 400, max_charge_current_a: 400");
    const BatteryStep s = b->step(30.0, 1.0);
    CHECK(s.current_a ==
          Approx((330.0 - std::sqrt(330.0 * 330.0 - 4 * 0.6 * 30000.0)) / 1.2).epsilon(1e-12));  // 114.92 A
    CHECK(b->capacity_kwh() == 10.0);
  }
}

TEST_CASE("battery.rint: current, voltage, power and SOC limits with unmet power reported", "[battery]") {
  SECTION("current limits") {
    auto b = battery("battery.rint",
                     kFlat + ", initial_soc_pct: 50, max_discharge_current_a: 100, max_charge_current_a: 50");
    // Discharge at 100 A: 330*100 - 0.6*100^2 = 27 kW.
    CHECK(b->max_discharge_kw() == Approx(27.0).epsilon(1e-12));
    // Charge at 50 A: 330*50 + 0.5*50^2 = 17.75 kW.
    CHECK(b->max_charge_kw() == Approx(17.75).epsilon(1e-12));
    BatteryStep s = b->step(40.0, 1.0);
    CHECK(s.current_a == Approx(100.0));
    CHECK(s.power_kw == Approx(27.0).epsilon(1e-12));
    CHECK(s.unmet_kw == Approx(13.0).epsilon(1e-12));
    s = b->step(-40.0, 1.0);
    CHECK(s.current_a == Approx(-50.0));
    CHECK(s.power_kw == Approx(-17.75).epsilon(1e-12));
    CHECK(s.unmet_kw == Approx(-22.25).epsilon(1e-12));
    double next = 0;
    CHECK_FALSE(b->predict(50, 40.0, 1.0, next));
    CHECK(b->predict(50, 20.0, 1.0, next));
  }
  SECTION("beyond the peak-power point Voc^2 / 4R") {
    auto b = battery(
        "battery.rint",
        kFlat + ", initial_soc_pct: 50, max_discharge_current_a: 1000, max_charge_current_a: 400, cell_v_min: 0.1");
    const BatteryStep s = b->step(60.0, 1.0);  // peak 330^2 / 2.4 = 45.375 kW
    CHECK(s.power_kw == Approx(45.375).epsilon(1e-12));
    CHECK(s.unmet_kw == Approx(60.0 - 45.375).epsilon(1e-12));
  }
  SECTION("cell voltage limits") {
    auto b = battery("battery.rint", kFlat +
                                         ", initial_soc_pct: 50, max_discharge_current_a: 400, max_charge_current_a: "
                                         "400, cell_v_min: 3.0, cell_v_max: 3.4");
    // Discharge: (330 - 300) / 0.6 = 50 A -> 15 kW. Charge: (340 - 330) / 0.5 = 20 A -> 6.8 kW.
    CHECK(b->max_discharge_kw() == Approx(15.0).epsilon(1e-12));
    CHECK(b->max_charge_kw() == Approx(6.8).epsilon(1e-12));
    const BatteryStep s = b->step(20.0, 1.0);
    CHECK(s.voltage_v == Approx(300.0).epsilon(1e-12));
    CHECK(s.unmet_kw == Approx(5.0).epsilon(1e-12));
  }
  SECTION("SOC floor and ceiling") {
    // 10 kWh, 330 V: 1 % SOC = 360000 J; at SOC 10.01 % only 3600 J above the 10 % floor.
    auto b = battery(
        "battery.rint",
        kFlat + ", initial_soc_pct: 10.01, soc_min_pct: 10, max_discharge_current_a: 400, max_charge_current_a: 400");
    const BatteryStep s = b->step(10.0, 1.0);
    CHECK(s.current_a == Approx(3600.0 / 330.0).epsilon(1e-9));
    CHECK(s.soc_pct == Approx(10.0).epsilon(1e-12));
    CHECK(s.unmet_kw > 0);
    CHECK(b->max_discharge_kw() == Approx(0.0).margin(1e-9));
    auto c = battery("battery.rint",
                     kFlat + ", initial_soc_pct: 100, max_discharge_current_a: 400, max_charge_current_a: 400");
    CHECK(c->max_charge_kw() == 0.0);
    CHECK(c->step(-5.0, 1.0).unmet_kw == Approx(-5.0));
  }
}

TEST_CASE("battery.rint: SOC follows eq. (8) from Voc and I over a sequence", "[battery]") {
  auto b = battery("battery.rint", kSony + ", initial_soc_pct: 80");
  const double cap = 98 * 20 * 3.0 * 3.2 / 1000.0;  // derived C_batt
  CHECK(b->capacity_kwh() == Approx(cap).epsilon(1e-15));
  const std::vector<double> p = {30, 60, -25, 0, 80, -40, 10, 95, -5, 20};
  double soc = 80;
  for (int rep = 0; rep < 50; ++rep)
    for (double pk : p) {
      double pred = 0;
      b->predict(soc, pk, 1.0, pred);  // stateless: from the same SOC it must agree with step()
      const BatteryStep s = b->step(pk, 1.0);
      soc -= s.voc_v * s.current_a * 1.0 / (3.6e6 * cap) * 100.0;
      REQUIRE(s.soc_pct == Approx(soc).epsilon(1e-13));
      REQUIRE(pred == Approx(s.soc_pct).epsilon(1e-13));
      REQUIRE(s.loss_kw >= 0);
    }
  CHECK(soc < 80);
  b->reset();
  CHECK(b->soc_pct() == 80.0);
}

TEST_CASE("battery.rint: the prepared step table gives predict()'s SOC, limits included, on any state range",
          "[battery]") {
  // The optimisers' fast path (prepare_states + step) against the stateless prediction, on the Sony
  // pack (dense tables) and the flat one, across the SOC floor/ceiling, current, voltage and
  // peak-power limits, in discharge and charge; NaN states stay NaN.
  for (const std::string& pack :
       {kSony + ", initial_soc_pct: 50",
        kFlat + ", initial_soc_pct: 50, soc_min_pct: 10, soc_max_pct: 95, max_discharge_current_a: 120, "
                "max_charge_current_a: 60, cell_v_min: 3.1, cell_v_max: 3.45"}) {
    auto b = battery("battery.rint", pack);
    std::vector<double> states;
    for (int i = 0; i <= 400; ++i) states.push_back(0.25 * i);  // 0 .. 100 %
    states.push_back(10.0005);
    states.push_back(94.9999);
    states.push_back(std::nan(""));
    const auto table = b->prepare_states(states.data(), states.size());
    REQUIRE(table->size() == states.size());
    std::vector<double> all(states.size()), part(states.size());
    for (double pk : {0.0, 0.5, 12.0, 40.0, 90.0, 250.0, -0.5, -15.0, -45.0, -200.0}) {
      for (double dt : {1.0, 10.0}) {
        table->step(pk, dt, all.data());
        for (std::size_t i = 0; i < states.size(); ++i) {
          INFO("pack " << pack.substr(0, 30) << " SOC " << states[i] << " P " << pk << " kW dt " << dt);
          if (std::isnan(states[i])) {
            CHECK(std::isnan(all[i]));
            continue;
          }
          double expect = 0;
          b->predict(states[i], pk, dt, expect);
          CHECK(all[i] == Approx(expect).epsilon(1e-13).margin(1e-13));
        }
        // A range gives exactly the same numbers as the whole table.
        const std::size_t first = 37, count = 101;
        table->step(pk, dt, first, count, part.data());
        for (std::size_t j = 0; j < count; ++j) REQUIRE(part[j] == all[first + j]);
      }
    }
  }
}

TEST_CASE("battery.rint and thevenin: predict_many() equals predict() bit for bit, in place or not", "[battery]") {
  // The optimisers' path for off-grid states (a DP's later steps in a stage) against the
  // stateless prediction: random and edge SOCs (the window's ends, outside 0-100 %, NaN), every
  // limit (current, voltage, peak power, SOC room), both signs of power, non-finite powers, three
  // steps, in place and into another array, counts that are not multiples of the vector width;
  // sorted runs of close states (a DP tile: the AVX-512 loop's contiguous look-up, across cell
  // boundaries of the dense tables and up to the table's end); both loops (the hand-written
  // AVX-512 one where the CPU has it, and the compiler's with HEVSIM_BATTERY_KERNEL=generic).
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> states{0.0,  100.0, 10.0,  95.0,   10.0005,      94.9999, 50.0,
                             -3.0, 104.0, 0.004, 99.996, std::nan(""), 12.0,    17.0};
  for (int i = 0; i < 3000; ++i) states.push_back(i % 5 == 0 ? 12.0 + 5.0 * U(rng) : 100.0 * U(rng));
  for (double from : {9.9, 12.0, 49.9973, 94.98, 99.95})
    for (double gap : {0.001, 0.0004, 0.0013, 0.0085, 0.0099})
      for (int i = 0; i < 100; ++i) states.push_back(from + gap * i);
  const std::string flat =
      kFlat +
      ", soc_min_pct: 10, soc_max_pct: 95, max_discharge_current_a: 120, max_charge_current_a: 60, "
      "cell_v_min: 3.1, cell_v_max: 3.45";
  std::size_t compared = 0;
  for (const bool generic : {false, true}) {
    if (generic)
      ::setenv("HEVSIM_BATTERY_KERNEL", "generic", 1);
    else
      ::unsetenv("HEVSIM_BATTERY_KERNEL");
    for (const std::string type : {"battery.rint", "battery.thevenin"})
      for (const std::string& pack : {kSony + ", initial_soc_pct: 50", flat + ", initial_soc_pct: 50"}) {
        auto b = battery(type, pack + (type == "battery.thevenin" ? ", r1_ohm: 0.01, tau_s: 20" : ""));
        for (double pk : {0.0, -0.0, 1e-9, 12.0, 40.0, 90.0, 250.0, 1e6, -0.5, -15.0, -45.0, -200.0, -1e6, std::nan(""),
                          HUGE_VAL}) {
          for (double dt : {1.0, 10.0, 0.25}) {
            std::vector<double> out(states.size()), inplace = states;
            b->predict_many(states.data(), states.size(), pk, dt, out.data());
            b->predict_many(inplace.data(), inplace.size(), pk, dt, inplace.data());
            for (std::size_t i = 0; i < states.size(); ++i) {
              double expect = states[i];
              if (!std::isnan(states[i])) b->predict(states[i], pk, dt, expect);
              INFO(type << " " << pack.substr(0, 20) << " SOC " << states[i] << " P " << pk << " kW dt " << dt);
              REQUIRE(std::memcmp(&out[i], &expect, sizeof(double)) == 0);
              REQUIRE(std::memcmp(&inplace[i], &expect, sizeof(double)) == 0);
              ++compared;
            }
            // Pieces of every length the vector loops and the in-place buffer split differently.
            for (std::size_t count : {1, 3, 7, 9, 255, 257, 513}) {
              const std::size_t first = 5;
              std::vector<double> part(states.begin() + first, states.begin() + first + count);
              b->predict_many(part.data(), count, pk, dt, part.data());
              REQUIRE(std::memcmp(part.data(), out.data() + first, count * sizeof(double)) == 0);
            }
          }
        }
      }
  }
  ::unsetenv("HEVSIM_BATTERY_KERNEL");
  CHECK(compared == 2 * 2 * 2 * 15 * 3 * states.size());
}

TEST_CASE("battery.thevenin reduces to battery.rint when R1 = 0", "[battery]") {
  auto r = battery("battery.rint", kSony + ", initial_soc_pct: 60");
  auto t = battery("battery.thevenin", kSony + ", initial_soc_pct: 60, r1_ohm: 0");
  auto t1 = battery("battery.thevenin", kSony + ", initial_soc_pct: 60, r1_ohm: 0.01, tau_s: 20");
  const std::vector<double> p = {30, 60, -25, 0, 80, -40, 10};
  bool differs = false;
  for (int rep = 0; rep < 20; ++rep)
    for (double pk : p) {
      const BatteryStep a = r->step(pk, 1.0), c = t->step(pk, 1.0), d = t1->step(pk, 1.0);
      REQUIRE(a.current_a == c.current_a);
      REQUIRE(a.voltage_v == c.voltage_v);
      REQUIRE(a.soc_pct == c.soc_pct);
      REQUIRE(a.loss_kw == c.loss_kw);
      if (std::fabs(d.current_a - a.current_a) > 1e-6) differs = true;
    }
  CHECK(differs);  // the RC pair does change the current
  CHECK(r->max_discharge_kw() == t->max_discharge_kw());
}

TEST_CASE("battery.thevenin: RC voltage follows the exact exponential update", "[battery]") {
  // Flat tables, 100s10p: R0 = 0.6 ohm, R1 = 10 * 0.01 = 0.1 ohm; tau = R1 C1 = 0.01 * 1000 = 10 s.
  auto t = battery(
      "battery.thevenin",
      kFlat +
          ", initial_soc_pct: 50, max_discharge_current_a: 400, max_charge_current_a: 400, r1_ohm: 0.01, c1_f: 1000");
  double v1 = 0;
  for (int k = 0; k < 30; ++k) {
    const BatteryStep s = t->step(20.0, 1.0);
    const double e = 330.0 - v1;
    const double i = (e - std::sqrt(e * e - 4 * 0.6 * 20000.0)) / 1.2;
    REQUIRE(s.current_a == Approx(i).epsilon(1e-10));
    REQUIRE(s.voltage_v == Approx(330.0 - v1 - 0.6 * i).epsilon(1e-12));
    v1 = v1 * std::exp(-0.1) + 0.1 * i * (1 - std::exp(-0.1));
  }
}

TEST_CASE("strategy.rule_based: timing, CS entry once, stays in CS", "[strategy]") {
  auto st = test::make<Strategy>("{type: strategy.rule_based, operating_point_kw: 20, min_off_time_s: 20}");
  Plan plan;
  ControlVariable var;
  var.name = "genset_cmd_kw";
  var.unit = "kW";
  plan.controls = {var};
  st->prepare(plan);
  // Small 1 kWh battery so the SOC crosses the 14-17 % window within seconds and the timers
  // bind (10 s on, 20 s off here); 10 kW load, the gen-set (no warm-up here) delivers 20 kW.
  const double cap = 1.0, dt = 1.0, load = 10.0;
  double soc = 30.0, last_change = -1e9;
  bool on = false;
  int mode_prev = 0, switches = 0, starts = 0, changes = 0;
  bool was_cs = false;
  for (int k = 0; k < 2000; ++k) {
    StrategyInput in;
    in.step = static_cast<std::size_t>(k);
    in.time_s = k * dt;
    in.dt_s = dt;
    in.soc_pct = soc;
    in.engine = on ? EngineState::delivering : EngineState::off;
    const StrategyOutput o = st->decide(in);
    const bool o_on = o.control.value[0] > 0;
    if (o.mode != mode_prev) ++switches;
    if (was_cs) REQUIRE(o.mode == 1);
    was_cs = was_cs || o.mode == 1;
    mode_prev = o.mode;
    if (o_on != on) {
      REQUIRE(in.time_s - last_change >= (o_on ? 20.0 : 10.0));
      if (o_on) {
        REQUIRE(soc < 14.0);
        ++starts;
      } else {
        REQUIRE(soc >= 17.0);
      }
      last_change = in.time_s;
      on = o_on;
      ++changes;
    }
    if (o.mode == 0) REQUIRE_FALSE(o_on);
    if (o_on) REQUIRE(o.control.value[0] == 20.0);
    const double gen = o_on ? o.control.value[0] : 0.0;
    soc -= (load - gen) * dt / (3600.0 * cap) * 100.0;
  }
  CHECK(switches == 1);
  CHECK(starts > 10);
  const Json s = st->summary();
  CHECK(s.find("cs_entered")->boolean());
  // SOC falls 0.2778 %/s from 30 %: first below 14 % at k = 58 (30 - 58 * 0.27778 = 13.89).
  CHECK(s.find("cs_entry_time_s")->number() == 58.0);
  CHECK(s.find("cs_entry_soc_pct")->number() == Approx(30.0 - 58 * 1000.0 / 3600.0));
  CHECK(s.find("genset_starts_commanded")->number() == starts);
  // With 20 s off time at -0.278 %/s the SOC swings from 17 % below 12 %: crossings are counted.
  CHECK(s.find("soc_floor_crossings")->number() > 0);
  CHECK(s.find("first_floor_crossing_time_s")->kind() == Json::Kind::number);
  (void)changes;
}

TEST_CASE("strategy.rule_based: invalid window gives ConfigError", "[strategy][config]") {
  CHECK_THROWS_AS(test::make<Strategy>("{type: strategy.rule_based, soc_low_pct: 18}"), ConfigError);
  CHECK_THROWS_AS(test::make<Strategy>("{type: strategy.rule_based, soc_low_pct: 15, soc_high_pct: 14}"), ConfigError);
  CHECK_THROWS_AS(test::make<Strategy>("{type: strategy.rule_based, cs_threshold_pct: 17}"), ConfigError);
  CHECK_THROWS_AS(test::make<Strategy>("{type: strategy.rule_based, operating_point_kw: -5}"), ConfigError);
  CHECK_NOTHROW(test::make<Strategy>("{type: strategy.rule_based}"));
}

TEST_CASE("obd.periodic_spin: events x event_energy, none in intervals with generation", "[obd]") {
  auto o = test::make<ObdScheduler>("{type: obd.periodic_spin}");
  o->reset();
  double drawn = 0;
  for (int k = 0; k < 100; ++k) {
    const double t = k;
    const bool gen = t >= 23 && t <= 37;  // intervals 20-30 and 30-40 see generation
    const double p = o->step(t, 1.0, gen ? EngineState::delivering : (t < 20 ? EngineState::fired : EngineState::off));
    drawn += p * 1.0 / 3600.0;
    if (t >= 20 && t < 40) REQUIRE(p == 0.0);
    if (k % 10 != 9) REQUIRE(p == 0.0);  // decided and drawn at the interval's last step
  }
  CHECK(o->events() == 8);
  CHECK(o->energy_kwh() == static_cast<double>(o->events()) * 0.00497);
  CHECK(drawn == Approx(o->energy_kwh()).epsilon(1e-12));
  CHECK(o->planned_energy_kwh(10.0) == Approx(0.00497));
  o->reset();
  CHECK(o->events() == 0);
  CHECK(o->energy_kwh() == 0.0);

  auto n = test::make<ObdScheduler>("{type: obd.none}");
  for (int k = 0; k < 50; ++k) REQUIRE(n->step(k, 1.0, EngineState::off) == 0.0);
  CHECK(n->events() == 0);
  CHECK(n->energy_kwh() == 0.0);
  CHECK_THROWS_AS(test::make<ObdScheduler>("{type: obd.periodic_spin, interval_s: 0}"), ConfigError);
}

TEST_CASE("battery: invalid parameters give ConfigError", "[battery][config]") {
  CHECK_THROWS_AS(battery("battery.rint", kSony + ", initial_soc_pct: 50, capacity_kwh: -1"), ConfigError);
  CHECK_THROWS_AS(battery("battery.rint", kSony + ", initial_soc_pct: 50, cells_series: 0"), ConfigError);
  CHECK_THROWS_AS(battery("battery.rint", kSony + ", initial_soc_pct: 50, soc_min_pct: 60"), ConfigError);
  CHECK_THROWS_AS(battery("battery.rint", kSony + ", initial_soc_pct: 50, cell_v_min: 3.7"), ConfigError);
  CHECK_THROWS_AS(battery("battery.rint", kSony + ", initial_soc_pct: 50, temperature_c: 70"), ConfigError);
  CHECK_THROWS_AS(battery("battery.rint", kSony), ConfigError);  // initial_soc_pct is required
  CHECK_THROWS_AS(battery("battery.thevenin", kSony + ", initial_soc_pct: 50, r1_ohm: 0.01"), ConfigError);
  CHECK_THROWS_AS(
      battery("battery.rint",
              "ocv_file: data/components/nope.csv, rint_charge_file: data/components/nope.csv, "
              "rint_discharge_file: data/components/nope.csv, cells_series: 98, cells_parallel: 20, "
              "cell_capacity_ah: 3, max_discharge_current_a: 1, max_charge_current_a: 1, initial_soc_pct: 50"),
      ConfigError);
  try {
    battery("battery.rint", kSony + ", initial_soc_pct: 50, temperature_c: 70");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("(got 70)") != std::string::npos);
  }
}

TEST_CASE("scenario fragment battery_lfp_18p9kwh.yaml builds an 18.9 kWh pack", "[battery][scenario]") {
  Value root =
      kernel::load_scenario(std::string(HEVSIM_SOURCE_DIR) + "/scenarios/components/battery_lfp_18p9kwh.yaml", {});
  Diagnostics d;
  Value sec = kernel::resolve_section(*root.find("battery"), "battery", "battery", test::registry(), d);
  d.throw_if_any();
  test::detail::TestContext ctx;
  auto b = ctx.create<Battery>(sec);
  CHECK(b->capacity_kwh() == 18.9);
  CHECK(b->soc_pct() == 100.0);
  CHECK(b->max_discharge_kw() > 100.0);
  const BatteryStep s = b->step(50.0, 1.0);
  CHECK(s.voc_v > 300.0);
  CHECK(s.voc_v < 98 * 3.6);
}
