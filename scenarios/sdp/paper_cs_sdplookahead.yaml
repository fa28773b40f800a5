# yaml-language-server: $schema=../../schemas/scenario.schema.json
# docs/sdp.md's matrix: paper_cs_sdp.yaml's policy with a one-step lookahead on its value function
# (decision: lookahead): each interval priced with its own flows instead of its driving state's mean.
hevsim: 1
name: paper_cs_sdplookahead
extends: paper_cs_sdp.yaml
strategy:
  decision: lookahead
