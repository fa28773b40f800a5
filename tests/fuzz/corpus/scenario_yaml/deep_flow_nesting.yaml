# error: deep_flow_nesting.yaml:6:78: error: description[0][0]
# error: nested more than 64 levels deep
hevsim: 1
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
description: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
