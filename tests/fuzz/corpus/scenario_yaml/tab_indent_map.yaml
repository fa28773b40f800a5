# error: tab_indent_map.yaml:5:1: error: tab character in indentation (YAML indents with spaces only)
hevsim: 1
cycle:
  type: cycle.standard
	name: udds
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
