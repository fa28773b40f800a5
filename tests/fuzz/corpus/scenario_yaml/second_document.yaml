# error: second_document.yaml:5:1: error: a second YAML document begins here; hevsim reads one document per file
hevsim: 1
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
---
hevsim: 1
name: silently ignored before
