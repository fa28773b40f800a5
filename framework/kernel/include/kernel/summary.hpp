#pragma once
// Kernel-private: the typed result of one run. The runner fills it, plausibility and the session
// read its fields, and to_json() turns it into summary.json once, at the edge. Plugin sections
// (vehicle, battery, powertrain, strategy, OBD, reports) stay the JSON their plugins return.
#include <hevsim/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// summary.scenario: what ran.
struct ScenarioFacts {
  std::string name;
  double time_step_s = 0;
  std::size_t intervals = 0;
  std::string cycle_type, vehicle_type;
  double vehicle_mass_kg = 0;
  std::string file;  ///< absolute scenario file; "" for an in-memory scenario (then not written)
};

/// summary.cycle: Table 2 of the trip (docs/metrics.md).
struct CycleFacts {
  double distance_km = 0, duration_s = 0, max_speed_kmh = 0, idle_time_pct = 0;
  /// The wheel-power metrics below exist (the vehicle gave the load at the wheels).
  bool at_wheels = false;
  double positive_propulsion_energy_wh_per_km = 0, peak_power_kw = 0, average_positive_power_kw = 0,
         negative_energy_wh_per_km = 0, positive_propulsion_energy_kwh = 0, negative_energy_kwh = 0;
  struct Part {
    std::string label;
    double start_s = 0, distance_km = 0;
  };
  std::vector<Part> parts;
};

/// summary.energy: the ledger's sums over the run (kWh).
struct EnergyTotals {
  bool battery = false;  ///< the battery terms exist
  double fuel_kwh = 0;
  double battery_chemical_net_kwh = 0, battery_out_kwh = 0, battery_in_kwh = 0;
  double wheel_net_kwh = 0, wheel_propulsion_kwh = 0, regen_wheel_kwh = 0, friction_brake_kwh = 0, trace_miss_kwh = 0;
  std::vector<std::pair<std::string, double>> losses;  ///< the powertrain's loss names, in its order
  double battery_loss_kwh = 0;
  double accessory_kwh = 0, obd_kwh = 0;
  double battery_unmet_kwh = 0;  ///< load the battery refused (+ discharge side)
  std::size_t battery_unmet_steps = 0;
  double balance_residual_kwh = 0, throughput_kwh = 0;
};

/// summary.soc.
struct SocFacts {
  double initial_pct = 0, final_pct = 0, min_pct = 0, max_pct = 0, capacity_kwh = 0;
};

/// A plugin's own section with the kernel's additions.
struct PluginSection {
  std::string type;
  Json facts = Json::object();  ///< what the plugin's summary() returned
};

/// summary.output: what timeseries.csv holds, so a thinned or absent series is never taken for whole.
struct OutputFacts {
  std::string timeseries = "full";
  int every_n = 0;  ///< written only for every_n
  std::size_t rows = 0;
};

/// One entry of summary.warnings.
struct Warning {
  std::string check;  ///< e.g. "trace_miss", "plant_check"
  std::string message;
};

/// summary.procedure: a procedure's own section and its runs (each with its own summary).
struct ProcedureFacts {
  std::string type;
  Json facts = Json::object();  ///< what Procedure::compute returned
  struct Run {
    std::string label, phase, timeseries;  ///< timeseries: the run's file in a run folder
    Json summary;                          ///< the run's summary.json object (no reports)
  };
  std::vector<Run> runs;
};

struct RunSummary {
  ScenarioFacts scenario;
  Json vehicle = Json::object();  ///< the vehicle plugin's facts (left out when empty)
  CycleFacts cycle;
  std::optional<EnergyTotals> energy;  ///< runs with a powertrain
  std::optional<SocFacts> soc;         ///< runs with a battery
  Json battery = Json::object();       ///< the battery plugin's facts (left out when empty)
  std::optional<PluginSection> powertrain;
  std::optional<PluginSection> strategy;
  std::size_t mode_switches = 0;  ///< CD/CS switches (with a strategy section)
  std::optional<PluginSection> obd;
  std::size_t obd_events = 0;
  double obd_energy_kwh = 0;
  std::optional<ProcedureFacts> procedure;            ///< runs of a procedure: the whole, summed
  std::vector<std::pair<std::string, Json>> reports;  ///< (summary key, section), in report order
  OutputFacts output;
  std::vector<Warning> warnings;
};

/// summary.json's object, in its documented key order.
Json to_json(const RunSummary& s);
Json to_json(const CycleFacts& c);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
