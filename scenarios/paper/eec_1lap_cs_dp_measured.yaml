# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The paper's framework step 3: the DP of eec_1lap_cs_dp.yaml fed with the (SYNTHETIC, see
# data/measured/PROVENANCE.md) test-log wheel load instead of the road-load model.
hevsim: 1
name: eec_1lap_cs_dp_measured
extends: eec_1lap_cs_dp.yaml
vehicle:
  type: vehicle.measured
  file: ../../data/measured/eec_synthetic_wheel_log.csv
  load_point: wheel
  power_column: wheel_power_kw
  mass_kg: 2800
strategy:
  # Not the paper's set: with the measured (+15.85 %) load, the stand-in gen-set's two feasible
  # paper points (20.0 and 23.5 kW) cannot hold the 12 % floor on US06 Highway; offer its range.
  control_unit: power_kw
  controls: [0, 15, 20, 25]
  controls_reading: "gen-set electrical powers 0, 15, 20, 25 kW (the stand-in's range), not the paper's dSOC set"
