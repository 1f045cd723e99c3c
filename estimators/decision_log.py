"""An append-only record of an estimator's decisions, kept out of per-step snapshots.

``filterpy.common.Saver`` deep-copies an estimator's ``__dict__`` at every ``save()``; a growing
list there would be copied at every step (quadratic time) and could not be stacked by
``to_array()``. A ``DecisionLog`` is therefore shared rather than copied (``copy.deepcopy``
returns the same log) and is not a sequence (numpy stores it as one object). Each record carries
its own step index, so the shared log loses nothing.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from typing import Any, Callable

import numpy as np


class DecisionLog:
    """Records (frozen dataclasses of one type) in the order they were made.

    ``build`` (optional) makes a record from the values given to ``append_fields`` (the record
    type itself, or a function that turns plain lists into the record's arrays). Those values are
    kept as given (a tuple) and the record is built when the log is read (any of ``records``,
    ``last``, ``arrays``): a per-update append is then one tuple, however costly the record's
    arrays are to make. The values must not be modified after the call.
    """

    def __init__(self, build: Callable[..., Any] | None = None) -> None:
        self._records: list[Any] = []
        self._pending: list[tuple] = []
        self._build = build

    @property
    def records(self) -> list[Any]:
        """The records, oldest first (the log's own list: read, do not modify)."""
        if self._pending:
            build = self._build
            self._records.extend(build(*values) for values in self._pending)
            self._pending.clear()
        return self._records

    def append(self, record: Any) -> None:
        """Add one record."""
        self.records.append(record)

    def append_fields(self, *values: Any) -> None:
        """Add one record given as the values ``build`` takes; it is built when the log is read."""
        if self._build is None:
            raise TypeError("DecisionLog.append_fields: the log was made without a build function")
        self._pending.append(values)

    def keep_last(self, n: int) -> None:
        """Drop all but the latest ``n`` records (a live run's bounded memory; ``count`` restarts from n)."""
        records = self.records
        del records[: max(len(records) - int(n), 0)]

    @property
    def count(self) -> int:
        """Number of records."""
        return len(self._records) + len(self._pending)

    def last(self) -> Any:
        """The latest record (``IndexError`` when empty)."""
        return self.records[-1]

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field stacked over the records: {field name: array with a first axis of length count}."""
        records = self.records
        if not records:
            return {}
        first = records[0]
        if not is_dataclass(first):
            raise TypeError("DecisionLog.arrays: records must be dataclasses")
        return {f.name: np.stack([np.asarray(getattr(r, f.name)) for r in records]) for f in fields(first)}

    def clear(self) -> None:
        """Forget every record."""
        self._records.clear()
        self._pending.clear()

    def __deepcopy__(self, memo: dict) -> "DecisionLog":
        return self

    def __repr__(self) -> str:
        return f"DecisionLog({self.count} records)"


__all__ = ["DecisionLog", "gate_decision_arrays"]


def gate_decision_arrays(log: DecisionLog, actions: tuple[str, ...]) -> dict[str, np.ndarray]:
    """A log of ``GateDecision`` records as arrays: step, action (index into ``actions``), m2,
    threshold, r_scale, state (the ``decision_arrays()`` of the gated estimators)."""
    d = log.records
    return {
        "step": np.array([e.step for e in d], dtype=int),
        "action": np.array([actions.index(e.action) for e in d], dtype=int),
        "m2": np.array([e.m2 for e in d]),
        "threshold": np.array([e.threshold for e in d]),
        "r_scale": np.array([e.r_scale for e in d]),
        "state": np.array([e.state for e in d], dtype=int),
    }
