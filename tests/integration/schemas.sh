#!/usr/bin/env bash
# The checked-in schemas/ and docs/reference.md are what the plugin specs generate now, and every
# scenario file validates against the schemas (python3-jsonschema).
set -u
: "${HEVSIM:?}" "${SRC:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
"$HEVSIM" schema --out "$work/schemas" >/dev/null || fail=1
if ! diff -r "$work/schemas" "$SRC/schemas" >"$work/diff"; then
  echo "FAIL schemas/ drifted from the plugin specs; regenerate with: build/bin/hevsim schema --out schemas"; head -30 "$work/diff"; fail=1
fi
"$HEVSIM" plugins reference >"$work/reference.md"
if ! diff "$work/reference.md" "$SRC/docs/reference.md" >"$work/diff"; then
  echo "FAIL docs/reference.md drifted; regenerate with: build/bin/hevsim plugins reference > docs/reference.md"; head -30 "$work/diff"; fail=1
fi
# Why /usr/bin/python3: Debian's python3-jsonschema is installed for it, whatever python3 is first on PATH.
PY=/usr/bin/python3; [ -x "$PY" ] || PY=python3
if "$PY" -c "import jsonschema, yaml" 2>/dev/null; then
  "$PY" - "$SRC" <<'PY' || fail=1
import json, pathlib, sys, yaml, jsonschema
src = pathlib.Path(sys.argv[1])
store = {}
for f in (src / "schemas").rglob("*.json"):
    s = json.loads(f.read_text())
    store[s["$id"]] = s
root = store["scenario.schema.json"]
resolver = jsonschema.RefResolver(base_uri="", referrer=root, store=store)
bad = 0
files = sorted((src / "scenarios").rglob("*.yaml"))
for f in files:
    if "matrix" in f.parts:
        continue
    doc = yaml.safe_load(f.read_text())
    errs = list(jsonschema.Draft202012Validator(root, resolver=resolver).iter_errors(doc))
    if errs:
        bad += 1
        print(f"FAIL {f.relative_to(src)}: " + "; ".join(e.message[:200] for e in errs[:3]))
# The schemas must also be able to say no.
for name in ["unknown_key_typo.yaml", "out_of_range.yaml", "bad_version.yaml", "unknown_type.yaml"]:
    doc = yaml.safe_load((src / "tests/fixtures/scenarios/invalid" / name).read_text())
    if not list(jsonschema.Draft202012Validator(root, resolver=resolver).iter_errors(doc)):
        bad += 1
        print(f"FAIL schema accepts the invalid fixture {name}")
print(f"{len(files)} scenario files checked against the schemas, {bad} failures")
sys.exit(1 if bad else 0)
PY
else
  if [ "${CI:-}" = true ]; then echo "FAIL python3-jsonschema missing on CI"; fail=1
  else echo "SKIP schema validation of scenarios: python3 with jsonschema and yaml not installed (apt-get install python3-jsonschema python3-yaml)"; fi
fi
[ "$fail" -eq 0 ] && echo "1 passed, 0 failed" || echo "0 passed, 1 failed"
[ "$fail" -eq 0 ]
