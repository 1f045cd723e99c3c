"""Lab Streaming Layer for ``limbtrack live`` (optional extra ``lsl``: ``pip install -e ".[lsl]"``).

Inlets (the field's usual way to stream lab sensors): an IMU stream of 6 channels
(ax, ay, az m/s², gx, gy, gz rad/s, body frame) and a Kinect stream of 4 channels (x, y, z m in
the camera frame, state 0/1/2), found by name; their LSL timestamps (s) are the samples' times,
the IMU's on the IMU clock (the calibration's offset applies), the Kinect's on the Kinect clock.
Outlet: the fused samples as 7 channels (x, y, z, sx, sy, sz m and the source as a number,
``SOURCE_CODES``), each stamped with its time t. LSL treats a time stamp of exactly 0.0 as "now".
"""

from __future__ import annotations

import time

import numpy as np
from typing import Any, Callable

SOURCE_CODES = {"both": 0, "imu": 1, "kinect": 2, "none": 3}
LINGER_S = 0.5
"""s an outlet stays open after the last sample when an inlet is connected (``LslSink.close``)."""
IMU_CHANNELS = 6
KINECT_CHANNELS = 4


def _pylsl():
    try:
        import pylsl
    except ImportError:
        raise ValueError("--lsl-*: Lab Streaming Layer needs pylsl; install it with pip install -e \".[lsl]\"") from None
    return pylsl


def open_inlet(name: str, channels: int, timeout: float) -> Any:
    """The inlet of the LSL stream called ``name`` with ``channels`` channels; ``ValueError`` if none within ``timeout`` s."""
    pylsl = _pylsl()
    found = pylsl.resolve_byprop("name", name, timeout=timeout)
    if not found:
        raise ValueError(f"LSL: no stream named {name!r} found within {timeout:g} s; start its outlet first "
                         "(or check lsl_api.cfg's ResolveScope)")
    if found[0].channel_count() != channels:
        raise ValueError(f"LSL: stream {name!r} has {found[0].channel_count()} channels, expected {channels}")
    inlet = pylsl.StreamInlet(found[0], max_buflen=60)
    inlet.open_stream(timeout=timeout)
    return inlet


class LslSink:
    """The fused samples to an LSL outlet named ``name`` (module docstring)."""

    def __init__(self, name: str) -> None:
        pylsl = _pylsl()
        info = pylsl.StreamInfo(name, "Position", 7, pylsl.IRREGULAR_RATE, "double64", f"limbtrack-{name}")
        self.outlet = pylsl.StreamOutlet(info)
        self.rows = 0

    def write(self, samples) -> None:
        for s in samples:
            self.outlet.push_sample([*map(float, s.position), *map(float, s.sigma), float(SOURCE_CODES[s.source])],
                                    float(s.t))
            self.rows += 1

    def close(self) -> None:
        """Give connected inlets ``LINGER_S`` to receive the last samples (liblsl sends from its own
        thread and drops what is queued when the outlet goes), then drop the outlet."""
        if self.outlet is not None and self.outlet.have_consumers():
            time.sleep(LINGER_S)
        self.outlet = None

    abort = close


def stream_lsl(tracker: Any, imu_inlet: Any, kinect_inlet: Any, emit: Callable, idle_timeout: float,
               hold: float = 0.1) -> None:
    """Pull both inlets into ``tracker`` until neither delivers for ``idle_timeout`` s (or Ctrl-C).

    The two inlets deliver independently (in chunks), so a sample is held until the other stream
    has reported a sample at or after its time, or for at most ``hold`` s of wall time (a stream
    that falls silent does not stop the other); the held samples are pushed merged in time order
    on the Kinect's clock (IMU stamps plus the calibration's offset; IMU first at equal times), as
    a replay pushes them. The pipeline therefore sees the same order
    as ``limbtrack fuse`` whatever the network's chunking, at the cost of up to one frame period of
    the other stream (33 ms at 30 fps) of extra latency. ``emit`` gets what each push released.
    """
    held: list[tuple[float, int, Any, float, float]] = []  # (t Kinect clock, kind 0 IMU / 1 Kinect, sample, wall, stamp)
    newest = [-np.inf, -np.inf]
    offset = float(tracker.calibration.offset)
    last = time.monotonic()

    def push(entry: tuple[float, int, Any, float, float]) -> None:
        _, kind, s, _, stamp = entry
        emit(tracker.push_imu(stamp, s[:3], s[3:6]) if kind == 0 else tracker.push_kinect(stamp, s[:3], s[3]))

    while True:
        imu, t_imu = imu_inlet.pull_chunk(timeout=0.0)
        kin, t_kin = kinect_inlet.pull_chunk(timeout=0.0)
        now = time.monotonic()
        held += [(t + offset, 0, s, now, t) for t, s in zip(t_imu, imu)] + [(t, 1, s, now, t) for t, s in zip(t_kin, kin)]
        if t_imu:
            newest[0] = max(newest[0], max(t_imu) + offset)
        if t_kin:
            newest[1] = max(newest[1], max(t_kin))
        held.sort(key=lambda e: (e[0], e[1]))
        horizon = min(newest)
        while held and (held[0][0] <= horizon or now - held[0][3] > hold):
            push(held.pop(0))
        if t_imu or t_kin:
            last = now
        elif now - last > idle_timeout:
            for entry in held:
                push(entry)
            return
        else:
            time.sleep(0.002)


__all__ = ["IMU_CHANNELS", "KINECT_CHANNELS", "LslSink", "SOURCE_CODES", "open_inlet", "stream_lsl"]
