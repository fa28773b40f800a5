# yaml-language-server: $schema=../../schemas/tune.schema.json
# The paper vehicle, charge sustaining from 13.99 %: the thermostat's parameters tuned on the E&EC lap,
# UDDS and HWFET, reported on US06, LA92, NYCC and SC03, which it is not tuned on, against the
# shipped rule-based strategy and the DP (docs/tuning.md). Run: hevsim tune THIS --out DIR
hevsim_tune: 1
name: series_cs_thermostat
base: series_cs.yaml
training:
  axes: {cycle.name: [eec, udds, hwfet]}
held_out:
  axes: {cycle.name: [us06, la92, nycc, sc03]}
parameters:
  - {key: strategy.operating_point_kw, min: 15, max: 27.5}     # the gen-set point (its range at 4500 rpm)
  - {key: strategy.soc_high_pct, min: 14.2, max: 17}          # the window: the DP keeps 12-17 %
  - {key: strategy.cs_threshold_pct, min: 12.5, max: 14}      # starting below the lap start 13.99 %
  - {key: strategy.min_on_time_s, min: 10, max: 600, scale: log}
  - {key: strategy.min_off_time_s, min: 10, max: 600, scale: log}
# The whole trip's fuel with the battery's net chemical energy priced at one fixed efficiency, so that
# a candidate gains nothing by ending with less charge (or by calling its first discharge "CD")
objective: {metric: soc_corrected_fuel_wh_per_km, reduce: mean}
correction_efficiency: 0.25                        # fuel to stored energy, the paper vehicle's gen-set+battery path
constraints:
  - soc.min_pct >= 12                              # the paper's floor, as the DP's window
  - soc.max_pct <= 17.1                            # the DP's 17 % top, plus one 1 s step of charging past the stop
  - soc.final_pct >= 13.99                         # charge sustaining: end at or above the start, as the DP
  - energy.trace_miss_kwh <= baseline + 0.001      # follow the trace no worse than the shipped strategy
baseline:                                          # what the tuned rules are compared with: the shipped strategy
  strategy: {type: strategy.rule_based, cs_threshold_pct: 14, soc_low_pct: 12, soc_high_pct: 17, min_on_time_s: 10,
             min_off_time_s: 10, operating_point_kw: 27}
reference:                                         # the DP under the same window and terminal SOC, 1 s decisions
  strategy: {type: strategy.dp, scope: whole_trip, soc_min_pct: 12, soc_max_pct: 17, soc_resolution_pct: 0.0025,
             decision_period_s: 1, control_unit: power_kw, terminal: at_least, terminal_soc_pct: -1,
             controls: [0, 10, 12, 14, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 27.5]}
algorithm: {global: GN_DIRECT_L, global_evaluations: 3000, local: auto, local_evaluations: 600, seed: 1}
