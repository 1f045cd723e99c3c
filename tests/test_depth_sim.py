"""Depth-frame renderer: hand-derived depths, shadow geometry, hole bookkeeping, seeds, bad input."""

from types import SimpleNamespace

import numpy as np
import pytest

from limbtrack.sensors.camera import KINECT_V1_DEPTH, KINECT_V2_DEPTH, back_project, project
from limbtrack.sensors.depth_sim import (
    HOLE_DARK,
    HOLE_NONE,
    HOLE_RANGE,
    HOLE_SHADOW,
    Capsule,
    SceneSpec,
    render_capsules,
    render_depth_frame,
    render_depth_sequence,
)
from limbtrack.sensors.kinect_sim import default_camera_pose
from limbtrack.sensors.model import Motion

# The default pose of docs/architecture.md: camera 2.5 m in front of the subject, 1.0 m high.
POSE = SimpleNamespace(
    R_cam_from_earth=np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]),
    origin=np.array([0.0, -2.5, 1.0]),
)
FX = KINECT_V2_DEPTH.fx


def standing_joints(arm_forward: float = 0.0) -> dict[str, np.ndarray]:
    """A standing person at the earth origin; the left wrist ``arm_forward`` m toward the camera."""
    j = {
        "Head": [0.0, 0.0, 1.65], "SpineShoulder": [0.0, 0.0, 1.42], "SpineBase": [0.0, 0.0, 0.95],
        "ShoulderRight": [-0.18, 0.0, 1.40], "ElbowRight": [-0.20, 0.0, 1.12],
        "WristRight": [-0.21, 0.0, 0.88], "HandRight": [-0.21, 0.0, 0.80],
        "ShoulderLeft": [0.18, 0.0, 1.40], "ElbowLeft": [0.20, -arm_forward / 2, 1.18],
        "WristLeft": [0.20, -arm_forward, 1.20], "HandLeft": [0.20, -arm_forward - 0.08, 1.21],
    }
    return {k: np.array(v) for k, v in j.items()}


@pytest.fixture(scope="module")
def frame():
    return render_depth_frame(standing_joints(0.4), POSE, seed=1)


def test_shapes_and_dtypes(frame):
    assert frame.true.shape == frame.observed.shape == frame.hole_type.shape == (424, 512)
    assert frame.true.dtype == np.uint16 and frame.observed.dtype == np.uint16
    assert frame.hole_type.dtype == np.uint8 and frame.person_mask.dtype == bool
    v1 = render_depth_frame(standing_joints(), POSE, intrinsics=KINECT_V1_DEPTH)
    assert v1.true.shape == (240, 320)


def test_wall_and_floor_depths_are_hand_derived(frame):
    # The wall is perpendicular to the optical axis 4.0 m away: camera z = 4000 mm on every wall pixel.
    assert frame.true[20, 20] == 4000 and frame.true[20, 500] == 4000
    # Floor 1.0 m below the camera: at row v, z = 1.0 * fy / (v - cy) = 365.456 / (400 - 205.395) m.
    assert frame.true[400, 30] == round(1000 * 365.456 / (400 - 205.395))


def test_sphere_nearest_depth():
    # Sphere of radius 0.1 m centred on the optical axis 2.0 m ahead (earth y = -0.5): nearest 1.900 m.
    ball = Capsule(np.array([0.0, -0.5, 1.0]), np.array([0.0, -0.5, 1.0]), 0.1, "ball")
    f = render_capsules([ball], POSE, holes=False)
    # The pixel nearest the axis is 0.4 px off it: the surface there is 1e-6 m farther, below 1 mm.
    assert f.true[205, 255] == 1900
    assert f.true[f.person_mask].min() == 1900
    # Its silhouette radius in rows: fy * r / sqrt(z^2 - r^2) = 18.3 px; the mask spans 2*18.3 +- 1 px.
    rows = np.flatnonzero(f.person_mask[:, 255])
    assert abs(rows.size - 2 * FX * 0.1 / np.sqrt(2.0**2 - 0.1**2)) <= 1.0


def _pole(depth_m: float, radius: float = 0.05) -> Capsule:
    y = depth_m - 2.5  # camera at earth y = -2.5 looking along +y
    return Capsule(np.array([0.0, y, 0.4]), np.array([0.0, y, 1.6]), radius, "pole")


