#!/usr/bin/env bash
# The worst case of each input limit (docs/reliability.md) is refused, or handled, within 512 MiB
# of address space and 10 s of CPU time: each command runs under `ulimit -v` and `ulimit -t`, so a
# case that needs more is killed (or fails to allocate) and the check fails; nothing here times a
# command. The Python limits are held to the same in python/tests/test_bad_inputs.py.
set -u
: "${HEVSIM:?}" "${SRC:?}"
. "$SRC/tests/integration/lib/common.bash"
make_work
# Why: the address-space limit counts what malloc reserves per thread (64 MiB arenas), not what is used.
export MALLOC_ARENA_MAX=2

# limited OUT ERR CMD...: CMD under 512 MiB of address space and 10 s of CPU; its exit status.
limited() {
  local out=$1 err=$2
  shift 2
  (ulimit -v $((512 * 1024)) && ulimit -t 10 && exec "$@") >"$out" 2>"$err"
}

# The limit itself holds a command to it: 1 GiB is more than a child under it may take.
limited /dev/null "$work/err" python3 -c 'b = bytearray(1 << 30)'
ok "a command under the limit cannot take 1 GiB" '[ $? -ne 0 ] && grep -q MemoryError "$work/err"'

base='vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
cycle: {type: cycle.standard, name: udds}'

# --- value trees (YAML files, --set values) ---------------------------------------------------
# Nodes: an alias bomb of 10 levels of 10 uses each (10^10 nodes when expanded; the limit is 100 000).
{
  echo "hevsim: 1"
  echo "$base"
  echo "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"
  for i in $(seq 1 9); do
    p=$((i - 1))
    echo "a$i: &a$i [*a$p, *a$p, *a$p, *a$p, *a$p, *a$p, *a$p, *a$p, *a$p, *a$p]"
  done
  echo "description: *a9"
} >"$work/bomb.yaml"
limited /dev/null "$work/err" "$HEVSIM" validate "$work/bomb.yaml"
ok "alias bomb: refused at 100000 nodes" '[ $? -eq 2 ] && grep -q "more than 100000 YAML nodes" "$work/err"'

# Text: one anchored string of 60 000 characters used 1000 times (60 MB when expanded; 32 MiB limit).
python3 - "$work/text.yaml" "$base" <<'PY'
import sys
with open(sys.argv[1], "w") as f:
    f.write("hevsim: 1\n" + sys.argv[2] + "\n")
    f.write("s: &s " + "x" * 60000 + "\n")
    f.write("description: [" + ", ".join(["*s"] * 1000) + "]\n")
PY
limited /dev/null "$work/err" "$HEVSIM" validate "$work/text.yaml"
ok "anchored long string: refused at 32 MiB of text" '[ $? -eq 2 ] && grep -q "more than 32 MiB of text" "$work/err"'

# Items: a list of 10 001 (limit 10 000), in a file of its size limit's order.
python3 -c "print('hevsim: 1'); print('''$base'''); print('description: [' + ','.join(['1'] * 10001) + ']')" >"$work/items.yaml"
limited /dev/null "$work/err" "$HEVSIM" validate "$work/items.yaml"
ok "list of 10001 items: refused" '[ $? -eq 2 ] && grep -q "a list of 10001 items, more than the limit of 10000" "$work/err"'

# Depth: 100 000 nested flow lists (limit 64).
python3 -c "print('hevsim: 1'); print('''$base'''); print('description: ' + '[' * 100000 + ']' * 100000)" >"$work/deep.yaml"
limited /dev/null "$work/err" "$HEVSIM" validate "$work/deep.yaml"
ok "100000 nested lists: refused" '[ $? -eq 2 ] && grep -q "nested more than 64 levels deep" "$work/err"'

# A file just under the size limit (1 MiB) of one-character list items (513 000 of them): the node
# limit, not memory.
python3 -c "
import sys
sys.stdout.write('hevsim: 1\n' + '''$base''' + '\n' + 'description:\n' + ('- [' + ','.join(['1'] * 9000) + ']\n') * 57)" >"$work/big.yaml"
limited /dev/null "$work/err" "$HEVSIM" validate "$work/big.yaml"
ok "1 MiB of small items: refused at 100000 nodes" '[ $? -eq 2 ] && grep -q "more than 100000 YAML nodes" "$work/err"'

