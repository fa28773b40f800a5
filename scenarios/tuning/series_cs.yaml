# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The tuning studies' series base (docs/tuning.md): the paper vehicle driven charge sustaining from
# 13.99 % (one E&EC lap; the studies swap the cycle), the shipped rule-based strategy, and the SOC
# correction at one fixed efficiency for every run, so that stored energy is priced alike whatever
# the strategy (the report's default, each run's own gen-set average, would credit a run's extra
# charge at that run's own efficiency).
hevsim: 1
name: series_cs
extends: ../paper/eec_1lap_cs_rule_based.yaml
reports:
  # soc_correction_efficiency: not in the paper; the stand-in gen-set's fuel-to-electricity
  # efficiency at its 20-27 kW points is 0.25-0.26 (docs/components.md), 0.25 for every run.
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, charger_efficiency: 0.83, uf_curve: fuf,
     soc_correction_efficiency: 0.25}
