"""Scenarios with ground truth, metrics, the comparison harness, figures and the command line."""

if __name__ != "limbtrack.evaluation":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.evaluation: import it as 'limbtrack.evaluation' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

import sys
import types

# Imported on first access (the harness pulls in numpy, pandas and every estimator), so that the
# command line (evaluation.cli) starts without them.
_LAZY = {"Scenario": ".scenarios", "SCENARIO_NAMES": ".scenarios", "make_scenario": ".scenarios"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class _EvaluationPackage(types.ModuleType):
    """``compare`` is the harness function, not its module ``evaluation/compare.py``: importing
    the module sets the package attribute of that name, which this property overrides."""

    @property
    def compare(self):
        from .compare import compare as harness

        return harness

    @compare.setter
    def compare(self, module) -> None:  # the import system binding the submodule; it stays in sys.modules
        pass


sys.modules[__name__].__class__ = _EvaluationPackage

__all__ = ["Scenario", "SCENARIO_NAMES", "make_scenario", "compare"]
