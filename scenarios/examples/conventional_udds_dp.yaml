# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The conventional car of conventional_udds.yaml with the gear as the strategy's control: the DP
# over gears (no battery, so its state is the powertrain's mode alone) picks the gear of least fuel
# that still follows the trace in every interval (docs/architectures.md#the-conventional-car).
hevsim: 1
name: conventional_udds_dp
extends: conventional_udds.yaml
powertrain:
  gear_source: control
strategy:
  type: strategy.dp
  decision_period_s: 1         # a gear per interval (the car has no memory: the optimum is per interval)
