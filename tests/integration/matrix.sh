#!/usr/bin/env bash
# hevsim matrix: validation diagnostics at the matrix line (exit 2), failing cases recorded while the
# others go on (exit 1), --jobs 2 == --jobs 1, SIGKILL + --resume == an uninterrupted run, merge
# of 3 shards == the unsharded run, compare within / beyond tolerance, missing case, status change,
# --update-baseline, plain progress lines when stderr is not a terminal.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
bgpid=""
trap '[ -n "$bgpid" ] && kill -9 "$bgpid" 2>/dev/null; rm -rf "$work"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
norm() { norm_results "$1"; }
same_results() { [ "$(norm "$1")" = "$(norm "$2")" ] && [ -n "$(norm "$1")" ]; }
same_cases() {  # every case's summary.json identical
  local a=$1 b=$2 id
  [ "$(ls "$a/cases")" = "$(ls "$b/cases")" ] || return 1
  for id in $(ls "$a/cases"); do cmp -s "$a/cases/$id/summary.json" "$b/cases/$id/summary.json" || return 1; done
}

# ---- validation: every error, at the matrix file line, nothing run -------------------------
cat >"$work/bad.yaml" <<EOS
hevsim_matrix: 1
base: $SRC/scenarios/cycles/udds.yaml
axes:
  vehicle.mass_kg: [2100, -5]
  cycle.name: [udds, nope]
zip:
  - [vehicle.mass_kg, cycle.name]
metrics: [cycle.distance_km]
EOS
"$HEVSIM" matrix run "$work/bad.yaml" --out "$work/bad" 2>"$work/err"; rc=$?
ok "invalid case: exit 2" '[ $rc -eq 2 ]'
ok "bad mass reported at its matrix line:col" 'grep -q "bad.yaml:4:27: error: vehicle.mass_kg: must be > 0 (got -5)" "$work/err"'
ok "bad cycle name reported at its matrix line" 'grep -q "bad.yaml:5:22: error: cycle.name: unknown value .nope." "$work/err"'
ok "both errors, nothing run" 'grep -q "2 errors; nothing was run" "$work/err" && [ ! -e "$work/bad/results.json" ]'
cat >"$work/zip.yaml" <<EOS
hevsim_matrix: 1
base: $SRC/scenarios/cycles/udds.yaml
axes:
  vehicle.mass_kg: [2100, 2800]
  cycle.name: [udds]
zip:
  - [vehicle.mass_kg, cycle.name]
EOS
"$HEVSIM" matrix list "$work/zip.yaml" 2>"$work/err"; rc=$?
ok "zip of unequal lengths: exit 2 at the zip line" '[ $rc -eq 2 ] && grep -q "zip.yaml:7:23: error: zip.0: zipped axes need equal lengths" "$work/err"'

# ---- a failing case does not stop the others ------------------------------------------------
printf 'time_s,speed_mps\n0,0\n1,-3\n2,0\n' >"$work/bad_cycle.csv"
cat >"$work/nan.yaml" <<EOS
hevsim: 1
plugin_paths: [$BUILD/tests/bad_plugins/faulty]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.fixture_nan, bad_step: 100000}
EOS
cat >"$work/failing.yaml" <<EOS
hevsim_matrix: 1
base: nan.yaml
axes:
  vehicle.bad_step: [7, 100000]
  cycle.name: [udds, hwfet]
cases:
  - {id: bad-cycle-file, cycle: {type: cycle.csv, file: bad_cycle.csv}}
