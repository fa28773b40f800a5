# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Adaptive ECMS over the first-generation Prius's joint points (prius_jpn.yaml: engine off, or on
# at 12 speeds x 20 torques), decided every second, in MODEL.md's SOC window.
hevsim: 1
strategy:
  type: strategy.ecms
  scope: whole_trip
  soc_target_pct: 59.5         # not in MODEL.md; the last stop's regeneration lifts the SOC by about 1-2 %, so
                               # steering to 59.5 % ends near the DP's terminal window 60 .. 61 %
  s0: 1.8                      # not in MODEL.md; the automatic s0 (2.3-2.6) ends JN1015 at 61.1 %; 1.8 ends
                               # the three cycles within 59-61 % at about the least fuel of 1.4-2.2 tried
  soc_low_pct: 45              # MODEL.md's SOC window
  soc_high_pct: 75
  decision_period_s: 1
  min_on_time_s: 0             # MODEL.md models no engine start; PTC_PRIUS_JPN's 3 s off time is the rule-based
  min_off_time_s: 0            # strategy's (held off, the ECMS missed the trace on UDDS)
  kp_per_pct: 0.5              # not in MODEL.md; the same feedback as the series scenarios
  ki_per_pct_s: 0.0005
