# A fuel calibration set (docs/calibration.md#fuel): the public-data Camry
# (scenarios/validation/camry_2018_xle.yaml) against its three dynamometer tests (data/measured/).
#   hevsim calibrate --fuel scenarios/calibration/camry_fuel.yaml --out out/camry_fit
# Each file's cycles are segments; the engine is switched off for the last 26 s of each test, so the
# segments end before that (data/measured/PROVENANCE.md). The study: docs/validation.md.
hevsim_calibration: 1
model: ../validation/camry_2018_xle.yaml
objective: cumulative
fit:
  - {key: powertrain.engine.power_fraction.peak_efficiency, min: 0.30, max: 0.41}  # Toyota: 40 %, 41 % for the hybrid
  - {key: powertrain.converter_slip, min: 0, max: 0.3}  # launch slip: converters slip 5-30 % before lock-up
tests:
  - name: udds_61811012
    log: ../../data/measured/anl_d3_2018_camry_xle_61811012.csv
    time_column: "Time[s]"
    speed_column: "Dyno_Spd[mph]"
    speed_unit: mph
    fuel_column: "Eng_FuelFlow_Direct_DI[ccps]"
    fuel_unit: cm3_per_s
    fuel_density_kg_per_l: 0.743
    segments:
      - {name: udds, to_s: 1378}
  - name: hwfet_61811013
    log: ../../data/measured/anl_d3_2018_camry_xle_61811013.csv
    time_column: "Time[s]"
    speed_column: "Dyno_Spd[mph]"
    speed_unit: mph
    fuel_column: "Eng_FuelFlow_Direct_DI[ccps]"
    fuel_unit: cm3_per_s
    fuel_density_kg_per_l: 0.743
    segments:
      - {name: hwfet_1, to_s: 772}
      - {name: hwfet_2, from_s: 772, to_s: 1549}
  - name: us06_61811014
    log: ../../data/measured/anl_d3_2018_camry_xle_61811014.csv
    time_column: "Time[s]"
    speed_column: "Dyno_Spd[mph]"
    speed_unit: mph
    fuel_column: "Eng_FuelFlow_Direct_DI[ccps]"
    fuel_unit: cm3_per_s
    fuel_density_kg_per_l: 0.743
    segments:
      - {name: us06_1, to_s: 650}
      - {name: us06_2, from_s: 650, to_s: 1294}
