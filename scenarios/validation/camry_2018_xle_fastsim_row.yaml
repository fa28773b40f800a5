# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The Camry as FASTSim's own database row gives it ("2016 TOYOTA Camry 4cyl 2WD": the SI efficiency
# curve, peak 0.36, no converter model), otherwise the public-data model camry_2018_xle.yaml: what a
# FASTSim user starts from. docs/validation.md compares the two.
hevsim: 1
name: camry_2018_xle_fastsim_row
extends: camry_2018_xle.yaml
powertrain:
  converter_lockup_speed_mps: 0   # FASTSim models no converter (its trans_eff covers the driveline)
  converter_slip: 0
  engine:
    power_fraction:
      file: ../../data/components/fastsim_default_si_eff_vs_power_fraction.csv   # FASTSim's row: fc_eff_type SI
      peak_efficiency: 0.36       # the SI curve's own peak, as FASTSim's row uses it
