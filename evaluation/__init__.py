"""Scenarios with ground truth, metrics, the comparison harness, figures and the command line."""

if __name__ != "limbtrack.evaluation":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.evaluation: import it as 'limbtrack.evaluation' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

from .scenarios import SCENARIO_NAMES, Scenario, make_scenario
from .compare import compare  # noqa: E402  (the harness function; its module is evaluation/compare.py)

__all__ = ["Scenario", "SCENARIO_NAMES", "make_scenario", "compare"]
