#!/usr/bin/env bash
# hevsim gap and hevsim tune from the command line (docs/tuning.md): gap's files and its refusal
# of different trips; a tune killed (kill -9, and a journal cut mid-line) resumes to the same best
# as an uninterrupted one; bad tuning files exit 2 with located errors and write nothing; the
# shipped tuning files validate.
set -u
. "$(dirname "$0")/lib/common.bash"
make_work
paper=$SRC/scenarios/paper

# --- gap -------------------------------------------------------------------------------------
"$HEVSIM" run "$paper/eec_1lap_cs_rule_based.yaml" --out "$work/rb" -q
"$HEVSIM" run "$paper/eec_1lap_cs_dp.yaml" --out "$work/dp" -q
"$HEVSIM" run "$SRC/scenarios/examples/parallel_hev_jn1015_rule_based.yaml" --out "$work/par" -q
"$HEVSIM" gap "$work/rb" "$work/dp" --out "$work/gap" >"$work/gap.out"
ok "hevsim gap exits 0" '[ $? -eq 0 ]'
ok "gap writes gap.json and gap.txt" '[ -s "$work/gap/gap.json" ] && [ -s "$work/gap/gap.txt" ]'
ok "gap prints its table" 'grep -q "residual" "$work/gap.out"'
# The terms add up to the SOC-corrected difference, and that plus the stored-energy term to the raw
# fuel difference, which is the two summaries' fuel_kwh difference (read here from the summaries).
ok "gap.json's terms add up to the two runs' fuel difference" "python3 - '$work' <<'PY'
import json, sys
w = sys.argv[1]
g = json.load(open(w + '/gap/gap.json'))
fa = json.load(open(w + '/rb/summary.json'))['energy']['fuel_kwh']
fb = json.load(open(w + '/dp/summary.json'))['energy']['fuel_kwh']
terms = sum(t['fuel_kwh'] for t in g['terms']) + g['residual_kwh']
raw = g['stored_energy_kwh'] + g['soc_corrected_difference_kwh']
assert abs(terms - g['soc_corrected_difference_kwh']) < 1e-9, (terms, g['soc_corrected_difference_kwh'])
assert abs(raw - (fb - fa)) < 1e-9 and abs(g['raw_difference_kwh'] - (fb - fa)) < 1e-9, (raw, fb - fa)
assert abs(g['residual_kwh']) < 1e-9 * fa, g['residual_kwh']
PY"
"$HEVSIM" gap "$work/rb" "$work/par" >/dev/null 2>"$work/err"
rc=$?
ok "gap refuses runs of different trips (exit 2)" '[ $rc -eq 2 ] && grep -q "not the same trip" "$work/err"'
"$HEVSIM" gap "$work/rb" "$work/nothing" >/dev/null 2>"$work/err"
ok "gap of a missing folder is an input error (exit 2)" '[ $? -eq 2 ]'

# --- tune: killed and resumed ----------------------------------------------------------------
cat >"$work/t.tune.yaml" <<YAML
hevsim_tune: 1
base: $paper/eec_1lap_cs_rule_based.yaml
parameters:
  - {key: strategy.operating_point_kw, min: 15, max: 27.5}
  - {key: strategy.soc_high_pct, min: 14.5, max: 17}
  - {key: strategy.min_on_time_s, min: 10, max: 300, scale: log}
objective: soc_corrected_fuel_wh_per_km
correction_efficiency: 0.25
constraints: ['soc.max_pct <= 16.5']
algorithm: {global_evaluations: 1500, local_evaluations: 300}
YAML
best() { python3 -c "import json,sys; b=json.load(open(sys.argv[1]))['best']; print(json.dumps([b['x'], b['objective'], b['feasible']], sort_keys=True))" "$1/tune.json"; }
"$HEVSIM" tune "$work/t.tune.yaml" --out "$work/full" --jobs 2 -q
ok "an uninterrupted tune exits 0" '[ $? -eq 0 ]'
ok "the tune writes tune.json, tuned.yaml, table.txt, journal.jsonl" \
  'for f in tune.json tuned.yaml table.txt journal.jsonl; do [ -s "$work/full/$f" ] || exit 1; done'
