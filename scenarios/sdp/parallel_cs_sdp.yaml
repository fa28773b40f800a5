# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the parallel example (shift schedule), the SDP policy trained on UDDS,
# HWFET and the 10-15 mode (parallel_cs.sdp.yaml). Train it first (bench/sdp_eval.sh does):
#   build/bin/hevsim sdp train scenarios/sdp/parallel_cs.sdp.yaml --out out/sdp/parallel_cs.policy
hevsim: 1
name: parallel_cs_sdp
extends: parallel_schedule.yaml
strategy:
  type: strategy.sdp
  policy: ../../out/sdp/parallel_cs.policy
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.27}
