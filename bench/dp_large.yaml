# yaml-language-server: $schema=../schemas/scenario.schema.json
# bench_dp's large problem (and bench/dp_numpy.py's): three E&EC laps as one DP over the whole trip,
# 1 s stages, 10,001 SOC points on 12-100 %, eight gen-set powers: 5607 x 10001 x 8 = 4.49e8
# evaluations. Not a study: a size that makes the solver's speed measurable.
# The plant's gen-set starts without warm-up (powertrain.genset.warmup_s: 0), so the plan (one mode, no start
# memory) and the simulation are the same problem. Why: with the stand-in's 10 s warm-up the 1 s
# plan starts the gen-set 284 times and the simulation spends 1123 s warming up (no output, 5 kW
# of fuel), so it predicted 19.95 kWh against 23.72 kWh simulated (+18.9 %; docs/dp.md).
hevsim: 1
name: dp_large
extends:
  - ../scenarios/paper/eec_3lap_dp_cs.yaml
powertrain:
  genset:
    warmup_s: 0
strategy:
  scope: whole_trip
  soc_min_pct: 12
  soc_max_pct: 100
  soc_resolution_pct: 0.0088   # (100 - 12) / 10000: 10,001 points
  decision_period_s: 1
  control_unit: power_kw
  controls: [0, 5, 10, 13, 16, 20, 23, 25]
  top_rule: false
  model_start: false           # one mode; the plant above has no warm-up to plan for
  terminal_soc_pct: 14
