# error: 3 errors; nothing was run
# error: vehicle.mass_kg: must be > 0 (got -1)
hevsim: 1
cycle: {type: cycle.standard, name: uds}
vehicle: {type: vehicle.road_load, mass_kg: -1, cd_a_m2: 0.75, crr: 0.009, colour: red}
