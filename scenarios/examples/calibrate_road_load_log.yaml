# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The log side of `hevsim calibrate`: the same speed trace, with the wheel load read from the
# SYNTHETIC dynamometer log (not a measurement; data/measured/PROVENANCE.md) instead of a model.
hevsim: 1
name: calibrate_road_load_log
extends: calibrate_road_load.yaml
vehicle:
  type: vehicle.measured
  file: ../../data/measured/SYNTHETIC_road_load_log_bmw330e.csv
  load_point: wheel
  power_column: wheel_power_kw
  sample_meaning: interval_mean
  mass_kg: 1927.78          # the logged vehicle's test mass (reported only)
