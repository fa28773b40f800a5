#!/usr/bin/env bash
# The SDP's two time targets (docs/sdp.md):
#  1. training the paper vehicle's policy (scenarios/sdp/paper_cs.sdp.yaml: 200 SOC points x 100
#     driving-state bins x the gen-set's 6 controls x 11 modes) on THREADS threads (default 2):
#     the trainer's own report (model, solve, total seconds), median of REPEATS trainings;
#  2. the online strategy's cost: whole-process wall time of `hevsim run` with strategy.sdp (and
#     with decision: lookahead) against
#     the same vehicle with the shipped rule-based strategy, on LAPS laps of LA92 (default 200,
#     about 80 h of driving, so that the steps outweigh the process start) without a time series,
#     median of REPEATS runs each, as a ratio. Both runs include process start, plugin loading and
#     validation; the SDP run also reads its policy. The ratio is of whole runs: the plant's work
#     differs too, as the two strategies drive the gen-set differently.
#   bench/sdp_train.sh [BUILD_DIR]      (default: build; the machine's load average is printed)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
hevsim=$build/bin/hevsim
threads=${THREADS:-2}
repeats=${REPEATS:-5}
laps=${LAPS:-200}
[ -x "$hevsim" ] || { echo "sdp_train: build first ($hevsim missing)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "sdp_train: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), median of $repeats"

for i in $(seq "$repeats"); do
  "$hevsim" sdp train scenarios/sdp/paper_cs.sdp.yaml --out "$work/paper_cs.policy" --force -j "$threads" --json -q \
    >"$work/train$i.json"
done
python3 - "$work" "$repeats" "$threads" <<'EOF'
import json, statistics as st, sys
work, n, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3]
r = [json.load(open(f"{work}/train{i}.json")) for i in range(1, n + 1)]
a = r[0]
med = lambda k: st.median(x[k] for x in r)
print(f"training paper_cs: {a['soc_points']} SOC points x {a['bins']} bins ({a['driving_states']} visited) x "
      f"{a['controls']} controls x {a['modes']} modes, {a['iterations']} iterations, {threads} threads: "
      f"model {med('model_seconds'):.2f} s, solve {med('solve_seconds'):.2f} s, total {med('total_seconds'):.2f} s "
      f"(target < 10 s)")
EOF

cycle="{type: cycle.composite, segments: [{type: cycle.standard, name: la92}], laps: $laps}"
run_median() {  # scenario [policy] -> median wall seconds
  local scen=$1 i s e
  shift
  for i in $(seq "$repeats"); do
    s=$(date +%s%N)
    "$hevsim" run "$scen" --out "$work/run" --force -q --set "cycle=$cycle" --set output.timeseries=none "$@"
    e=$(date +%s%N)
    echo $(((e - s) / 1000))
  done | sort -n | awk '{a[NR]=$1} END {printf "%.4f\n", a[int((NR+1)/2)]/1e6}'
}
rb=$(run_median scenarios/sdp/paper_cs_rule_based.yaml)
sdp=$(run_median scenarios/sdp/paper_cs_sdp.yaml --set "strategy.policy=$work/paper_cs.policy")
la=$(run_median scenarios/sdp/paper_cs_sdplookahead.yaml --set "strategy.policy=$work/paper_cs.policy")
python3 -c "
rb, sdp, la = $rb, $sdp, $la
print(f'online, paper vehicle, {$laps} laps of LA92: rule-based {rb:.3f} s, sdp {sdp:.3f} s, ratio {sdp / rb:.3f} '
      f'(+{100 * (sdp / rb - 1):.1f} %; target < +10 %); sdp lookahead {la:.3f} s, ratio {la / rb:.3f}')"
# The strategy's own share of the SDP run (its decide() and the policy's reading), where perf is
# installed and allowed: what the ratio above leaves to the plant.
if command -v perf >/dev/null && perf record -o "$work/perf.data" -q -- "$hevsim" run scenarios/sdp/paper_cs_sdp.yaml \
  --out "$work/run" --force -q --set "cycle=$cycle" --set output.timeseries=none \
  --set "strategy.policy=$work/paper_cs.policy" 2>/dev/null; then
  perf report -i "$work/perf.data" --no-children --sort symbol --stdio 2>/dev/null |
    awk '/SdpStrategy|hevsim_sdp::/ {gsub("%", "", $1); s += $1} END {printf "strategy.sdp own share of the SDP run (perf): %.1f %%\n", s}'
else
  echo "strategy.sdp own share: perf not available"
fi
