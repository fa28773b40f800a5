# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Drive-cycle analysis of the standard cycle 'sc03' with the reference vehicle at test mass.
hevsim: 1
name: cycle_sc03
extends: ../components/vehicle_malibu_test_mass.yaml
cycle:
  type: cycle.standard
  name: "sc03"
