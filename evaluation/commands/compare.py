"""``limbtrack compare``: run the comparison harness and write its table, summary and figures.

Writes into ``--out`` (default ``out/compare``):

- ``results.csv``: the tidy table (scenario, seed, estimator, metric, value) of ``evaluation.compare``;
- ``summary.md``: the estimators ranked per scenario, the paper's method marked, the paper's
  figures (7.8 mm, ~50 % fewer zero pixels, 1.2 s) beside the ones of this run;
- ``figures/*.png``: the comparison of all estimators per scenario (RMSE, and RMSE during
  occlusions), and paper figs. 8, 9 and 11 on seed 0 of z-line, z-line-occlusion and wrist-raise
  when those scenarios were run.

With no arguments it runs the default scenarios (every synthetic and semi-real one and four
UTD-MHAD trials) on the shipped data with 5 seeds on local worker processes. The output folder
is checked for writing before any work; every file is written under a temporary name and then
renamed, so an interrupted run leaves no half-written file; figures of an earlier run into the
same folder that this run does not redraw are removed.

Ctrl-C (SIGINT) or SIGTERM stops the run at once (the workers are killed): one line on stderr,
exit code 130 (143), the files of an earlier run kept, and the cases finished so far saved as
``results.partial.csv`` (removed again by the next complete run).
"""

from __future__ import annotations

import argparse
import shlex
import time
from pathlib import Path

from ..cli_io import check_output_folder, report_interrupt, write_atomic

PARTIAL_RESULTS = "results.partial.csv"
"""The table of the cases an interrupted run finished (the name says it is not a whole run)."""

FIGURE_CASES = {  # figure file -> (scenario, function name)
    "fig8_fused_z.png": ("z-line-bmi160", "fig8_fused_z"),
    "fig9_occlusion.png": ("z-line-occlusion-bmi160", "fig9_occlusion"),
    "fig11_wrist_3d.png": ("wrist-raise-bmi160", "fig11_wrist_3d"),
}


COMPARISON_FIGURES = {"rmse_mm": "comparison_rmse.png", "occluded_rmse_mm": "comparison_occluded_rmse.png"}
FIGURE_FILES = (*COMPARISON_FIGURES.values(), *FIGURE_CASES)
"""Every figure file the command writes (when its data are in the run)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``compare`` parser (its options on first use, ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "compare",
        help="run every estimator on the scenarios over seeds; write results.csv, summary.md and figures",
        description=__doc__.split("\n\n")[0].replace("``", ""),
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``compare``."""
    from ..compare import DEFAULT_SEEDS
    from ..estimator_runs import HARNESS_ESTIMATORS
    from ..harness_scenarios import DEFAULT_SCENARIOS, SCENARIO_GROUPS

    parser.add_argument("--scenario", nargs="+", action="extend", metavar="NAME", default=None,
                        help=f"harness scenarios (e.g. z-line-occlusion-bmi160, broad-14, utd-a9_s1_t1), base "
                             f"scenarios (x-move: both IMU presets) or groups ({', '.join(SCENARIO_GROUPS)}, all); "
                             f"default: the {len(DEFAULT_SCENARIOS)} default scenarios")
    parser.add_argument("--estimator", nargs="+", action="extend", metavar="NAME", default=None,
                        help=f"estimators (default all): {', '.join(HARNESS_ESTIMATORS)}")
    parser.add_argument("--utd-root", type=Path, default=None, metavar="DIR",
                        help="a UTD-MHAD folder (Inertial/, Skeleton/; e.g. the whole data set): its right-wrist "
                             "trials are the real group (utd-<trial>) instead of the shipped ones; without "
                             "--scenario, the run is that group")
    parser.add_argument("--seeds", type=int, default=DEFAULT_SEEDS, metavar="N",
                        help=f"seeds 0..N-1 per scenario (default {DEFAULT_SEEDS})")
    parser.add_argument("--out", type=Path, default=Path("out/compare"), metavar="DIR",
                        help="output folder (default out/compare; created)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: the CPU count; 1 runs in this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the tasks on the Dask cluster at ADDRESS (e.g. tcp://127.0.0.1:8786); "
                             "needs pip install 'limbtrack[dask]'")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def command_line(args: argparse.Namespace) -> str:
    """The ``limbtrack compare`` command that repeats this run (options given, in a fixed order)."""
    from ..compare import DEFAULT_SEEDS

    parts = ["limbtrack", "compare"]
    if args.scenario:
        parts += ["--scenario", *args.scenario]
    if args.estimator:
        parts += ["--estimator", *args.estimator]
    if args.utd_root is not None:
        parts += ["--utd-root", str(args.utd_root)]
    if args.seeds != DEFAULT_SEEDS:
        parts += ["--seeds", str(args.seeds)]
    parts += ["--out", str(args.out)]
    if args.workers is not None:
        parts += ["--workers", str(args.workers)]
    if args.scheduler is not None:
        parts += ["--scheduler", args.scheduler]
    return " ".join(shlex.quote(p) for p in parts)


