# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The first-generation Prius (input power-split; data/components/power_split_prius_example/MODEL.md)
# on the EPA urban cycle (UDDS) with adaptive ECMS. summary.json: fuel.l_per_100km, fuel.mpg_us, soc.final_pct.
hevsim: 1
name: power_split_prius_udds_ecms
extends: [../components/prius_jpn.yaml, ../components/prius_jpn_ecms.yaml]
cycle: {type: cycle.standard, name: udds}
