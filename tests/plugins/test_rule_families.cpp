// The series rule families (plugins/rule_based/): the power follower and the multi-point
// thermostat on a bus whose demand the test sets (a stand-in powertrain), the expected commands
// computed here from the documented rules, with the SOC integrated by the test.
#include <algorithm>
#include <cmath>

#include "plugin_fixture.hpp"

using namespace hevsim;

namespace {

/// A series bus with a demand the test prescribes per interval: with the gen-set off, the battery
/// carries it (what series_rules::bus_demand reads from evaluate()).
class DemandBus final : public Powertrain {
 public:
  explicit DemandBus(std::vector<double> demand) : demand_(std::move(demand)) {}
  std::vector<ControlVariable> control_space() const override {
    ControlVariable v;
    v.name = "genset_cmd_kw";
    v.unit = "kW";
    v.min = 0;
    v.max = 27.5;
    return {v};
  }
  std::vector<std::string> loss_names() const override { return {}; }
  void begin(const PowertrainRun&) override {}
  void reset() override {}
  std::size_t mode() const override { return 0; }
  void evaluate(std::size_t k, std::size_t, const Control& c, Flows& out) const override {
    out = Flows();
    out.battery_kw = demand_[k] - c.value[0];
  }
  void step(std::size_t, const Control&, Bus&, Flows&) override {}

 private:
  std::vector<double> demand_;
};

Plan plan_of(const DemandBus& bus, std::size_t n) {
  Plan plan;
  plan.dt_s = 1;
  plan.intervals = n;
  for (std::size_t k = 0; k < n; ++k) plan.time_s.push_back(static_cast<double>(k));
  plan.powertrain = &bus;
  plan.powertrain_type = "powertrain.series";
  plan.controls = bus.control_space();
  return plan;
}

StrategyInput input(std::size_t k, double soc) {
  StrategyInput in;
  in.step = k;
  in.time_s = static_cast<double>(k);
  in.dt_s = 1;
  in.soc_pct = soc;
  return in;
}

}  // namespace

TEST_CASE(
    "strategy.power_follower: on a constant demand the power is demand + k (target - SOC), clamped and "
    "rate-limited; minimum on and off times hold",
    "[strategy][rules]") {
  // A 5 kWh pack (16 kW moves the SOC 0.089 %/s) and a 16 kW demand throughout. The target 18 %
  // lies above the 17 % stop, so the feedback still charges at the stop; a 300 s minimum on time
  // keeps the gen-set on past 17 % and a 60 s minimum off time keeps it off below 14 %.
  const double D = 16, k_fb = 3, target = 18, pmin = 12, pmax = 25, rate = 1.5, cap_kwh = 5;
  const double min_on = 300, min_off = 60;
  auto st = test::make<Strategy>(
      "{type: strategy.power_follower, cs_threshold_pct: 14, soc_high_pct: 17, soc_low_pct: 12, "
      "soc_target_pct: 18, gain_kw_per_pct: 3, min_power_kw: 12, max_power_kw: 25, demand_on_kw: 40, "
      "demand_off_kw: 20, rate_kw_per_s: 1.5, min_on_time_s: 300, min_off_time_s: 60}");
  const std::size_t n = 2400;
  DemandBus bus(std::vector<double>(n, D));
  st->prepare(plan_of(bus, n));
  double soc = 14.5, expected_p = 0, last_change = -1e9;
  bool on = false, cs = false;
  int starts = 0, stops = 0, rate_limited = 0, clamped_high = 0, held_on = 0, held_off = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const StrategyOutput o = st->decide(input(k, soc));
    const double p = o.control.value[0];
    const bool o_on = p > 0;
    const double t = static_cast<double>(k);
    // On/off: CS from the first SOC below 14 %; then on below it, off at or above 17 % (the demand
    // 16 kW is below demand_off_kw = 20 and below demand_on_kw = 40).
    cs = cs || soc < 14.0;
    bool want = cs && (on ? !(soc >= 17.0) : soc < 14.0);
    if (want != on && t - last_change < (on ? min_on : min_off)) {
      (on ? held_on : held_off) += 1;
      want = on;
    }
    INFO("k = " << k << ", SOC = " << soc);
    REQUIRE(o_on == want);
    if (o_on != on) {
      (o_on ? starts : stops) += 1;
      last_change = t;
      if (o_on) expected_p = pmin;  // a start commands from the lowest power
    }
    on = o_on;
    if (on) {
      const double feedback = D + k_fb * (target - soc);
      const double aim = std::min(pmax, std::max(pmin, feedback));
      rate_limited += std::fabs(aim - expected_p) > rate;
      clamped_high += feedback > pmax;
      expected_p += std::min(rate, std::max(-rate, aim - expected_p));
      REQUIRE(p == Approx(expected_p).margin(1e-12));
    } else {
      REQUIRE(p == 0.0);
    }
    soc -= (D - p) / (3600.0 * cap_kwh) * 100.0;
  }
  // Every branch was exercised: several on/off cycles, both timers binding, the rate limit and the
  // upper clamp (16 + 3 (18 - 13.9) = 28.3 > 25 kW at a start).
  CHECK(starts >= 3);
  CHECK(stops >= 3);
  CHECK(held_on > 0);
  CHECK(held_off > 0);
  CHECK(rate_limited > 0);
  CHECK(clamped_high > 0);
  const Json s = st->summary();
  CHECK(s.find("genset_starts_commanded")->number() == starts);
  CHECK(s.find("genset_stops_commanded")->number() == stops);
}

