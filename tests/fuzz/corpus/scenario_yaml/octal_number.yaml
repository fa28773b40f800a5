# error: vehicle.mass_kg: expected a number in kg (got 0280)
hevsim: 1
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 0280, cd_a_m2: 0.75, crr: 0.009}
