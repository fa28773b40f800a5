#!/usr/bin/env bash
# Long runs: `hevsim run` of 1, 10, 100 and 1000 E&EC laps (scenarios/paper/eec_3lap_rule_based.yaml
# with cycle.laps), time series in full, thinned (every_n: 10) and not written (none): wall time,
# peak RSS, bytes written, and the writing rate (bytes / (wall full - wall none)). The 1000-lap run
# again with HEVSIM_THREADS=1 (the writer formats on the run's own thread) beside the default (on a
# thread of its own when there are two cores). Medians of REPEAT runs (default 3).
# Usage: bash bench/long_runs.sh [BUILD_DIR] (default: build)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
hevsim=$build/bin/hevsim
repeat=${REPEAT:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$hevsim" "$here/scenarios/paper/eec_3lap_rule_based.yaml" "$work" "$repeat" <<'PY'
import os, resource, shutil, statistics, subprocess, sys, time, json
hevsim, scenario, work, repeat = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def one(laps, output, threads=None):
    """Wall seconds, peak RSS (MiB) and timeseries.csv bytes of one run, measured in a child."""
    out = os.path.join(work, "out")
    shutil.rmtree(out, ignore_errors=True)  # outside the timed run: deleting 660 MB is not writing it
    env = dict(os.environ)
    if threads: env["HEVSIM_THREADS"] = str(threads)
    cmd = [hevsim, "run", scenario, "--set", f"cycle.laps={laps}", "--set", f"output.timeseries={output}",
           "--out", out, "-q"]
    probe = ("import resource,subprocess,sys,time,json;t=time.perf_counter();"
             "subprocess.run(sys.argv[1:],check=True,stdout=subprocess.DEVNULL);"
             "print(json.dumps([time.perf_counter()-t,resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss]))")
    r = subprocess.run(["/usr/bin/python3", "-c", probe] + cmd, env=env, check=True, capture_output=True, text=True)
    wall, rss_kib = json.loads(r.stdout)
    size = os.path.getsize(os.path.join(out, "timeseries.csv"))
    return wall, rss_kib / 1024.0, size

def median(laps, output, threads=None):
    runs = [one(laps, output, threads) for _ in range(repeat)]
    return statistics.median(r[0] for r in runs), max(r[1] for r in runs), runs[0][2]

print(f"hevsim run, E&EC laps (rule-based), medians of {repeat}; {os.cpu_count()} cores")
print(f"{'laps':>5} {'output':>8} {'wall s':>8} {'peak MiB':>9} {'csv MB':>9} {'write MB/s':>11}")
for laps in (1, 10, 100, 1000):
    res = {o: median(laps, o) for o in ("none", "every_n", "full")}
    for o in ("full", "every_n", "none"):
        wall, rss, size = res[o]
        rate = ""
        if o != "none" and wall > res["none"][0] and size > 1e6:
            rate = f"{size / 1e6 / (wall - res['none'][0]):.0f}"
        print(f"{laps:>5} {o:>8} {wall:>8.3f} {rss:>9.1f} {size / 1e6:>9.1f} {rate:>11}")
print()
print("1000 laps, full series: the writer on the run's thread (HEVSIM_THREADS=1) vs the default")
n1 = median(1000, "none", 1)
s1 = median(1000, "full", 1)
d = median(1000, "full")
n2 = median(1000, "none")
print(f"  HEVSIM_THREADS=1: wall {s1[0]:.3f} s (none {n1[0]:.3f} s), writing {s1[2] / 1e6 / max(1e-9, s1[0] - n1[0]):.0f} MB/s")
print(f"  default:          wall {d[0]:.3f} s (none {n2[0]:.3f} s), writing {d[2] / 1e6 / max(1e-9, d[0] - n2[0]):.0f} MB/s")
print(f"  ratio default / one thread (wall): {d[0] / s1[0]:.2f}")
PY