TEST_CASE(
    "strategy.power_follower: demand above demand_on_kw starts the gen-set at high SOC; a light demand holds "
    "the lower clamp",
    "[strategy][rules]") {
  auto st = test::make<Strategy>(
      "{type: strategy.power_follower, cs_threshold_pct: 14, soc_high_pct: 17, soc_target_pct: 15, "
      "gain_kw_per_pct: 5, min_power_kw: 15, max_power_kw: 27.5, demand_on_kw: 40, demand_off_kw: 10, "
      "rate_kw_per_s: 2, min_on_time_s: 10, min_off_time_s: 10}");
  // 45 kW (>= 40) at 16.5 % SOC: on although the SOC is high; 45 + 5 (15 - 16.5) = 37.5 > 27.5, so
  // the command rises from 15 kW at 2 kW/s to 27.5 kW and stays there.
  const std::size_t n = 60;
  std::vector<double> demand(n, 45.0);
  for (std::size_t k = 30; k < n; ++k) demand[k] = 2.0;  // then light: 2 + 5 (15 - 16.5) < 15 kW
  DemandBus bus(demand);
  st->prepare(plan_of(bus, n));
  CHECK(st->decide(input(0, 13.9)).control.value[0] == Approx(15.0 + 2.0));  // the CS latch; on below 14 %
  double p_prev = 17.0;
  for (std::size_t k = 1; k < n; ++k) {
    const double soc = 16.5;
    const double p = st->decide(input(k, soc)).control.value[0];
    INFO("k = " << k);
    if (k < 30) {
      CHECK(p == Approx(std::min(27.5, p_prev + 2.0)));
    } else {
      // light demand, SOC below 17 %: stays on; the aim is the 15 kW clamp, reached at -2 kW/s
      CHECK(p == Approx(std::max(15.0, p_prev - 2.0)));
    }
    p_prev = p;
  }
}

TEST_CASE("strategy.multipoint: the point follows the SOC band and the demand, each held min_point_time_s",
          "[strategy][rules]") {
  auto st = test::make<Strategy>(
      "{type: strategy.multipoint, cs_threshold_pct: 14, soc_high_pct: 17, point_low_kw: 10, point_mid_kw: 20, "
      "point_high_kw: 27, band_low_pct: 14.5, band_high_pct: 16, demand_low_kw: 8, demand_high_kw: 30, "
      "min_point_time_s: 20, min_on_time_s: 10, min_off_time_s: 10}");
  // A script of (SOC, demand) phases that visits each point and each boundary; the SOC stays below
  // 17 % so the gen-set, once on, stays on.
  struct Phase {
    std::size_t until;
    double soc, demand;
  };
  // 80-85: 5 s of heavy demand switch to the high point, which is then held 20 s into the light phase.
  const Phase phases[] = {{40, 13.9, 5},   {80, 15, 5},     {85, 16.5, 35}, {120, 16.5, 5},
                          {160, 16.5, 35}, {200, 16.5, 12}, {240, 14, 5}};
  const std::size_t n = 240;
  std::vector<double> demand(n), soc(n);
  for (std::size_t k = 0, ph = 0; k < n; ++k) {
    while (k >= phases[ph].until) ++ph;
    demand[k] = phases[ph].demand;
    soc[k] = phases[ph].soc;
  }
  DemandBus bus(demand);
  st->prepare(plan_of(bus, n));
  const double kw[3] = {10, 20, 27};
  int point = 1, seen[3] = {0, 0, 0}, held = 0;
  double since = -1e9;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k);
    const double p = st->decide(input(k, soc[k])).control.value[0];
    const int wanted = (soc[k] < 14.5 || demand[k] > 30) ? 2 : (soc[k] > 16 && demand[k] < 8) ? 0 : 1;
    if (wanted != point && t - since >= 20) {
      point = wanted;
      since = t;
    } else if (wanted != point) {
      ++held;
    }
    INFO("k = " << k);
    REQUIRE(p == kw[point]);
    ++seen[point];
  }
  CHECK(seen[0] > 0);
  CHECK(seen[1] > 0);
  CHECK(seen[2] > 0);
  CHECK(held == 15);  // k = 85 .. 99: the high point chosen at k = 80 is held to k = 100
}
