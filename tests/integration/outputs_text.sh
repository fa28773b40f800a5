#!/usr/bin/env bash
# What hevsim writes reads back the same elsewhere (issue 13): scenario.resolved.yaml loads in a
# YAML 1.1 reader (PyYAML) with every number a number, equal to the value given, and validates
# against the schemas; summary.json stays valid JSON when a name holds invalid UTF-8; a CSV with a
# UTF-8 byte-order mark gives the same run as one without.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
PY=/usr/bin/python3

# Numbers in the forms YAML 1.1 reads as strings (1e+01, 1e-4, -.5 ...), and words it reads as
# booleans, given through --set and in the scenario file.
cat >"$work/s.yaml" <<EOS
hevsim: 1
name: "ON"
description: "yes"
extends: $SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml
vehicle: {crr: 9e-3, mass_kg: 28E2}
EOS
"$HEVSIM" run "$work/s.yaml" --out "$work/r" -q --set simulation.time_step_s=1e+0 --set battery.initial_soc_pct=.1399e2 \
  --set strategy.soc_high_pct=1.7E1 --set simulation.accessory_load_kw=5e-1; rc=$?
ok "run with exponent-form numbers: exit 0" '[ $rc -eq 0 ]'
ok "scenario.resolved.yaml: PyYAML reads every number as a number, equal to the value given, and the words as strings" \
  '"$PY" - "$work/r/scenario.resolved.yaml" <<PYEOF
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
want = {("simulation", "time_step_s"): 1.0, ("battery", "initial_soc_pct"): 13.99, ("strategy", "soc_high_pct"): 17.0,
        ("simulation", "accessory_load_kw"): 0.5, ("vehicle", "crr"): 0.009, ("vehicle", "mass_kg"): 2800.0}
for (a, b), v in want.items():
    got = d[a][b]
    assert isinstance(got, (int, float)) and not isinstance(got, bool) and got == v, (a, b, repr(got))
assert d["name"] == "ON" and d["description"] == "yes", (d["name"], d["description"])
def walk(x, path):
    if isinstance(x, dict):
        for k, v in x.items(): walk(v, path + "." + str(k))
    elif isinstance(x, list):
        for i, v in enumerate(x): walk(v, path + "[%d]" % i)
    elif isinstance(x, str):
        try:
            float(x)
        except ValueError:
            return
        raise AssertionError("a number read as a string at " + path + ": " + x)
walk(d, "")
PYEOF'
ok "scenario.resolved.yaml (read by PyYAML) validates against the schemas" \
  '"$PY" - "$work/r/scenario.resolved.yaml" "$SRC/schemas" <<PYEOF
import json, pathlib, sys, yaml, jsonschema
doc = yaml.safe_load(open(sys.argv[1]))
base = pathlib.Path(sys.argv[2])
store = {f.resolve().as_uri(): json.loads(f.read_text()) for f in base.rglob("*.json")}
root_uri = (base / "scenario.schema.json").resolve().as_uri()
root = store[root_uri]
errs = list(jsonschema.Draft202012Validator(root, resolver=jsonschema.RefResolver(base_uri=root_uri, referrer=root, store=store)).iter_errors(doc))
assert not errs, [e.message[:200] for e in errs[:3]]
PYEOF'
"$HEVSIM" run "$work/r/scenario.resolved.yaml" --out "$work/r2" -q; rc=$?
ok "the resolved scenario runs again to the same summary" '[ $rc -eq 0 ] && "$PY" -c "
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
a[\"scenario\"].pop(\"file\"); b[\"scenario\"].pop(\"file\")
assert a == b" "$work/r/summary.json" "$work/r2/summary.json"'

# Names from the file system need not be UTF-8: a scenario file named so (no `name:`) names the
# run in summary.json, which must stay valid JSON.
bad=$(printf '%s/sc\xff\xfeenario.yaml' "$work")
printf 'hevsim: 1\ncycle: {type: cycle.standard, name: udds}\nvehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n' >"$bad"
"$HEVSIM" run "$bad" --out "$work/u" -q; rc=$?
ok "a scenario file whose name is not UTF-8: exit 0" '[ $rc -eq 0 ]'
ok "... and summary.json is valid (strict UTF-8) JSON, the bad bytes replaced" '"$PY" -c "
import json, sys
s = json.loads(open(sys.argv[1], \"rb\").read().decode(\"utf-8\"))
assert s[\"scenario\"][\"name\"] == \"sc\ufffd\ufffdenario\", s[\"scenario\"]
" "$work/u/summary.json"'
# Inside a YAML file invalid UTF-8 is an error at its place.
printf 'hevsim: 1\nname: caf\xe9\ncycle: {type: cycle.standard, name: udds}\n' >"$work/latin1.yaml"
"$HEVSIM" validate "$work/latin1.yaml" 2>"$work/err"; rc=$?
ok "a Latin-1 byte in a scenario: exit 2 at its line and column" '[ $rc -eq 2 ] && grep -q "latin1.yaml:2:10: error: not valid UTF-8 (byte .xe9)" "$work/err"'

# A UTF-8 byte-order mark before a CSV header is not part of the first column name.
printf 'time_s,speed_mps\n0,0\n10,10\n20,12\n30,0\n' >"$work/plain_trace.csv"
printf '\xef\xbb\xbftime_s,speed_mps\r\n0,0\r\n10,10\r\n20,12\r\n30,0\r\n' >"$work/bom_trace.csv"
for f in plain_trace bom_trace; do
  "$HEVSIM" run "$SRC/scenarios/cycles/udds.yaml" --out "$work/$f" -q --set "cycle={type: cycle.csv, file: $work/$f.csv}"
done
ok "a CSV with a byte-order mark and CRLF lines: the same run as without" \
  '[ -s "$work/bom_trace/summary.json" ] && cmp -s "$work/plain_trace/timeseries.csv" "$work/bom_trace/timeseries.csv"'

finish
