# yaml-language-server: $schema=../../schemas/tune.schema.json
# The parallel example (MODEL.md): strategy.parallel_rules tuned on JN1015 with its prescribed gears
# against the DP of parallel_hev_jn1015_dp.yaml, reported on UDDS and HWFET (shifting on the
# gearbox's schedule), which it is not tuned on (docs/tuning.md). Run: hevsim tune THIS --out DIR
hevsim_tune: 1
name: parallel_jn1015_rules
base: ../examples/parallel_hev_jn1015_rule_based.yaml
held_out:
  cases:
    - {id: udds, cycle: {type: cycle.standard, name: udds}, powertrain.gear_source: schedule}
    - {id: hwfet, cycle: {type: cycle.standard, name: hwfet}, powertrain.gear_source: schedule}
parameters:
  - {key: strategy.ev_max_power_kw, min: 0, max: 20}
  - {key: strategy.ev_max_speed_mps, min: 0, max: 25}
  - {key: strategy.ev_min_soc_pct, min: 45, max: 60}
  - {key: strategy.soc_target_pct, min: 50, max: 60}
  - {key: strategy.gain_per_pct, min: 0.005, max: 1, scale: log}
  - {key: strategy.min_split, min: -1, max: 0}
  - {key: strategy.max_split, min: 0, max: 0.9}
# Fuel with the battery's net chemical energy priced at one efficiency: on the training cycle the
# constraints hold the final SOC in the DP's window, so this is the DP's own cost (fuel) to within
# the window's width; on the held-out cycles, whose final SOC the rules do not hold, it keeps the
# comparison fair. Fuel and final SOC are reported beside it.
objective: {metric: soc_corrected_fuel_kwh, reduce: mean}
correction_efficiency: 0.34                        # engine.csv's 0.42 peak x machine ~0.9 x coulombic 0.9 (MODEL.md)
report: [energy.fuel_kwh, soc.final_pct]
constraints:
  - soc.final_pct >= 55                            # the DP's terminal window 55 .. 56 % (MODEL.md)
  - soc.final_pct <= 56
  - soc.min_pct >= 40                              # the DP's SOC window (MODEL.md)
  - soc.max_pct <= 70
  - energy.trace_miss_kwh <= baseline + 0.001      # follow the trace no worse than the hand-tuned rules
reference:                                         # the DP of parallel_hev_jn1015_dp.yaml
  strategy: {type: strategy.dp, scope: whole_trip, soc_min_pct: 40, soc_max_pct: 70, soc_resolution_pct: 0.075,
             decision_period_s: 1, control_unit: native, control_levels: 81, terminal: equal,
             terminal_soc_pct: 55.5, terminal_tolerance_pct: 0.5, model_start: false, battery_limits: infeasible}
algorithm: {global: GN_DIRECT_L, global_evaluations: 3000, local: auto, local_evaluations: 600, seed: 1}
