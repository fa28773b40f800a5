# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the paper vehicle charge sustaining, adaptive ECMS (scenarios/paper's).
hevsim: 1
name: paper_cs_ecms
extends: ../paper/eec_1lap_cs_ecms.yaml
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.255}
