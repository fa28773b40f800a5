# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The first-generation (Japanese 1997-2000) Toyota Prius of NREL's ADVISOR, an input power-split
# hybrid: data/components/power_split_prius_example/MODEL.md gives every figure below (and the
# PROVENANCE.md beside it their source); nothing here is this project's choice unless it says so.
# The scenarios add a cycle and a strategy: scenarios/examples/power_split_prius_*.yaml.
hevsim: 1
simulation:
  time_step_s: 1.0             # MODEL.md: 1 s intervals
  accessory_load_kw: 0.7       # MODEL.md: ADVISOR ACC_PRIUS_JPN, 0.7 kW on the HV bus
vehicle:
  type: vehicle.road_load
  mass_kg: 1368                # MODEL.md: ADVISOR's saved vehicle
  cd_a_m2: 0.5238              # MODEL.md: drag coefficient 0.30 x frontal area 1.746 m^2
  crr: 0.009                   # MODEL.md
  air_density_kg_m3: 1.2       # MODEL.md
  gravity_m_s2: 9.81           # MODEL.md
  rotating_inertia_factor: 1.0 # MODEL.md: no rotating-mass factor
powertrain:
  type: powertrain.power_split
  ring_teeth: 78               # MODEL.md
  sun_teeth: 30                # MODEL.md
  final_drive_ratio: 3.93      # MODEL.md
  wheel_radius_m: 0.287        # MODEL.md
  axle_loss_torque_nm: 7.072   # MODEL.md: 1.6 + 8.0 * 1368 / 2000 N m
  friction_brake_speeds_mph: [0, 10, 60]   # MODEL.md: ADVISOR wh_fa_fric_brake_frac
  friction_brake_shares: [0.8, 0.4, 0.1]
  engine:
    type: engine.fuel_map
    fuel_map_file: ../../data/components/power_split_prius_example/engine_fuel_g_per_s.csv
    torque_limits_file: ../../data/components/power_split_prius_example/engine_torque_limits.csv
    min_speed_rad_s: 125.66370614359172   # MODEL.md: 1200 rpm
    max_speed_rad_s: 418.87902047863906   # MODEL.md: 4000 rpm
    fuel_lhv_mj_per_kg: 42.6   # MODEL.md
    below_first_torque: linear # MODEL.md: linear toward 0 N m below 8.5 N m
    inertia_kg_m2: 0           # MODEL.md: quasi-static
  mg1:
    type: machine.map
    efficiency_map:
      type: map.csv
      file: ../../data/components/power_split_prius_example/mg1_efficiency.csv
      quantity: efficiency
    map_torque: signed         # MODEL.md: bilinear in signed speed and torque
    torque_limits_file: ../../data/components/power_split_prius_example/mg1_torque_limits.csv
    inertia_kg_m2: 0           # MODEL.md: quasi-static
  mg2:
    type: machine.map
    efficiency_map:
      type: map.csv
      file: ../../data/components/power_split_prius_example/mg2_efficiency.csv
      quantity: efficiency
    map_torque: signed         # MODEL.md
    torque_limits_file: ../../data/components/power_split_prius_example/mg2_torque_limits.csv
    generating_torque_column: max_generating_torque_nm   # MODEL.md: motoring and generating limits
    inertia_kg_m2: 0           # MODEL.md: quasi-static
  operating_line:
    file: ../../data/components/power_split_prius_example/engine_operating_line.csv   # ADVISOR cs_fc_*_opt
battery:
  type: battery.table
  file: ../../data/components/power_split_prius_example/battery_module.csv
  modules_series: 40           # MODEL.md: 40 ESS_NIMH6 modules in series
  capacity_ah: 6               # MODEL.md
  initial_soc_pct: 60          # MODEL.md: start at 0.60
  coulombic_efficiency_charge: 0.905   # MODEL.md: ADVISOR's coulombic efficiency on charge
  coulombic_efficiency_discharge: 1.0  # MODEL.md: none on discharge
  min_voltage_v: 240           # MODEL.md: 40 x 6 V
  max_voltage_v: 360           # MODEL.md: 40 x 9 V
  max_discharge_current_a: 10000   # not in MODEL.md: no current limit of its own (the voltage limits bind)
  max_charge_current_a: 10000      # not in MODEL.md: as above
reports:
  - {type: report.fuel_economy, fuel_lhv_mj_per_kg: 42.6, fuel_density_kg_per_l: 0.749}   # MODEL.md: 42.6 MJ/kg, 749 g/L
