# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Table 2 "Phys. Test" column workflow: the E&EC lap with the wheel load taken from a test log
# instead of the road-load model -- one `type:` changed. The log shipped here is SYNTHETIC (the
# paper's is not public; see data/measured/PROVENANCE.md). Compare with:
#   hevsim compare-cycle scenarios/paper/eec_cycle_analysis.yaml scenarios/paper/eec_measured_analysis.yaml
hevsim: 1
name: eec_measured_analysis
extends: eec_cycle_analysis.yaml
vehicle:
  type: vehicle.measured
  file: ../../data/measured/eec_synthetic_wheel_log.csv
  load_point: wheel
  power_column: wheel_power_kw
  mass_kg: 2800            # paper test mass (reported only)
