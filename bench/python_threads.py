#!/usr/bin/env python3
"""Two hevsim.run calls in Python threads vs one after the other (the GIL is released while a run
and a DP solve go on). Prints the ratio; not a test (the machine's load decides the figure).
A DP run alone takes every core (strategy.dp's threads); two at once share them, so the ratio
that shows the GIL released is the one with HEVSIM_THREADS=1.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_threads.py [SCENARIO] [REPEATS]
"""
import os
import statistics
import sys
import threading
import time

import hevsim

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SCEN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(SRC, "scenarios", "paper", "eec_3lap_dp_cs.yaml")
REPEATS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
hevsim.set_log_level(-1)  # strategy.dp's warnings about controls it drops, once per run


def sequential():
    hevsim.run(SCEN)
    hevsim.run(SCEN)


def threaded():
    ts = [threading.Thread(target=hevsim.run, args=(SCEN,)) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()


def median(fn):
    fn()
    ts = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


seq, thr = median(sequential), median(threaded)
print(f"{os.path.basename(SCEN)}, {os.cpu_count()} cores, median of {REPEATS}:")
print(f"  two runs in sequence: {seq * 1e3:.1f} ms; in two threads: {thr * 1e3:.1f} ms; threads / sequence = {thr / seq:.2f}")
