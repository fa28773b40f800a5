// The SDP solver in its finite-horizon case on a deterministic chain (one cycle, the state is the
// time step, every transition certain) is the DP of that cycle: its value at the start and its
// decisions along the way are strategy.dp's on the same problem (the paper vehicle with its
// warm-up modes, the gen-set's candidate controls at 1 s, the SOC grid of the window), within the
// grid's tolerance.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kernel/session.hpp"
#include "kernel/simulation.hpp"
#include "sdp/chain.hpp"
#include "sdp/decisions.hpp"
#include "sdp/model.hpp"
#include "sdp/solver.hpp"

using namespace hevsim;
using namespace hevsim::sdp;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = HEVSIM_SOURCE_DIR;

/// The first 180 s of US06 (two hard accelerations): long enough that the gen-set must run, short
/// enough that 180 sweeps of value iteration over 181 states take a fraction of a second.
std::string short_cycle() {
  const fs::path d = fs::path(HEVSIM_BINARY_DIR) / "tests" / ("tmp_sdp_dp_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ifstream in(kSrc + "/data/cycles/us06.csv");
  std::ofstream out(d / "us06_180.csv");
  std::string line;
  for (int i = 0; i < 182 && std::getline(in, line); ++i) out << line << "\n";
  return (d / "us06_180.csv").string();
}

}  // namespace

TEST_CASE("a deterministic chain solved over its horizon gives strategy.dp's cost and policy on that cycle",
          "[sdp][dp]") {
  const std::string cycle = short_cycle();
  // The DP: 1 s periods, the powertrain's candidates, the window 12-15 % on a 0.02 % grid
  // (151 points), back to the start SOC (13.5 %) or above at the end, the battery's limits applied
  // but not priced (battery_limits: clamp; the SDP with unmet_cost 0). Why not priced: with the
  // price, strategy.dp's predicted cost on this trip (4.105 kWh) lies below its own path's priced
  // cost (4.132 kWh of fuel + 100 x 0.00145 kWh unmet), so it is not the reference to compare with.
  const std::vector<std::string> sets = {"cycle={type: cycle.csv, file: " + cycle + "}",
                                         "battery.initial_soc_pct=13.5",
                                         "strategy.decision_period_s=1",
                                         "strategy.control_unit=native",
                                         "strategy.controls=[]",
                                         "strategy.top_rule=false",
                                         "strategy.soc_min_pct=12",
                                         "strategy.soc_max_pct=15",
                                         "strategy.terminal=at_least",
                                         "strategy.terminal_soc_pct=13.5",
                                         "strategy.soc_resolution_pct=0.02",
                                         "strategy.battery_limits=clamp"};
  kernel::Session session;
  kernel::ScenarioInput in;
  in.file = kSrc + "/scenarios/paper/eec_1lap_cs_dp.yaml";
  in.sets = sets;
  kernel::Prepared dp = session.prepare(in, {});
  const kernel::RunResult r = session.run(dp, kernel::RunOutputs{nullptr, true, ""});
  const Json j = r.json();
  const double dp_cost = j.find_path("strategy.predicted_cost_kwh")->number();
  const double dp_fuel = j.find_path("energy.fuel_kwh")->number();
  REQUIRE(dp_fuel > 0.05);  // the gen-set runs: the problem is not trivial
  // The SDP's model of the same plant on the same trip: every interval its own state.
  kernel::Prepared plant = session.prepare(in, {});
  kernel::Simulation sim(plant.plant, "sdp");
  sim.begin(kernel::Simulation::Decisions::external);
  const Demand& demand = sim.partial().demand;
  const std::size_t N = demand.speed_mps.size();
  const Powertrain& pt = *plant.plant.powertrain();
  const Chain chain = deterministic_chain(N);
  Trip trip{"us06_180", &pt, &demand, {}};
  for (std::size_t k = 0; k < N; ++k) trip.state.push_back(static_cast<std::uint32_t>(k));
  const std::vector<Control> controls = candidate_controls(pt);
  // The end state has no interval: only the fallback control (0, off), SOC kept, nothing paid.
  const StageTable table = evaluate_states({trip}, controls, chain.states(), pt.modes(), 0, 1);
  CHECK(table.fallback == pt.modes());
  Costs costs;
  costs.capacity_kwh = plant.plant.battery()->capacity_kwh();
  costs.unmet_cost = 0;
  costs.window_low_pct = 12;
  costs.window_high_pct = 15;
  costs.window_penalty = 2;  // above what a percent of SOC is worth in fuel (0.75 kWh): as the DP's window
  const SocGrid grid{12, 0.02, 151};
  Problem P = make_problem(table, chain, *plant.plant.battery(), grid, costs);
  P.criterion = Criterion::finite;
  P.horizon = N;
  // The terminal constraint: at the end state 2 kWh per percent below 13.5 % (likewise).
  P.terminal.assign(chain.states() * pt.modes() * grid.n, 0.0);
  for (std::size_t m = 0; m < pt.modes(); ++m)
    for (std::size_t i = 0; i < grid.n; ++i)
      P.terminal[(N * pt.modes() + m) * grid.n + i] = 2 * std::max(0.0, 13.5 - grid.at(i));
  const Solution s = solve(P);
  CHECK(s.iterations == N);
  // The value at the start (state 0, mode 0, 13.5 % SOC: a grid point) is the DP's cost-to-go.
  const double v0 = s.value[static_cast<std::size_t>((13.5 - 12) / 0.02 + 0.5)];
  CHECK(v0 == Approx(dp_cost).epsilon(0.002));
  // The decisions along the way: the path of the SDP's own model from the start, against the DP's
  // run (its plan path): the same fuel within the grid's tolerance, nearly the same commands.
  const Decisions d = decision_tables(P, s);
  const std::vector<double>* cmd = r.series.column("genset_cmd_kw");
  REQUIRE(cmd != nullptr);
  double x = 13.5, fuel = 0;
  std::size_t m = 0, same = 0;
  for (std::size_t k = 0; k < N; ++k) {
    const std::uint16_t u = decide(d, k * pt.modes() + m, x);
    const std::size_t t = (k * pt.modes() + m) * controls.size() + u;
    fuel += table.fuel_kw[t] / 3600.0;
    plant.plant.battery()->predict(x, table.battery_kw[t], 1.0, x);
    // Out of mode 1 (generating) every positive command starts or continues the warm-up alike.
    const double a = controls[u].value[0], b = (*cmd)[k];
    same += a == b || (m != 1 && a > 0 && b > 0);
    m = table.mode_after[t];
  }
  CHECK(fuel == Approx(dp_fuel).epsilon(0.002));
  CHECK(same >= 0.9 * static_cast<double>(N));  // 169 of 180 here
  CHECK(x >= 13.5 - 1e-6);
}