@pytest.mark.parametrize("baseline", [0.075, 0.05, -0.075])
def test_shadow_band_side_and_width(baseline):
    f = render_capsules([_pole(2.0)], POSE, seed=0, baseline_m=baseline)
    row = 205  # the pole spans rows ~120-290; this row is on the optical axis
    pole_cols = np.flatnonzero(f.person_mask[row])
    shadow_cols = np.flatnonzero(f.hole_type[row] == HOLE_SHADOW)
    expected = FX * abs(baseline) * (1 / 2.0 - 1 / 4.0)  # disparity difference front vs wall, px
    # Width within 1.5 px: pixel quantisation of both band ends (1 px) plus the emitter's and the
    # camera's tangent points on the 5 cm pole differing by < 0.3 px.
    assert abs(shadow_cols.size - expected) <= 1.5
    assert np.all(np.diff(shadow_cols) == 1)  # one contiguous band
    if baseline > 0:  # emitter at camera +x: band on the -u (left) side, touching the pole
        assert shadow_cols.max() == pole_cols.min() - 1
    else:
        assert shadow_cols.min() == pole_cols.max() + 1
    # the band is background: the wall's true depth, not the pole's
    assert np.all(f.true[row, shadow_cols] == 4000)


def test_shadow_width_grows_with_depth_difference():
    widths = []
    for z in (1.5, 2.5, 3.5):
        f = render_capsules([_pole(z)], POSE, baseline_m=0.075)
        widths.append(int(np.sum(f.hole_type[205] == HOLE_SHADOW)))
    expected = [FX * 0.075 * (1 / z - 1 / 4.0) for z in (1.5, 2.5, 3.5)]  # 11.4, 4.1, 1.0 px
    assert widths[0] > widths[1] > widths[2]
    np.testing.assert_allclose(widths, expected, atol=1.5)  # same quantisation bound as above


def test_hole_bookkeeping(frame):
    holes = frame.hole_type != HOLE_NONE
    assert np.all(frame.observed[holes] == 0)
    np.testing.assert_array_equal(frame.observed[~holes], frame.true[~holes])
    assert np.all(frame.true > 0)  # every ray meets the wall or the floor
    assert np.all(frame.true[frame.person_mask] < 4000)


def test_default_hole_fraction_and_every_cause_present(frame):
    # Target band of the issue: 10-20 % holes (the paper's v2 frame had 14.6 %).
    assert 0.10 <= frame.hole_fraction <= 0.20
    by_type = frame.hole_fraction_by_type()
    for name in ("shadow", "speckle", "edge", "low_reflectance", "vignetting"):
        assert by_type[name] > 0.001, name
    assert by_type["out_of_range"] == 0.0  # wall at 4.0 m, person at 2.1-2.5 m: all in 0.5-4.5 m
    assert sum(by_type.values()) == pytest.approx(frame.hole_fraction)


def test_no_holes_when_disabled():
    f = render_depth_frame(standing_joints(), POSE, holes=False)
    np.testing.assert_array_equal(f.observed, f.true)
    assert not f.hole_type.any()


def test_out_of_range():
    far = render_depth_frame(standing_joints(), POSE, scene=SceneSpec(wall_distance=5.0), holes=True)
    wall = far.true == 5000
    assert wall.sum() > 50_000 and np.all(far.hole_type[wall] == HOLE_RANGE)
    near = render_capsules([_pole(0.4)], POSE)  # 0.35-0.4 m from the camera, nearer than 0.5 m
    assert np.all(near.hole_type[near.person_mask] == HOLE_RANGE)
    assert np.all(near.true[near.person_mask] > 0)  # the truth keeps the surface


def test_seeds_reproducible_and_distinct():
    a = render_depth_frame(standing_joints(), POSE, seed=7)
    b = render_depth_frame(standing_joints(), POSE, seed=7)
    c = render_depth_frame(standing_joints(), POSE, seed=8)
    np.testing.assert_array_equal(a.observed, b.observed)
    np.testing.assert_array_equal(a.hole_type, b.hole_type)
    assert np.mean(a.observed != c.observed) > 0.01
    np.testing.assert_array_equal(a.true, c.true)


def test_person_mask_and_roi(frame):
    left, top, right, bottom = frame.roi  # (x0, y0, x1, y1), exclusive ends
    assert frame.person_mask[:top].sum() == frame.person_mask[bottom:].sum() == 0
    assert frame.person_mask[:, :left].sum() == frame.person_mask[:, right:].sum() == 0
    assert frame.person_mask[top].any() and frame.person_mask[bottom - 1].any()  # tight box
    assert frame.person_mask[:, left].any() and frame.person_mask[:, right - 1].any()
    # Head top: sphere r = 0.1 at camera (0, 0.65, 2.5): tangent row cy - fy*tan(atan(0.65/2.5) + asin(0.1/2.583))
    ang = np.arctan2(0.65, 2.5) + np.arcsin(0.1 / np.hypot(0.65, 2.5))
    assert abs(top - (KINECT_V2_DEPTH.cy - FX * np.tan(ang))) <= 1.0  # within a pixel (quantisation)
    wrist = project(frame.joints_cam["WristLeft"])
    np.testing.assert_allclose(frame.joints_cam["WristLeft"], [-0.20, 1.20 - 1.0, 2.1], atol=1e-12)
    assert frame.person_mask[int(round(wrist[1])), int(round(wrist[0]))]


