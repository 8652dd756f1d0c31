#!/usr/bin/env python3
"""Campaign throughput (runs/s) on this machine, one campaign per path, in the same run:

  1. local: ``quadland.sweep`` on the local rayon pool (one thread per core);
  2. ``concurrent.futures.ProcessPoolExecutor(max_workers=W)``;
  3. a Dask ``LocalCluster(n_workers=W, threads_per_worker=1)``, through
     ``Client.get_executor()``.

Each executor path is timed from the call to the returned dict, with the pool or cluster
already started and warmed (one small campaign first, so that every worker has imported
quadland); the start-up itself is reported separately. The per-run overhead of a path is
(its wall time − the local wall time) / n, which is the cost of the executor (pickling the
TOML and the result arrays, scheduling, the merge) when both use the same cores. Every
path's result is checked equal to the local one.

Usage (from the repository root, with the test venv):
  .venv/bin/python benches/sweep_executors.py [--n 2000] [--workers 2] [--repeat 3]
      [--scenario fig6-oscillating] [--chunk-size N]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import time

import numpy as np

import quadland


def identical(a: dict, b: dict) -> bool:
    for k in a:
        x, y = a[k], b[k]
        if x.dtype != y.dtype or x.shape != y.shape:
            return False
        if x.dtype == object:
            if list(x) != list(y):
                return False
        elif not np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
            return False
    return list(a) == list(b)


def best_of(repeat: int, fn) -> tuple:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="runs per campaign")
    ap.add_argument("--workers", type=int, default=2, help="executor workers")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many")
    ap.add_argument("--scenario", default="fig6-oscillating")
    ap.add_argument("--chunk-size", type=int, default=None, help="None: quadland's default")
    a = ap.parse_args()

    print(f"machine: {platform.processor() or platform.machine()}, nproc {os.cpu_count()}, "
          f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print(f"scenario {a.scenario}, n = {a.n}, seed 1, best of {a.repeat}, "
          f"chunk_size {a.chunk_size or 'default'}")

    def run(executor=None):
        return quadland.sweep(a.scenario, a.n, seed=1, executor=executor,
                              chunk_size=a.chunk_size)

    rows = []
    t_local, ref = best_of(a.repeat, run)
    rows.append(("local rayon (one thread per core)", t_local, 0.0, True))

    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(max_workers=a.workers) as ex:
        quadland.sweep(a.scenario, a.workers * 2, seed=1, executor=ex, chunk_size=1)
        start = time.perf_counter() - t0
        t, got = best_of(a.repeat, lambda: run(ex))
    rows.append((f"ProcessPoolExecutor, {a.workers} workers (start-up {start:.2f} s)",
                 t, start, identical(ref, got)))

    try:
        import distributed
    except ImportError:
        print("dask: `distributed` is not installed; skipped")
    else:
        t0 = time.perf_counter()
        with distributed.LocalCluster(n_workers=a.workers, threads_per_worker=1,
                                      processes=True, dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            ex = client.get_executor()
            quadland.sweep(a.scenario, a.workers * 2, seed=1, executor=ex, chunk_size=1)
            start = time.perf_counter() - t0
            t, got = best_of(a.repeat, lambda: run(ex))
        rows.append((f"Dask LocalCluster, {a.workers} workers (start-up {start:.2f} s)",
                     t, start, identical(ref, got)))

    print()
    print("| path | wall, s | runs/s | overhead per run vs local | identical |")
    print("|---|---:|---:|---:|---|")
    for name, t, _, same in rows:
        over = (t - t_local) / a.n * 1e3
        print(f"| {name} | {t:.2f} | {a.n / t:.0f} | "
              f"{'—' if t is t_local else f'{over:+.2f} ms'} | {'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
