#!/usr/bin/env bash
# Every file in tests/fixtures/scenarios/invalid states, in its leading "# error:" comment lines,
# diagnostics that `hevsim run` must print. Each must exit 2 with compiler-style messages and
# leave no output directory behind.
set -u
: "${HEVSIM:?}" "${SRC:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0 n=0
for f in "$SRC"/tests/fixtures/scenarios/invalid/*.yaml; do
  n=$((n + 1))
  name=$(basename "$f" .yaml)
  out="$work/out_$name"
  "$HEVSIM" run "$f" --out "$out" >"$work/stdout" 2>"$work/stderr"
  rc=$?
  problems=""
  [ "$rc" -eq 2 ] || problems+=" exit=$rc (want 2);"
  [ -e "$out" ] && problems+=" output directory was created;"
  ls -a "$work" | grep -q "^\.out_$name" && problems+=" temporary output left behind;"
  grep -Eq '^[^ ]+:[0-9]+(:[0-9]+)?: error: ' "$work/stderr" || problems+=" no compiler-style 'file:line:col: error:' line;"
  expected=0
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
    sed 's/^/    | /' "$work/stderr"
  fi
done
echo "$((n - fail)) passed, $fail failed"
[ "$n" -ge 15 ] || { echo "only $n fixtures (want >= 15)"; exit 1; }
[ "$fail" -eq 0 ]
