# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Beyond the paper: the Table 3 case (three E&EC laps, CS part) with adaptive ECMS choosing among
# the gen-set's operating points each second.
# Stand-in components: scenarios/components/*.yaml (each value not in the paper has its reason there).
hevsim: 1
name: eec_3lap_ecms_cs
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
  type: strategy.ecms
  scope: cs_only             # as the paper's strategies: CD first
  cs_threshold_pct: 14       # paper
  soc_low_pct: 12            # paper SOC window (guards)
  soc_high_pct: 17
  soc_target_pct: -1         # = SOC at CS entry (charge sustaining, like the DP's terminal constraint)
  min_on_time_s: 10          # paper
  min_off_time_s: 10         # paper
obd:
  type: obd.none
reports:
  # method: the paper's trip-level reading of eq. (17) fills the headline keys; ec.cycle_by_cycle (SAE J1711)
  # is reported beside it (docs/battery_strategy_ec.md: here it has no whole CS cycle in the trip).
  - {type: report.sae_j1711, method: paper_trip_level, charger_efficiency: 0.83, uf_curve: fuf}
