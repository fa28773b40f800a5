# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The model side of `hevsim calibrate` (docs/calibration.md): a vehicle.road_load on the logged
# speed trace, entered with the EPA target coefficients of the test car list (A lbf, B lbf/mph,
# C lbf/mph^2). The values here are deliberately a first guess (the EPA figures rounded and 20 %
# off); calibrate them against the SYNTHETIC dynamometer log with:
#   hevsim calibrate scenarios/examples/calibrate_road_load.yaml \
#                    scenarios/examples/calibrate_road_load_log.yaml --out out/calibrate
# The log (data/measured/SYNTHETIC_road_load_log_bmw330e.csv) was made from the road-load equation
# with the 2022 BMW 330e's targets A = 45.000 lbf, B = 0.0750 lbf/mph, C = 0.01735 lbf/mph^2 at
# 1927.78 kg; the fit recovers them within its standard errors (tests/integration/calibrate.sh).
hevsim: 1
name: calibrate_road_load
cycle:
  type: cycle.csv
  file: ../../data/measured/SYNTHETIC_road_load_log_bmw330e.csv   # the logged speed (UDDS + HWFET)
vehicle:
  type: vehicle.road_load
  mass_kg: 1927.78          # equivalent test weight 4250 lb: EPA targets hold the test mass
  coefficients:
    units: epa_lbf_mph
    a_lbf: 36.0
    b_lbf_per_mph: 0.09
    c_lbf_per_mph2: 0.0139
