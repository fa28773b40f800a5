# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Gen-set: the paper's 33 kW diesel belted 2.7:1 to a 37 kW (continuous) generator (eq. 5-6, Fig. 7).
# The Kubota and TM4 maps are not public; ADVISOR FC_CI37 (37 kW 1.47 L diesel) and GC_PM63
# (Mannesmann Sachs 63 kW PM generator) stand in, scaled (see data/components/PROVENANCE.md and
# docs/components.md).
hevsim: 1
powertrain:
  type: powertrain.series   # the paper's architecture (section 2)
  genset:
    type: genset.map
    engine_map:
      type: map.csv
      file: ../../data/components/engine_ci37_bsfc_g_per_kWh.csv
      quantity: bsfc_g_per_kwh
      x_scale: 1.0               # not in the paper; the Kubota's speed range is not given, keep the CI37's 1500-5000 rpm
      y_scale: 0.8919            # not in the paper; 33/37: torque (and so power) scaled from the CI37's 37 kW to 33 kW
      out_of_range: clamp        # not in the paper; the map has no points below 20.9 N m, low loads hold the edge BSFC
    full_load_file: ../../data/components/engine_ci37_max_torque.csv   # CI37 full-load curve (ADVISOR fc_max_trq)
    full_load_column: max_torque_Nm
    full_load_speed_scale: 1.0   # = engine_map x_scale
    full_load_torque_scale: 0.8919   # = engine_map y_scale (33/37)
    generator_map:
      type: map.csv
      file: ../../data/components/generator_mannesmann_gc_pm63_eff.csv
      quantity: efficiency
      x_scale: 2.45455            # not in the paper; 2.7 * 5000 rpm = 13500 rpm = 5500 rpm * 2.45455: covers the engine range
      y_scale: 0.2379            # not in the paper; 37 kW / (63.36 kW * 2.45455): the PM63's 63 kW rating to the paper's 37 kW
      out_of_range: error        # the scaled axes cover every gen-set point, so any miss is a bug
    fuel_lhv_mj_per_kg: 43.0     # not in the paper; ADVISOR FC_CI37's own LHV (data/components/diesel_fuel_properties.yaml)
    belt_ratio: 2.7              # paper
    belt_efficiency: 1.0         # not in the paper; the paper merges the two maps directly (Fig. 7)
    engine_speed_rpm: 4500       # not in the paper; the speed at which the stand-in reaches 27 kW electrical, what the
                                 # rule-based point needs to hold the 12 % floor on US06 Highway (docs/components.md)
    point_powers_kw: [10, 15, 20, 25, 27]   # not in the paper; its DP points above 27.5 kW exceed the stand-in
    max_elec_kw: 0               # 0 = what the maps give at engine_speed_rpm and full torque
    warmup_s: 10                 # not in the paper; matches its 10 s minimum on-time and 10 s OBD spin
    warmup_fuel_kw: 5.0          # not in the paper; ~0.5 L/h idle of a 1.5 L diesel (0.5*0.85*43/3.6 = 5.1 kW)
    warmup_spin_kw: 0.0          # not in the paper; the fired engine turns itself while warming up
