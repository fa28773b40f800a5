# Fully resolved scenario written by hevsim: every default filled in, paths absolute.
# Source: ../../../scenarios/paper/eec_1lap_cs_rule_based_obd.yaml
# Run it again with: hevsim run scenario.resolved.yaml --out DIR
hevsim: 1
name: "eec_1lap_cs_rule_based_obd"
simulation:
  time_step_s: 1
  accessory_load_kw: 0
  max_regen_current_a: 0
cycle:
  type: cycle.standard
  name: eec
vehicle:
  type: vehicle.road_load
  mass_kg: 2800
  rotating_inertia_factor: 1.0
  cd_a_m2: 0.75
  crr: 0.009
  air_density_kg_m3: 1.2
  gravity_m_s2: 9.81
motor:
  type: motor.map
  efficiency_map:
    type: map.csv
    file: "../../../data/components/motor_uqm_powerphase100_eff.csv"
    quantity: efficiency
    out_of_range: clamp
    x_scale: 1.88
    y_scale: 0.524
    mirror_negative_y: true
  torque_limits_file: "../../../data/components/motor_uqm_powerphase100_torque_limits.csv"
  speed_column: speed_rpm
  torque_column: max_peak_torque_Nm
  speed_scale: 1.88
  torque_scale: 0.524
  gear_ratio: 7.82
  gear_efficiency: 0.97
  wheel_radius_m: 0.326
  max_regen_power_kw: 0
genset:
  type: genset.map
  engine_map:
    type: map.csv
    file: "../../../data/components/engine_ci37_bsfc_g_per_kWh.csv"
    quantity: bsfc_g_per_kwh
    out_of_range: clamp
    x_scale: 1.0
    y_scale: 0.8919
    mirror_negative_y: false
  generator_map:
    type: map.csv
    file: "../../../data/components/generator_mannesmann_gc_pm63_eff.csv"
    quantity: efficiency
    out_of_range: error
    x_scale: 2.45455
    y_scale: 0.2379
    mirror_negative_y: false
  fuel_lhv_mj_per_kg: 43.0
  belt_ratio: 2.7
  belt_efficiency: 1.0
  engine_speed_rpm: 4000
  engine_max_torque_nm: 0
  full_load_file: "../../../data/components/engine_ci37_max_torque.csv"
  full_load_column: max_torque_Nm
  full_load_speed_scale: 1.0
  full_load_torque_scale: 0.8919
  max_elec_kw: 0
  point_powers_kw: [10, 15, 20, 25]
  warmup_s: 10
  warmup_fuel_kw: 5.0
  warmup_spin_kw: 0.0
battery:
  type: battery.rint
  ocv_file: "../../../data/components/battery_lfp_sony_us26650_ocv.csv"
  rint_charge_file: "../../../data/components/battery_lfp_sony_us26650_rint_charge_ohm.csv"
  rint_discharge_file: "../../../data/components/battery_lfp_sony_us26650_rint_discharge_ohm.csv"
  temperature_c: 25
  cells_series: 98
  cells_parallel: 20
  cell_capacity_ah: 3.0
  cell_nominal_v: 3.2
  capacity_kwh: 18.9
  initial_soc_pct: 13.99
  max_discharge_current_a: 400
  max_charge_current_a: 200
  cell_v_min: 2.0
  cell_v_max: 3.6
  soc_min_pct: 0
  soc_max_pct: 100
strategy:
  type: strategy.rule_based
  cs_threshold_pct: 14
  soc_high_pct: 17
  soc_low_pct: 12
  min_on_time_s: 10
  min_off_time_s: 10
  operating_point_kw: 20
obd:
  type: obd.periodic_spin
  event_energy_kwh: 0.00497
  interval_s: 10
reports:
  - type: report.sae_j1711
    charger_efficiency: 0.83
    uf_curve: fuf
