# error: alias_recursive_top.yaml:4:6: error: lol
# error: nested more than 64 levels deep
hevsim: 1
lol: &a [*a]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