def _figures(table, names: tuple[str, ...], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import figures
    from ..estimator_runs import run_all
    from ..figure_style import save_figure
    from ..harness_scenarios import build_case

    written = []

    def save(fig, name: str) -> None:
        path = out / "figures" / name
        save_figure(fig, path, write=write_atomic)  # a 300 dpi PNG and a vector PDF beside it
        plt.close(fig)
        written.append(path)

    for metric, name in COMPARISON_FIGURES.items():
        if (table.metric == metric).any():
            save(figures.comparison_figure(table, metric), name)
    ran = set(names)
    for file, (scenario, fn) in FIGURE_CASES.items():
        if scenario in ran:
            case = build_case(scenario, 0)
            save(getattr(figures, fn)(case, run_all(case)), file)
    return written


def save_partial(out: Path, stop: KeyboardInterrupt, total: int) -> str:
    """Write the finished cases an interrupted ``compare`` carries (``stop.partial``) to
    ``out/results.partial.csv``; returns the sentence the interrupt line ends with."""
    partial = getattr(stop, "partial", None)
    if partial is None or partial.empty:
        said = "no case had finished, nothing saved"
        if (out / PARTIAL_RESULTS).exists():  # an older interrupted run's: it must not pass for this one's
            (out / PARTIAL_RESULTS).unlink()
            said += f" (the {PARTIAL_RESULTS} of an earlier interrupted run removed)"
    else:
        cases = len(partial[["scenario", "seed"]].drop_duplicates())
        path = write_atomic(out / PARTIAL_RESULTS, lambda tmp: partial.to_csv(tmp, index=False, float_format="%.6g"))
        said = f"the {cases} of {total} case(s) finished are in {path} (a partial run)"
    if (out / "results.csv").exists():
        said += "; the earlier results.csv is left as it was"
    return said


def run(args: argparse.Namespace) -> int:
    """Validate everything, check the output folder, run, write; returns 0 (130/143 when interrupted)."""
    from ..compare import check_seeds, compare
    from ..estimator_runs import check_estimators
    from ..executors import check_workers
    from ..harness_scenarios import resolve_scenarios
    from ..summary import depth_zero_reduction, write_summary

    utd_root = None if args.utd_root is None else str(args.utd_root)
    names = resolve_scenarios(args.scenario, utd_root)
    estimators = check_estimators(args.estimator)
    seeds = check_seeds(args.seeds)
    if args.scheduler is None:
        check_workers(args.workers)
    out: Path = check_output_folder(args.out, subfolders=("figures",))
    command = command_line(args)
    start = time.perf_counter()
    try:
        table = compare(names, estimators, seeds, workers=args.workers, scheduler=args.scheduler,
                        progress=not args.quiet, utd_root=utd_root)
    except KeyboardInterrupt as stop:
        return report_interrupt("compare", stop, save_partial(out, stop, len(names) * len(seeds)))
    wall = time.perf_counter() - start
    if table.empty:
        raise ValueError("no estimator could run on the scenarios given: " + "; ".join(table.attrs.get("problems", [])[:5]))
    write_atomic(out / "results.csv", lambda tmp: table.to_csv(tmp, index=False, float_format="%.6g"))
    (out / PARTIAL_RESULTS).unlink(missing_ok=True)  # an earlier interrupted run's cases must not pass for this run's
    figs = [] if args.no_figures else _figures(table, names, out)
    for name in FIGURE_FILES:  # a figure this run did not draw must not pass for one of its own
        stale = out / "figures" / name
        if stale not in figs:
            stale.unlink(missing_ok=True)
            stale.with_suffix(".pdf").unlink(missing_ok=True)  # and the vector copy save_figure writes beside it
    zero = depth_zero_reduction() if any(n.startswith(("x-move", "z-line", "wrist-raise")) for n in names) else None
    text = write_summary(table, command, wall, seeds, zero_reduction=zero, problems=table.attrs.get("problems", []),
                         figures=[p.relative_to(out).as_posix() for p in figs], utd_root=utd_root)
    write_atomic(out / "summary.md", lambda tmp: tmp.write_text(text, encoding="utf-8"))
    total = time.perf_counter() - start
    print(f"limbtrack compare: {len(table)} values from {len(names)} scenario(s) x {len(seeds)} seed(s) "
          f"in {wall:.1f} s (harness), {total:.1f} s in all")
    print(f"  {out / 'results.csv'}\n  {out / 'summary.md'}" + "".join(f"\n  {p}" for p in figs))
    return 0
