# yaml-language-server: $schema=../../schemas/scenario.schema.json
# SAE J1634 (JUL2017) multi-cycle range test of a battery-electric car built from the paper's parts:
# its 2800 kg test mass and road load, the stand-in 100 kW motor and the 18.9 kWh LFP pack, without
# the gen-set. UDDS and HWFET segments with 65 mph constant-speed phases until the trace is lost.
hevsim: 1
name: bev_j1634
extends:
  - ../components/vehicle_malibu_test_mass.yaml
  - ../components/motor_uqm100_scaled.yaml
  - ../components/battery_lfp_18p9kwh.yaml
powertrain:
  type: powertrain.bev
battery:
  initial_soc_pct: 100       # J1634: the test starts fully charged
procedure: sae_j1634
