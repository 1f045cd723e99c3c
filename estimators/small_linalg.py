"""Closed-form inverse of a 3x3 matrix: the Kinect innovation covariance of every update.

``numpy.linalg.inv`` spends about 20 µs on a 3x3 matrix (dispatch and error-state handling, not
arithmetic); the adjugate over the determinant in plain floats takes a few µs. Used where a
filter inverts its 3x3 innovation covariance ``S`` once per Kinect frame.
"""

from __future__ import annotations

import numpy as np


def inverse_3x3(m: np.ndarray) -> np.ndarray:
    """(3, 3) inverse of ``m`` (3, 3) by the adjugate: ``adj(m) / det(m)``.

    Raises ``np.linalg.LinAlgError`` when ``m`` is singular to working precision (the determinant
    is 0 or not finite, or below 1e-300 of the product of the row norms), as ``numpy.linalg.inv`` does.
    """
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(m, dtype=float).tolist()
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * A + b * B + c * C
    scale = ((a * a + b * b + c * c) * (d * d + e * e + f * f) * (g * g + h * h + i * i)) ** 0.5
    if not (det == det and abs(det) > 1e-300 * max(scale, 1e-300)) or abs(det) == float("inf"):
        raise np.linalg.LinAlgError("inverse_3x3: the matrix is singular")
    r = 1.0 / det
    return np.array(((A * r, (c * h - b * i) * r, (b * f - c * e) * r),
                     (B * r, (a * i - c * g) * r, (c * d - a * f) * r),
                     (C * r, (b * g - a * h) * r, (a * e - b * d) * r)))


__all__ = ["inverse_3x3"]
