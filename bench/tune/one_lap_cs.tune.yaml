# yaml-language-server: $schema=../../schemas/tune.schema.json
# The throughput bench's tune (bench/tune_throughput.sh): the thermostat of the one-lap CS scenario,
# five parameters, no reference, a fixed budget, so that the figure is candidate runs per second.
hevsim_tune: 1
name: bench_one_lap_cs
base: ../../scenarios/paper/eec_1lap_cs_rule_based.yaml
parameters:
  - {key: strategy.operating_point_kw, min: 15, max: 27.5}
  - {key: strategy.soc_high_pct, min: 14.2, max: 17}
  - {key: strategy.cs_threshold_pct, min: 12.5, max: 14}
  - {key: strategy.min_on_time_s, min: 10, max: 600, scale: log}
  - {key: strategy.min_off_time_s, min: 10, max: 600, scale: log}
objective: {metric: soc_corrected_fuel_wh_per_km, reduce: mean}
correction_efficiency: 0.25
constraints: ['soc.min_pct >= 12', 'soc.final_pct >= 13.99']
algorithm: {global: GN_DIRECT_L, global_evaluations: 2000, local: none}
