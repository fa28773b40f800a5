// Training a policy (sdp/sdp.hpp): the training trips through the session, the chain, the model,
// the solve, the decision tables, the policy file.
#include <chrono>
#include <cmath>
#include <hevsim/text.hpp>
#include <memory>

#include "kernel/digest.hpp"
#include "kernel/output.hpp"
#include "kernel/simulation.hpp"
#include "sdp/decisions.hpp"
#include "sdp/sdp.hpp"
#include "sdp_policy.hpp"

namespace hevsim::sdp {
namespace {

/// One training cycle run up to its first interval: the plant with that cycle, its trip begun.
struct TrainingRun {
  std::unique_ptr<kernel::Prepared> prepared;
  std::unique_ptr<kernel::Simulation> sim;
  const Demand& demand() const { return sim->partial().demand; }
};

std::vector<TrainingRun> begin_trips(kernel::Session& session, const SdpSpec& spec) {
  std::vector<TrainingRun> runs;
  for (std::size_t i = 0; i < spec.training.size(); ++i) {
    Value tree = spec.plant;
    tree.set("cycle", spec.training[i], spec.training[i].mark());
    kernel::PrepareOptions po;
    po.threads = 1;
    po.resolve.allow_scenario_code = true;  // resolved already, with the user's opt-in
    TrainingRun r;
    r.prepared = std::make_unique<kernel::Prepared>(session.prepare_resolved(tree, spec.scenario, po));
    r.sim = std::make_unique<kernel::Simulation>(r.prepared->plant, spec.training_names[i]);
    r.sim->begin(kernel::Simulation::Decisions::external);
    if (r.demand().speed_mps.empty())
      throw ConfigError(spec.training[i].mark(), "training[" + std::to_string(i) + "]", "the cycle has no interval");
    runs.push_back(std::move(r));
  }
  return runs;
}

/// The candidates and the index of the powertrain's default control among them (appended when absent).
std::vector<Control> controls_of(const Powertrain& pt, std::size_t& fallback) {
  std::vector<Control> c = candidate_controls(pt);
  const Control d = pt.default_control();
  const std::size_t nv = pt.control_space().size();
  for (fallback = 0; fallback < c.size(); ++fallback) {
    bool same = true;
    for (std::size_t v = 0; v < nv; ++v) same = same && c[fallback].value[v] == d.value[v];
    if (same) return c;
  }
  c.push_back(d);
  return c;
}

}  // namespace

TrainReport train(kernel::Session& session, const SdpSpec& spec, const TrainOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  TrainReport rep;
  std::vector<TrainingRun> runs = begin_trips(session, spec);
  const kernel::Plant& plant = runs.front().prepared->plant;
  const Powertrain& pt = *plant.powertrain();
  // The chain: every interval binned, each trip a loop.
  std::vector<std::vector<std::uint32_t>> bins(runs.size());
  for (std::size_t t = 0; t < runs.size(); ++t) {
    const Demand& d = runs[t].demand();
    bins[t] = spec.bins.bins_of(d, spec.costs.dt_s);
    rep.training.push_back({spec.training_names[t], d.speed_mps.size()});
  }
  const Chain chain = estimate_chain(spec.bins, bins);
  // The model: the powertrain at every training interval, averaged per state.
  std::size_t fallback = 0;
  const std::vector<Control> controls = controls_of(pt, fallback);
  std::vector<Trip> trips(runs.size());
  for (std::size_t t = 0; t < runs.size(); ++t) {
    trips[t].powertrain = runs[t].prepared->plant.powertrain();
    trips[t].demand = &runs[t].demand();
    trips[t].name = spec.training_names[t];
    for (std::uint32_t b : bins[t]) trips[t].state.push_back(chain.state_of_bin[b]);
  }
  const unsigned threads = opts.threads ? opts.threads : spec.threads;
  const StageTable table = evaluate_states(trips, controls, chain.states(), pt.modes(), fallback, threads);
  Costs costs = spec.costs;
  costs.capacity_kwh = plant.battery()->capacity_kwh();
  Problem P = make_problem(table, chain, *plant.battery(), spec.grid, costs);
  P.criterion = spec.criterion;
  P.discount = spec.discount;
  P.tolerance = spec.tolerance_kwh;
  P.max_iterations = spec.max_iterations;
  P.threads = threads;
  rep.model_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.solution = solve(P);
  if (!rep.solution.converged)
    throw RuntimeError("the value iteration did not meet its stopping rule in " +
                       std::to_string(rep.solution.iterations) + " iterations (bound " +
                       format_number(rep.solution.bound) + " kWh, tolerance " + format_number(spec.tolerance_kwh) +
                       " kWh): raise max_iterations or tolerance_kwh; no policy written");
  const Decisions dec = decision_tables(P, rep.solution);
  PolicyInputs in{spec, plant, chain, table, controls, fallback, rep.solution, dec, rep.training};
  const std::string bytes = policy_bytes(in);
  if (!opts.out.empty()) {
    kernel::write_file_atomic(opts.out, bytes);
    rep.policy = opts.out;
  }
  rep.policy_bytes = bytes.size();
  rep.bins = spec.bins.count();
  rep.states = chain.states();
  rep.transitions = chain.col.size();
  rep.modes = pt.modes();
  rep.controls = controls.size();
  rep.soc_points = spec.grid.n;
  rep.evaluations = table.evaluations;
  rep.partial_states = table.partial;
  rep.fallback_states = table.fallback;
  rep.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace hevsim::sdp
