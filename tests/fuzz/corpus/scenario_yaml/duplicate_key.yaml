# error: duplicate key 'crr'
hevsim: 1
cycle: {type: cycle.standard, name: udds}
vehicle:
  type: vehicle.road_load
  mass_kg: 2800
  cd_a_m2: 0.75
  crr: 0.009
  crr: 0.010
