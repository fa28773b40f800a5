# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The optimisation problem that goes with the parallel example (MODEL.md): DP over the torque split,
# SOC grid 0.40 .. 0.70, start 0.55, end inside [0.55, 0.56], minimum fuel, 1 s stages.
# The grid convergence (SOC points x split levels): docs/architectures.md.
hevsim: 1
name: parallel_hev_jn1015_dp
extends: parallel_hev_jn1015.yaml
strategy:
  type: strategy.dp
  scope: whole_trip            # MODEL.md: the whole cycle is optimised
  soc_min_pct: 40              # MODEL.md
  soc_max_pct: 70              # MODEL.md
  soc_resolution_pct: 0.075    # 401 SOC points; docs/architectures.md shows the grid convergence
  decision_period_s: 1         # MODEL.md: 1 s stages
  control_unit: native
  control_levels: 81           # MODEL.md: u evenly spaced from -1 to 1 (21, 41 or 81 levels)
  terminal: equal
  terminal_soc_pct: 55.5       # MODEL.md: end inside [0.55, 0.56] = 55.5 +- 0.5 %
  terminal_tolerance_pct: 0.5
  model_start: false           # the example has no engine start cost
  battery_limits: infeasible   # MODEL.md: V^2 < 4RP, I > 100 A or -I > 125 A is infeasible
