#!/usr/bin/env bash
# The bad-input catalogue. Every file in tests/fixtures/scenarios/invalid (run with `hevsim run`)
# and tests/fixtures/matrix/invalid (run with `hevsim matrix validate`, and `matrix run`) states in
# its leading comment lines what must happen:
#   # error: TEXT        TEXT must appear in stderr (one line each, at least one)
#   # absent: TEXT       TEXT must not appear in stderr (what an error must not echo)
#   # exit: N            expected exit code (default 2, a configuration error)
#   # command: validate  run `hevsim validate` instead of `hevsim run`
#   # set: key=value     passed as --set (one line each)
#   # unreadable: PATH   run a copy of the fixture, with PATH beside it (relative to the fixture;
#                        "." = the fixture itself) made unreadable (chmod 000)
#   # fifo: NAME         run a copy of the fixture with a FIFO called NAME beside it
#   # sparse: NAME SIZE  run a copy of the fixture with a sparse file NAME of SIZE (truncate -s) beside it
# tests/fixtures/results/invalid/*.json are damaged or hostile matrix results; each has its
# expectations in NAME.json.expect (same lines) and is given to `matrix compare` as the results,
# as the baseline, and to `matrix merge`.
# Exit 2 must come with compiler-style `file:line[:col]: error:` lines (results files: a
# `hevsim matrix: error: FILE: ...` line); exit 1 with "run failed". Every command runs under a
# 60 s timeout (a hang fails). Nothing may be left behind: no output directory, no temporary one.
set -u
: "${HEVSIM:?}" "${SRC:?}"
work=$(mktemp -d)
trap 'chmod -R u+rwX "$work" 2>/dev/null; rm -rf "$work"' EXIT
chmod 755 "$work"
fail=0 n=0 skipped=0
# Root reads files whatever their mode: run the unreadable cases as an unprivileged user then.
as_user=()
if [ "$(id -u)" -eq 0 ]; then
  if command -v setpriv >/dev/null && id nobody >/dev/null 2>&1; then
    as_user=(setpriv --reuid=nobody --regid="$(id -g nobody)" --clear-groups --)
  else
    as_user=(none)
  fi
fi

run_fixture() {  # kind (scenario|matrix) fixture
  local kind=$1 f=$2 name want_rc=2 unreadable="" fifo="" sparse="" command=run line
  local sets=()
  name=$kind.$(basename "$f" .yaml)
  local out="$work/out_$name"
  while IFS= read -r line; do
    case "$line" in
      "# exit: "*) want_rc=${line#"# exit: "} ;;
      "# unreadable: "*) unreadable=${line#"# unreadable: "} ;;
      "# fifo: "*) fifo=${line#"# fifo: "} ;;
      "# sparse: "*) sparse=${line#"# sparse: "} ;;
      "# command: "*) command=${line#"# command: "} ;;
      "# set: "*) sets+=(--set "${line#"# set: "}") ;;
      "#"*) ;;
      *) break ;;
    esac
  done <"$f"
  local target=$f runner=(timeout 60)
  if [ -n "$fifo$sparse" ]; then
    local d="$work/case_$name"
    mkdir -p "$d" && cp "$f" "$d/"
    target="$d/$(basename "$f")"
    [ -n "$fifo" ] && mkfifo "$d/$fifo"
    # shellcheck disable=SC2086
    [ -n "$sparse" ] && truncate -s ${sparse#* } "$d/${sparse%% *}"
    out="$d/out"
  fi
  if [ -n "$unreadable" ]; then
    if [ "${as_user[0]:-}" = none ]; then
      skipped=$((skipped + 1)); echo "SKIP $name: running as root without setpriv"; return
    fi
    local d="$work/case_$name"
    mkdir -p "$d" && chmod 755 "$d"
    cp "$f" "$d/" && chmod 644 "$d/$(basename "$f")"
    target="$d/$(basename "$f")"
    if [ "$unreadable" = . ]; then
      chmod 000 "$target"
    else
      printf 'time_s,speed_mps\n0,0\n1,1\n2,1\n' >"$d/$unreadable"
      chmod 000 "$d/$unreadable"
    fi
    runner=(timeout 60 "${as_user[@]}")
    out="$d/out"
  fi
  n=$((n + 1))
  if [ "$kind" = scenario ] && [ "$command" = validate ]; then
    "${runner[@]}" "$HEVSIM" validate "$target" "${sets[@]}" >"$work/stdout" 2>"$work/stderr"
  elif [ "$kind" = scenario ]; then
    "${runner[@]}" "$HEVSIM" run "$target" --out "$out" "${sets[@]}" >"$work/stdout" 2>"$work/stderr"
  else
    "${runner[@]}" "$HEVSIM" matrix validate "$target" >"$work/stdout" 2>"$work/stderr"
  fi
  local rc=$? problems=""
  [ "$rc" -eq "$want_rc" ] || problems+=" exit=$rc (want $want_rc);"
  if [ "$kind" = matrix ] && [ "$rc" -eq 2 ]; then
    # `matrix run` validates first too: the same exit and no results directory.
    timeout 60 "$HEVSIM" matrix run "$target" --out "$out" >/dev/null 2>&1
    local rc2=$?
    [ "$rc2" -eq 2 ] || problems+=" matrix run exit=$rc2 (want 2);"
  fi
  [ -e "$out" ] && problems+=" output directory was created;"
  ls -aR "$work" 2>/dev/null | grep -q "^\.out" && problems+=" temporary output left behind;"
  if [ "$unreadable" = . ]; then
    # Nothing of an unreadable file can be pointed at: `file: error:` without a line.
    grep -Eq '^[^ ]+: error: ' "$work/stderr" || problems+=" no 'file: error:' line;"
  elif [ "$want_rc" -eq 2 ]; then
    # (A --set value is located in its own text: `<--set key=value>:1:7: error: ...`.)
    grep -Eq '^([^ ]+|<--set .*>):[0-9]+(:[0-9]+)?: error: ' "$work/stderr" || problems+=" no compiler-style 'file:line:col: error:' line;"
  elif [ "$want_rc" -eq 1 ]; then
    grep -q "run failed" "$work/stderr" || problems+=" no 'run failed' line;"
  fi
  check_expectations "$f" "$name" "$problems"
}

