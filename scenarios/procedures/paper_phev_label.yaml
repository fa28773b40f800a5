# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Window-sticker values of the paper's series PHEV (rule-based strategy): city (UDDS) and highway
# (HWFET) by the SAE J1711 CD and CS tests, EPA's derived five-cycle adjustment, the UF-weighted
# values (SAE J2841 multi-day individual UF) and the all-electric range.
hevsim: 1
name: paper_phev_label
extends: ../paper/eec_1lap_cs_rule_based.yaml
battery:
  initial_soc_pct: 100       # the CD test starts fully charged
fuel:
  density_kg_per_l: 0.832    # not in the paper; diesel (EN 590: 0.820-0.845 kg/L at 15 degC); the heating value is the engine's (43.0 MJ/kg)
procedure: epa_label
reports: []
