# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The reference study's 18.9 kWh LiFePO4 pack (paper section 2.3, eq. 7-8) built from the only
# LFP cell with public resistance tables, the Sony/Murata US26650FTC1 (data/components/PROVENANCE.md
# section 4). Not the vehicle's real pack: its cells and layout are not published.
hevsim: 1
battery:
  type: battery.rint
  ocv_file: ../../data/components/battery_lfp_sony_us26650_ocv.csv                 # SimSES Sony LFP OCV (PROVENANCE.md 4)
  rint_charge_file: ../../data/components/battery_lfp_sony_us26650_rint_charge_ohm.csv
  rint_discharge_file: ../../data/components/battery_lfp_sony_us26650_rint_discharge_ohm.csv
  temperature_c: 25          # not in the paper; no thermal model, 25 degC is the tables' reference column
  cells_series: 98           # not in the paper; 98s20p (battery_pack_config_options.yaml): 313.6 V nominal, 196-352.8 V
  cells_parallel: 20         # not in the paper; 98 x 20 x 3.0 Ah x 3.2 V = 18.82 kWh, the option closest to 18.9 kWh
  cell_capacity_ah: 3.0      # Sony US26650FTC1 3.0 Ah (PROVENANCE.md 4)
  cell_nominal_v: 3.2        # Sony US26650FTC1 3.2 V nominal (PROVENANCE.md 4)
  capacity_kwh: 18.9         # paper: C_batt = 18.9 kWh in eq. (8), so SOC % (and the DP's dSOC steps) match the paper's
  initial_soc_pct: 100       # not in the paper; a fully charged pack at the start of the CD test
  max_discharge_current_a: 400   # not in the paper; the 100 kW motor at ~300 V needs ~330 A (20 A per cell string)
  max_charge_current_a: 200      # not in the paper; admits the 38.6 kW top gen-set point (~125 A) plus regen (10 A per cell)
  cell_v_min: 2.0            # Sony US26650FTC1 range 2.0-3.6 V (PROVENANCE.md 4)
  cell_v_max: 3.6            # Sony US26650FTC1 range 2.0-3.6 V (PROVENANCE.md 4)
  soc_min_pct: 0             # not in the paper; physical range = the tables' range; the strategy keeps its 12-17 % window
  soc_max_pct: 100           # not in the paper; the tables' range
