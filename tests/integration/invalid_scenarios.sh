#!/usr/bin/env bash
# The bad-input catalogue. Every file in tests/fixtures/scenarios/invalid (run with `hevsim run`)
# and tests/fixtures/matrix/invalid (run with `hevsim matrix validate`, and `matrix run`) states in
# its leading comment lines what must happen:
#   # error: TEXT        TEXT must appear in stderr (one line each, at least one)
#   # exit: N            expected exit code (default 2, a configuration error)
#   # unreadable: PATH   run a copy of the fixture, with PATH beside it (relative to the fixture;
#                        "." = the fixture itself) made unreadable (chmod 000)
# Exit 2 must come with compiler-style `file:line[:col]: error:` lines; exit 1 with "run failed".
# Nothing may be left behind: no output directory, no temporary one.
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
  local kind=$1 f=$2 name want_rc=2 unreadable="" line
  name=$kind.$(basename "$f" .yaml)
  local out="$work/out_$name"
  while IFS= read -r line; do
    case "$line" in
      "# exit: "*) want_rc=${line#"# exit: "} ;;
      "# unreadable: "*) unreadable=${line#"# unreadable: "} ;;
      "#"*) ;;
      *) break ;;
    esac
  done <"$f"
  local target=$f runner=()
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
    runner=("${as_user[@]}")
    out="$d/out"
  fi
  n=$((n + 1))
  if [ "$kind" = scenario ]; then
    "${runner[@]}" "$HEVSIM" run "$target" --out "$out" >"$work/stdout" 2>"$work/stderr"
  else
    "${runner[@]}" "$HEVSIM" matrix validate "$target" >"$work/stdout" 2>"$work/stderr"
  fi
  local rc=$? problems=""
  [ "$rc" -eq "$want_rc" ] || problems+=" exit=$rc (want $want_rc);"
  if [ "$kind" = matrix ] && [ "$rc" -eq 2 ]; then
    # `matrix run` validates first too: the same exit and no results directory.
    "$HEVSIM" matrix run "$target" --out "$out" >/dev/null 2>&1
    local rc2=$?
    [ "$rc2" -eq 2 ] || problems+=" matrix run exit=$rc2 (want 2);"
  fi
  [ -e "$out" ] && problems+=" output directory was created;"
  ls -aR "$work" 2>/dev/null | grep -q "^\.out" && problems+=" temporary output left behind;"
  if [ "$unreadable" = . ]; then
    # Nothing of an unreadable file can be pointed at: `file: error:` without a line.
    grep -Eq '^[^ ]+: error: ' "$work/stderr" || problems+=" no 'file: error:' line;"
  elif [ "$want_rc" -eq 2 ]; then
    grep -Eq '^[^ ]+:[0-9]+(:[0-9]+)?: error: ' "$work/stderr" || problems+=" no compiler-style 'file:line:col: error:' line;"
  elif [ "$want_rc" -eq 1 ]; then
    grep -q "run failed" "$work/stderr" || problems+=" no 'run failed' line;"
  fi
  local expected=0 want
  while IFS= read -r line; do
    case "$line" in
      "# error: "*) expected=$((expected + 1)); want=${line#"# error: "}
        grep -qF -- "$want" "$work/stderr" || problems+=" missing diagnostic '$want';" ;;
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

for f in "$SRC"/tests/fixtures/scenarios/invalid/*.yaml; do run_fixture scenario "$f"; done
for f in "$SRC"/tests/fixtures/matrix/invalid/*.yaml; do run_fixture matrix "$f"; done
echo "$((n - fail)) passed, $fail failed, $skipped skipped"
[ "$n" -ge 40 ] || { echo "only $n fixtures (want >= 40)"; exit 1; }
[ "$fail" -eq 0 ]
