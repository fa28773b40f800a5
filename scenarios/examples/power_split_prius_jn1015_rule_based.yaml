# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The first-generation Prius (input power-split; data/components/power_split_prius_example/MODEL.md)
# on the Japanese 10-15 mode (the published 28 km/L is on it) with ADVISOR's rule-based control (strategy.power_split_rules). summary.json: fuel.l_per_100km, fuel.mpg_us, soc.final_pct.
hevsim: 1
name: power_split_prius_jn1015_rule_based
extends: [../components/prius_jpn.yaml, ../components/prius_jpn_rule_based.yaml]
cycle: {type: cycle.csv, file: ../../data/cycles/jn1015_with_gears.csv}   # its gear column is not used
