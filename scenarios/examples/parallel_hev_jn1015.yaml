# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The DP literature's standard parallel-hybrid example (data/components/parallel_hev_example/MODEL.md:
# the example vehicle of DPM, Sundstrom and Guzzella 2009) on the Japanese 10-15 mode with its
# prescribed gears. Every figure below is MODEL.md's; none is this project's choice. No strategy:
# the powertrain's default control (torque split 0: engine only, the motor idle). The strategies:
# parallel_hev_jn1015_{dp,rule_based,ecms}.yaml.
hevsim: 1
name: parallel_hev_jn1015
extends: [../components/example_vehicle_1800kg.yaml, ../components/example_engine_gearbox.yaml]
simulation:
  time_step_s: 1.0
cycle:
  type: cycle.csv
  file: ../../data/cycles/jn1015_with_gears.csv
  gear_column: gear            # MODEL.md: use the speed and the gear of each sample
powertrain:
  type: powertrain.parallel
  gear_source: cycle           # MODEL.md: the gear of each sample
  machine:
    type: machine.map
    efficiency_map:
      type: map.csv
      file: ../../data/components/parallel_hev_example/motor_efficiency.csv
      quantity: efficiency
      out_of_range: error      # MODEL.md: outside the map the point is infeasible (machine.map checks first)
    torque_limits_file: ../../data/components/parallel_hev_example/motor_max_torque.csv
    inertia_kg_m2: 0.03        # MODEL.md
battery:
  type: battery.table
  file: ../../data/components/parallel_hev_example/battery.csv
  capacity_ah: 6               # MODEL.md
  initial_soc_pct: 55          # MODEL.md: start at 0.55
  coulombic_efficiency_charge: 0.9   # MODEL.md
  max_discharge_current_a: 100       # MODEL.md
  max_charge_current_a: 125          # MODEL.md
fuel:
  density_kg_per_l: 0.745      # not in MODEL.md; gasoline (E0) at 15 degC, 0.72-0.77 kg/L (EN 228); the heating value is the engine's (42.5 MJ/kg)
reports:
  - {type: report.fuel_economy}
