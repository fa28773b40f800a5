# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: parallel_cs_sdp.yaml's policy with a one-step lookahead on its value function
# (decision: lookahead): each interval priced with its own flows instead of its driving state's mean.
hevsim: 1
name: parallel_cs_sdplookahead
extends: parallel_cs_sdp.yaml
strategy:
  decision: lookahead
