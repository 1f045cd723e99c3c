"""Quaternion helpers: [w, x, y, z] order, body-to-earth direction, read-only inputs."""

import numpy as np

from limbtrack.preprocessing.rotations import angle_between, from_rotation, rotate, rotate_inverse, to_rotation

# 90 degrees about earth z: cos(45°) + sin(45°)·k, stored [w, x, y, z]
QZ90 = np.array([np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])


def test_rotation_about_z_maps_body_x_to_earth_y():
    np.testing.assert_allclose(rotate(QZ90, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(rotate_inverse(QZ90, [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0], atol=1e-12)
    assert np.isclose(angle_between(np.array([1.0, 0, 0, 0]), QZ90), np.pi / 2)


def test_read_only_arrays_are_accepted_and_left_alone():
    q = np.tile(QZ90, (3, 1))
    v = np.eye(3)
    q.setflags(write=False)
    v.setflags(write=False)
    out = rotate(q, v)
    np.testing.assert_allclose(out[0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_array_equal(v, np.eye(3))


def test_round_trip_keeps_scalar_first_with_non_negative_w():
    q = from_rotation(to_rotation(-QZ90))  # -q is the same rotation
    np.testing.assert_allclose(q, QZ90, atol=1e-12)
