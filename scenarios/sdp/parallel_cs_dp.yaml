# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the parallel example (shift schedule), the DP with the whole trip known
# over the SDP's controls (the powertrain's 21 split levels, every second), back to 55 % or above.
hevsim: 1
name: parallel_cs_dp
extends: parallel_schedule.yaml
strategy:
  type: strategy.dp
  scope: whole_trip
  soc_min_pct: 40              # MODEL.md
  soc_max_pct: 70              # MODEL.md
  soc_resolution_pct: 0.075    # 401 points, as parallel_hev_jn1015_dp.yaml
  decision_period_s: 1
  control_unit: native
  terminal: at_least
  terminal_soc_pct: 55         # the start SOC
  model_start: false           # the example has no engine start cost
  battery_limits: penalty      # US06 asks more than the battery's limits allow at some steps
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.27}
