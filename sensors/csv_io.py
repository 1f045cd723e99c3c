"""CSV files in the project's conventions (DESIGN.md).

A header row; ``t`` in seconds; IMU columns ``ax, ay, az`` (m/s²) and ``gx, gy, gz`` (rad/s);
joint and trajectory columns ``x, y, z`` (m). The kind is told by the columns: ``ax`` means an
IMU recording, a ``state`` or ``joint`` column means a joint stream, otherwise a trajectory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .file_kinds import binary_kind, is_mat_file
from .model import ImuRecording, JointStream, Trajectory
from .validation import MAX_TRACK_INTERVAL, check_time_units

Recording = ImuRecording | JointStream | Trajectory


def read_csv(path: str | Path) -> Recording:
    """Read a CSV file and return an ``ImuRecording``, ``JointStream`` or ``Trajectory``.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming the problem and the
    fix for: a file that is not text (a MATLAB .mat file or an image, told by its content), an
    empty file, a file separated by semicolons or tabs, a truncated file (with its last line),
    a row with missing fields (with its line), a joint frame without a row for every joint
    (with its line), a value that is not a number (with its line and column), missing columns or
    invalid values. The file is only read.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file" + (" (it is a folder)" if path.is_dir() else ""))
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty; expected a header row and samples")
    kind = binary_kind(path)
    if kind is not None:
        hint = (" Read BROAD and UTD-MHAD .mat recordings with their loaders (limbtrack.load_broad, "
                "limbtrack.load_utd_mhad; on the command line --format broad or --format utd-mhad)"
                if is_mat_file(kind) else "")
        raise ValueError(f"{path}: is {kind}, not a CSV table (a text file with a header row).{hint}")
    check_separator(path)
    try:
        frame = pd.read_csv(path)
    except pd.errors.ParserError as err:
        raise ValueError(f"{path}: not a well-formed CSV table (truncated or ragged rows?): {err}") from None
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: holds no table (only blank lines); expected a header row and samples") from None
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: is not UTF-8 text (byte {err.start} cannot be decoded); save it as UTF-8 CSV") from None
    check_complete_rows(frame, path)
    check_numeric_values(frame, path)
    name = path.stem
    columns = set(frame.columns)
    if "ax" not in columns:
        check_complete_frames(frame, path)
    try:
        if "ax" in columns:
            return ImuRecording.from_frame(frame, name=name)
        if "joint" in columns or "state" in columns:
            return JointStream.from_frame(frame, name=name)
        track = Trajectory.from_frame(frame, name=name)
        check_time_units(track.t, max_interval=MAX_TRACK_INTERVAL, what="recorded track")
        return track
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


def check_separator(path: Path) -> None:
    """Refuse a table separated by semicolons or tabs (the conventions use commas), naming it."""
    with open(path, encoding="utf-8", errors="replace") as f:
        header = f.readline()
    for sep, name, example in ((";", "semicolon", "sep=';', decimal=','"), ("\t", "tab", "sep='\\t'")):
        if sep in header and "," not in header:
            raise ValueError(
                f"{path}: is {name}-separated (header {header.strip()[:60]!r}); the project's CSV uses commas "
                f"and a decimal point: convert it with pandas.read_csv(path, {example}).to_csv(new_path, index=False)"
            )


def check_complete_rows(frame: pd.DataFrame, path: Path) -> None:
    """Refuse rows with missing fields, naming the line (1 is the header); the last row being the
    only one means the file is truncated. ``state`` may be blank only where the joint is untracked
    (x, y, z blank too)."""
    required = [c for c in frame.columns if c not in ("x", "y", "z", "var")] if "state" in frame.columns else list(frame.columns)
    missing = frame[required].isna().any(axis=1).to_numpy()
    if not missing.any():
        return
    row = int(np.flatnonzero(missing)[0])
    line = row + 2
    if row == len(frame) - 1:
        raise ValueError(f"{path}: the last line ({line}) is cut short: the file looks truncated. Copy it again, "
                         f"or drop that line")
    empty = [c for c in required if pd.isna(frame[c].iloc[row])]
    raise ValueError(f"{path}: line {line} has no value for {', '.join(map(str, empty))}; every row needs a value "
                     "in every column")


TEXT_COLUMNS = ("joint", "source")
"""Columns that hold names; every other column holds numbers."""


def check_numeric_values(frame: pd.DataFrame, path: Path) -> None:
    """Refuse a value that is not a number in a numeric column (every column but ``TEXT_COLUMNS``),
    naming its line (1 is the header), its column and the value: a unit typed into the cell, a
    decimal comma, a second header row pasted into the middle."""
    for column in frame.columns:
        if column in TEXT_COLUMNS or pd.api.types.is_numeric_dtype(frame[column]):
            continue
        values = frame[column]
        bad = (pd.to_numeric(values, errors="coerce").isna() & values.notna()).to_numpy()
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{path}: line {row + 2}, column {column!r} holds {values.iloc[row]!r}, not a number; "
                             f"every value but the {' and '.join(TEXT_COLUMNS)} names must be a plain number (no units, a "
                             f"decimal point): fix or drop that line")


def check_complete_frames(frame: pd.DataFrame, path: Path) -> None:
    """Refuse a joint table (long format) where a frame lacks some joint's row, naming its line;
    a short last frame means a truncated file."""
    if "joint" not in frame.columns or frame.empty:
        return
    joints = list(dict.fromkeys(frame["joint"].astype(str)))
    counts = frame.groupby("t", sort=False)["joint"].nunique()
    short = counts[counts < len(joints)]
    if short.empty:
        return
    t_short = short.index[0]
    rows = np.flatnonzero(frame["t"].to_numpy() == t_short)
    have = set(frame["joint"].iloc[rows].astype(str))
    lacking = [j for j in joints if j not in have]
    line = int(rows[-1]) + 2
    if t_short == frame["t"].iloc[-1]:
        raise ValueError(f"{path}: the last frame (t = {float(t_short):.6g} s, ending at line {line}) lacks the rows "
                         f"of {', '.join(lacking)}: the file looks truncated. Copy it again, or drop that frame")
    raise ValueError(f"{path}: the frame at t = {float(t_short):.6g} s (line {line}) has no row for "
                     f"{', '.join(lacking)}; every frame needs a row for every joint (state 0 marks an untracked one)")


def write_csv(obj: Recording, path: str | Path) -> Path:
    """Write ``obj`` (any data-model object) to ``path`` in the CSV conventions; returns the path.

    The file is written to a temporary name and renamed, so an interrupted write leaves no
    half-written file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    try:
        obj.to_frame().to_csv(tmp, index=False, float_format="%.9g")
        tmp.replace(path)
    finally:  # an interrupted or failed write leaves no .part behind
        tmp.unlink(missing_ok=True)
    return path
