"""Where fused samples go: a CSV file written as they arrive, stdout, UDP datagrams, a live plot.

One row format for all of them (``TRACK_COLUMNS``: t, x, y, z in m on the Kinect clock and in
the camera frame, sx, sy, sz the 1-sigma in m, source): numbers as ``%.9g`` (the project's CSV
precision, ``sensors.write_csv``), so ``limbtrack fuse`` and ``limbtrack live`` write the same
bytes for the same samples. ``CsvFileSink`` writes to a temporary file beside the target and
renames it on ``close()``: an interrupted run leaves a complete file of the samples released
before the interrupt (the tracker flushed first) and never a half-written one. ``PlotSink``
(``limbtrack live --plot``) draws the last seconds of the track with matplotlib, imported only
when the sink is made.
"""

from __future__ import annotations

import os
import socket
import sys
import uuid
from pathlib import Path
from typing import Iterable, TextIO

import numpy as np

TRACK_COLUMNS = ("t", "x", "y", "z", "sx", "sy", "sz", "source")
HEADER = ",".join(TRACK_COLUMNS)


ROW_FORMAT = ",".join(["%.9g"] * 7) + ",%s"
"""t, x, y, z, sx, sy, sz as ``%.9g``, then the source."""


def track_row(sample) -> str:
    """One CSV row (no newline) of a ``tracking.FusedSample``: one format of seven ``%.9g`` numbers
    and the source (the bytes of formatting each number alone and joining them). The (3,) arrays
    are read as Python floats with one ``tolist`` each, the same values as ``float`` of each element."""
    position = np.asarray(sample.position, dtype=float).tolist()
    sigma = np.asarray(sample.sigma, dtype=float).tolist()
    return ROW_FORMAT % (float(sample.t), *position, *sigma, sample.source)


class CsvFileSink:
    """Rows to ``path`` through a temporary file renamed on ``close()``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._tmp = self.path.with_name(f".{self.path.stem}.{uuid.uuid4().hex}.tmp{self.path.suffix}")
        self._file: TextIO | None = open(self._tmp, "w", encoding="utf-8", newline="\n")
        self._file.write(HEADER + "\n")
        self.rows = 0

    def write(self, samples: Iterable) -> None:
        for s in samples:
            self._file.write(track_row(s) + "\n")
            self.rows += 1

    def close(self) -> None:
        """Finish the file: flushed, synced, renamed to ``path``."""
        if self._file is None:
            return
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._file = None
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        """Drop the temporary file (nothing is written at ``path``)."""
        if self._file is not None:
            self._file.close()
            self._file = None
        if self._tmp.exists():
            self._tmp.unlink()


class StreamSink:
    """Rows to a text stream (stdout), header first, flushed per write."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = sys.stdout if stream is None else stream
        self.stream.write(HEADER + "\n")
        self.rows = 0

    def write(self, samples: Iterable) -> None:
        for s in samples:
            self.stream.write(track_row(s) + "\n")
            self.rows += 1
        self.stream.flush()

    def close(self) -> None:
        self.stream.flush()

    abort = close


