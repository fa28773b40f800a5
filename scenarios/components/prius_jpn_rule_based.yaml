# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The rule-based control of ADVISOR's PTC_PRIUS_JPN for the first-generation Prius (prius_jpn.yaml):
# electric launch below 45 km/h, the engine on above a 6 kW request or below 50 % SOC, on its
# operating line, off for at least 3 s, SOC window 45-75 %, target 60 %.
hevsim: 1
strategy:
  type: strategy.power_split_rules
  operating_line_file: ../../data/components/power_split_prius_example/engine_operating_line.csv   # cs_fc_*_opt
  electric_launch_speed_mps: 12.5   # PTC_PRIUS_JPN cs_electric_launch_spd
  engine_on_power_kw: 6        # cs_min_pwr
  engine_on_soc_pct: 50        # cs_eng_on_soc
  soc_low_pct: 45              # cs_lo_soc
  soc_high_pct: 75             # cs_hi_soc
  soc_target_pct: 60           # cs_target_soc
  min_off_time_s: 3            # cs_min_off_time
  charge_power_kw_per_pct: 2   # not in the data: ends within 1.5 % of the target on UDDS, HWFET and JN1015
