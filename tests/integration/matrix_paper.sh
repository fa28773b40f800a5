#!/usr/bin/env bash
# The paper regression suites (scenarios/matrix/paper.yaml, cycles.yaml) against their stored
# baselines (tests/baselines/*_matrix.json): fails on any metric beyond tolerance, a missing case or a
# changed status. After a deliberate change, refresh the baseline with
#   hevsim matrix run scenarios/matrix/paper.yaml --out OUT
#   hevsim matrix compare OUT tests/baselines/paper_matrix.json --update-baseline
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
for suite in paper:24 cycles:20; do
  name=${suite%%:*} count=${suite##*:}
  "$HEVSIM" matrix run "$SRC/scenarios/matrix/$name.yaml" --out "$work/$name" --jobs 2 -q; rc=$?
  ok "$name suite runs, every case ok" '[ $rc -eq 0 ]'
  ok "$name: $count cases" '[ $(($(wc -l <"$work/$name/results.csv") - 1)) -eq $count ]'
  "$HEVSIM" matrix compare "$work/$name" "$SRC/tests/baselines/${name}_matrix.json" >"$work/cmp"; rc=$?
  cat "$work/cmp"
  ok "$name: no regression against tests/baselines/${name}_matrix.json" '[ $rc -eq 0 ]'
done
finish
