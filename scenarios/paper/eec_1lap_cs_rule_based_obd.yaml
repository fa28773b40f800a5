# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Paper Table 4 "w/ OBD" / Fig. 10: as eec_1lap_cs_rule_based.yaml with an OBD gen-set spin of 0.00497 kWh
# in every 10 s interval in which the gen-set does not generate.
hevsim: 1
name: eec_1lap_cs_rule_based_obd
extends: eec_1lap_cs_rule_based.yaml
obd:
  type: obd.periodic_spin
  event_energy_kwh: 0.00497  # paper
  interval_s: 10             # paper
