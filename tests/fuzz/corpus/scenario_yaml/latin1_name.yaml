# error: latin1_name.yaml:3:10: error: not valid UTF-8 (byte \xe9); YAML files are UTF-8 text
hevsim: 1
name: café
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