check_expectations() {  # expectation-file name problems-so-far: the # error: / # absent: lines
  local f=$1 name=$2 problems=$3 expected=0 want line
  while IFS= read -r line; do
    case "$line" in
      "# error: "*) expected=$((expected + 1)); want=${line#"# error: "}
        grep -qF -- "$want" "$work/stderr" || problems+=" missing diagnostic '$want';" ;;
      "# absent: "*) want=${line#"# absent: "}
        grep -qF -- "$want" "$work/stderr" && problems+=" echoes '$want';" ;;
      "#"*) ;;
      *) break ;;
    esac
  done <"$f"
  [ "$expected" -gt 0 ] || problems+=" fixture states no '# error:' line;"
  if [ -n "$problems" ]; then
    fail=$((fail + 1))
    echo "FAIL $name:$problems"
    sed 's/^/    | /' "$work/stderr" | head -20
  fi
}

# A damaged or hostile results file: refused (exit 2, the file named) as results, as a baseline
# and as a shard to merge; nothing written.
good=$work/good_results
timeout 60 "$HEVSIM" matrix run "$SRC/tests/fixtures/matrix/small.yaml" --out "$good" -q 2>/dev/null ||
  { echo "FAIL: the good results for the results fixtures"; fail=$((fail + 1)); }
run_results_fixture() {
  local f=$1 name want_rc=2 line problems="" mode rc
  name=results.$(basename "$f" .json)
  while IFS= read -r line; do
    case "$line" in "# exit: "*) want_rc=${line#"# exit: "} ;; esac
  done <"$f.expect"
  for mode in results baseline merge; do
    n=$((n + 1))
    case $mode in
      results) timeout 60 "$HEVSIM" matrix compare "$f" "$good" >"$work/stdout" 2>"$work/stderr" ;;
      baseline) timeout 60 "$HEVSIM" matrix compare "$good" "$f" >"$work/stdout" 2>"$work/stderr" ;;
      merge) timeout 60 "$HEVSIM" matrix merge "$work/merged_$name" "$f" >"$work/stdout" 2>"$work/stderr" ;;
    esac
    rc=$?
    problems=""
    [ "$rc" -eq "$want_rc" ] || problems+=" $mode: exit=$rc (want $want_rc);"
    grep -qF "hevsim matrix: error: $f" "$work/stderr" || problems+=" $mode: the file is not named;"
    [ -e "$work/merged_$name" ] && problems+=" merge created its output;"
    check_expectations "$f.expect" "$name ($mode)" "$problems"
  done
}

for f in "$SRC"/tests/fixtures/scenarios/invalid/*.yaml; do run_fixture scenario "$f"; done
for f in "$SRC"/tests/fixtures/matrix/invalid/*.yaml; do run_fixture matrix "$f"; done
for f in "$SRC"/tests/fixtures/results/invalid/*.json; do run_results_fixture "$f"; done
echo "$((n - fail)) passed, $fail failed, $skipped skipped"
[ "$n" -ge 150 ] || { echo "only $n fixtures (want >= 150)"; exit 1; }
[ "$fail" -eq 0 ]
