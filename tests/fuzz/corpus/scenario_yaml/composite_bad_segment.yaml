# error: cycle.segments[1].name: unknown value 'hwy'
hevsim: 1
cycle:
  type: cycle.composite
  segments:
    - {type: cycle.standard, name: udds}
    - {type: cycle.standard, name: hwy}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
