# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The engine and six-speed gearbox of the DP literature's parallel-hybrid example (MODEL.md in
# data/components/parallel_hev_example/), shared by powertrain.parallel and powertrain.conventional
# (no powertrain type here: the scenario names it).
hevsim: 1
powertrain:
  gear_ratios: [17, 9.6, 6.3, 4.6, 3.7, 3.5]   # MODEL.md, final drive included
  gear_efficiency: 0.95        # MODEL.md
  wheel_radius_m: 0.3          # MODEL.md
  engine:
    type: engine.curves
    file: ../../data/components/parallel_hev_example/engine.csv
    fuel_model: efficiency_curve
    idle_speed_rad_s: 100      # MODEL.md
    inertia_kg_m2: 0.14        # MODEL.md
    fuel_lhv_mj_per_kg: 42.5   # MODEL.md
