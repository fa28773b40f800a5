# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Traction motor: the paper's 100 kW peak PM motor behind a 7.82:1 single-speed gear (eq. 4).
# The Magna motor's map is not public; the UQM PowerPhase 100 (ADVISOR MC_PM100_UQM, see
# data/components/PROVENANCE.md) stands in, scaled in speed so that 7.82:1 reaches 130 km/h.
hevsim: 1
# No powertrain type here: series (with genset_ci37_pm63.yaml) and battery-electric scenarios share it.
powertrain:
  motor:
    type: motor.map
    efficiency_map:
      type: map.csv
      file: ../../data/components/motor_uqm_powerphase100_eff.csv
      quantity: efficiency
      x_scale: 1.88              # not in the paper; = speed_scale (4400 rpm -> 8272 rpm, 130 km/h at 7.82:1, r 0.326 m)
      y_scale: 0.524             # not in the paper; = torque_scale (keeps 100 kW peak: 101.5 kW * 1.88 * 0.524)
      mirror_negative_y: true    # not in the paper; generating losses taken equal to motoring losses, as ADVISOR does
      out_of_range: clamp        # not in the paper; above 130 km/h the edge efficiency is held (counted in clamps)
    torque_limits_file: ../../data/components/motor_uqm_powerphase100_torque_limits.csv
    speed_column: speed_rpm
    torque_column: max_peak_torque_Nm   # peak curve (not the continuous one): the paper rates the motor at 100 kW peak
    speed_scale: 1.88          # not in the paper; same reason as x_scale above
    torque_scale: 0.524        # not in the paper; same reason as y_scale above
    gear_ratio: 7.82           # paper
    gear_efficiency: 0.97      # not in the paper; typical single-stage helical reduction with differential
    wheel_radius_m: 0.326      # not in the paper; 2013 Malibu 225/50R17 tire, 0.328 m unloaded, ~0.326 m rolling
    max_regen_power_kw: 0      # not in the paper; 0 = no cap beyond the bus limit the kernel passes each step
