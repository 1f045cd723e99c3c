"""Occluders for depth-rendered scenarios: a pole whose infrared shadow falls across a joint.

The Kinect's emitter sits beside its camera along camera +x (``sensors.depth_sim``), so an object
in front of a surface casts a shadow band, about ``fx * baseline * (1/z_pole - 1/z_surface)``
px wide, on the surface's image side away from the emitter (toward -u). A thin vertical pole
placed just to the emitter's side of a joint's line of sight (camera +x) throws that band across
the joint while hiding little of it: the hard case for depth repair, a limb inside a shadow.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from limbtrack.sensors.depth_sim import Capsule
from limbtrack.sensors.kinect_sim import CameraPose, default_camera_pose

from .scenarios import Scenario


def shadowing_pole(
    scenario: Scenario,
    intervals: Sequence[tuple[float, float]],
    joint: str = "WristRight",
    distance: float = 1.2,
    beside: float = 0.05,
    radius: float = 0.04,
    height: float = 0.8,
    pose: CameraPose | None = None,
) -> Callable[[float], tuple[Capsule, ...]]:
    """Props for ``render_depth_sequence``: a vertical pole present during ``intervals`` (s).

    The pole stands ``distance`` m from the camera on the line of sight to ``joint`` at the middle
    of the first interval, moved ``beside`` m toward camera +x (the emitter's side), with
    ``radius`` m and ``height`` m (earth z up, centred on that line of sight).
    """
    if not intervals:
        raise ValueError("shadowing_pole: give at least one (start, end) interval in seconds")
    pose = default_camera_pose() if pose is None else pose
    track = scenario.motion.joints.get(joint)
    if track is None:
        raise ValueError(f"shadowing_pole: the scenario has no joint {joint!r}; it has {sorted(scenario.motion.joints)}")
    a, b = intervals[0]
    point = track[int(np.clip(np.searchsorted(scenario.motion.t, 0.5 * (a + b)), 0, len(track) - 1))]
    ray = point - pose.origin
    on_ray = pose.origin + ray * (distance / np.linalg.norm(ray))
    camera_x_in_earth = pose.rotation[0]  # row 0 of R_cam<-earth: the camera's +x axis in the earth frame
    base = on_ray + beside * camera_x_in_earth
    half = np.array([0.0, 0.0, height / 2])
    pole = (Capsule(base - half, base + half, radius, "pole"),)
    spans = tuple((float(s), float(e)) for s, e in intervals)

    def props(t: float) -> tuple[Capsule, ...]:
        return pole if any(s <= t < e for s, e in spans) else ()

    return props


def pole_intervals(scenario: Scenario, share: float = 0.6) -> tuple[tuple[float, float], ...]:
    """The scenario's occlusions, or, when it has none, the middle ``share`` of its motion
    (between the first rest's end and the last rest's start)."""
    if scenario.occlusions:
        return tuple(scenario.occlusions)
    start, stop = scenario.rests[0][1], scenario.rests[-1][0]
    margin = 0.5 * (1 - share) * (stop - start)
    return ((start + margin, stop - margin),)


__all__ = ["shadowing_pole", "pole_intervals"]
