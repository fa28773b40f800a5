# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Drive-cycle analysis of the standard cycle 'la92' with the reference vehicle at test mass.
hevsim: 1
name: cycle_la92
extends: ../components/vehicle_malibu_test_mass.yaml
cycle:
  type: cycle.standard
  name: "la92"
