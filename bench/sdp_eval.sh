#!/usr/bin/env bash
# docs/sdp.md's evaluation: trains the two SDP policies (scenarios/sdp/*.sdp.yaml, on UDDS, HWFET
# and the 10-15 mode) into out/sdp/, runs scenarios/matrix/sdp.yaml (SDP, rule-based, ECMS and DP
# on the paper vehicle in CS and on the parallel example, on training and held-out cycles) into
# OUT (default out/sdp/matrix) and prints the SOC-corrected fuel table and the targets' figures.
#   bench/sdp_eval.sh [BUILD_DIR] [OUT] [PAPER_TRAINING]
# PAPER_TRAINING (default scenarios/sdp/paper_cs.sdp.yaml) is the paper vehicle's training file,
# e.g. scenarios/sdp/paper_cs_wide.sdp.yaml (docs/sdp.md#wider-training); its policy is written to
# out/sdp/paper_cs.policy, where the matrix's SDP scenarios read it.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/sdp/matrix}
paper_training=${3:-scenarios/sdp/paper_cs.sdp.yaml}
hevsim=$build/bin/hevsim
[ -x "$hevsim" ] || { echo "sdp_eval: build first ($hevsim missing)" >&2; exit 2; }
mkdir -p out/sdp
"$hevsim" sdp train "$paper_training" --out out/sdp/paper_cs.policy --force -q
"$hevsim" sdp train scenarios/sdp/parallel_cs.sdp.yaml --out out/sdp/parallel_cs.policy --force -q
rm -rf "$out"
# Why not set -e here: a failed case (see docs/sdp.md) is reported in the table, not fatal.
"$hevsim" matrix run scenarios/matrix/sdp.yaml --out "$out" -q || true
python3 bench/sdp_table.py "$out/results.csv"
