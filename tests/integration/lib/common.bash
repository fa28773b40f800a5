# Shared by the CLI tests in tests/integration/*.sh (sourced, not a test itself).
# Sourcing it starts the counters (n checks, fail failures) that ok and finish use.
fail=0 n=0

# make_work: $work, a temporary folder removed when the test exits (scripts that need more at exit
# set their own trap instead).
make_work() {
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
}

# finish: prints the counts; its status (the script's last command) is the test's verdict.
finish() {
  echo "$((n - fail)) passed, $fail failed"
  [ "$fail" -eq 0 ]
}

# ok NAME EXPR: counts a check; EXPR is evaluated, a false result is a reported failure. EXPR sees
# in $? the status of the command before `ok` (e.g. ok "exits 2" '[ $? -eq 2 ]').
ok() {
  local last=$?
  n=$((n + 1))
  if ! { (exit "$last"); eval "$2"; }; then fail=$((fail + 1)); echo "FAIL $1"; fi
}

# norm_results DIR: a matrix output's results.json and results.csv without their timing fields
# (seconds, wall_seconds, run_seconds; the csv's last column): what must be identical between
# runs that should agree.
norm_results() {
  python3 - "$1" <<'PY'
import csv, json, sys, os
d = sys.argv[1]
j = json.load(open(os.path.join(d, "results.json")))
j.pop("wall_seconds", None)
j.pop("run_seconds", None)
for r in j["cases"]:
    r.pop("seconds", None)
print(json.dumps(j))
for row in csv.reader(open(os.path.join(d, "results.csv"))):
    print(row[:-1])
PY
}

# nan_vehicle_scenario FILE: a UDDS run whose vehicle (vehicle.fixture_nan of
# tests/fixtures/bad_plugins) returns NaN wheel power at step 7: a plugin fault outside the step loop.
nan_vehicle_scenario() {
  cat >"$1" <<EOS
hevsim: 1
plugin_paths: [$BUILD/tests/bad_plugins/faulty]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.fixture_nan, bad_step: 7}
EOS
}
