#!/usr/bin/env bash
# Both command lines (CLI11): --help on every subcommand, options only where they mean something
# (an option of another subcommand is a usage error, exit 2), and the exit codes of usage errors.
set -u
: "${HEVSIM:?}" "${SRC:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
udds=$SRC/scenarios/cycles/udds.yaml
m=$SRC/tests/fixtures/matrix/small.yaml
for sub in "" help run validate plugins "plugins list" "plugins describe" "plugins reference" compare-cycle schema \
           matrix "matrix run" "matrix list" "matrix validate" "matrix compare" "matrix merge"; do
  # shellcheck disable=SC2086
  "$HEVSIM" $sub --help >"$work/out" 2>&1; rc=$?
  ok "hevsim $sub --help: exit 0 with a usage line" '[ $rc -eq 0 ] && grep -q "^Usage: hevsim" "$work/out"'
done
usage() {  # name command...: exit 2, an error line, nothing on stdout
  local name=$1; shift
  "$@" >"$work/out" 2>"$work/err"; local rc=$?
  ok "$name: exit 2 (got $rc)" '[ $rc -eq 2 ] && grep -q "error: " "$work/err" && [ ! -s "$work/out" ]'
}
usage "plugins list --force --plot" "$HEVSIM" plugins list --force --plot
usage "validate --out" "$HEVSIM" validate "$udds" --out "$work/o"
usage "validate --plot" "$HEVSIM" validate "$udds" --plot
usage "schema --set" "$HEVSIM" schema --set a=1
usage "run with two scenarios" "$HEVSIM" run "$udds" "$udds" --out "$work/o2"
usage "run without --out" "$HEVSIM" run "$udds"
usage "--set without a value" "$HEVSIM" run "$udds" --out "$work/o3" --set
usage "matrix list --jobs" "$HEVSIM" matrix list "$m" --jobs 2
usage "matrix compare --resume" "$HEVSIM" matrix compare a b --resume
usage "matrix run --jobs 0" "$HEVSIM" matrix run "$m" --out "$work/o4" --jobs 0
usage "matrix run --shard 2/2" "$HEVSIM" matrix run "$m" --out "$work/o5" --shard 2/2
# The same definitions, and words, as hevsim.matrix.run's shard= and jobs= (python/tests/test_bad_inputs.py).
"$HEVSIM" matrix run "$m" --out "$work/o6" --shard 3/2 2>"$work/err"; rc=$?
ok "--shard 3/2: the option and the rule named" '[ $rc -eq 2 ] && grep -q "error: --shard: K/N, whole numbers with 0 <= K < N <= 4096 (got .3/2.)" "$work/err" && [ ! -e "$work/o6" ]'
"$HEVSIM" matrix run "$m" --out "$work/o6" --shard a/b 2>"$work/err"; rc=$?
ok "--shard a/b: refused" '[ $rc -eq 2 ] && grep -q "error: --shard: K/N" "$work/err"'
"$HEVSIM" matrix run "$m" --out "$work/o6" --jobs -3 2>"$work/err"; rc=$?
ok "--jobs -3: refused, the range named" '[ $rc -eq 2 ] && grep -q "error: --jobs: cases run at once, a whole number from 1 to 4096 (got -3)" "$work/err"'
usage "matrix without a subcommand" "$HEVSIM" matrix
usage "no command" "$HEVSIM"
"$HEVSIM" valdate "$udds" 2>"$work/err"; rc=$?
ok "an unknown command: exit 2 with a suggestion" '[ $rc -eq 2 ] && grep -q "unknown command .valdate. (did you mean .validate.?)" "$work/err"'
ok "nothing was written by the refused commands" '[ -z "$(ls -d "$work"/o "$work"/o[0-9] 2>/dev/null)" ]'
"$HEVSIM" help >"$work/out"; rc=$?
ok "hevsim help: the top-level help" '[ $rc -eq 0 ] && grep -q "^Subcommands:" "$work/out" && grep -q "compare-cycle" "$work/out"'
"$HEVSIM" --version >"$work/out"; rc=$?
ok "--version" '[ $rc -eq 0 ] && grep -q "^hevsim [0-9.]* (plugin ABI [0-9]*)" "$work/out"'
"$HEVSIM" run "$udds" --out="$work/eq" --set vehicle.mass_kg=2100 --set=vehicle.crr=0.01 -q; rc=$?
ok "--out=DIR, --set twice (both forms)" '[ $rc -eq 0 ] && grep -q "mass_kg: 2100" "$work/eq/scenario.resolved.yaml" && grep -q "crr: 0.01" "$work/eq/scenario.resolved.yaml"'
"$HEVSIM" plugins describe vehicle.road_load --json >"$work/d.json"; rc=$?
ok "plugins describe TYPE --json" '[ $rc -eq 0 ] && grep -q "\"mass_kg\"" "$work/d.json"'
finish
