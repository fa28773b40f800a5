# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Window-sticker values of the first-generation Prius (a charge-sustaining hybrid: no charger, so no
# CD test): each cycle's test counts only charge balanced (|NEC| within 1 % of its fuel energy).
hevsim: 1
name: prius_label
extends: ../examples/power_split_prius_udds_rule_based.yaml
fuel:
  density_kg_per_l: 0.749    # MODEL.md: 749 g/L (the heating value is the engine's, 42.6 MJ/kg)
procedure: epa_label
reports: []
