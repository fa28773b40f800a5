# yaml-language-server: $schema=../../schemas/scenario.schema.json
# A conventional car: the parallel example's vehicle, engine and six-speed gearbox without the
# machine and battery (MODEL.md in data/components/parallel_hev_example/), shifting by its schedule,
# on the EPA udds cycle. summary.json fuel.l_per_100km and fuel.mpg_us.
hevsim: 1
name: conventional_udds
extends: [../components/example_vehicle_1800kg.yaml, ../components/example_engine_gearbox.yaml]
cycle: {type: cycle.standard, name: udds}
powertrain:
  type: powertrain.conventional
  gear_source: schedule        # not in MODEL.md (its cycle prescribes gears); the gearbox's default shift speeds
  start_stop: false
reports:
  - {type: report.fuel_economy, fuel_lhv_mj_per_kg: 42.5, fuel_density_kg_per_l: 0.745}
