# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Adaptive ECMS over the parallel example's torque split (the same SOC window and target as the
# DP: parallel_hev_jn1015_dp.yaml), decided every second from the powertrain's 21 split levels.
hevsim: 1
name: parallel_hev_jn1015_ecms
extends: parallel_hev_jn1015.yaml
strategy:
  type: strategy.ecms
  scope: whole_trip
  soc_target_pct: 54.5         # not in MODEL.md; the regeneration of the cycle's last stop lifts the SOC by about 1.4 %,
                               # so steering to 54.5 % ends inside the DP's terminal window 55 .. 56 % (MODEL.md)
  s0: 1.5                      # not in MODEL.md; s0 = 0 (the cheapest engine charging, 2.7) overcharges on this
                               # cycle; 1.5 ends in the window at the least fuel of the values tried (docs/architectures.md)
  soc_low_pct: 40              # MODEL.md's SOC window
  soc_high_pct: 70
  decision_period_s: 1
  min_on_time_s: 0             # MODEL.md has no engine timing rule
  min_off_time_s: 0
  kp_per_pct: 0.5              # not in MODEL.md; the same feedback as the series scenarios
  ki_per_pct_s: 0.0005
