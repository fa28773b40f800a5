# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the paper vehicle charge sustaining, the shipped rule-based strategy (the
# paper's, 27 kW point). The cycle is the matrix's axis; SOC-corrected at one efficiency for all.
hevsim: 1
name: paper_cs_rule_based
extends: ../paper/eec_1lap_cs_rule_based.yaml
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.255}
    # not in the paper; the gen-set's electrical output per fuel over the DP runs of the matrix (0.246-0.259)