metrics: [cycle.distance_km]
EOS
"$HEVSIM" matrix run "$work/failing.yaml" --allow-plugin-paths --out "$work/f" --jobs 2 2>"$work/err"; rc=$?
ok "failed cases: exit 1" '[ $rc -eq 1 ]'
ok "all 5 cases in the results" '[ $(python3 -c "import json;print(len(json.load(open(\"$work/f/results.json\"))[\"cases\"]))") -eq 5 ]'
ok "run-time failure recorded with its error" 'grep -q "^bad_step-7__name-udds,failed,.*not finite" "$work/f/results.csv"'
ok "creation failure (bad cycle file) recorded" 'grep -q "^bad-cycle-file,failed,.*negative speed" "$work/f/results.csv"'
ok "the other cases ran" '[ $(grep -c "^bad_step-100000__name-[a-z]*,ok," "$work/f/results.csv") -eq 2 ] && [ -s "$work/f/cases/bad_step-100000__name-hwfet/summary.json" ]'
ok "failed cases leave no run directory" '[ ! -e "$work/f/cases/bad_step-7__name-udds" ] && [ -z "$(ls -A "$work/f/cases" | grep "^\.")" ]'
ok "plain progress lines without a terminal" 'grep -q "^matrix: \[[0-9]*/5\] ok " "$work/err" && grep -q "FAILED bad_step-7__name-udds" "$work/err"'
"$HEVSIM" matrix run "$work/failing.yaml" --allow-plugin-paths --out "$work/f" 2>"$work/err"; rc=$?
ok "refuses a non-empty --out without --resume" '[ $rc -eq 2 ] && grep -q "pass --resume" "$work/err"'

# ---- a slower matrix for jobs / kill / shards -----------------------------------------------
cat >"$work/slow.yaml" <<EOS
hevsim_matrix: 1
base: $SRC/scenarios/cycles/udds.yaml
axes:
  cycle.name: [udds, ftp75, hwfet, us06, us06_city, us06_highway, "505", eec]
  simulation.time_step_s: [0.05, 0.1, 0.2]
  vehicle.mass_kg: [2100, 2800]
exclude:
  - {cycle.name: eec, simulation.time_step_s: 0.2}
metrics: [cycle.distance_km, cycle.positive_propulsion_energy_kwh, cycle.peak_power_kw]
EOS
ok "expansion: 8 x 3 x 2 - 2 excluded = 46 cases" '[ $("$HEVSIM" matrix list "$work/slow.yaml" | wc -l) -eq 46 ]'
"$HEVSIM" matrix run "$work/slow.yaml" --out "$work/j1" --jobs 1 -q; rc1=$?
"$HEVSIM" matrix run "$work/slow.yaml" --out "$work/j2" --jobs 2 -q; rc2=$?
ok "jobs 1 and jobs 2 succeed" '[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ]'
ok "--jobs 2 results == --jobs 1 results" 'same_results "$work/j1" "$work/j2" && same_cases "$work/j1" "$work/j2"'

# SIGKILL mid-way, then --resume. A run that finished before the kill landed is tried again.
done_before=0
for attempt in 1 2 3 4 5; do
  rm -rf "$work/k"
  "$HEVSIM" matrix run "$work/slow.yaml" --out "$work/k" --jobs 1 -q 2>/dev/null &
  bgpid=$!
  for _ in $(seq 2000); do
    [ "$(ls "$work/k/cases" 2>/dev/null | wc -l)" -ge 3 ] && break
    sleep 0.005
  done
  kill -9 "$bgpid" 2>/dev/null; wait "$bgpid" 2>/dev/null; bgpid=""
  done_before=$(ls "$work/k/cases" 2>/dev/null | wc -l)
  [ "$done_before" -lt 46 ] && [ ! -e "$work/k/results.json" ] && break
done
echo "info: killed after $done_before of 46 cases (attempt $attempt)"
ok "killed mid-way (some but not all cases done, no results yet)" '[ "$done_before" -ge 1 ] && [ "$done_before" -lt 46 ] && [ ! -e "$work/k/results.json" ]'
"$HEVSIM" matrix run "$work/slow.yaml" --out "$work/k" --jobs 2 --resume 2>"$work/err"; rc=$?
ok "resume exit 0 and skipped the complete cases" '[ $rc -eq 0 ] && grep -q "($done_before resumed)" "$work/err"'
ok "killed + resumed == uninterrupted" 'same_results "$work/k" "$work/j1" && same_cases "$work/k" "$work/j1"'
ok "no temporaries left after resume" '[ -z "$(ls -A "$work/k/cases" | grep "^\.")" ]'

