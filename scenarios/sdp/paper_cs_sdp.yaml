# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the paper vehicle charge sustaining, the SDP policy trained on UDDS, HWFET
# and the 10-15 mode (paper_cs.sdp.yaml). Train it first (bench/sdp_eval.sh does):
#   build/bin/hevsim sdp train scenarios/sdp/paper_cs.sdp.yaml --out out/sdp/paper_cs.policy
hevsim: 1
name: paper_cs_sdp
extends: ../paper/eec_1lap_cs_ecms.yaml
strategy:
  type: strategy.sdp
  policy: ../../out/sdp/paper_cs.policy
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.255}
