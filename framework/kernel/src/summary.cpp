// summary.json from the typed run summary (kernel/summary.hpp): the one place its keys are named.
#include "kernel/summary.hpp"

namespace hevsim::kernel {
namespace {

Json scenario_json(const ScenarioFacts& f) {
  Json j = Json::object();
  j["name"] = f.name;
  j["time_step_s"] = f.time_step_s;
  j["intervals"] = static_cast<unsigned long>(f.intervals);
  j["cycle_type"] = f.cycle_type;
  j["vehicle_type"] = f.vehicle_type;
  j["vehicle_mass_kg"] = f.vehicle_mass_kg;
  if (!f.file.empty()) j["file"] = f.file;
  return j;
}

Json energy_json(const EnergyTotals& e) {
  Json j = Json::object();
  j["fuel_kwh"] = e.fuel_kwh;
  if (e.battery) {
    j["battery_chemical_net_kwh"] = e.battery_chemical_net_kwh;
    j["battery_out_kwh"] = e.battery_out_kwh;
    j["battery_in_kwh"] = e.battery_in_kwh;
  }
  j["wheel_net_kwh"] = e.wheel_net_kwh;
  j["wheel_propulsion_kwh"] = e.wheel_propulsion_kwh;
  j["regen_wheel_kwh"] = e.regen_wheel_kwh;
  j["friction_brake_kwh"] = e.friction_brake_kwh;
  j["trace_miss_kwh"] = e.trace_miss_kwh;
  Json losses = Json::object();
  for (const auto& l : e.losses) losses[l.first + "_kwh"] = l.second;
  if (e.battery) losses["battery_kwh"] = e.battery_loss_kwh;
  j["losses"] = losses;
  j["accessory_kwh"] = e.accessory_kwh;
  j["obd_kwh"] = e.obd_kwh;
  if (e.battery) {
    j["battery_unmet_kwh"] = e.battery_unmet_kwh;
    j["battery_unmet_steps"] = static_cast<unsigned long>(e.battery_unmet_steps);
  }
  j["balance_residual_kwh"] = e.balance_residual_kwh;
  j["throughput_kwh"] = e.throughput_kwh;
  return j;
}

Json soc_json(const SocFacts& s) {
  Json j = Json::object();
  j["initial_pct"] = s.initial_pct;
  j["final_pct"] = s.final_pct;
  j["min_pct"] = s.min_pct;
  j["max_pct"] = s.max_pct;
  j["capacity_kwh"] = s.capacity_kwh;
  return j;
}

Json section_json(const PluginSection& p) {
  Json j = p.facts.is_object() ? p.facts : Json::object();
  j["type"] = p.type;
  return j;
}

Json output_json(const OutputFacts& o) {
  Json j = Json::object();
  j["timeseries"] = o.timeseries;
  if (o.timeseries == "every_n") j["every_n"] = o.every_n;
  j["rows"] = static_cast<unsigned long>(o.rows);
  return j;
}

}  // namespace

Json to_json(const CycleFacts& c) {
  Json j = Json::object();
  j["distance_km"] = c.distance_km;
  j["duration_s"] = c.duration_s;
  j["max_speed_kmh"] = c.max_speed_kmh;
  j["idle_time_pct"] = c.idle_time_pct;
  if (c.at_wheels) {
    j["positive_propulsion_energy_wh_per_km"] = c.positive_propulsion_energy_wh_per_km;
    j["peak_power_kw"] = c.peak_power_kw;
    j["average_positive_power_kw"] = c.average_positive_power_kw;
    j["negative_energy_wh_per_km"] = c.negative_energy_wh_per_km;
    j["positive_propulsion_energy_kwh"] = c.positive_propulsion_energy_kwh;
    j["negative_energy_kwh"] = c.negative_energy_kwh;
  }
  if (!c.parts.empty()) {
    Json parts = Json::array();
    for (const auto& p : c.parts) {
      Json pj = Json::object();
      pj["label"] = p.label;
      pj["start_s"] = p.start_s;
      pj["distance_km"] = p.distance_km;
      parts.push_back(pj);
    }
    j["parts"] = parts;
  }
  return j;
}

Json to_json(const RunSummary& s) {
  Json j = Json::object();
  j["scenario"] = scenario_json(s.scenario);
  if (!s.vehicle.members().empty()) j["vehicle"] = s.vehicle;
  j["cycle"] = to_json(s.cycle);
  if (s.energy) j["energy"] = energy_json(*s.energy);
  if (s.soc) j["soc"] = soc_json(*s.soc);
  if (!s.battery.members().empty()) j["battery"] = s.battery;
  if (s.powertrain) j["powertrain"] = section_json(*s.powertrain);
  if (s.strategy) {
    Json sj = section_json(*s.strategy);
    sj["mode_switches"] = static_cast<unsigned long>(s.mode_switches);
    j["strategy"] = sj;
  }
  if (s.obd) {
    Json oj = Json::object();
    oj["type"] = s.obd->type;
    oj["events"] = static_cast<unsigned long>(s.obd_events);
    oj["energy_kwh"] = s.obd_energy_kwh;
    j["obd"] = oj;
  }
  if (s.procedure) {
    Json pj = s.procedure->facts.is_object() ? s.procedure->facts : Json::object();
    pj["type"] = s.procedure->type;
    Json runs = Json::array();
    for (const auto& r : s.procedure->runs) {
      Json rj = Json::object();
      rj["label"] = r.label;
      rj["phase"] = r.phase;
      rj["timeseries"] = r.timeseries.empty() ? Json() : Json(r.timeseries);
      rj["summary"] = r.summary;
      runs.push_back(rj);
    }
    pj["runs"] = runs;
    j["procedure"] = pj;
  }
  for (const auto& r : s.reports) j[r.first] = r.second;
  j["output"] = output_json(s.output);
  Json w = Json::array();
  for (const auto& x : s.warnings) {
    Json wj = Json::object();
    wj["check"] = x.check;
    wj["message"] = x.message;
    w.push_back(wj);
  }
  j["warnings"] = w;
  return j;
}

}  // namespace hevsim::kernel
