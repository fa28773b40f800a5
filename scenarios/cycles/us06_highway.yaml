# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Drive-cycle analysis of the standard cycle 'us06_highway' with the reference vehicle at test mass.
hevsim: 1
name: cycle_us06_highway
extends: ../components/vehicle_malibu_test_mass.yaml
cycle:
  type: cycle.standard
  name: "us06_highway"
