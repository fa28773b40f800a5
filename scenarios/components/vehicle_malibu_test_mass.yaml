# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The reference study's vehicle (converted 2013 Malibu), at its test mass: Table 1 of the paper.
hevsim: 1
vehicle:
  type: vehicle.road_load
  mass_kg: 2800          # paper Table 1: test mass (2100 kg + driver, passenger, trailer 700 kg)
  cd_a_m2: 0.75          # paper Table 1
  crr: 0.009             # paper Table 1
  rotating_inertia_factor: 1.0   # not in the paper; 1.0 = pure road-load trace (see docs/metrics.md)
  air_density_kg_m3: 1.2         # not in the paper; dry air near 20 C
