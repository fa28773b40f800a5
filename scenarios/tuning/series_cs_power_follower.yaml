# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The series tuning base with the power follower (strategy.power_follower) at its defaults: the
# scenario `series_cs_power_follower.tune.yaml` tunes (docs/tuning.md).
hevsim: 1
name: series_cs_power_follower
extends: series_cs.yaml
strategy:
  type: strategy.power_follower
