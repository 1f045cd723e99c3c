"""The comparison harness: scenarios x estimators x seeds -> one tidy table.

``compare(scenarios, estimators, seeds)`` builds every (scenario, seed) ``Case``
(``evaluation.harness_scenarios``), runs every estimator on it (``evaluation.estimator_runs``),
scores each result with every metric plugin (``evaluation.metrics``) and returns a
``pandas.DataFrame`` with one row per value: columns ``scenario, seed, estimator, metric, value``.

One task is one (scenario, seed): it runs where the executor puts it (``evaluation.executors``:
this process, local worker processes, or a Dask cluster), and the table does not depend on
which (the tasks are seeded and independent; only the timing metrics ``cost_us_per_sample`` and
``latency_*_ms``, being wall-clock measurements, vary from run to run).
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import as_completed
from typing import IO, Iterable, Sequence

import pandas as pd

from .estimator_runs import HARNESS_ESTIMATORS, check_estimators, run_estimator
from .executors import make_executor
from .harness_scenarios import build_case, resolve_scenarios
from .metrics import score

COLUMNS = ("scenario", "seed", "estimator", "metric", "value")
"""Columns of the tidy result table."""
DEFAULT_SEEDS = 5
"""Seeds per scenario when none are given (0-4): the default scenarios then take about 30 s on two
free cores, and stay under 5 minutes on two cores shared with several other jobs."""


def check_seeds(seeds: int | Iterable[int]) -> tuple[int, ...]:
    """Seeds from a count N (0..N-1) or an iterable of non-negative integers."""
    if isinstance(seeds, bool):
        raise ValueError(f"seeds: expected a count or a list of seeds, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ValueError(f"seeds: expected at least 1 seed, got {seeds}")
        return tuple(range(seeds))
    try:
        out = tuple(dict.fromkeys(int(s) for s in seeds))
    except (TypeError, ValueError):
        raise ValueError(f"seeds: expected a count or a list of non-negative integers, got {seeds!r}") from None
    if not out or min(out) < 0:
        raise ValueError(f"seeds: expected a non-empty list of non-negative integers, got {seeds!r}")
    return out


def _reason(err: Exception) -> str:
    """The message of an expected refusal (``ValueError``), or the type and message of anything else."""
    return str(err) if type(err) is ValueError else f"{type(err).__name__}: {err}"


def run_case(scenario: str, seed: int, estimators: Sequence[str], utd_root: str | None = None) -> tuple[list[tuple], list[str]]:
    """One task: build the case (``utd_root``: ``harness_scenarios.scenario_registry``), run and
    score every estimator.

    Returns (rows, problems): rows ``(scenario, seed, estimator, metric, value)`` and one line per
    estimator (or case) that could not run, with the reason (a ``ValueError``'s message; any other
    exception with its type, so that a failure is visible in the summary without sinking the run).
    """
    try:
        case = build_case(scenario, seed, utd_root)
    except Exception as err:  # one bad case must not sink the run: it is reported in summary.md
        return [], [f"{scenario} seed {seed}: case not built: {_reason(err)}"]
    rows: list[tuple] = []
    problems: list[str] = []
    for name in estimators:
        try:
            result = run_estimator(name, case)
        except Exception as err:  # reported, as above; the other estimators still run
            problems.append(f"{scenario} seed {seed} {name}: {_reason(err)}")
            continue
        rows += [(scenario, seed, name, metric, float(value)) for metric, value in score(case, result).items()]
    return rows, problems


class Progress:
    """A plain one-line progress bar on a stream (stderr by default)."""

    def __init__(self, total: int, stream: IO[str] | None = None, width: int = 30, label: str = "compare") -> None:
        self.total, self.done, self.width, self.label = total, 0, width, label
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.closed = False

    def close(self) -> None:
        """End the bar's line now (the run stopped early); later steps draw nothing."""
        if not self.closed and 0 < self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()
        self.closed = True

    def step(self, what: str = "") -> None:
        """One more task finished."""
        if self.closed:
            return
        self.done += 1
        filled = int(round(self.width * self.done / max(self.total, 1)))
        elapsed = time.perf_counter() - self.start
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {elapsed:5.1f} s {what[:40]:<40}")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


