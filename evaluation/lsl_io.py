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


def stream_lsl(tracker: Any, imu_inlet: Any, kinect_inlet: Any, emit: Callable, idle_timeout: float) -> None:
    """Pull both inlets into ``tracker`` until neither delivers for ``idle_timeout`` s (or Ctrl-C);
    each pull's samples are pushed merged in time order; ``emit`` gets what each push released."""
    last = time.monotonic()
    while True:
        imu, t_imu = imu_inlet.pull_chunk(timeout=0.0)
        kin, t_kin = kinect_inlet.pull_chunk(timeout=0.0)
        merged = sorted([(t, 0, s) for t, s in zip(t_imu, imu)] + [(t, 1, s) for t, s in zip(t_kin, kin)],
                        key=lambda e: (e[0], e[1]))
        for t, kind, s in merged:
            if kind == 0:
                emit(tracker.push_imu(t, s[:3], s[3:6]))
            else:
                emit(tracker.push_kinect(t, s[:3], s[3]))
        now = time.monotonic()
        if merged:
            last = now
        elif now - last > idle_timeout:
            return
        else:
            time.sleep(0.002)


__all__ = ["IMU_CHANNELS", "KINECT_CHANNELS", "LslSink", "SOURCE_CODES", "open_inlet", "stream_lsl"]
