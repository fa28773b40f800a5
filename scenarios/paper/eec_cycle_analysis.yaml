# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Table 2 of the reference study: energy and power at the wheels on one E&EC lap, test mass 2800 kg.
# The E&EC trace is unpublished; cycle.standard `eec` is the composite 505 + HWFET + US06 City +
# US06 Highway (35.17 km, where the paper states 22.55 km), so distance-based numbers differ.
hevsim: 1
name: eec_cycle_analysis
extends: ../components/vehicle_malibu_test_mass.yaml
cycle:
  type: cycle.standard
  name: eec
simulation:
  time_step_s: 1.0