def compare(scenarios: Sequence[str] | str | None = None, estimators: Sequence[str] | str | None = None,
            seeds: int | Iterable[int] = DEFAULT_SEEDS, workers: int | None = None, scheduler: str | None = None,
            progress: bool | IO[str] = False, utd_root: str | None = None) -> pd.DataFrame:
    """Run the harness; returns the tidy table (``COLUMNS``).

    Parameters
    ----------
    scenarios : harness scenario names or groups (``evaluation.harness_scenarios.resolve_scenarios``);
        None runs ``DEFAULT_SCENARIOS``.
    estimators : names from ``HARNESS_ESTIMATORS``; None runs all.
    seeds : a count N (seeds 0..N-1) or the seeds themselves.
    workers : local worker processes (1 = this process; None, the default, = the CPU count).
    scheduler : a Dask scheduler address; the tasks run there instead (``workers`` is ignored).
    progress : True (stderr) or a text stream for a progress bar; False for none.
    utd_root : a UTD-MHAD folder whose right-wrist trials are the real group instead of the shipped
        ones (``harness_scenarios.scenario_registry``); with ``scheduler``, a path the workers see.

    Notes
    -----
    The table's ``attrs["problems"]`` lists every case or estimator that could not run, with why
    (e.g. the paper's IMU method on a recording that does not start at rest).

    Interrupted (``KeyboardInterrupt``: Ctrl-C, or SIGTERM through the command line), the
    workers are stopped at once and the exception, re-raised, carries ``partial``: the same table
    for the cases finished so far.
    """
    names = resolve_scenarios(scenarios, utd_root)
    ests = check_estimators(estimators)
    seed_list = check_seeds(seeds)
    tasks = [(s, seed) for s in names for seed in seed_list]
    bar = None
    if progress:
        bar = Progress(len(tasks), None if progress is True else progress)
    pending: list = []  # every submitted future
    results: dict = {}  # future -> (rows, problems); one store per case, so an interrupt never half-adds one
    with make_executor(workers, scheduler) as executor:
        try:
            for s, seed in tasks:
                future = executor.submit(run_case, s, seed, ests, utd_root)
                pending.append(future)
                if bar is not None:  # called when the task ends (at once for the serial executor)
                    future.add_done_callback(lambda f, what=f"{s} seed {seed}": bar.step(what))
                if future.done():  # the serial executor ran it: keep its rows should the run stop later
                    results[future] = future.result()
            for future in as_completed(pending):
                results[future] = future.result()
        except KeyboardInterrupt as stop:  # closed before the executor cancels the rest (their callbacks)
            if bar is not None:
                bar.close()
            for future in pending:  # finished before the interrupt but not yet collected: theirs too
                if future not in results and future.done() and not future.cancelled() \
                        and future.exception() is None:
                    results[future] = future.result()
            stop.partial = tidy_table(results.values(), names)
            raise
    return tidy_table(results.values(), names)


def tidy_table(case_results: Iterable[tuple[list[tuple], list[str]]], names: Sequence[str]) -> pd.DataFrame:
    """The result table (``COLUMNS``) of ``run_case`` results (rows, problems), sorted by scenario
    (in ``names`` order), seed, estimator (``HARNESS_ESTIMATORS`` order) and metric;
    ``attrs["problems"]`` the sorted problems."""
    case_results = list(case_results)
    rows = [row for case_rows, _ in case_results for row in case_rows]
    problems = [p for _, case_problems in case_results for p in case_problems]
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    order = {n: i for i, n in enumerate(names)}
    est_order = {n: i for i, n in enumerate(HARNESS_ESTIMATORS)}
    table = table.sort_values(["scenario", "seed", "estimator", "metric"],
                              key=lambda col: col.map(order) if col.name == "scenario"
                              else col.map(est_order) if col.name == "estimator" else col,
                              kind="stable").reset_index(drop=True)
    table.attrs["problems"] = sorted(problems)
    return table


__all__ = ["COLUMNS", "DEFAULT_SEEDS", "compare", "check_seeds", "run_case", "tidy_table", "Progress"]
