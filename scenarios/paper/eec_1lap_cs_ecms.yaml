# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Table 4 counterpart (beyond the paper): one E&EC lap, CS only, the gen-set commanded by adaptive ECMS. Stand-in components: scenarios/components/*.yaml.
hevsim: 1
name: eec_1lap_cs_ecms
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
  type: strategy.ecms
  scope: whole_trip          # the whole lap is CS
  soc_low_pct: 12            # paper SOC window (guards)
  soc_high_pct: 17
  soc_target_pct: -1         # = the start SOC (charge sustaining)
  min_on_time_s: 10          # paper
  min_off_time_s: 10         # paper
obd:
  type: obd.none
reports:
  # method: the paper's trip-level reading of eq. (17) fills the headline keys (here CS only: UF = 0);
  # ec.cycle_by_cycle (SAE J1711) is reported beside it, the lap as one CS test cycle (cycles_from:
  # whole_trip; cycle.standard eec is split into its four segments).
  - {type: report.sae_j1711, method: paper_trip_level, cycles_from: whole_trip, charger_efficiency: 0.83, uf_curve: fuf}
