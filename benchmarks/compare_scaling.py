"""Throughput of the comparison harness with the number of workers.

Run: ``python benchmarks/compare_scaling.py [--seeds 100] [--scenario NAME] [--workers 1 2] [--rounds 4] [--dask]``.

Runs ``evaluation.compare`` on one scenario over ``--seeds`` seeds (every estimator) with each
worker count, and prints the wall time, the throughput (cases per second) and the speed-up over
the first worker count (the anchor, measured in the same run). The seeds are split into
``--rounds`` batches and the worker counts take turns on each batch, so that a change in the
machine's load during the benchmark falls on all of them alike. Worker processes are started and
torn down inside each timing (a fresh ``ProcessPoolExecutor``, each worker importing the package
and compiling its numba kernels), as ``limbtrack compare`` does. With ``--dask`` the same run is
also timed on a local Dask cluster of as many worker processes as the largest ``--workers``.
The tables of all runs are checked to agree (except the wall-clock metrics).
"""

from __future__ import annotations

import argparse
import os
import time

import pandas as pd

from limbtrack.evaluation.compare import compare

TIMING = ("cost_us_per_sample", "latency_mean_ms", "latency_max_ms")


def _timed(**kwargs) -> tuple[float, float, pd.DataFrame]:
    """(wall s, CPU s of this process and its finished child processes, table)."""
    t0, start = os.times(), time.perf_counter()
    table = compare(**kwargs)
    wall, t1 = time.perf_counter() - start, os.times()
    cpu = (t1.user + t1.system + t1.children_user + t1.children_system) - (t0.user + t0.system + t0.children_user + t0.children_system)
    return wall, cpu, table


def _differences(a: pd.DataFrame, b: pd.DataFrame) -> str:
    """'none', or how many values differ between two tables (wall-clock metrics left out) and where."""
    keys = ["scenario", "seed", "estimator", "metric"]
    keep = lambda t: t[~t.metric.isin(TIMING)].set_index(keys).value  # noqa: E731
    both = pd.concat([keep(a), keep(b)], axis=1, keys=["a", "b"])
    diff = both[~((both.a == both.b) | (both.a.isna() & both.b.isna()))]
    if diff.empty:
        return "none"
    where = sorted({f"seed {s} {e}" for _, s, e, _ in diff.index})[:5]
    return f"{len(diff)} of {len(both)} values (e.g. {', '.join(where)})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100, help="seeds (cases) per run (default 100)")
    parser.add_argument("--scenario", default="z-line-occlusion-bmi160", help="harness scenario (default z-line-occlusion-bmi160)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts to time (default 1 2)")
    parser.add_argument("--rounds", type=int, default=4, help="batches the worker counts take turns on (default 4)")
    parser.add_argument("--dask", action="store_true", help="also time a local Dask cluster")
    args = parser.parse_args()

    print(f"compare: scenario {args.scenario}, {args.seeds} seeds, all estimators; {os.cpu_count()} CPU(s)")
    batches = [list(range(args.seeds))[k::args.rounds] for k in range(args.rounds)]
    executors = [(f"{n} local process(es)" if n > 1 else "1 (this process)", {"workers": n}) for n in args.workers]
    cluster = None
    if args.dask:
        from distributed import LocalCluster

        n = max(args.workers)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        executors.append((f"Dask LocalCluster, {n} worker process(es)", {"scheduler": cluster.scheduler_address}))
    walls = [0.0] * len(executors)
    cpus = [0.0] * len(executors)
    parts: list[list[pd.DataFrame]] = [[] for _ in executors]
    try:
        for batch in batches:
            for i, (_, kwargs) in enumerate(executors):
                wall, cpu, table = _timed(scenarios=[args.scenario], seeds=batch, **kwargs)
                walls[i] += wall
                cpus[i] += cpu
                parts[i].append(table)
    finally:
        if cluster is not None:
            cluster.close()
    rows = [(name, wall, cpu) for (name, _), wall, cpu in zip(executors, walls, cpus)]
    tables = [pd.concat(p).sort_values(["seed", "estimator", "metric"], kind="stable").reset_index(drop=True) for p in parts]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average (1 min) at the end: {load:.1f}")
    anchor = rows[0][1]
    print(f"{'executor':<40} {'wall s':>8} {'cases/s':>8} {'speed-up':>9} {'CPU s':>7} {'CPU/wall':>9}")
    for name, wall, cpu in rows:
        dask = name.startswith("Dask")  # its worker processes outlive each run: their CPU is not counted
        cpu_text = f"{'n/a':>7} {'n/a':>9}" if dask else f"{cpu:7.1f} {cpu / wall:9.2f}"
        print(f"{name:<40} {wall:8.1f} {args.seeds / wall:8.2f} {anchor / wall:9.2f} {cpu_text}")
    print("CPU/wall is the number of cores the run got; the speed-up is bounded by it when other jobs share the machine")
    for (name, _, _), table in zip(rows[1:], tables[1:]):
        print(f"values differing from the first run ({name}):", _differences(tables[0], table))


if __name__ == "__main__":
    main()
