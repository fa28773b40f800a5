# The out-of-tree fuel-cell powertrain on one E&EC lap, its fuel-cell power scheduled by the shipped
# strategy.dp (no kernel rebuild: the plugin's folder goes on HEVSIM_PLUGIN_PATH; see
# docs/writing-a-powertrain-plugin.md). The paper vehicle's body, motor and battery.
hevsim: 1
name: eec_1lap_fuel_cell_dp
extends:
  - ../../scenarios/components/vehicle_malibu_test_mass.yaml
  - ../../scenarios/components/motor_uqm100_scaled.yaml
  - ../../scenarios/components/battery_lfp_18p9kwh.yaml
cycle: {type: cycle.standard, name: eec}
powertrain:
  type: powertrain.fuel_cell
  max_power_kw: 80
  min_power_kw: 5
battery:
  initial_soc_pct: 50
strategy:
  type: strategy.dp
  scope: whole_trip
  soc_min_pct: 40
  soc_max_pct: 60
  soc_resolution_pct: 0.05
  decision_period_s: 10
  terminal: at_least
  model_start: false
reports:
  - {type: report.fuel_economy, fuel_lhv_mj_per_kg: 120, fuel_density_kg_per_l: 0.042}   # hydrogen: 120 MJ/kg; 0.042 kg/L at 700 bar
