# yaml-language-server: $schema=../../schemas/scenario.schema.json
# A rule-based torque split on the parallel example: electric at low power and speed, the engine
# above with an SOC-sustaining offset (strategy.parallel_rules). Same vehicle and cycle as the DP.
hevsim: 1
name: parallel_hev_jn1015_rule_based
extends: parallel_hev_jn1015.yaml
strategy:
  type: strategy.parallel_rules
  ev_max_power_kw: 10          # not in MODEL.md; the least fuel of 3, 6, 10 kW tried (docs/architectures.md)
  ev_max_speed_mps: 12.5       # not in MODEL.md; the strategy's default (about 45 km/h)
  ev_min_soc_pct: 50           # not in MODEL.md; the strategy's default, 10 % above the DP's floor
  soc_target_pct: 53           # not in MODEL.md; the last stop's regeneration lifts the SOC by about 1.4 %, so the
                               # run ends near the DP's terminal window 55 .. 56 %
  gain_per_pct: 0.05           # not in MODEL.md; the strategy's default