# Shards and merge.
for k in 0 1 2; do "$HEVSIM" matrix run "$work/slow.yaml" --out "$work/s$k" --shard $k/3 --jobs 2 -q; done
ok "3 shards split the cases" '[ $(( $(ls "$work/s0/cases" | wc -l) + $(ls "$work/s1/cases" | wc -l) + $(ls "$work/s2/cases" | wc -l) )) -eq 46 ]'
"$HEVSIM" matrix merge "$work/m" "$work/s0" "$work/s1" 2>"$work/err"; rc=$?
ok "merge of 2 of 3 shards: incomplete, exit 1" '[ $rc -eq 1 ] && grep -q "incomplete" "$work/err"'
"$HEVSIM" matrix merge "$work/m" "$work/s2" "$work/s0" "$work/s1" 2>/dev/null; rc=$?
ok "merge of 3 shards exit 0" '[ $rc -eq 0 ]'
ok "merge of 3 shards == unsharded run" 'same_results "$work/m" "$work/j1" && same_cases "$work/m" "$work/j1"'
"$HEVSIM" matrix merge "$work/m2" "$work/s0" "$work/s0" 2>/dev/null; rc=$?
ok "merge refuses a shard given twice" '[ $rc -eq 2 ]'
# A shard folder holding only its results.json (the case folders lost or never copied): refused,
# naming the case, instead of "merged" with an empty cases/.
mkdir -p "$work/bare" && cp "$work/s0/results.json" "$work/bare/"
"$HEVSIM" matrix merge "$work/m3" "$work/bare" "$work/s1" "$work/s2" 2>"$work/err"; rc=$?
ok "merge refuses a shard without its case folders" '[ $rc -eq 2 ] && grep -q "but its folder .* is missing" "$work/err" && [ ! -e "$work/m3" ]'
"$HEVSIM" matrix merge "$work/m4" "$work/s0/results.json" "$work/s1" "$work/s2" 2>/dev/null; rc=$?
ok "merge takes a shard's results.json for its folder" '[ $rc -eq 0 ] && same_cases "$work/m4" "$work/j1"'
# Rows without "seconds" (optional in a results file, and absent from a baseline): merged, the
# CSV's seconds cell left empty (results_csv once read past the missing field; found by fuzz_results_json).
cp -r "$work/s0" "$work/s0_nosec"
python3 - "$work/s0_nosec/results.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for r in j["cases"]:
    r.pop("seconds", None)
json.dump(j, open(sys.argv[1], "w"))
PY
"$HEVSIM" matrix merge "$work/m5" "$work/s0_nosec" "$work/s1" "$work/s2" 2>/dev/null; rc=$?
ok "merge of rows without seconds: exit 0, their seconds cells empty" '[ $rc -eq 0 ] && [ "$(grep -c ",$" "$work/m5/results.csv")" -eq "$(ls "$work/s0/cases" | wc -l)" ]'
"$HEVSIM" matrix run "$work/slow.yaml" --out "$work/x" --shard 3/3 2>/dev/null; rc=$?
ok "--shard 3/3 is a usage error" '[ $rc -eq 2 ]'

# ---- compare ---------------------------------------------------------------------------------
cp "$work/j1/results.json" "$work/base.json"
"$HEVSIM" matrix compare "$work/j2" "$work/base.json" >"$work/out"; rc=$?
ok "compare identical: exit 0" '[ $rc -eq 0 ] && grep -q "0 regressions" "$work/out"'
edit() {  # file id metric factor
  python3 - "$@" <<'EOF'
import json, sys
f, cid, m, fac = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
j = json.load(open(f))
for r in j["cases"]:
    if r["id"] == cid:
        r["metrics"][m] *= fac
json.dump(j, open(f, "w"), indent=2)
EOF
}
cid=$(head -1 <("$HEVSIM" matrix list "$work/slow.yaml") | cut -f1)
cp -r "$work/j2" "$work/r"
edit "$work/r/results.json" "$cid" cycle.distance_km 1.0000000001
"$HEVSIM" matrix compare "$work/r" "$work/base.json" >"$work/out"; rc=$?
ok "a change within tolerance passes but is shown" '[ $rc -eq 0 ] && grep -q "within tolerance" "$work/out"'
edit "$work/r/results.json" "$cid" cycle.distance_km 1.01
"$HEVSIM" matrix compare "$work/r" "$work/base.json" >"$work/out"; rc=$?
ok "a change beyond tolerance: exit 1 with the delta" '[ $rc -eq 1 ] && grep "$cid" "$work/out" | grep -q "cycle.distance_km.*REGRESSION: beyond tolerance" && grep -q "1 regressions" "$work/out"'
"$HEVSIM" matrix compare "$work/s0" "$work/base.json" >"$work/out"; rc=$?
ok "cases missing from the results: exit 1" '[ $rc -eq 1 ] && grep -q "case missing" "$work/out"'
"$HEVSIM" matrix compare "$work/f" "$work/f" >/dev/null; rc=$?
ok "compare a run with failed cases to itself: exit 0" '[ $rc -eq 0 ]'
cp "$work/f/results.json" "$work/fb.json"
python3 -c "
import json; f='$work/fb.json'; j=json.load(open(f))
for r in j['cases']:
    if r['id']=='bad_step-7__name-udds': r['status']='ok'
