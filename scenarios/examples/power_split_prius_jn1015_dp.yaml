# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The first-generation Prius (input power-split; data/components/power_split_prius_example/MODEL.md)
# on the Japanese 10-15 mode (the published 28 km/L is on it) with the DP of MODEL.md's optimisation problem. summary.json: fuel.l_per_100km, fuel.mpg_us, soc.final_pct.
hevsim: 1
name: power_split_prius_jn1015_dp
extends: [../components/prius_jpn.yaml, ../components/prius_jpn_dp.yaml]
cycle: {type: cycle.csv, file: ../../data/cycles/jn1015_with_gears.csv}   # its gear column is not used
