# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the paper vehicle charge sustaining, the DP with the whole trip known: the
# optimum over the SDP's own controls (the gen-set's candidates, decided every second, its warm-up
# modelled), back to the start SOC or above.
hevsim: 1
name: paper_cs_dp
extends: ../paper/eec_1lap_cs_dp.yaml
strategy:
  decision_period_s: 1       # as the SDP decides (the paper's DP: 10 s)
  control_unit: native
  controls: []               # the gen-set's candidates: off, 10, 15, 20, 25, 27 kW (the SDP's)
  controls_reading: ""
  top_rule: false
  soc_resolution_pct: 0.01   # 501 points on the paper's 12-17 % window
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.255}
