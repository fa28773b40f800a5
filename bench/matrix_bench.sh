#!/usr/bin/env bash
# Cases per second of the paper suite (scenarios/matrix/paper.yaml) with --jobs 1 and --jobs 2,
# and the parallel efficiency  E = (cases/s at jobs 2) / (2 * cases/s at jobs 1).
# Two figures: end to end (process start, plugin loading, validating every case, running, writing
# results) and the run phase alone (the thread pool; results.json `run_seconds`). Each is the
# median of REPEATS runs (default 7). The machine's load average is printed: other processes on
# the 2 cores lower the jobs 2 figure. Outputs go to a temporary folder under BENCH_TMP (default
# /tmp); files are written atomically (no fsync unless HEVSIM_FSYNC=1), so on a disk the figure includes some I/O.
# With /dev/shm present the suite is measured there too (memory-backed: CPU-bound figure).
#   bench/matrix_bench.sh [BUILD_DIR]      (default: build; MATRIX=file benches another matrix)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
hevsim=$build/bin/hevsim
matrix=${MATRIX:-scenarios/matrix/paper.yaml}
repeats=${REPEATS:-7}
work=""
trap '[ -n "$work" ] && rm -rf "$work"' EXIT
[ -x "$hevsim" ] || { echo "matrix_bench: build first ($hevsim missing)" >&2; exit 2; }
measure() {  # jobs -> "end_to_end_s run_s cases" (medians)
  local j=$1 i
  for i in $(seq "$repeats"); do
    rm -rf "$work/out"
    local s e
    s=$(date +%s.%N)
    "$hevsim" matrix run "$matrix" --out "$work/out" --jobs "$j" -q 2>/dev/null
    e=$(date +%s.%N)
    python3 -c "import json,sys; r=json.load(open('$work/out/results.json')); print($e-$s, r['run_seconds'], len(r['cases']))"
  done | python3 -c "
import sys, statistics as st
rows = [list(map(float, l.split())) for l in sys.stdin]
print(st.median(r[0] for r in rows), st.median(r[1] for r in rows), int(rows[0][2]))"
}
echo "matrix_bench: $matrix, median of $repeats runs, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
bases=("${BENCH_TMP:-/tmp}")
[ -d /dev/shm ] && [ -w /dev/shm ] && [ -z "${BENCH_TMP:-}" ] && bases+=(/dev/shm)
for base in "${bases[@]}"; do
  work=$(mktemp -d -p "$base")
  read -r e1 r1 n <<<"$(measure 1)"
  read -r e2 r2 _ <<<"$(measure 2)"
  # Free cores: two independent --jobs 1 processes side by side, against one alone.
  pair=$(for i in $(seq "$repeats"); do
    rm -rf "$work/a" "$work/b" "$work/c"
    s=$(date +%s.%N)
    "$hevsim" matrix run "$matrix" --out "$work/a" -q 2>/dev/null &
    "$hevsim" matrix run "$matrix" --out "$work/b" -q 2>/dev/null
    wait
    m=$(date +%s.%N)
    "$hevsim" matrix run "$matrix" --out "$work/c" -q 2>/dev/null
    e=$(date +%s.%N)
    echo "$s $m $e"
  done | python3 -c "
import sys, statistics as st
r = [list(map(float, l.split())) for l in sys.stdin]
print(st.median((b - a) / (c - b) for a, b, c in r))")
  rm -rf "$work"
  work=""
  python3 - "$base" "$n" "$e1" "$r1" "$e2" "$r2" "$pair" <<'PY'
import sys
base = sys.argv[1]
n, e1, r1, e2, r2, pair = int(sys.argv[2]), *map(float, sys.argv[3:])
print(f"outputs in {base}: {n} cases")
print(f"  end to end  jobs 1: {n/e1:8.1f} cases/s   jobs 2: {n/e2:8.1f} cases/s   efficiency {(n/e2)/(2*n/e1):.2f}")
print(f"  run phase   jobs 1: {n/r1:8.1f} cases/s   jobs 2: {n/r2:8.1f} cases/s   efficiency {(n/r2)/(2*n/r1):.2f}")
print(f"  machine: two independent --jobs 1 runs side by side took {pair:.2f}x one alone (1.00 = two free cores, 2.00 = one)")
PY
done
