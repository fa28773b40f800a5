# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: the parallel example (shift schedule) charge sustaining from 55 %, the
# rule-based torque split of scenarios/examples/parallel_hev_jn1015_rule_based.yaml.
hevsim: 1
name: parallel_cs_rule_based
extends: parallel_schedule.yaml
strategy:
  type: strategy.parallel_rules
  ev_max_power_kw: 10          # as parallel_hev_jn1015_rule_based.yaml
  soc_target_pct: 53           # as parallel_hev_jn1015_rule_based.yaml
reports:
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, soc_correction_efficiency: 0.27}
    # not in MODEL.md; about the example engine's efficiency while charging (0.30) times the machine's (0.9)