json.dump(j, open(f,'w'))"
"$HEVSIM" matrix compare "$work/f" "$work/fb.json" >"$work/out"; rc=$?
ok "status changed: exit 1" '[ $rc -eq 1 ] && grep -q "status changed" "$work/out"'
"$HEVSIM" matrix compare "$work/r" "$work/nobase.json" >/dev/null 2>&1; rc=$?
ok "missing baseline without --update-baseline: exit 2" '[ $rc -eq 2 ]'
"$HEVSIM" matrix compare "$work/r" "$work/newbase.json" --update-baseline >/dev/null; rc=$?
ok "--update-baseline writes the baseline without timing" '[ $rc -eq 0 ] && [ -s "$work/newbase.json" ] && ! grep -q "\"seconds\"" "$work/newbase.json"'
"$HEVSIM" matrix compare "$work/r" "$work/newbase.json" >/dev/null; rc=$?
ok "compare against the updated baseline: exit 0" '[ $rc -eq 0 ]'

# Cores handed out: each of the cases running at once gets cores / jobs threads (at least 1)
# unless HEVSIM_THREADS says how many every run may use. strategy.dp reports what it ran on.
cores=$(nproc)
cat >"$work/dpm.yaml" <<EOS
hevsim_matrix: 1
name: dp_threads
axes:
  base: [$SRC/scenarios/paper/eec_1lap_cs_dp.yaml]
  strategy.soc_resolution_pct: [0.01, 0.02]
metrics: [strategy.threads]
EOS
threads_of() { python3 -c "import json,sys; print(sorted({int(c['metrics']['strategy.threads']) for c in json.load(open(sys.argv[1]))['cases']}))" "$1/results.json"; }
env -u HEVSIM_THREADS "$HEVSIM" matrix run "$work/dpm.yaml" --out "$work/t2" --jobs 2 -q 2>/dev/null
want=$(( cores / 2 > 0 ? cores / 2 : 1 ))
ok "--jobs 2 on $cores cores: each DP case runs on $want thread(s)" '[ "$(threads_of "$work/t2")" = "[$want]" ]'
env -u HEVSIM_THREADS "$HEVSIM" matrix run "$work/dpm.yaml" --out "$work/t1" --jobs 1 -q 2>/dev/null
ok "--jobs 1: every core ($cores)" '[ "$(threads_of "$work/t1")" = "[$cores]" ]'
HEVSIM_THREADS=3 "$HEVSIM" matrix run "$work/dpm.yaml" --out "$work/t3" --jobs 2 -q 2>/dev/null
ok "HEVSIM_THREADS=3 wins over the share" '[ "$(threads_of "$work/t3")" = "[3]" ]'
HEVSIM_THREADS=lots "$HEVSIM" matrix run "$work/dpm.yaml" --out "$work/tx" -q >/dev/null 2>"$work/err"; rc=$?
ok "a bad HEVSIM_THREADS is an error naming it" '[ $rc -ne 0 ] && grep -q "HEVSIM_THREADS must be a whole number" "$work/err"'

finish
