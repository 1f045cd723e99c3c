"""Joint angles and trunk displacement from Kinect skeleton joints (camera frame, m).

Definitions (vectors between joint centres; all angles in degrees):

- **Elbow flexion**: ``180° - ∠(shoulder - elbow, wrist - elbow)``: 0 with the arm straight,
  growing as the elbow bends (the inter-segment angle of the upper arm and forearm, as in
  Kinect validation studies such as Kuster et al., BMC Med Inform Decis Mak 16:1 (2016)).
- **Trunk frame**: ``up`` from the trunk's base (SpineBase, or HipCenter for Kinect v1) to
  SpineShoulder (ShoulderCenter); ``right`` from ShoulderLeft to ShoulderRight, made orthogonal
  to ``up``; ``forward = up × right`` (the way the subject faces).
- **Shoulder flexion**: the upper arm (elbow - shoulder) projected on the sagittal plane
  (``up``, ``forward``), its angle from hanging down, positive forward:
  ``atan2(a·forward, -a·up)`` (0 hanging, 90 reaching forward at shoulder height, 180 overhead).
- **Shoulder abduction**: the same in the frontal plane (``up``, outward), outward = ``right``
  for the right arm, ``-right`` for the left: ``atan2(a·outward, -a·up)``.
- **Shoulder elevation**: the angle between the upper arm and the trunk's down axis,
  ``arccos(-a·up / |a|)``, whatever the plane (always defined; flexion is undefined near 90° of
  pure abduction and abduction near 90° of pure flexion, where their plane's projection of the
  arm vanishes and atan2 of two near-zeros jumps).
- **Trunk displacement**: the largest distance of SpineShoulder (ShoulderCenter) from where it
  was at the movement's onset, m (compensatory trunk movement in reaching, Schwarz et al. 2022).
- **Range of motion** of an angle over a movement: its maximum minus its minimum.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

TRUNK_TOP = ("SpineShoulder", "ShoulderCenter")
"""Joint names accepted for the top of the trunk (Kinect v2, v1)."""
TRUNK_BASE = ("SpineBase", "HipCenter", "SpineMid", "Spine")
"""Joint names accepted for the base of the trunk, in order of preference."""
SIDES = ("right", "left")


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / n, np.nan)


def elbow_flexion_deg(shoulder: np.ndarray, elbow: np.ndarray, wrist: np.ndarray) -> np.ndarray:
    """(M,) deg, elbow flexion from joint positions (M, 3) m each."""
    upper, fore = _unit(np.asarray(shoulder) - elbow), _unit(np.asarray(wrist) - elbow)
    cos = np.clip(np.sum(upper * fore, axis=-1), -1.0, 1.0)
    return 180.0 - np.degrees(np.arccos(cos))


def trunk_axes(top: np.ndarray, base: np.ndarray, shoulder_right: np.ndarray, shoulder_left: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(up, right, forward), each (M, 3) unit vectors of the trunk frame (module docstring)."""
    up = _unit(np.asarray(top) - base)
    across = np.asarray(shoulder_right) - shoulder_left
    right = _unit(across - np.sum(across * up, axis=-1, keepdims=True) * up)
    return up, right, np.cross(up, right)


def shoulder_angles_deg(shoulder: np.ndarray, elbow: np.ndarray, up: np.ndarray, right: np.ndarray,
                        forward: np.ndarray, side: str = "right") -> tuple[np.ndarray, np.ndarray]:
    """(flexion, abduction), each (M,) deg, of the arm on ``side`` from joint positions (M, 3) m
    and the trunk axes of ``trunk_axes``."""
    if side not in SIDES:
        raise ValueError(f"side: expected 'right' or 'left', got {side!r}")
    a = np.asarray(elbow) - shoulder
    down = -np.sum(a * up, axis=-1)
    outward = right if side == "right" else -right
    flexion = np.degrees(np.arctan2(np.sum(a * forward, axis=-1) + 0.0, down + 0.0))  # + 0.0: no -0 (atan2 -> 180)
    abduction = np.degrees(np.arctan2(np.sum(a * outward, axis=-1) + 0.0, down + 0.0))
    return flexion, abduction


