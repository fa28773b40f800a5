# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Paper Fig. 9 / Table 3 "Optimization-Based": the CS part of three E&EC laps scheduled by DP (eq. 9-16).
# the 12-17 % SOC window with one gen-set operating point (paper section 2.4 and 3.2).
# Stand-in components: scenarios/components/*.yaml (each value not in the paper has its reason there).
hevsim: 1
name: eec_3lap_dp_cs
extends:
  - ../components/vehicle_malibu_test_mass.yaml
  - ../components/motor_uqm100_scaled.yaml
  - ../components/genset_ci37_pm63.yaml
  - ../components/battery_lfp_18p9kwh.yaml
simulation:
  time_step_s: 1.0
  accessory_load_kw: 0.0     # not in the paper; no accessory data, so none is assumed
cycle:
  type: cycle.composite
  laps: 3                    # paper: three E&EC laps
  segments:
    - {type: cycle.standard, name: eec}   # approximation of the unpublished E&EC trace (docs/cycles.md)
battery:
  initial_soc_pct: 100       # not in the paper; a full charge before the test (see README on the CD distance)
strategy:
  type: strategy.dp
  scope: cs_only             # paper: only the CS part is optimised; CD is the same as rule-based
  cs_threshold_pct: 14       # paper
  soc_min_pct: 12            # paper SOC window
  soc_max_pct: 17
  soc_resolution_pct: 0.0025 # not in the paper; within 0.05 % of the converged optimum (docs/dp.md)
  decision_period_s: 10      # paper
  control_unit: dsoc_pct     # paper eq. 14-16
  controls: [0, 0.294, 0.345, 0.396, 0.447, 0.498, 0.549]
  controls_reading: "0 + 0.294:0.051:0.567 (six values) = seven options; points above the stand-in gen-set's 26.5 kW are dropped"
  top_rule: true             # paper eq. 14
  terminal: at_least         # paper: DP ends at the CS entry SOC
  terminal_soc_pct: -1       # = the CS entry SOC (terminal_reference: cs_entry), the reference every strategy is judged from
  terminal_reference: cs_entry
obd:
  type: obd.none
reports:
  # method: the paper's trip-level reading of eq. (17) fills the headline keys; ec.cycle_by_cycle (SAE J1711)
  # is reported beside it (docs/battery_strategy_ec.md: here it has no whole CS cycle in the trip).
  - {type: report.sae_j1711, method: paper_trip_level, charger_efficiency: 0.83, uf_curve: fuf}