# Killed with kill -9 once its journal holds some evaluations (if it finishes first, the resume
# replays the whole journal: the same check).
"$HEVSIM" tune "$work/t.tune.yaml" --out "$work/killed" --jobs 2 -q &
pid=$!
for _ in $(seq 1 400); do
  [ "$({ wc -l <"$work/killed/journal.jsonl"; } 2>/dev/null || echo 0)" -gt 200 ] && break
  sleep 0.01
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
echo "killed the tune at $({ wc -l <"$work/killed/journal.jsonl"; } 2>/dev/null || echo 0) journal lines (of $(wc -l <"$work/full/journal.jsonl"))"
ok "the killed tune left no tune.json (nothing that looks whole)" '[ ! -e "$work/killed/tune.json" ] || [ -s "$work/killed/tuned.yaml" ]'
"$HEVSIM" tune "$work/t.tune.yaml" --out "$work/killed" --jobs 2 -q --resume
ok "the resumed tune exits 0" '[ $? -eq 0 ]'
ok "a killed and resumed tune gives the uninterrupted best" '[ "$(best "$work/killed")" = "$(best "$work/full")" ]'
# A journal cut in the middle of a line (a kill while writing it): the partial line is dropped.
mkdir -p "$work/cut"
cp "$work/full/.hevsim-output" "$work/cut/"
head -c "$(($(head -n 301 "$work/full/journal.jsonl" | wc -c) + 40))" "$work/full/journal.jsonl" >"$work/cut/journal.jsonl"
"$HEVSIM" tune "$work/t.tune.yaml" --out "$work/cut" --jobs 1 -q --resume
ok "a tune resumed from a journal cut mid-line exits 0" '[ $? -eq 0 ]'
ok "... and gives the uninterrupted best" '[ "$(best "$work/cut")" = "$(best "$work/full")" ]'
ok "... and its journal is whole JSON lines again" \
  "python3 -c \"import json,sys; [json.loads(l) for l in open(sys.argv[1])]\" '$work/cut/journal.jsonl'"
ok "... and as long as the uninterrupted one's" \
  '[ "$(wc -l <"$work/cut/journal.jsonl")" -eq "$(wc -l <"$work/full/journal.jsonl")" ]'
"$HEVSIM" tune "$work/t.tune.yaml" --out "$work/full" -q 2>"$work/err"
ok "tune refuses a used folder without --resume (exit 2)" '[ $? -eq 2 ] && grep -q -- "--resume" "$work/err"'
sed 's/min: 15, max: 27.5/min: 16, max: 27.5/' "$work/t.tune.yaml" >"$work/t2.tune.yaml"
"$HEVSIM" tune "$work/t2.tune.yaml" --out "$work/full" --resume -q 2>"$work/err"
ok "a changed tuning file does not resume another's journal (exit 2)" '[ $? -eq 2 ] && grep -q "another tuning file" "$work/err"'

# --- tune: bad files -------------------------------------------------------------------------
cat >"$work/bad.tune.yaml" <<YAML
hevsim_tune: 1
base: $paper/eec_1lap_cs_rule_based.yaml
parameters:
  - {key: strategy.soc_hihg_pct, min: 14, max: 17}
  - {key: strategy.operating_point_kw, min: 27, max: 15}
objective: energy.fuel_kwh
YAML
"$HEVSIM" tune "$work/bad.tune.yaml" --out "$work/bad" 2>"$work/err"
ok "a bad tuning file exits 2" '[ $? -eq 2 ]'
ok "... every error located, compiler-style" \
  'grep -q "bad.tune.yaml:4:[0-9]*: error: parameters\[0\].key" "$work/err" && grep -q "bad.tune.yaml:5:[0-9]*: error: parameters\[1\].max" "$work/err"'
ok "... and nothing was written" '[ ! -e "$work/bad" ]'
cat >"$work/metric.tune.yaml" <<YAML
hevsim_tune: 1
base: $paper/eec_1lap_cs_rule_based.yaml
parameters: [{key: strategy.operating_point_kw, min: 15, max: 27}]
objective: energy.fuel_kwhh
YAML
"$HEVSIM" tune "$work/metric.tune.yaml" --out "$work/metric" 2>"$work/err"
ok "a metric the summary lacks exits 2, located, with a suggestion" \
  '[ $? -eq 2 ] && grep -q "metric.tune.yaml:4:[0-9]*: error: objective: .*did you mean .energy.fuel_kwh." "$work/err"'
ok "... and nothing was written" '[ ! -e "$work/metric" ]'

# --- the shipped tuning files: every case valid, the metrics in the first baseline's summary ------
for f in "$SRC"/scenarios/tuning/*.tune.yaml; do
  "$HEVSIM" tune "$f" --check >"$work/out" 2>"$work/err"
  ok "$(basename "$f") validates" '[ $? -eq 0 ] && grep -q ": ok (" "$work/out"'
done
# --jobs as hevsim.tune's jobs=: 0 is every core, 4097 is refused (at most 4096 cases at once).
"$HEVSIM" tune "$SRC/scenarios/tuning/series_cs_thermostat.tune.yaml" --check --jobs 0 >/dev/null 2>&1
ok "tune --jobs 0 (every core) is taken" '[ $? -eq 0 ]'
"$HEVSIM" tune "$SRC/scenarios/tuning/series_cs_thermostat.tune.yaml" --check --jobs 4097 >/dev/null 2>"$work/err"
ok "tune --jobs 4097 is a usage error" '[ $? -eq 2 ] && grep -q -- "--jobs" "$work/err"'
finish
