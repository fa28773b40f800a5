# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The public-data Camry (camry_2018_xle.yaml) on the roll speed of test 61811014 (data/measured/).
hevsim: 1
name: camry_2018_xle_us06
extends: camry_2018_xle.yaml
cycle: {file: ../../data/measured/anl_d3_2018_camry_xle_61811014.csv}
