#!/usr/bin/env bash
# The CLI-level fuzzer (tools/cli-fuzz) for a bounded time: mutations of the shipped scenarios and
# matrices, including anchors, aliases and extends, through validate, run and matrix validate.
# Zero findings (crashes, hangs, exit codes outside 0-2, unlocated errors, leftover outputs).
# HEVSIM_CLI_FUZZ_SECONDS (default 30) bounds it; HEVSIM_CLI_FUZZ_SEED repeats a run.
set -u
: "${HEVSIM:?}" "${SRC:?}"
secs=${HEVSIM_CLI_FUZZ_SECONDS:-30}
[ "$secs" = 0 ] && { echo "SKIP: HEVSIM_CLI_FUZZ_SECONDS=0"; exit 0; }
seed=()
[ -n "${HEVSIM_CLI_FUZZ_SEED:-}" ] && seed=(--seed "$HEVSIM_CLI_FUZZ_SEED")
/usr/bin/python3 "$SRC/tools/cli-fuzz" "$HEVSIM" "$SRC" "$secs" "${seed[@]}" --verbose
