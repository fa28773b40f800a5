# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Paper Table 4 "w/o OBD" / Fig. 10: one E&EC lap driven charge sustaining only, the gen-set
# scheduled by DP (eq. 9-16). Stand-in components: scenarios/components/*.yaml.
hevsim: 1
name: eec_1lap_cs_dp
extends:
  - ../components/vehicle_malibu_test_mass.yaml
  - ../components/motor_uqm100_scaled.yaml
  - ../components/genset_ci37_pm63.yaml
  - ../components/battery_lfp_18p9kwh.yaml
cycle:
  type: cycle.standard
  name: eec                  # one lap; approximation of the unpublished E&EC trace (docs/cycles.md)
battery:
  initial_soc_pct: 14        # not in the paper; "CS mode only": start at the CS threshold
strategy:
  type: strategy.dp
  scope: whole_trip          # the whole lap is CS
  soc_min_pct: 12            # paper SOC window
  soc_max_pct: 17
  soc_resolution_pct: 0.0025 # not in the paper; within 0.05 % of the converged optimum (docs/dp.md)
  decision_period_s: 10      # paper
  control_unit: dsoc_pct     # paper eq. 14-16
  controls: [0, 0.294, 0.345, 0.396, 0.447, 0.498, 0.549]
  controls_reading: "0 + 0.294:0.051:0.567 (six values) = seven options; points above the stand-in gen-set's 26.5 kW are dropped"
  top_rule: true             # paper eq. 14
  terminal: at_least         # charge sustaining: end at or above the start SOC
  terminal_soc_pct: -1
obd:
  type: obd.none
reports:
  # method: the paper's trip-level reading of eq. (17) fills the headline keys (here CS only: UF = 0);
  # ec.cycle_by_cycle (SAE J1711) is reported beside it, the lap as one CS test cycle (cycles_from:
  # whole_trip; cycle.standard eec is split into its four segments).
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, charger_efficiency: 0.83, uf_curve: fuf}
