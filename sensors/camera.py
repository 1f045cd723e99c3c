"""Pinhole models of the Kinect depth cameras: intrinsics, projection and back-projection.

Conventions
-----------
- Camera frame (``docs/architecture.md``): x horizontal, **y up**, z along the optical axis away
  from the camera, metres. Depth is the z coordinate (what a Kinect stores), not the ray length.
- Image: ``u`` is the column, growing to the right; ``v`` is the row, growing **downward**.
  Integer ``(u, v)`` is the centre of pixel ``image[v, u]``.
- Because y is up and rows grow down, the projection is ::

      u = cx + fx * x / z
      v = cy - fy * y / z

  and back-projection inverts it: ``x = (u - cx) z / fx``, ``y = -(v - cy) z / fy``. This is the
  Kinect for Windows SDK 1.8 ``NuiTransformSkeletonToDepthImage`` convention (skeleton y up,
  image y down), so SDK skeletons project onto their own depth images with these intrinsics.

Presets
-------
- ``KINECT_V1_DEPTH``: 320x240, fx = fy = 285.63 px, cx = 160, cy = 120. Source: Kinect for
  Windows SDK 1.8, ``NuiImageCamera.h``: ``NUI_CAMERA_DEPTH_NOMINAL_FOCAL_LENGTH_IN_PIXELS =
  285.63f`` "based on 320x240 pixel size" (571.26 px at 640x480), with the skeleton-to-depth
  mapping centred at (160, 120); its stated field of view is 58.5 x 45.6 deg. UTD-MHAD's depth
  clips are 320x240 from this SDK. Range 0.8-4.0 m (default, non-near mode).
- ``KINECT_V2_DEPTH``: 512x424, fx = fy = 365.456 px, cx = 254.878, cy = 205.395. Source: the
  factory IR-camera intrinsics stored in a Kinect v2 and read through libfreenect2's
  ``Freenect2Device::getIrCameraParams()`` (the values reproduced in the widely used Kinect v2
  point-cloud examples, e.g. the Processing "CameraParams" class of Shiffman's Kinect v2
  tutorials); each device differs by a few pixels. They give a 70.0 x 60.2 deg field of view,
  matching Microsoft's stated 70.6 x 60 deg. Range 0.5-4.5 m (Microsoft's specification).

Lens distortion is not modelled (the v2's k1 ~ 0.09 moves a corner pixel by ~5 px); pass your
own ``CameraIntrinsics`` for a calibrated device.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a depth camera, with its valid depth range.

    Attributes
    ----------
    width, height : image size, px (columns, rows).
    fx, fy : focal lengths, px.
    cx, cy : principal point, px (column, row), pixel-centre convention.
    min_depth, max_depth : the sensor's valid depth range, m; nearer or farther reads 0.
    name : label.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    min_depth: float = 0.5
    max_depth: float = 4.5
    name: str = ""

    def __post_init__(self) -> None:
        for f in ("width", "height"):
            v = getattr(self, f)
            if int(v) != v or v <= 0:
                raise ValueError(f"CameraIntrinsics.{f}: must be a positive whole number of pixels, got {v!r}")
            object.__setattr__(self, f, int(v))
        for f in ("fx", "fy", "cx", "cy", "min_depth", "max_depth"):
            v = float(getattr(self, f))
            if not math.isfinite(v):
                raise ValueError(f"CameraIntrinsics.{f}: must be finite, got {v!r}")
            object.__setattr__(self, f, v)
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"CameraIntrinsics: focal lengths must be positive pixels, got fx={self.fx}, fy={self.fy}")
        if not (0 <= self.min_depth < self.max_depth):
            raise ValueError(
                f"CameraIntrinsics: need 0 <= min_depth < max_depth (m), got {self.min_depth}, {self.max_depth}"
            )

    @property
    def shape(self) -> tuple[int, int]:
        """Image array shape (rows, columns) = (height, width)."""
        return (self.height, self.width)

    @property
    def fov_deg(self) -> tuple[float, float]:
        """Full horizontal and vertical field of view, degrees, edge to edge of the pixel grid."""
        left, right = self.cx + 0.5, self.width - 0.5 - self.cx
        top, bottom = self.cy + 0.5, self.height - 0.5 - self.cy
        h = math.degrees(math.atan(left / self.fx) + math.atan(right / self.fx))
        v = math.degrees(math.atan(top / self.fy) + math.atan(bottom / self.fy))
        return (h, v)

    def in_range(self, depth_m: np.ndarray) -> np.ndarray:
        """Boolean mask of depths (any shape, m) inside ``[min_depth, max_depth]``."""
        d = np.asarray(depth_m, dtype=float)
        return (d >= self.min_depth) & (d <= self.max_depth)

    def scaled(self, factor: float, name: str = "") -> "CameraIntrinsics":
        """The same lens at an image ``factor`` times as large (e.g. 0.5 for 640x480 -> 320x240).

        Pixel-centre convention: a pixel centre c at the old size maps to (c + 0.5) * factor - 0.5.
        """
        if not factor > 0:
            raise ValueError(f"scaled: factor must be positive, got {factor!r}")
        w, h = self.width * factor, self.height * factor
        if abs(w - round(w)) > 1e-9 or abs(h - round(h)) > 1e-9:
            raise ValueError(f"scaled: {self.width}x{self.height} times {factor} is not a whole image size")
        return CameraIntrinsics(
            width=round(w), height=round(h), fx=self.fx * factor, fy=self.fy * factor,
            cx=(self.cx + 0.5) * factor - 0.5, cy=(self.cy + 0.5) * factor - 0.5,
            min_depth=self.min_depth, max_depth=self.max_depth, name=name or self.name,
        )

    def pixel_rays(self) -> np.ndarray:
        """Ray through every pixel centre, scaled to z = 1: (height, width, 3) in the camera frame.

        A surface at depth z seen by pixel (v, u) is at ``z * pixel_rays()[v, u]``.
        """
        u = np.arange(self.width, dtype=float)
        v = np.arange(self.height, dtype=float)
        rays = np.empty((self.height, self.width, 3))
        rays[:, :, 0] = ((u - self.cx) / self.fx)[None, :]
        rays[:, :, 1] = (-(v - self.cy) / self.fy)[:, None]
        rays[:, :, 2] = 1.0
        return rays


KINECT_V1_DEPTH = CameraIntrinsics(
    width=320, height=240, fx=285.63, fy=285.63, cx=160.0, cy=120.0,
    min_depth=0.8, max_depth=4.0, name="Kinect v1 depth 320x240 (SDK 1.8 nominal)",
)
"""Kinect v1 depth camera at 320x240 (UTD-MHAD's depth clips); SDK 1.8 nominal focal length."""

KINECT_V2_DEPTH = CameraIntrinsics(
    width=512, height=424, fx=365.456, fy=365.456, cx=254.878, cy=205.395,
    min_depth=0.5, max_depth=4.5, name="Kinect v2 depth 512x424 (factory IR intrinsics)",
)
"""Kinect v2 depth (IR) camera at 512x424; factory intrinsics as read by libfreenect2."""


def project(points_cam: np.ndarray, intrinsics: CameraIntrinsics = KINECT_V2_DEPTH) -> np.ndarray:
    """Project camera-frame points to pixel coordinates.

    Parameters
    ----------
    points_cam : (N, 3) or (3,) m in the camera frame (x right, y up, z forward); z > 0.
    intrinsics : the camera.

    Returns
    -------
    (N, 2) or (2,) float ``[u, v]`` px: ``u = cx + fx x/z`` (column), ``v = cy - fy y/z`` (row,
    growing downward). Points outside the image are returned as they fall; test with
    ``in_image``.
    """
    p = np.asarray(points_cam, dtype=float)
    single = p.ndim == 1
    p2 = np.atleast_2d(p)
    if p2.ndim != 2 or p2.shape[1] != 3:
        raise ValueError(f"project: points_cam must have shape (N, 3) (metres, camera frame), got {p.shape}")
    if not np.all(np.isfinite(p2)):
        raise ValueError("project: points_cam holds NaN or inf; drop missing joints before projecting")
    z = p2[:, 2]
    if np.any(z <= 0):
        i = int(np.flatnonzero(z <= 0)[0])
        raise ValueError(
            f"project: point {i} has z = {z[i]:.3f} m, at or behind the camera; only points in front "
            "(z > 0) project. Are the points in the camera frame (z forward) and in metres?"
        )
    uv = np.empty((p2.shape[0], 2))
    uv[:, 0] = intrinsics.cx + intrinsics.fx * p2[:, 0] / z
    uv[:, 1] = intrinsics.cy - intrinsics.fy * p2[:, 1] / z
    return uv[0] if single else uv


def back_project(
    u: np.ndarray, v: np.ndarray, depth_m: np.ndarray, intrinsics: CameraIntrinsics = KINECT_V2_DEPTH
) -> np.ndarray:
    """Lift pixels with depth to camera-frame points (the inverse of ``project``).

    Parameters
    ----------
    u, v : (N,) or scalars, column and row px (broadcast together with ``depth_m``).
    depth_m : (N,) or scalar, depth = camera z, m. 0 marks a hole: its row is NaN.
    intrinsics : the camera.

    Returns
    -------
    (N, 3) m ``[x, y, z]`` with ``x = (u - cx) z / fx``, ``y = -(v - cy) z / fy`` (y up), ``z = depth``.
    """
    if isinstance(u, _SCALARS) and isinstance(v, _SCALARS) and isinstance(depth_m, _SCALARS):
        return _back_project_one(float(u), float(v), float(depth_m), intrinsics)
    uu, vv, d = np.broadcast_arrays(
        np.atleast_1d(np.asarray(u, dtype=float)),
        np.atleast_1d(np.asarray(v, dtype=float)),
        np.atleast_1d(np.asarray(depth_m, dtype=float)),
    )
    if uu.ndim != 1:
        raise ValueError(f"back_project: u, v and depth_m must be 1-D or scalars, got shape {uu.shape}")
    if not (np.all(np.isfinite(uu)) and np.all(np.isfinite(vv))):
        raise ValueError("back_project: u and v must be finite pixel coordinates")
    if np.any(d < 0) or np.any(np.isnan(d)):
        raise ValueError(
            "back_project: depth_m must be >= 0 metres (0 = hole) and not NaN; "
            "uint16 Kinect depth is in millimetres: divide by 1000"
        )
    z = np.where(d > 0, d, np.nan)
    out = np.empty((uu.size, 3))
    out[:, 0] = (uu - intrinsics.cx) * z / intrinsics.fx
    out[:, 1] = -(vv - intrinsics.cy) * z / intrinsics.fy
    out[:, 2] = z
    return out


_SCALARS = (float, int, np.floating, np.integer)


def _back_project_one(u: float, v: float, d: float, intrinsics: CameraIntrinsics) -> np.ndarray:
    """``back_project`` of one pixel, (1, 3) m: the same checks and arithmetic on Python floats
    (each value bit-identical to the array form's), without the array form's broadcasting and
    reductions, which cost about 20x more for one point (the live depth path lifts each joint
    with several calls)."""
    if not (math.isfinite(u) and math.isfinite(v)):
        raise ValueError("back_project: u and v must be finite pixel coordinates")
    if d < 0 or math.isnan(d):
        raise ValueError(
            "back_project: depth_m must be >= 0 metres (0 = hole) and not NaN; "
            "uint16 Kinect depth is in millimetres: divide by 1000"
        )
    z = d if d > 0 else math.nan
    return np.array([[(u - intrinsics.cx) * z / intrinsics.fx, -(v - intrinsics.cy) * z / intrinsics.fy, z]])


def in_image(uv: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """(N,) bool: pixel coordinates ``uv`` (N, 2) whose nearest pixel lies inside the image."""
    uv = np.atleast_2d(np.asarray(uv, dtype=float))
    col, row = np.round(uv[:, 0]), np.round(uv[:, 1])
    return (col >= 0) & (col < intrinsics.width) & (row >= 0) & (row < intrinsics.height)


__all__ = ["CameraIntrinsics", "KINECT_V1_DEPTH", "KINECT_V2_DEPTH", "project", "back_project", "in_image"]
