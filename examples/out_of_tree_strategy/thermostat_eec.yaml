# The example strategy on one E&EC lap, starting just above its thermostat band so that the lap
# shows a charge-depleting start, gen-set starts and the power ramp. Run it with the plugin's
# folder on HEVSIM_PLUGIN_PATH (docs/writing-a-strategy-plugin.md).
hevsim: 1
name: eec_1lap_thermostat_ramp
extends:
  - ../../scenarios/components/vehicle_malibu_test_mass.yaml
  - ../../scenarios/components/motor_uqm100_scaled.yaml
  - ../../scenarios/components/genset_ci37_pm63.yaml
  - ../../scenarios/components/battery_lfp_18p9kwh.yaml
cycle: {type: cycle.standard, name: eec}
battery:
  initial_soc_pct: 25
strategy:
  type: strategy.thermostat_ramp
  soc_on_pct: 14
  soc_off_pct: 17
  start_kw: 10
  max_kw: 30
  ramp_kw_per_s: 0.2
obd:
  type: obd.none