def parse_host_port(text: str) -> tuple[str, int]:
    """``HOST:PORT`` -> (host, port); ``ValueError`` naming ``--udp`` otherwise."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"--udp: expected HOST:PORT (e.g. 127.0.0.1:9870), got {text!r}")
    return host, int(port)


class UdpSink:
    """One datagram per sample (its CSV row, UTF-8) to ``host:port``, e.g. a game engine."""

    def __init__(self, address: str) -> None:
        self.address = parse_host_port(address)
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.rows = 0

    def write(self, samples: Iterable) -> None:
        for s in samples:
            self.socket.sendto(track_row(s).encode("utf-8"), self.address)
            self.rows += 1

    def close(self) -> None:
        self.socket.close()

    abort = close


class PlotSink:
    """A live plot of the fused track: x, y, z (m) and their 1-sigma bands against stream time,
    over the last ``window_s`` s of stream, redrawn at most every ``refresh_s`` s of wall time, and
    late enough after the last redraw that drawing, which blocks the pipeline's thread, takes at
    most ``max_draw_share`` of its time (0.2: the next redraw waits four times the last one's duration).

    matplotlib is imported here (the other sinks never need it); the figure takes the project's
    style (``evaluation.figure_style``: the estimator's colour, the title, the publication rc
    settings, ``save_figure``). With an interactive backend the window is shown and kept
    responsive with ``plt.pause``, with a non-interactive one (``Agg``, ``MPLBACKEND=Agg``) the
    canvas is drawn only. Memory: the samples of the window (at most ``max_points``).
    ``updates`` counts the redraws; ``close()`` draws the last state and, with ``save_to``, saves
    it there as a PNG and a PDF beside it (each written under a temporary name, then renamed),
    then closes the figure. ``estimator`` names the estimator (its colour and the title).
    """

    def __init__(self, window_s: float = 10.0, refresh_s: float = 0.1, max_points: int = 20000,
                 save_to: str | Path | None = None, estimator: str = "", max_draw_share: float = 0.2) -> None:
        import matplotlib.pyplot as plt
        from collections import deque

        from .figure_style import estimator_colour, figure_title, publication_style

        if not window_s > 0 or not refresh_s >= 0 or not 0 < max_draw_share <= 1:
            raise ValueError(f"--plot: window must be > 0 s, refresh >= 0 s and the drawing share in (0, 1], got "
                             f"{window_s}, {refresh_s}, {max_draw_share}")
        self._draw_wait = (1.0 - max_draw_share) / max_draw_share  # x the last redraw's duration
        self.window_s, self.refresh_s = float(window_s), float(refresh_s)
        self.save_to = None if save_to is None else Path(save_to)
        self._plt = plt
        self._points: deque = deque(maxlen=int(max_points))
        colour = estimator_colour(estimator) if estimator else None
        self.lines = []
        self.bands: list = [None, None, None]
        with publication_style():  # every artist made here takes the project's style
            self.fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6.5, 5.0))
            self.axes = list(axes)
            for ax, label in zip(self.axes, "xyz"):
                (line,) = ax.plot([], [], color=colour)
                ax.set_ylabel(f"{label} (m)")
                self.lines.append(line)
            self.axes[-1].set_xlabel("t (s, Kinect clock)")
            figure_title(self.fig, f"limbtrack live: fused wrist{f' ({estimator})' if estimator else ''}, "
                                   "camera frame; band: 1-sigma")
        self.interactive = plt.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo", "template")
        if self.interactive:
            plt.show(block=False)
        self._last_draw = -float("inf")
        self._draw_s = 0.0  # s, wall time of the last redraw
        self.updates = 0
        self.rows = 0

    def write(self, samples: Iterable) -> None:
        import time

        for s in samples:
            self._points.append((float(s.t), *map(float, s.position), *map(float, s.sigma)))
            self.rows += 1
        now = time.perf_counter()
        if self._points and now - self._last_draw >= max(self.refresh_s, self._draw_wait * self._draw_s):
            self._last_draw = now
            self.draw()
            self._draw_s = time.perf_counter() - now

    def draw(self) -> None:
        """Redraw the window of samples now."""
        import numpy as np

        data = np.array(self._points)
        data = data[data[:, 0] >= data[-1, 0] - self.window_s]
        t = data[:, 0]
        for k, (ax, line) in enumerate(zip(self.axes, self.lines)):
            line.set_data(t, data[:, 1 + k])
            if self.bands[k] is not None:
                self.bands[k].remove()
            self.bands[k] = ax.fill_between(t, data[:, 1 + k] - data[:, 4 + k], data[:, 1 + k] + data[:, 4 + k],
                                            alpha=0.25, lw=0, color=line.get_color())
            ax.relim()
            ax.autoscale_view()
        self.axes[-1].set_xlim(t[0], max(t[-1], t[0] + 1e-3))
        if self.interactive:
            self._plt.pause(0.001)
        else:
            self.fig.canvas.draw()
        self.updates += 1

    def close(self) -> None:
        """The last state drawn (and saved to ``save_to``), the figure closed."""
        if self.fig is None:
            return
        if self._points:
            self.draw()
        if self.save_to is not None:
            from .cli_io import write_atomic
            from .figure_style import save_figure

            save_figure(self.fig, self.save_to, write=write_atomic)
        self._plt.close(self.fig)
        self.fig = None

    abort = close


__all__ = ["CsvFileSink", "HEADER", "PlotSink", "StreamSink", "TRACK_COLUMNS", "UdpSink", "parse_host_port", "track_row"]
