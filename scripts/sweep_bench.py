#!/usr/bin/env python3
"""Runs per second of a sweep in-process, on 1 Dask worker and on 2, and the scaling ratio.

    python scripts/sweep_bench.py [CASE] [--runs 24] [--t-final 20] [--workers 1,2] [--out bench.json]

Times the same runs in one process run (see mmdyn.sweep.bench); prints a table and, with
--out, writes the numbers (and the machine's description and load) as JSON.
"""

import argparse
import sys

if __name__ == "__main__":
    from mmdyn import io
    from mmdyn.sweep.bench import benchmark, format_benchmark

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "case", nargs="?", default="omni", help="omni (default), diff-circle, diff-lemniscate, diff-lissajous"
    )
    p.add_argument("--runs", type=int, default=24, help="timed runs per mode (default 24)")
    p.add_argument("--t-final", type=float, default=20.0, help="length of each run in s (default 20)")
    p.add_argument("--workers", default="1,2", help="LocalCluster sizes to time (default 1,2)")
    p.add_argument("--no-in-process", action="store_true", help="skip the in-process baseline")
    p.add_argument("--out", help="write the result as JSON here")
    a = p.parse_args()
    res = benchmark(
        a.case,
        runs=a.runs,
        t_final=a.t_final,
        workers=[int(w) for w in a.workers.split(",")],
        in_process=not a.no_in_process,
    )
    print(format_benchmark(res))
    if a.out:
        io.write_json(a.out, res)
    sys.exit(0 if res["identical_metrics"] else 1)
