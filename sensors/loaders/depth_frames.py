"""Depth images to uint16 millimetres, 0 = no reading, with each dataset's own encoding.

- plain millimetres (Redwood-style 16-bit PNG, e.g. ``rgbd-frames/TestData/RGBD/depth/*.png``);
- TUM RGB-D 16-bit PNG: ``value / 5000`` m, so ``mm = value / 5`` (rounded to the nearest mm);
- SUN RGB-D 16-bit PNG: the millimetres are bit-rotated; ``mm = (v >> 3) | (v << 13)`` (uint16);
- NYU Depth v2 raw ``.pgm``: Kinect v1 disparity ``d`` stored little-endian after a 17-byte
  header; ``depth_m = 351.3 / (1092.5 - d)``, ``d = 2047`` (and any ``d >= 1092.5``) invalid;
- UTD-MHAD ``*_depth.mat``: ``d_depth`` (240, 320, F) uint16 mm, returned frame-first.

The images are read with ``cv2.imread(path, cv2.IMREAD_UNCHANGED)``; files are never written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._files import existing_file, mat_variable, numeric_array, read_mat
from ..file_kinds import binary_kind, is_mat_file

DEPTH_ENCODINGS = ("mm", "tum", "sun")
"""Encodings ``read_depth_png`` understands."""

TUM_UNITS_PER_M = 5000.0
"""TUM RGB-D depth PNG: counts per metre."""

NYU_HEADER_BYTES = 17
NYU_INVALID = 2047
NYU_DISPARITY_A, NYU_DISPARITY_B = 351.3, 1092.5
"""NYU raw disparity to metres: ``depth_m = A / (B - d)`` (Open3D's CreateRGBDImageFromNYUFormat)."""


def tum_to_mm(values: np.ndarray) -> np.ndarray:
    """TUM counts (1/5000 m) -> uint16 mm, rounded to the nearest mm; 0 stays 0."""
    v = np.asarray(values, dtype=np.uint32)
    return ((v + 2) // 5).astype(np.uint16)


def sun_to_mm(values: np.ndarray) -> np.ndarray:
    """SUN RGB-D stored values -> uint16 mm: right-rotate each 16-bit value by 3 bits."""
    v = np.asarray(values, dtype=np.uint16)
    return ((v >> np.uint16(3)) | (v << np.uint16(13))).astype(np.uint16)


def nyu_disparity_to_mm(disparity: np.ndarray) -> np.ndarray:
    """NYU raw Kinect v1 disparity -> uint16 mm; invalid disparities (2047 or >= 1092.5) -> 0."""
    d = np.asarray(disparity, dtype=float)
    valid = (d < NYU_DISPARITY_B) & (d != NYU_INVALID)
    mm = np.zeros(d.shape, dtype=np.uint16)
    depth = 1000.0 * NYU_DISPARITY_A / (NYU_DISPARITY_B - d[valid])
    mm[valid] = np.clip(np.rint(depth), 0, np.iinfo(np.uint16).max).astype(np.uint16)
    return mm


PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"
"""The last 12 bytes of every complete PNG: the empty IEND chunk and its CRC."""


def png_is_complete(path: str | Path) -> bool:
    """True when the PNG file at ``path`` ends with its IEND chunk (it was not cut short)."""
    with open(path, "rb") as f:
        f.seek(0, 2)
        size = f.tell()
        f.seek(max(0, size - len(PNG_END)))
        return f.read() == PNG_END


def read_png16(path: str | Path) -> np.ndarray:
    """The raw values of a single-channel 16-bit PNG, (H, W) uint16.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` for an empty or undecodable
    file or an image that is not 16-bit single-channel.
    """
    path = existing_file(path, "16-bit single-channel depth PNG")
    kind = binary_kind(path)
    if is_mat_file(kind):
        raise ValueError(
            f"{path}: is {kind}, not a PNG; a UTD-MHAD depth clip (*_depth.mat) holds a whole sequence of "
            "frames: take frame k with limbtrack.sensors.load_utd_mhad_depth(path)[k] and save it as a 16-bit "
            "PNG with cv2.imwrite('frame.png', frame)"
        )
    if kind is None:
        raise ValueError(f"{path}: is a text file, not a PNG image; pass a 16-bit single-channel depth PNG")
    if kind.startswith("a JPEG"):
        raise ValueError(f"{path}: is {kind}: 8-bit and lossy, it holds no depth; pass the 16-bit depth PNG")
    if kind.startswith("a PNG") and not png_is_complete(path):  # told before libpng prints its own error
        raise ValueError(f"{path}: the PNG is truncated and cannot be decoded (its data stop before the closing IEND chunk, after "
                         f"{path.stat().st_size} bytes); copy it again from its source")
    import cv2  # here, not at module level: importing the loaders (the live pipeline does) skips OpenCV

    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        what = "a PNG whose data are cut short (truncated)" if kind.startswith("a PNG") else kind
        raise ValueError(f"{path}: cannot be decoded as an image: it is {what}; copy it again from its source")
    if image.dtype != np.uint16 or image.ndim != 2:
        channels = 1 if image.ndim == 2 else image.shape[2]
        raise ValueError(
            f"{path}: a {image.dtype} image with {channels} channel(s); expected a 16-bit single-channel depth "
            "PNG (an 8-bit or colour image holds no depth: pass the depth file, not the colour one)"
        )
    return image


def read_depth_png(path: str | Path, encoding: str = "mm") -> np.ndarray:
    """A depth PNG as (H, W) uint16 millimetres (0 = no reading).

    ``encoding``: ``"mm"`` (values are mm), ``"tum"`` (1/5000 m) or ``"sun"`` (bit-rotated mm).
    """
    if encoding not in DEPTH_ENCODINGS:
        raise ValueError(f"encoding: {encoding!r} is not one of {DEPTH_ENCODINGS}")
    raw = read_png16(path)
    if encoding == "tum":
        return tum_to_mm(raw)
    if encoding == "sun":
        return sun_to_mm(raw)
    return raw.copy()


def read_tum_depth(path: str | Path) -> np.ndarray:
    """TUM RGB-D depth PNG -> (H, W) uint16 mm."""
    return read_depth_png(path, "tum")


def read_sun_depth(path: str | Path) -> np.ndarray:
    """SUN RGB-D depth PNG -> (H, W) uint16 mm."""
    return read_depth_png(path, "sun")


def read_nyu_disparity(path: str | Path) -> np.ndarray:
    """The raw disparities of an NYU Depth v2 ``.pgm`` (H, W) uint16.

    The files carry a ``P5 W H 65535`` header but little-endian samples (the PGM standard says
    big-endian, so generic readers give wrong values).
    """
    path = existing_file(path, "NYU Depth v2 raw .pgm")
    data = path.read_bytes()
    header = data[:NYU_HEADER_BYTES].split()
    try:
        if header[0] != b"P5":
            raise ValueError
        width, height, maxval = (int(v) for v in header[1:4])
    except (ValueError, IndexError):
        raise ValueError(f"{path}: no 'P5 W H 65535' header in the first {NYU_HEADER_BYTES} bytes; not an NYU raw depth .pgm") from None
    expected = NYU_HEADER_BYTES + 2 * width * height
    if maxval != 65535 or len(data) != expected:
        raise ValueError(
            f"{path}: {len(data)} bytes with maxval {maxval}; expected {expected} bytes of 16-bit samples "
            f"for {width}x{height} (the file may be truncated)"
        )
    return np.frombuffer(data, dtype="<u2", offset=NYU_HEADER_BYTES).reshape(height, width).copy()


def read_nyu_depth(path: str | Path) -> np.ndarray:
    """NYU Depth v2 raw ``.pgm`` -> (H, W) uint16 mm (unregistered to the colour image)."""
    return nyu_disparity_to_mm(read_nyu_disparity(path))


def load_utd_mhad_depth(path: str | Path) -> np.ndarray:
    """A UTD-MHAD depth clip ``*_depth.mat`` as (F, 240, 320) uint16 mm.

    The file stores ``d_depth`` (240, 320, F); frame ``k`` is returned as ``clip[k]`` and belongs
    to skeleton frame ``k`` of the same trial. The background was removed by the dataset: pixels
    outside the person's silhouette are 0.
    """
    what = "UTD-MHAD depth .mat (variable d_depth, 240 x 320 x F uint16)"
    contents = read_mat(path, what)
    depth = numeric_array(mat_variable(contents, "d_depth", path, what), "d_depth", path, 3)
    if depth.dtype != np.uint16 or depth.shape[:2] != (240, 320):
        raise ValueError(f"{path}: 'd_depth' is {depth.dtype} {depth.shape}; expected uint16 (240, 320, F) millimetres")
    return np.ascontiguousarray(np.transpose(depth, (2, 0, 1)))


__all__ = [
    "DEPTH_ENCODINGS",
    "tum_to_mm",
    "sun_to_mm",
    "nyu_disparity_to_mm",
    "read_png16",
    "read_depth_png",
    "read_tum_depth",
    "read_sun_depth",
    "read_nyu_disparity",
    "read_nyu_depth",
    "load_utd_mhad_depth",
]
