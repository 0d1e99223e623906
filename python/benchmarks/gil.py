"""The GIL is released while kneesim runs: the same flexion runs, on one thread and then split
over two threads. With the GIL released, two threads on two cores take about half the time.
Second measure: how much pure-Python work another thread gets done while a run is going (about
all of it with a free core; none if the run held the GIL).

    python python/benchmarks/gil.py [--runs 8] [--dt 2e-5]

Not a test (timings depend on the machine and its load); it prints the wall times, the
speed-up and the other thread's share.
"""

from __future__ import annotations

import argparse
import os
import threading
import time

import kneesim


def wall(threads: int, runs: int, params: kneesim.Params) -> float:
    """Wall time [s] of `runs` flexion runs spread over `threads` threads."""
    per = [runs // threads + (i < runs % threads) for i in range(threads)]

    def work(n: int) -> None:
        for _ in range(n):
            kneesim.flexion(params)

    pool = [threading.Thread(target=work, args=(n,)) for n in per]
    start = time.perf_counter()
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    return time.perf_counter() - start


def python_rate(seconds: float, during=None) -> float:
    """Iterations per second of a pure-Python loop on a second thread, alone for `seconds` or
    while `during()` runs on this thread."""
    stop = threading.Event()
    count = [0]

    def spin() -> None:
        n = 0
        while not stop.is_set():
            n += 1
        count[0] = n

    t = threading.Thread(target=spin)
    start = time.perf_counter()
    t.start()
    if during is None:
        time.sleep(seconds)
    else:
        during()
    stop.set()
    t.join()
    return count[0] / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8, help="flexion runs in all (default 8)")
    ap.add_argument("--dt", type=float, default=2e-5, help="trajectory.dt_s (default 2e-5 s)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many (default 3)")
    args = ap.parse_args()
    params = kneesim.Params({"trajectory.dt_s": args.dt})
    samples = len(kneesim.flexion(params)["time"])
    print(
        f"kneesim {kneesim.__version__}: {args.runs} flexion runs of {samples} samples "
        f"(dt = {args.dt:g} s), {os.cpu_count()} cores, best of {args.repeat}"
    )
    one = min(wall(1, args.runs, params) for _ in range(args.repeat))
    two = min(wall(2, args.runs, params) for _ in range(args.repeat))
    print(f"1 thread : {one:7.3f} s ({one / args.runs * 1e3:6.1f} ms per run)")
    print(f"2 threads: {two:7.3f} s ({two / args.runs * 1e3:6.1f} ms per run)")
    print(f"speed-up : {one / two:5.2f}x (2.00x is perfect on 2 free cores; 1.00x: GIL held)")
    alone = python_rate(one / args.runs * 4)
    during = python_rate(0.0, lambda: [kneesim.flexion(params) for _ in range(4)])
    print(
        f"another Python thread during runs: {during / alone:5.0%} of its speed alone "
        f"(0 % if the runs held the GIL)"
    )


if __name__ == "__main__":
    main()
