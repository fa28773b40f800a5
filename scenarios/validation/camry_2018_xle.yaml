# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The 2018 Toyota Camry XLE 2.5 L from public data only (data/components/toyota_camry_2018/MODEL.md
# gives each figure's source): EPA road load and test weight, FASTSim's database row for the Camry
# (149 kW, 0.7 kW accessories, gearbox 0.92), Toyota's 40 % peak efficiency on FASTSim's Atkinson
# curve. Its cycle is the roll speed of the UDDS test 61811012 (data/measured/); the measured fuel
# rides along as a channel. The study: docs/validation.md.
#   hevsim run scenarios/validation/camry_2018_xle.yaml --out out/camry_udds
hevsim: 1
name: camry_2018_xle
simulation:
  time_step_s: 1
  accessory_load_kw: 0.7          # FASTSim's row: aux_kw 0.7 (on the engine: alternator_efficiency 1)
cycle:
  type: cycle.csv
  file: ../../data/measured/anl_d3_2018_camry_xle_61811012.csv
  time_column: "Time[s]"
  speed_column: "Dyno_Spd[mph]"
  speed_unit: mph
  channels: ["Eng_FuelFlow_Direct_DI[ccps]"]   # measured fuel flow, cm^3/s (plotted beside the model's)
vehicle:
  type: vehicle.road_load
  mass_kg: 1700.97                # EPA equivalent test weight 3750 lb
  rotating_inertia_factor: 1.0085 # the two driven wheels on the rolls (FASTSim wheel inertia 0.815 kg m^2 each)
  coefficients: {units: epa_lbf_mph, a_lbf: 32.527, b_lbf_per_mph: 0.22484, c_lbf_per_mph2: 0.017128}
powertrain:
  type: powertrain.conventional
  gear_ratios: [14.7, 8.4812, 5.46, 4.0796, 3.4188, 2.8, 2.2652, 1.8844]  # UA80E x axle 2.80
  gear_efficiency: 0.92           # FASTSim's row: trans_eff
  wheel_radius_m: 0.336           # FASTSim's row
  gear_source: schedule
  upshift_shaft_speed_rad_s: 157.08    # assumption: next gear above 1500 rpm
  downshift_shaft_speed_rad_s: 115.19  # assumption: below 1100 rpm
  alternator_efficiency: 1.0      # FASTSim's row: alt_eff 1 (its aux_kw is the engine's load)
  converter_lockup_speed_mps: 10  # assumption: the converter slips below 22 mph
  converter_slip: 0.05            # assumption
  kickdown: true                  # an automatic shifts down when the driver asks for more torque
  start_stop: false               # the tests idle at every stop
  engine:
    type: engine.curves
    file: ../../data/components/toyota_camry_2018/engine_a25a_curves.csv
    speed_column: speed_rpm
    speed_unit: rpm
    fuel_model: power_fraction
    power_fraction:
      file: ../../data/components/fastsim_default_atkinson_eff_vs_power_fraction.csv
      peak_efficiency: 0.40       # Toyota: 40 % thermal efficiency (Dynamic Force 2.5 L)
      rated_power_kw: 149         # FASTSim's row: fc_max_kw
    idle_speed_rad_s: 73.3        # assumption: 700 rpm
    max_speed_rad_s: 691.15       # 6600 rpm, the rated speed
    inertia_kg_m2: 0.14           # assumption (a 2.5 L four's crank, flywheel and converter impeller)
    idle_fuel_kw: 2.98            # FASTSim's row: idle_fc_kw
    fuel_lhv_mj_per_kg: 42.67     # PROVENANCE.md: 18,344 BTU/lbm
reports:
  - {type: report.fuel_economy, fuel_lhv_mj_per_kg: 42.67, fuel_density_kg_per_l: 0.743}
