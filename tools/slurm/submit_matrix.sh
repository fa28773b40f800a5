#!/usr/bin/env bash
# Submits a scenario matrix to Slurm: a job array with one task per shard
# (`hevsim matrix run MATRIX --shard K/N --resume --out OUT/shard-K`) and a merge job that starts
# after every task succeeded (afterok) and writes OUT/results.csv, OUT/results.json, OUT/cases/.
#
#   tools/slurm/submit_matrix.sh MATRIX OUT [--shards N] [--jobs J] [--hevsim PATH] [--wait]
#                                [-- extra sbatch options...]
#
# A shard whose cases failed (hevsim exit 1) still counts as a successful task: its failures are
# results, recorded in its results.json, and the merge (which exits 1 then) reports them. A
# configuration or plugin error (exit 2/3) fails the task, and the merge is then cancelled
# (--kill-on-invalid-dep). --resume lets a requeued task keep the cases it finished.
# Prints "array=<job id> merge=<job id>"; with --wait, waits for the merge and exits with its code.
set -euo pipefail

usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 2 ] || usage
matrix=$1 out=$2
shift 2
shards=4 jobs=1 wait=0
hevsim=${HEVSIM:-$(command -v hevsim || true)}
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --hevsim) hevsim=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --) shift; extra=("$@"); break ;;
    *) usage ;;
  esac
done
[ -n "$hevsim" ] && [ -x "$hevsim" ] || { echo "submit_matrix: hevsim not found (give --hevsim PATH or set HEVSIM)" >&2; exit 2; }
case $shards in '' | *[!0-9]* | 0) echo "submit_matrix: --shards needs a number >= 1" >&2; exit 2 ;; esac
hevsim=$(readlink -f "$hevsim")
mkdir -p "$out/logs"
out=$(readlink -f "$out")

# Validate first, so that a broken matrix fails here and not in N tasks.
"$hevsim" matrix validate "$matrix" >/dev/null

q() { printf '%q' "$1"; }
array=$(sbatch --parsable --job-name=hevsim-matrix --array="0-$((shards - 1))" --cpus-per-task="$jobs" \
  --output="$out/logs/shard-%a.out" "${extra[@]}" \
  --wrap "$(q "$hevsim") matrix run $(q "$matrix") --out $(q "$out")/shard-\$SLURM_ARRAY_TASK_ID --shard \$SLURM_ARRAY_TASK_ID/$shards --jobs $jobs --resume; rc=\$?; [ \$rc -le 1 ] || exit \$rc")
array=${array%%;*}
dirs=""
for k in $(seq 0 $((shards - 1))); do dirs="$dirs $(q "$out/shard-$k")"; done
wait_opt=()
[ "$wait" -eq 1 ] && wait_opt=(--wait)
echo "array=$array"
set +e
merge=$(sbatch --parsable --job-name=hevsim-matrix-merge --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$out/logs/merge.out" "${wait_opt[@]}" "${extra[@]}" \
  --wrap "$(q "$hevsim") matrix merge $(q "$out")$dirs")
rc=$?
set -e
echo "merge=${merge%%;*}"
[ "$wait" -eq 1 ] || [ $rc -eq 0 ] || exit $rc
exit $rc
