# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the parallel example (shift schedule), adaptive ECMS as in
# scenarios/examples/parallel_hev_jn1015_ecms.yaml, steering back to the start SOC.
hevsim: 1
name: parallel_cs_ecms
extends: parallel_schedule.yaml
strategy:
  type: strategy.ecms
  scope: whole_trip
  soc_target_pct: -1           # the start SOC (charge sustaining)
  s0: 1.5                      # as parallel_hev_jn1015_ecms.yaml
  soc_low_pct: 40              # MODEL.md's SOC window
  soc_high_pct: 70
  decision_period_s: 1
  min_on_time_s: 0
  min_off_time_s: 0
  kp_per_pct: 0.5
  ki_per_pct_s: 0.0005
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.27}
