#!/usr/bin/env bash
# The Slurm path end to end: brings up a throw-away single-node cluster (tools/slurm/single_node.sh),
# submits the paper matrix as a 4-shard job array plus the dependent merge
# (tools/slurm/submit_matrix.sh --wait) and checks the merged results equal a local unsharded run.
# Needs root and slurmctld, slurmd, sbatch, munged (tools/dev installs them). Without them it
# prints a SKIP line and exits 0 -- except under CI=true, where a missing prerequisite is a
# failure: CI must exercise this path, never pass it silently.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
missing=""
for b in slurmctld slurmd sbatch munged setpriv; do command -v "$b" >/dev/null || missing="$missing $b"; done
[ "$(id -u)" -eq 0 ] || missing="$missing (root)"
if [ -n "$missing" ]; then
  if [ "${CI:-}" = true ]; then
    echo "FAIL: Slurm test cannot run under CI=true: missing$missing (tools/dev installs slurmctld slurmd slurm-client munge)"
    echo "0 passed, 1 failed"
    exit 1
  fi
  echo "SKIP: Slurm test not run: missing$missing (apt-get install slurmctld slurmd slurm-client munge, run as root)"
  echo "0 passed, 0 failed, 1 skipped"
  exit 0
fi
work=$(mktemp -d)
chmod 755 "$work"
export HEVSIM_SLURM_DIR=$work/cluster
cleanup() { bash "$SRC/tools/slurm/single_node.sh" stop 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
norm() { norm_results "$1"; }
bash "$SRC/tools/slurm/single_node.sh" start >"$work/env" 2>"$work/start.err"; rc=$?
ok "cluster comes up" '[ $rc -eq 0 ]'
[ $rc -eq 0 ] || cat "$work/start.err"
eval "$(cat "$work/env")"
matrix=$SRC/scenarios/matrix/paper.yaml
bash "$SRC/tools/slurm/submit_matrix.sh" "$matrix" "$work/slurm" --shards 4 --hevsim "$HEVSIM" --wait >"$work/sub" 2>&1; rc=$?
cat "$work/sub"
ok "array + merge job succeed" '[ $rc -eq 0 ] && grep -q "^array=[0-9]" "$work/sub" && grep -q "^merge=[0-9]" "$work/sub"'
ok "4 shard outputs" '[ $(ls -d "$work"/slurm/shard-* | wc -l) -eq 4 ] && [ -s "$work/slurm/shard-3/results.json" ]'
ok "each shard ran a part" '! grep -q "\"shard\": \"all\"" "$work/slurm/shard-1/results.json"'
"$HEVSIM" matrix run "$matrix" --out "$work/local" -q 2>/dev/null; rc=$?
ok "local run" '[ $rc -eq 0 ]'
ok "Slurm merge == local unsharded run" '[ -n "$(norm "$work/local")" ] && [ "$(norm "$work/slurm")" = "$(norm "$work/local")" ]'
ok "case folders merged" '[ "$(ls "$work/slurm/cases")" = "$(ls "$work/local/cases")" ]'
finish
