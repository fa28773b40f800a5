#!/usr/bin/env bash
# The paper regression suite (scenarios/matrix/paper.yaml) against its stored baseline
# (tests/baselines/paper_matrix.json): fails on any metric beyond tolerance, a missing case or a
# changed status. After a deliberate change, refresh the baseline with
#   hevsim matrix run scenarios/matrix/paper.yaml --out OUT
#   hevsim matrix compare OUT tests/baselines/paper_matrix.json --update-baseline
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0 n=0
ok() { n=$((n + 1)); if ! eval "$2"; then fail=$((fail + 1)); echo "FAIL $1"; fi; }
"$HEVSIM" matrix run "$SRC/scenarios/matrix/paper.yaml" --out "$work/out" --jobs 2 -q; rc=$?
ok "paper suite runs, every case ok" '[ $rc -eq 0 ]'
ok "18 cases (9 scenarios x 2 masses)" '[ $(($(wc -l <"$work/out/results.csv") - 1)) -eq 18 ]'
"$HEVSIM" matrix compare "$work/out" "$SRC/tests/baselines/paper_matrix.json" >"$work/cmp"; rc=$?
cat "$work/cmp"
ok "no regression against tests/baselines/paper_matrix.json" '[ $rc -eq 0 ]'
echo "$((n - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