def test_sequence_follows_motion_and_keeps_dark_clothes():
    t = np.linspace(0.0, 1.0, 101)
    start, end = standing_joints(0.0), standing_joints(0.6)
    joints = {k: start[k] + (end[k] - start[k]) * t[:, None] for k in start}
    z3 = np.zeros((t.size, 3))
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1))
    motion = Motion(t=t, pos=joints["WristLeft"], vel=z3, acc=z3, quat=quat, gyr=z3, joints=joints)
    frames = render_depth_sequence(motion, [0.0, 0.5, 1.0], POSE, seed=3)
    assert len(frames) == 3
    wrist_depth = [f.joints_cam["WristLeft"][2] for f in frames]
    np.testing.assert_allclose(wrist_depth, [2.5, 2.2, 1.9], atol=1e-9)  # linear interpolation, exact
    # per-frame noise differs, the static wall patch stays
    assert np.mean(frames[0].hole_type != frames[1].hole_type) > 0.01
    wall0 = (frames[0].hole_type == HOLE_DARK) & ~frames[0].person_mask & (frames[0].true == 4000)
    wall2 = (frames[2].hole_type == HOLE_DARK) & ~frames[2].person_mask & (frames[2].true == 4000)
    box0, box2 = np.argwhere(wall0), np.argwhere(wall2)
    np.testing.assert_array_equal(box0.min(0), box2.min(0))
    np.testing.assert_array_equal(box0.max(0), box2.max(0))
    with pytest.raises(ValueError, match="inside the motion"):
        render_depth_sequence(motion, [0.5, 1.5], POSE)


def test_caller_joints_unchanged():
    j = standing_joints()
    keep = {k: v.copy() for k, v in j.items()}
    render_depth_frame(j, POSE)
    for k in j:
        np.testing.assert_array_equal(j[k], keep[k])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"joints_earth": {"Head": np.zeros(3)}}, "missing"),
        ({"joints_earth": {k: v * 1000 for k, v in standing_joints().items()}}, "millimetres"),
        ({"joints_earth": {**standing_joints(), "Head": np.array([0.0, np.nan, 1.6])}}, "NaN"),
        ({"pose": SimpleNamespace(R_cam_from_earth=2 * np.eye(3), origin=np.zeros(3))}, "proper rotation"),
        ({"pose": object()}, "R_cam_from_earth"),
        ({"speckel_prob": 0.1}, "unknown hole parameter"),
        ({"speckle_prob": 1.5}, "probability"),
        ({"intrinsics": "v2"}, "CameraIntrinsics"),
    ],
)
def test_bad_input(kwargs, message):
    args = {"joints_earth": standing_joints(), "pose": POSE, **kwargs}
    with pytest.raises(ValueError, match=message):
        render_depth_frame(**args)


# Every mechanism switched off; each test below switches one back on.
QUIET = dict(baseline_m=0.0, speckle_prob=0.0, edge_prob=0.0, grazing_start_deg=89.0, grazing_full_deg=90.0,
             dark_prob=0.0, vignette_r0=5.0, vignette_r1=6.0)


def test_quiet_parameters_give_no_holes():
    f = render_depth_frame(standing_joints(0.4), POSE, **QUIET)
    # only silhouette pixels within 1 deg of grazing may still drop; they are a few dozen at most
    assert np.count_nonzero(f.hole_type) < 100


def test_speckle_rate_follows_inverse_square_return():
    f = render_depth_frame(standing_joints(), POSE, seed=2, **{**QUIET, "speckle_prob": 0.01})
    wall = (f.true == 4000) & ~f.person_mask
    expected = 0.01 * (4.0 / 2.5) ** 2  # speckle_prob * (z / speckle_ref_depth)^2 = 0.0256
    measured = np.mean(f.hole_type[wall] == 2)
    # binomial standard error over ~150k pixels is 0.0004; 0.002 is 5 of them
    assert abs(measured - expected) < 0.002


def test_grazing_dropout_matches_incidence_angle_on_the_floor():
    f = render_depth_frame(standing_joints(), POSE, seed=4, **{**QUIET, "grazing_start_deg": 70.0,
                                                                "grazing_full_deg": 85.0})
    rays = KINECT_V2_DEPTH.pixel_rays()
    cos_inc = np.abs(rays[:, :, 1]) / np.linalg.norm(rays, axis=2)  # floor normal is camera +y
    p = np.clip((np.cos(np.radians(70)) - cos_inc) / (np.cos(np.radians(70)) - np.cos(np.radians(85))), 0, 1)
    floor = (f.true < 4000) & ~f.person_mask & (np.arange(424)[:, None] > 290)
    near = floor & (np.arange(424)[:, None] > 380)  # z < 2.1 m: incidence < 65 deg, no dropout
    assert not np.any(f.hole_type[near])
    band = floor & (p > 0.2) & (p < 0.8)
    assert band.sum() > 2000
    # measured rate vs the mean predicted probability: binomial error ~0.01 over > 2000 pixels
    assert abs(np.mean(f.hole_type[band] == 3) - p[band].mean()) < 0.04