# --set: a value of 60 000 list items (what one command-line argument can hold, 128 KiB).
printf 'hevsim: 1\n%s\n' "$base" >"$work/ok.yaml"
big_set="description=[$(python3 -c "print(','.join(['1'] * 60000))")]"
limited /dev/null "$work/err" "$HEVSIM" validate "$work/ok.yaml" --set "$big_set"
ok "--set of 60000 items: refused" '[ $? -eq 2 ] && grep -q "a list of 60000 items, more than the limit of 10000" "$work/err"'

# --- results files: at the case and value limits, inside the 64 MiB size limit ------------------
# 10 000 cases (the case limit) of 40 metrics (the value limit's 500 000 allows that), each row
# with an error text long enough that the file is 60 MiB: compare with itself, merge as one shard.
python3 - "$work/r" <<'PY'
import json, os, sys
d = sys.argv[1]
os.makedirs(os.path.join(d, "cases"))
ids = ["c%05d" % i for i in range(10000)]
metrics = ["m%02d" % k for k in range(40)]
rows = [{"id": i, "status": "failed", "error": "e" * 5600, "overrides": {"x": "1"}, "seconds": 0.1,
         "metrics": {m: None for m in metrics}} for i in ids]
j = {"hevsim_matrix_results": 1, "matrix": "m.yaml", "case_ids": ids, "metrics": metrics,
     "tolerances": {"default": {"abs": 0, "rel": 1e-9}, "metrics": {}}, "shard": "all",
     "counts": {"cases": 10000, "ok": 0, "failed": 10000, "with_warnings": 0}, "cases": rows}
with open(os.path.join(d, "results.json"), "w") as f:
    json.dump(j, f)
PY
size=$(stat -c %s "$work/r/results.json")
ok "the results file is between 56 and 64 MiB" '[ "$size" -gt $((56 << 20)) ] && [ "$size" -lt $((64 << 20)) ]'
limited "$work/out" "$work/err" "$HEVSIM" matrix compare "$work/r" "$work/r"
ok "compare of two results files at the limits: done" '[ $? -eq 0 ]'
limited "$work/out" "$work/err" "$HEVSIM" matrix merge "$work/merged" "$work/r"
ok "merge of a results file at the limits: done (failed cases, exit 1)" '[ $? -eq 1 ] && [ -s "$work/merged/results.json" ]'

# Past the case limit: 370 000 rows of 54 MiB are refused while they are counted.
python3 - "$work/many" <<'PY'
import json, os, sys
d = sys.argv[1]
os.makedirs(d)
rows = ",".join('{"id":"c%06d","status":"ok","error":"","overrides":{},"metrics":{"m":1.0},"seconds":0.1}' % i
                for i in range(370000))
with open(os.path.join(d, "results.json"), "w") as f:
    f.write('{"hevsim_matrix_results":1,"matrix":"m.yaml","case_ids":["c000000"],"metrics":["m"],'
            '"tolerances":{"default":{"abs":0,"rel":1e-9},"metrics":{}},"shard":"all","counts":{},"cases":[' + rows + ']}')
PY
limited "$work/out" "$work/err" "$HEVSIM" matrix compare "$work/many" "$work/many"
ok "370000 rows: refused" '[ $? -eq 2 ] && grep -q "more than the 10000 cases a matrix may have" "$work/err"'
limited "$work/out" "$work/err" "$HEVSIM" matrix merge "$work/m2" "$work/many"
ok "370000 rows: merge refuses them" '[ $? -eq 2 ] && [ ! -e "$work/m2" ]'

# --- data files: a cycle CSV at its size limit -----------------------------------------------
python3 - "$work/cycle.csv" <<'PY'
import sys
with open(sys.argv[1], "w") as f:
    f.write("time_s,speed_mps\n")
    i = 0
    while f.tell() < (64 << 20) - 64:
        f.write("%d,%.6f\n" % (i, (i % 600) / 30.0))
        i += 1
PY
printf 'hevsim: 1\nvehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\ncycle: {type: cycle.csv, file: cycle.csv}\n' >"$work/csv.yaml"
limited "$work/out" "$work/err" "$HEVSIM" validate "$work/csv.yaml"
ok "a cycle CSV of 64 MiB (3.9 million rows): read, refused at the interval limit" '[ $? -eq 2 ] && grep -q "intervals of 1 s, more than the limit of 2000000" "$work/err"'
finish
