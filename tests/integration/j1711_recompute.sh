#!/usr/bin/env bash
# Every figure of summary.json's "ec" (report.sae_j1711) for the three 3-lap paper scenarios of
# Table 3, recomputed from the run's timeseries.csv, summary.json and scenario.resolved.yaml alone
# by tests/integration/j1711_recompute.py (SAE J1711 / J2841 written there, no hevsim code), to
# 1e-9 relative. Also: two one-lap CS runs (the CS test from the same trip is used there) and the
# rule-based 3-lap run with cycle_by_cycle in the headline and criteria of 3 % (lap 3 its CS test).
set -u
: "${HEVSIM:?}" "${SRC:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
runs=()
for s in eec_3lap_rule_based eec_3lap_dp_cs eec_3lap_ecms_cs eec_1lap_cs_rule_based eec_1lap_cs_dp_obd; do
  "$HEVSIM" run "$SRC/scenarios/paper/$s.yaml" --out "$work/$s" -q; rc=$?
  ok "$s runs" '[ $rc -eq 0 ]'
  runs+=("$work/$s")
done
"$HEVSIM" run "$SRC/scenarios/paper/eec_3lap_rule_based.yaml" --out "$work/rb_cycle_by_cycle" -q \
  --set reports.0.method=cycle_by_cycle --set reports.0.cd_end_nec_pct=3 --set reports.0.cs_nec_tolerance_pct=3; rc=$?
ok "eec_3lap_rule_based with cycle_by_cycle in the headline runs" '[ $rc -eq 0 ]'
runs+=("$work/rb_cycle_by_cycle")
# Why /usr/bin/python3: CI has Debian's python3-yaml, not the pyenv python3 that may come first on PATH.
/usr/bin/python3 "$SRC/tests/integration/j1711_recompute.py" "${runs[@]}"; rc=$?
ok "every ec figure recomputed to 1e-9" '[ $rc -eq 0 ]'
finish