def test_vignetting_in_corners_only():
    f = render_depth_frame(standing_joints(), POSE, seed=5, **{**QUIET, "vignette_r0": 1.1, "vignette_r1": 1.3})
    u = (np.arange(512) - KINECT_V2_DEPTH.cx) / 256
    v = (np.arange(424) - KINECT_V2_DEPTH.cy) / 212
    r = np.hypot(u[None, :], v[:, None])
    assert not np.any(f.hole_type[r < 1.1])
    assert np.all(f.hole_type[r > 1.3] == 5)


def test_hair_is_dark_with_the_set_probability():
    f = render_depth_frame(standing_joints(), POSE, seed=6, **{**QUIET, "dark_prob": 0.9, "n_dark_bands": 0,
                                                                "n_dark_wall_patches": 0})
    dark = f.hole_type == HOLE_DARK
    # hair: head-sphere points more than 0.2 radii (0.02 m) above the head centre, camera (0, 0.65, 2.5)
    v, u = np.nonzero(f.person_mask)
    pts = back_project(u, v, f.true[v, u] / 1000.0)
    on_head = np.linalg.norm(pts - [0.0, 0.65, 2.5], axis=1) < 0.1 + 0.002  # 2 mm: depth rounding
    hair = on_head & (pts[:, 1] - 0.65 > 0.02 + 0.002)
    below = on_head & (pts[:, 1] - 0.65 < 0.02 - 0.002)
    assert hair.sum() > 100
    assert not np.any(dark[v[below], u[below]])
    # fraction dropped within the hair: 0.9 +- 0.08 (binomial error 0.023 over ~170 pixels: 3.5 of them)
    assert abs(dark[v[hair], u[hair]].mean() - 0.9) < 0.08


def test_default_pose_is_the_architecture_pose():
    a = render_depth_frame(standing_joints(0.3), None, seed=9)
    b = render_depth_frame(standing_joints(0.3), POSE, seed=9)
    np.testing.assert_array_equal(a.observed, b.observed)
    # a CameraPose 3.0 m away: the wall stays 4.0 m from the camera, the head centre is 3.0 m deep
    far = render_depth_frame(standing_joints(), default_camera_pose(distance=3.0), holes=False)
    assert far.true[20, 20] == 4000
    np.testing.assert_allclose(far.joints_cam["Head"], [0.0, 0.65, 3.0], atol=1e-12)


def test_prop_occludes_the_wrist_and_is_not_the_person():
    joints = standing_joints(0.4)
    wrist_uv = np.round(project(POSE.R_cam_from_earth @ (joints["WristLeft"] - POSE.origin))).astype(int)
    # a 4 cm pole standing 1.5 m from the camera on the wrist's line of sight
    ray = joints["WristLeft"] - POSE.origin
    mid = POSE.origin + ray * (1.5 / ray[1])
    pole = Capsule(mid - [0, 0, 0.3], mid + [0, 0, 0.3], 0.04, "pole")
    f = render_depth_frame(joints, POSE, props=[pole], holes=False)
    assert not f.person_mask[wrist_uv[1], wrist_uv[0]]
    assert abs(int(f.true[wrist_uv[1], wrist_uv[0]]) - 1460) <= 2  # pole front at 1.5 - 0.04 m
    times = np.array([0.0, 1.0])
    z3 = np.zeros((2, 3))
    motion = Motion(t=times, pos=z3, vel=z3, acc=z3, quat=np.tile([1.0, 0, 0, 0], (2, 1)), gyr=z3,
                    joints={k: np.tile(v, (2, 1)) for k, v in joints.items()})
    frames = render_depth_sequence(motion, times, POSE, holes=False, props=lambda t: [pole] if t > 0.5 else [])
    assert frames[0].person_mask[wrist_uv[1], wrist_uv[0]] and not frames[1].person_mask[wrist_uv[1], wrist_uv[0]]


def test_person_out_of_view_has_no_roi():
    joints = {k: v + [10.0, 0.0, 0.0] for k, v in standing_joints().items()}
    f = render_depth_frame(joints, POSE)
    assert f.roi is None and not f.person_mask.any()


def test_bad_capsule():
    with pytest.raises(ValueError, match="radius"):
        Capsule(np.zeros(3), np.ones(3), -0.1)
    with pytest.raises(ValueError, match=r"\(3,\) point"):
        Capsule(np.zeros(2), np.ones(3), 0.1)