def shoulder_elevation_deg(shoulder: np.ndarray, elbow: np.ndarray, up: np.ndarray) -> np.ndarray:
    """(M,) deg, the upper arm's angle from the trunk's down axis ``up`` (M, 3) (0 hanging, 180 overhead)."""
    a = _unit(np.asarray(elbow) - shoulder)
    return np.degrees(np.arccos(np.clip(-np.sum(a * up, axis=-1), -1.0, 1.0)))


def _pick(joints: Mapping[str, np.ndarray], names: tuple[str, ...], what: str) -> np.ndarray:
    for n in names:
        if n in joints:
            return np.asarray(joints[n], dtype=float)
    raise ValueError(f"skeleton: no {what} joint (expected one of {', '.join(names)}); the skeleton holds "
                     f"{', '.join(joints)}")


ANGLE_COLUMNS = ("elbow_flexion_rom_deg", "shoulder_flexion_rom_deg", "shoulder_abduction_rom_deg",
                 "shoulder_elevation_rom_deg", "shoulder_flexion_max_deg", "shoulder_abduction_max_deg",
                 "trunk_displacement_mm")
"""Skeleton columns added per movement."""


def skeleton_angles(joints: Mapping[str, np.ndarray], side: str = "right") -> dict[str, np.ndarray]:
    """Angle series (M,) deg: ``elbow_flexion``, ``shoulder_flexion``, ``shoulder_abduction``,
    ``shoulder_elevation``, and
    ``trunk`` (M, 3) m, from ``joints`` {Kinect joint name: (M, 3) m} (NaN where not tracked)."""
    cap = side.capitalize()
    need = [f"Shoulder{cap}", f"Elbow{cap}", f"Wrist{cap}", "ShoulderRight", "ShoulderLeft"]
    missing = [n for n in need if n not in joints]
    if missing:
        raise ValueError(f"skeleton: joints {', '.join(missing)} missing for the {side} arm's angles; "
                         f"the skeleton holds {', '.join(joints)}")
    top, base = _pick(joints, TRUNK_TOP, "trunk-top"), _pick(joints, TRUNK_BASE, "trunk-base")
    up, right, forward = trunk_axes(top, base, joints["ShoulderRight"], joints["ShoulderLeft"])
    sh, el, wr = (np.asarray(joints[n], dtype=float) for n in need[:3])
    flexion, abduction = shoulder_angles_deg(sh, el, up, right, forward, side)
    return {"elbow_flexion": elbow_flexion_deg(sh, el, wr), "shoulder_flexion": flexion,
            "shoulder_abduction": abduction, "shoulder_elevation": shoulder_elevation_deg(sh, el, up), "trunk": top}


def movement_angles(t: np.ndarray, angles: Mapping[str, np.ndarray], start_s: float, end_s: float) -> dict[str, float]:
    """``ANGLE_COLUMNS`` of one movement from ``skeleton_angles`` series at times ``t`` (M,) s;
    NaN where fewer than 2 skeleton samples with finite values fall inside the movement."""
    inside = (np.asarray(t) >= start_s) & (np.asarray(t) <= end_s)

    def rom(x: np.ndarray) -> float:
        x = x[inside & np.isfinite(x)]
        return float(x.max() - x.min()) if x.size >= 2 else float("nan")

    def top(x: np.ndarray) -> float:
        x = x[inside & np.isfinite(x)]
        return float(x.max()) if x.size >= 2 else float("nan")

    trunk = np.asarray(angles["trunk"])[inside]
    trunk = trunk[np.all(np.isfinite(trunk), axis=1)]
    disp = float(1000.0 * np.max(np.linalg.norm(trunk - trunk[0], axis=1))) if len(trunk) >= 2 else float("nan")
    return {"elbow_flexion_rom_deg": rom(angles["elbow_flexion"]),
            "shoulder_flexion_rom_deg": rom(angles["shoulder_flexion"]),
            "shoulder_abduction_rom_deg": rom(angles["shoulder_abduction"]),
            "shoulder_elevation_rom_deg": rom(angles["shoulder_elevation"]),
            "shoulder_flexion_max_deg": top(angles["shoulder_flexion"]),
            "shoulder_abduction_max_deg": top(angles["shoulder_abduction"]),
            "trunk_displacement_mm": disp}


__all__ = ["TRUNK_TOP", "TRUNK_BASE", "ANGLE_COLUMNS", "elbow_flexion_deg", "trunk_axes", "shoulder_angles_deg",
           "shoulder_elevation_deg",
           "skeleton_angles", "movement_angles"]
