# error: YAML merge keys ('<<') are not supported
hevsim: 1
base: &b {type: cycle.standard, name: udds}
cycle:
  <<: *b
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
