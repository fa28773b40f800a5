#!/usr/bin/env bash
# Every scenario under scenarios/ validates and runs (fragments under scenarios/components/ are
# validated as fragments); each run writes the three outputs; the resolved scenario reproduces it.
set -u
: "${HEVSIM:?}" "${SRC:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0 n=0
while IFS= read -r f; do
  n=$((n + 1))
  rel=${f#"$SRC/"}
  case "$rel" in
    scenarios/components/*)
      "$HEVSIM" validate --fragment "$f" >/dev/null 2>"$work/err" || { fail=$((fail + 1)); echo "FAIL fragment $rel"; cat "$work/err"; }
      continue ;;
    scenarios/matrix/* | scenarios/calibration/* | *.tune.yaml) continue ;;  # matrix files, fuel calibration sets, tuning files
    scenarios/sdp/*) continue ;;  # SDP training files, and scenarios that need a trained policy (sdp.sh)
  esac
  out="$work/$(echo "$rel" | tr / _)"
  if ! "$HEVSIM" validate "$f" >/dev/null 2>"$work/err"; then fail=$((fail + 1)); echo "FAIL validate $rel"; cat "$work/err"; continue; fi
  if ! "$HEVSIM" run "$f" --out "$out" -q 2>"$work/err"; then fail=$((fail + 1)); echo "FAIL run $rel"; cat "$work/err"; continue; fi
  # A procedure's run folder holds each run's series (timeseries_NN_<label>.csv) instead of one.
  series=timeseries.csv
  grep -q '^procedure:' "$out/scenario.resolved.yaml" && series=$(cd "$out" && ls timeseries_01_*.csv 2>/dev/null | head -1)
  for x in summary.json "${series:-timeseries_01_*.csv}" scenario.resolved.yaml; do
    [ -s "$out/$x" ] || { fail=$((fail + 1)); echo "FAIL $rel: no $x"; }
  done
  head -c 4 "$f" | grep -q '^# ya' || { fail=$((fail + 1)); echo "FAIL $rel: first line is not the yaml-language-server schema comment"; }
  # The resolved scenario runs again to the same results.
  if ! "$HEVSIM" run "$out/scenario.resolved.yaml" --out "$out.again" -q 2>"$work/err"; then
    fail=$((fail + 1)); echo "FAIL rerun $rel"; cat "$work/err"; continue
  fi
  for x in "$out"/timeseries*.csv; do
    cmp -s "$x" "$out.again/${x##*/}" || { fail=$((fail + 1)); echo "FAIL $rel: resolved re-run time series ${x##*/} differs"; }
  done
  grep -v '"file"' "$out/summary.json" >"$work/a"; grep -v '"file"' "$out.again/summary.json" >"$work/b"
  sed -i 's/"name": .*//' "$work/a" "$work/b"
  cmp -s "$work/a" "$work/b" || { fail=$((fail + 1)); echo "FAIL $rel: resolved re-run summary differs"; diff "$work/a" "$work/b" | head; }
  rm -rf "$out.again"
done < <(find "$SRC/scenarios" -name '*.yaml' | sort)
echo "$((n - fail)) passed, $fail failed"
[ "$n" -gt 0 ] && [ "$fail" -eq 0 ]
