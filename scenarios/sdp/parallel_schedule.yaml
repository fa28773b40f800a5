# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The parallel example (MODEL.md) with the gearbox's shift schedule instead of the 10-15 mode's
# prescribed gears, so that it drives any cycle; no strategy (the SDP training file's plant, and
# the base of docs/sdp.md's matrix for the parallel vehicle).
hevsim: 1
name: parallel_schedule
extends: ../examples/parallel_hev_jn1015.yaml
cycle: {type: cycle.standard, name: udds}
powertrain:
  gear_source: schedule        # not in MODEL.md (its cycle prescribes gears); the gearbox's default shift speeds
