"""Where fused samples go: a CSV file written as they arrive, stdout, UDP datagrams.

One row format for all of them (``TRACK_COLUMNS``: t, x, y, z in m on the Kinect clock and in
the camera frame, sx, sy, sz the 1-sigma in m, source): numbers as ``%.9g`` (the project's CSV
precision, ``sensors.write_csv``), so ``limbtrack fuse`` and ``limbtrack live`` write the same
bytes for the same samples. ``CsvFileSink`` writes to a temporary file beside the target and
renames it on ``close()``: an interrupted run leaves a complete file of the samples released
before the interrupt (the tracker flushed first) and never a half-written one.
"""

from __future__ import annotations

import os
import socket
import sys
import uuid
from pathlib import Path
from typing import Iterable, TextIO

TRACK_COLUMNS = ("t", "x", "y", "z", "sx", "sy", "sz", "source")
HEADER = ",".join(TRACK_COLUMNS)


def track_row(sample) -> str:
    """One CSV row (no newline) of a ``tracking.FusedSample``."""
    values = (sample.t, *sample.position, *sample.sigma)
    return ",".join("%.9g" % float(v) for v in values) + "," + sample.source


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


__all__ = ["CsvFileSink", "HEADER", "StreamSink", "TRACK_COLUMNS", "UdpSink", "parse_host_port", "track_row"]
