# yaml-language-server: $schema=../../schemas/scenario.schema.json
# MODEL.md's optimisation problem for the first-generation Prius (prius_jpn.yaml): minimum fuel,
# charge sustaining from 60 % SOC, end in [60, 61] %, window 45-75 %, 1 s stages; the controls
# are the powertrain's joint points: engine off, or on at 12 speeds (1200-3950 rpm) x 20 torques
# (5-100 N m). The grid convergence (SOC points x speeds x torques): docs/architectures.md.
hevsim: 1
strategy:
  type: strategy.dp
  scope: whole_trip            # MODEL.md: the whole cycle is optimised
  soc_min_pct: 45              # MODEL.md: window 0.45-0.75
  soc_max_pct: 75
  soc_resolution_pct: 0.075    # 401 SOC points (docs/architectures.md: the grid convergence)
  decision_period_s: 1         # MODEL.md: 1 s stages
  terminal: equal              # MODEL.md: end in [0.60, 0.61]
  terminal_soc_pct: 60.5
  terminal_tolerance_pct: 0.5
  model_start: false           # MODEL.md models no engine start
  battery_limits: infeasible   # MODEL.md: the battery's voltage limits bound every point
