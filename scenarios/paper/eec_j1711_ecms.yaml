# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Table 3 by the SAE J1711 procedure: the CD test drives one E&EC lap again and again from 100 % SOC
# until a lap's net energy change is within 1 % of its fuel energy; the CS test then drives one lap from
# the SOC where the last CD lap ended. The same vehicle and strategy as eec_3lap_ecms_cs.yaml, whose trip-level
# reading (the paper's) is reported beside these figures (README, tools/paper-tables).
hevsim: 1
name: eec_j1711_ecms
extends: eec_3lap_ecms_cs.yaml
cycle:
  type: cycle.standard
  name: eec                  # one lap per test cycle; approximation of the unpublished E&EC trace (docs/cycles.md)
procedure:
  type: procedure.sae_j1711
  max_cd_cycles: 10          # 10 laps (352 km) is far beyond this pack's CD range
reports:
  # cycle_by_cycle: SAE J1711 over the procedure's runs (each lap one cycle, the CS test a run of its own)
  - {type: report.sae_j1711, method: cycle_by_cycle, charger_efficiency: 0.83, uf_curve: fuf}
