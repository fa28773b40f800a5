# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The vehicle of the DP literature's parallel-hybrid example (data/components/parallel_hev_example/MODEL.md).
hevsim: 1
vehicle:
  type: vehicle.road_load
  mass_kg: 1800                # MODEL.md
  coefficients: {a_n: 144, b_n_per_mps: 0, c_n_per_mps2: 0.48}   # MODEL.md: F = 144 N + 0.48 v^2 + m a
  rotating_inertia_factor: 1.0 # MODEL.md: no rotating-mass factor (engine and motor inertia act on the shaft)
