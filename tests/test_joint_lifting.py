"""Joint lifting (sensors.joint_lifting): hand-built depth frames with known answers, and a few
rendered frames where repair must rescue a wrist inside a shadow."""

import numpy as np
import pytest

from limbtrack.evaluation.occluders import pole_intervals, shadowing_pole
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.depth_repair import repair_depth
from limbtrack.sensors import KINECT_V1_DEPTH, KINECT_V2_DEPTH, back_project, project
from limbtrack.sensors.depth_sim import render_depth_sequence
from limbtrack.sensors.joint_lifting import (
    SURFACE_OFFSETS,
    LiftParams,
    depth_candidates,
    lift_frame,
    lift_sequence,
    lift_variance,
    ray_sphere_depth,
    ray_sphere_roots,
)
from limbtrack.sensors.kinect_sim import KINECT_PRESETS
from limbtrack.sensors.model import INFERRED, NOT_TRACKED, TRACKED

CAM = KINECT_V2_DEPTH


def _scene(limb_mm=2000, wall_mm=3000, box=(200, 200, 240, 240)):
    """A wall with a square limb in front: depth (424, 512) uint16 mm."""
    depth = np.full(CAM.shape, wall_mm, dtype=np.uint16)
    c0, r0, c1, r1 = box
    depth[r0:r1, c0:c1] = limb_mm
    return depth


def test_lift_on_a_flat_limb_matches_back_projection_and_variance():
    depth = _scene()
    uv = np.array([[220.0, 215.0]])
    out = lift_frame(uv, depth, CAM, ("WristRight",))
    z = 2.0 + SURFACE_OFFSETS["WristRight"]
    np.testing.assert_allclose(out.positions[0], back_project(220.0, 215.0, z, CAM)[0], atol=1e-12)
    assert out.state[0] == TRACKED
    # the variance by hand: Kinect v2 lateral a + c z, axial a + b z^2, plus (1 px * z / f)^2 on two axes
    spec = KINECT_PRESETS["v2"]
    lat, ax = spec.noise_floor + spec.noise_lateral_coef * z, spec.noise_floor + spec.noise_axial_coef * z**2
    expected = (2 * lat**2 + ax**2) / 3 + 2 / 3 * (z / CAM.fx) ** 2
    assert out.variance[0] == pytest.approx(expected, rel=1e-12)


def test_variance_grows_with_depth():
    z = np.array([1.0, 2.0, 4.0])
    var = lift_variance(z, CAM, np.full(3, TRACKED))
    assert np.all(np.diff(var) > 0)
    inferred = lift_variance(z, CAM, np.full(3, INFERRED))
    assert np.all(inferred > var)


def test_foreground_cluster_wins_at_a_limb_edge():
    # pixel (201, 220): the 7x7 patch holds 4 limb columns (28 px at 2.0 m) and 3 wall columns
    cands = depth_candidates(_scene(), 201, 220, LiftParams())
    assert [round(c[0], 3) for c in cands] == [2.0, 3.0]
    out = lift_frame(np.array([[201.0, 220.0]]), _scene(), CAM, ("WristRight",))
    assert out.positions[0, 2] == pytest.approx(2.0 + SURFACE_OFFSETS["WristRight"])


def test_hole_at_the_pixel_gives_an_inferred_patch_depth():
    depth = _scene()
    depth[213:218, 218:223] = 0          # a 5x5 hole around the joint; the 7x7 patch keeps a ring
    out = lift_frame(np.array([[220.0, 215.0]]), depth, CAM, ("WristRight",))
    assert out.state[0] == INFERRED
    assert out.positions[0, 2] == pytest.approx(2.0 + SURFACE_OFFSETS["WristRight"])


def test_no_depth_outside_image_or_missing_pixel_is_not_tracked():
    depth = _scene()
    depth[205:226, 205:226] = 0          # larger than the patch
    uv = np.array([[215.0, 215.0], [-5.0, 10.0], [np.nan, 3.0], [511.6, 10.0]])
    out = lift_frame(uv, depth, CAM, ("WristRight", "ElbowRight", "HandRight", "Head"))
    assert list(out.state) == [NOT_TRACKED] * 4
    assert np.all(np.isnan(out.positions)) and np.all(np.isnan(out.variance))


def test_bone_check_prefers_the_cluster_that_fits_and_falls_back_to_the_ray():
    joints = ("ElbowRight", "WristRight")
    elbow = np.array([0.0, 0.0, 2.5])
    wrist_surface = 2.3                   # the wrist's visible skin, 0.2 m in front of the elbow
    depth = np.full(CAM.shape, 2500, dtype=np.uint16)
    uv_w = project(np.array([0.1, 0.0, wrist_surface + 0.03]), CAM)
    c, r = np.round(uv_w).astype(int)
    depth[r - 10:r + 11, c - 10:c + 11] = int(wrist_surface * 1000)
    depth[r - 3:r + 4, c - 3:c - 1] = 1200  # an occluder covering part of the wrist's patch
    uv = np.array([project(elbow, CAM), uv_w])
    length = float(np.linalg.norm(back_project(*uv_w, wrist_surface + 0.03, CAM)[0] - (elbow + [0, 0, 0.04])))
    out = lift_frame(uv, depth, CAM, joints, {("ElbowRight", "WristRight"): length})
    assert depth_candidates(depth, *uv_w)[0][0] == pytest.approx(1.2)   # nearest is the occluder
    assert out.positions[1, 2] == pytest.approx(wrist_surface + 0.03)   # but the wrist is chosen
    assert out.state[1] == TRACKED
    # a bone 30 % longer than any surface allows: the joint goes on its ray at the bone's length
    out = lift_frame(uv, depth, CAM, joints, {("ElbowRight", "WristRight"): 1.3 * length})
    assert out.state[1] == INFERRED
    assert np.linalg.norm(out.positions[1] - out.positions[0]) == pytest.approx(1.3 * length, rel=1e-9)


def test_ray_sphere_depth_picks_the_intersection_behind_the_surface():
    centre = np.array([0.0, 0.0, 2.0])
    z = ray_sphere_depth(CAM.cx, CAM.cy, centre, 0.3, 1.0, CAM)   # the optical axis through the centre
    assert z == pytest.approx(1.7)                                  # near root, behind a surface at 1.0 m
    assert ray_sphere_depth(CAM.cx, CAM.cy, centre, 0.3, 1.9, CAM) == pytest.approx(2.3)


def test_bad_frames_raise():
    uv = np.array([[10.0, 10.0]])
    with pytest.raises(ValueError, match="does not match the intrinsics"):
        lift_frame(uv, np.ones(KINECT_V1_DEPTH.shape, np.uint16), CAM, ("WristRight",))
    with pytest.raises(ValueError, match="uint16"):
        lift_frame(uv, np.ones(CAM.shape), CAM, ("WristRight",))
    with pytest.raises(ValueError, match=r"\(1, 2\)"):
        lift_frame(np.ones((2, 2)), np.ones(CAM.shape, np.uint16), CAM, ("WristRight",))


def test_repair_rescues_a_wrist_inside_a_shadow():
    # wrist-raise with a pole whose IR shadow crosses the wrist: at 1.6-1.8 s the wrist's pixel
    # and its whole patch are holes in the raw depth
    sc = make_scenario("wrist-raise")
    times = np.array([0.5, 0.8, 1.6, 1.7, 1.8])   # two calibration frames at rest, three in the shadow
    frames = render_depth_sequence(sc.motion, times, seed=0, props=shadowing_pole(sc, pole_intervals(sc)))
    joints = tuple(frames[0].joints_cam)
    truth = np.stack([[f.joints_cam[j] for j in joints] for f in frames])
    uv = np.stack([project(x, CAM) for x in truth])
    w = joints.index("WristRight")
    raw = lift_sequence(times, uv, [f.observed for f in frames], CAM, joints)
    fixed = lift_sequence(times, uv, [repair_depth(f.observed, "improved", roi=f.roi) for f in frames], CAM, joints)
    assert np.all(raw.state[2:, w] == NOT_TRACKED)           # raw: the wrist drops out
    assert np.all(fixed.state[2:, w] != NOT_TRACKED)
    err = np.linalg.norm(fixed.positions[2:, w] - truth[2:, w], axis=1)
    # measured 3-48 mm: the repaired shadow takes the depth of the nearest lit wrist skin; 60 mm
    # is still far below the raw depth's dropout and the ~1 m of a lift onto the pole or the wall
    assert np.all(err < 0.06)


# --- repaired frames: measured-pixel masks -------------------------------------------------------

def test_measured_mask_of_a_raw_frame_changes_nothing():
    # raw depth has no repaired pixels: its mask (depth > 0) must give exactly the maskless lift
    depth = _scene()
    depth[213:218, 218:223] = 0
    uv = np.array([[220.0, 215.0], [201.0, 220.0], [300.0, 300.0]])
    joints = ("WristRight", "ElbowRight", "Head")
    a = lift_frame(uv, depth, CAM, joints)
    b = lift_frame(uv, depth, CAM, joints, measured=depth > 0)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.variance, b.variance)


def test_measured_pixels_outrank_a_nearer_repaired_surface():
    # the wrist's own pixel and the 5x5 around it were holes that a repair filled with an
    # occluder's depth (1.2 m, the shadow filled with foreground); the 24 measured pixels of the
    # 7x7 patch ring show the wrist skin at 2.0 m
    depth = _scene()
    measured = np.ones(CAM.shape, bool)
    depth[213:218, 218:223] = 1200
    measured[213:218, 218:223] = False
    uv = np.array([[220.0, 215.0]])
    assert lift_frame(uv, depth, CAM, ("WristRight",)).positions[0, 2] == pytest.approx(1.2 + 0.03)  # unmasked
    out = lift_frame(uv, depth, CAM, ("WristRight",), measured=measured)
    assert out.positions[0, 2] == pytest.approx(2.0 + SURFACE_OFFSETS["WristRight"])
    assert out.state[0] == INFERRED       # the own pixel is repaired: never tracked


def test_cluster_depth_comes_from_its_measured_pixels():
    # one cluster (all within the 5 cm gap): 24 measured pixels at 2.000 m, 25 repaired at 2.040 m
    depth = _scene()
    measured = np.ones(CAM.shape, bool)
    depth[213:218, 218:223] = 2040
    measured[213:218, 218:223] = False
    cands = depth_candidates(depth, 220, 215, LiftParams(), measured)
    assert len(cands) == 1 and cands[0].measured == 24 and not cands[0].own
    assert cands[0].depth == pytest.approx(2.0)                               # the median of the measured ones
    assert depth_candidates(depth, 220, 215, LiftParams())[0].depth == pytest.approx(2.04)  # all pixels


def test_a_joint_on_repaired_pixels_is_inferred_with_the_larger_variance():
    depth = _scene()
    uv = np.array([[220.0, 215.0]])
    tracked = lift_frame(uv, depth, CAM, ("WristRight",))
    repaired = lift_frame(uv, depth, CAM, ("WristRight",), measured=np.zeros(CAM.shape, bool))
    np.testing.assert_allclose(repaired.positions, tracked.positions, atol=1e-12)   # same surface
    assert (tracked.state[0], repaired.state[0]) == (TRACKED, INFERRED)
    factor = KINECT_PRESETS["v2"].inferred_noise_factor
    assert repaired.variance[0] > tracked.variance[0] * min(factor**2, 1.0 + 1e-9)
    assert repaired.variance[0] == pytest.approx(lift_variance(np.array([tracked.positions[0, 2]]), CAM,
                                                               np.array([INFERRED]))[0], rel=1e-12)


def _forearm_toward_camera(wrist_z: float, fill_z: float | None):
    """Elbow measured at 2.30 m; the forearm (0.27 m) points at the camera with the wrist at
    ``wrist_z``. Returns (uv (2, 2), depth frame, measured mask, wrist (3,), far root depth):
    the wrist's 9x9 neighbourhood is repaired with ``fill_z`` m (None: the far intersection of
    the wrist's ray with the forearm's sphere, minus the wrist's surface offset: the torso
    behind, as the improved repair fills a shadow)."""
    elbow = np.array([0.15, 0.05, 2.30])
    forearm = 0.27
    dz = elbow[2] - wrist_z
    wrist = elbow + np.array([0.0, -np.sqrt(forearm**2 - dz**2), -dz])
    uv = np.array([project(elbow, CAM), project(wrist, CAM)])
    far = max(ray_sphere_roots(*uv[1], elbow, forearm, CAM))
    depth = np.full(CAM.shape, 2600, dtype=np.uint16)
    measured = np.ones(CAM.shape, bool)
    ce, re = np.round(uv[0]).astype(int)
    depth[re - 6:re + 7, ce - 6:ce + 7] = round((elbow[2] - SURFACE_OFFSETS["ElbowRight"]) * 1000)
    cw, rw = np.round(uv[1]).astype(int)
    fill = far - SURFACE_OFFSETS["WristRight"] if fill_z is None else fill_z
    depth[rw - 4:rw + 5, cw - 4:cw + 5] = round(fill * 1000)
    measured[rw - 4:rw + 5, cw - 4:cw + 5] = False
    return uv, depth, measured, wrist, far


@pytest.mark.parametrize("dt", [1 / 30, 0.2])
def test_a_shadow_filled_with_the_torso_behind_does_not_capture_the_wrist(dt):
    # frame 0: the wrist's skin measured at 2.10 m. Frame 1: the wrist moved 1 cm toward the
    # camera into a shadow the repair filled with the torso behind it, which sits on the far
    # intersection of the wrist's ray with the forearm's sphere and so passes the bone check.
    # At 1/30 s the torso is beyond max_speed * dt of the path; at 0.2 s it is within reach but
    # farther from the path than the sphere's near intersection.
    uv0, depth0, _, wrist0, _ = _forearm_toward_camera(2.10, fill_z=2.10 - SURFACE_OFFSETS["WristRight"])
    uv1, depth1, measured1, wrist1, far = _forearm_toward_camera(2.09, fill_z=None)
    joints = ("ElbowRight", "WristRight")
    bones = {("ElbowRight", "WristRight"): 0.27}
    assert far - wrist1[2] > 0.3                         # the torso fill is > 30 cm behind the wrist
    args = (np.array([0.0, dt]), np.stack([uv0, uv1]), [depth0, depth1], CAM, joints, bones)
    if dt > 0.15:
        # without a mask the torso fill looks measured, is within reach of the last tracked
        # position, passes the bone check and is taken (at 1/30 s the reach alone rejects it)
        fooled = lift_sequence(*args)
        assert fooled.positions[1, 1, 2] == pytest.approx(far, abs=1e-3)   # 1 mm: the fill's mm rounding
        assert fooled.state[1, 1] == TRACKED
    out = lift_sequence(*args, measured=[np.ones(CAM.shape, bool), measured1])
    # the wrist goes on its ray at the forearm's length from the elbow, the intersection nearest
    # its path: exact up to the elbow's mm depth rounding (< 1 mm)
    assert np.linalg.norm(out.positions[1, 1] - wrist1) < 1e-3
    assert out.state[1, 1] == INFERRED and out.state[1, 0] == TRACKED


def test_a_repaired_surface_that_continues_the_path_is_used():
    # the same shadow, but filled with the wrist's own depth (a correct repair): the lift takes it
    uv0, depth0, _, _, _ = _forearm_toward_camera(2.10, fill_z=2.10 - SURFACE_OFFSETS["WristRight"])
    fill = 2.09 - SURFACE_OFFSETS["WristRight"]
    uv1, depth1, measured1, wrist1, _ = _forearm_toward_camera(2.09, fill_z=fill)
    out = lift_sequence(np.array([0.0, 1 / 30]), np.stack([uv0, uv1]), [depth0, depth1], CAM,
                        ("ElbowRight", "WristRight"), {("ElbowRight", "WristRight"): 0.27},
                        measured=[np.ones(CAM.shape, bool), measured1])
    np.testing.assert_allclose(out.positions[1, 1], back_project(*uv1[1], round(fill * 1000) / 1000 + 0.03, CAM)[0],
                               atol=1e-12)
    assert out.state[1, 1] == INFERRED


def test_bad_measured_masks_raise():
    depth = _scene()
    uv = np.array([[220.0, 215.0]])
    with pytest.raises(ValueError, match="measured: expected a bool mask"):
        lift_frame(uv, depth, CAM, ("WristRight",), measured=np.ones((10, 10), bool))
    with pytest.raises(ValueError, match="measured: expected a bool mask"):
        lift_frame(uv, depth, CAM, ("WristRight",), measured=depth)
    with pytest.raises(ValueError, match="give one per frame"):
        lift_sequence(np.zeros(1), uv[None], [depth], CAM, ("WristRight",), measured=[depth > 0, depth > 0])


def test_improved_repair_with_masks_keeps_the_raised_wrist_off_the_torso():
    # wrist-raise with the shadowing pole: from about 2.1 s the forearm points at the camera
    # inside the pole's shadow band, and the improved repair fills the band with the torso
    # 0.3-0.6 m behind the wrist (the far intersection of its ray with the forearm's sphere)
    sc = make_scenario("wrist-raise")
    times = np.r_[0.0, 1 / 3, 2 / 3, np.arange(21, 40) * 2 / 30]   # rest (bone lengths), then 15 Hz
    frames = render_depth_sequence(sc.motion, times, seed=0, props=shadowing_pole(sc, pole_intervals(sc)))
    joints = tuple(frames[0].joints_cam)
    truth = np.stack([[f.joints_cam[j] for j in joints] for f in frames])
    uv = np.stack([project(x, CAM) for x in truth])
    w = joints.index("WristRight")
    pix = np.round(uv[:, w]).astype(int)
    hole = np.array([f.observed[r, c] == 0 for f, (c, r) in zip(frames, pix)])
    repaired = [repair_depth(f.observed, "improved", roi=f.roi) for f in frames]
    masked = lift_sequence(times, uv, repaired, CAM, joints, measured=[f.observed > 0 for f in frames])
    unmasked = lift_sequence(times, uv, repaired, CAM, joints)
    err = np.linalg.norm(masked.positions[hole, w] - truth[hole, w], axis=1)
    fooled = np.linalg.norm(unmasked.positions[hole, w] - truth[hole, w], axis=1)
    assert hole.sum() >= 12
    assert fooled.max() > 0.3                   # measured 0.27-0.50 m from 2.1 s on: the torso captures it
    # measured 4-118 mm, median 14 mm: the hidden wrist sits on the sphere around a lifted elbow
    # that is itself 2-4 cm off (at the last frame more), and early in the shadow the fill lies
    # 4-7 cm from the skin. 30 mm on the median and 0.15 m on every frame stay well below the
    # torso capture's 0.3-0.5 m.
    assert np.median(err) < 0.03
    assert np.all(err < 0.15)
    assert np.all(masked.state[hole, w] == INFERRED)


def test_short_bones_get_the_absolute_tolerance_floor():
    # a 0.16 m bone seen 4 cm short: beyond 15 % (2.4 cm) but within the 5 cm floor
    joints = ("ElbowRight", "WristRight")
    depth = np.full(CAM.shape, 2500, dtype=np.uint16)           # the elbow lifts to 2.54 m
    surface = 2.45
    uv_w = project(np.array([0.08, 0.0, surface + 0.03]), CAM)
    c, r = np.round(uv_w).astype(int)
    depth[r - 4:r + 5, c - 4:c + 5] = int(surface * 1000)
    uv = np.array([[CAM.cx, CAM.cy], uv_w])
    elbow = back_project(CAM.cx, CAM.cy, 2.5 + SURFACE_OFFSETS["ElbowRight"], CAM)[0]
    seen = float(np.linalg.norm(back_project(*uv_w, surface + 0.03, CAM)[0] - elbow))
    bones = {("ElbowRight", "WristRight"): seen + 0.04}
    out = lift_frame(uv, depth, CAM, joints, bones)
    assert out.state[1] == TRACKED and out.positions[1, 2] == pytest.approx(surface + 0.03)
    strict = lift_frame(uv, depth, CAM, joints, bones, LiftParams(bone_tolerance_min=0.0))
    assert strict.state[1] == INFERRED
    assert np.linalg.norm(strict.positions[1] - strict.positions[0]) == pytest.approx(seen + 0.04, rel=1e-9)


def test_a_neighbours_surface_must_continue_the_joints_path():
    # frame 0: the wrist's skin (2.0 m) measured on its pixel, tracked. Frames 1-10 (30 Hz): its
    # pixel is a hole but the patch's ring shows the skin (inferred). Frame 11: the patch shows
    # only an occluder's edge at 1.0 m, which does not hold the wrist's pixel. The last tracked
    # position is 11/30 s old (reach 1.47 m at 4 m/s, so that check passes), but the last lifted
    # one is 1/30 s old (reach 0.13 m): the occluder is rejected and the wrist keeps its depth.
    uv = np.tile([[220.0, 215.0]], (12, 1, 1))
    frames = [_scene()]
    for _ in range(10):
        frames.append(_scene())
        frames[-1][213:218, 218:223] = 0
    occluded = _scene()
    occluded[212:219, 217:224] = 0
    occluded[212:219, 223] = 1000
    frames.append(occluded)
    out = lift_sequence(np.arange(12) / 30, uv, frames, CAM, ("WristRight",))
    z = 2.0 + SURFACE_OFFSETS["WristRight"]
    assert out.state[0, 0] == TRACKED and np.all(out.state[1:, 0] == INFERRED)
    assert out.positions[11, 0, 2] == pytest.approx(z)    # not 1.0 + 0.03


# --- rigid joints: a hidden shoulder keeps its side of the trunk -----------------------------------

def _shoulder_behind_the_arm():
    """SpineShoulder (skin 2.40 m, joint 2.50 m) and ShoulderRight (skin 2.47 m, joint 2.52 m), the
    shoulder 0.18 m to the side. Frame 0 shows both. Frame 1: the shoulder's pixel and the 5x5
    around it are holes and its patch's ring shows skin at 2.41 m (it lifts 6 cm in front of the
    shoulder). Frame 2: the upper arm (skin 2.15 m) covers the shoulder's whole patch. Returns
    (t, uv (3, 2, 2), frames, shoulder (3,))."""
    spine, shoulder = np.array([0.0, -0.30, 2.50]), np.array([0.18, -0.30, 2.52])
    uv = np.array([project(spine, CAM), project(shoulder, CAM)])
    c, r = np.round(uv[1]).astype(int)
    trunk = np.full(CAM.shape, 2400, dtype=np.uint16)
    trunk[r - 8:r + 9, c - 8:c + 9] = 2470
    ring = trunk.copy()
    ring[r - 3:r + 4, c - 3:c + 4] = 2410
    ring[r - 2:r + 3, c - 2:c + 3] = 0
    arm = trunk.copy()
    arm[r - 5:r + 6, c - 5:c + 6] = 2150
    return np.arange(3) / 30, np.stack([uv] * 3), [trunk, ring, arm], shoulder


def test_a_hidden_rigid_joint_takes_the_sphere_root_its_last_tracked_offset_points_to():
    # the bone table says 0.195 m; frame 0 sees 0.181 m (inside the 5 cm floor: tracked), frame 1
    # the ring's skin, 0.185 m from the spine (plausible: inferred, 6 cm in front). In frame 2 the
    # arm's surface is 0.35 m from the spine (rejected) and the shoulder is hidden: of the two
    # roots of its ray with the bone's sphere, the one nearest its last lifted position (frame 1,
    # in front) is the near one, 9 cm off. The shoulder girdle moves with the trunk, so its
    # frame-0 offset from the spine is the better reference: it points to the far root, 5 cm off.
    t, uv, frames, shoulder = _shoulder_behind_the_arm()
    joints, bones = ("SpineShoulder", "ShoulderRight"), {("SpineShoulder", "ShoulderRight"): 0.195}
    out = lift_sequence(t, uv, frames, CAM, joints, bones)
    assert list(out.state[:, 1]) == [TRACKED, INFERRED, INFERRED]
    assert out.positions[1, 1, 2] == pytest.approx(2.41 + SURFACE_OFFSETS["ShoulderRight"])
    near, far = ray_sphere_roots(*uv[2, 1], out.positions[2, 0], 0.195, CAM)
    assert abs(near - out.positions[1, 1, 2]) < abs(far - out.positions[1, 1, 2])   # the path points near
    assert abs(far - shoulder[2]) < abs(near - shoulder[2]) - 0.03                  # the truth is nearer far
    assert out.positions[2, 1, 2] == pytest.approx(far, abs=1e-9)


def test_a_non_rigid_joint_still_follows_its_last_lifted_position():
    # the same frames with the joints named as an elbow and a wrist (a forearm turns about the
    # elbow, so a stale offset says nothing): the hidden wrist takes the root nearest its path
    t, uv, frames, _ = _shoulder_behind_the_arm()
    joints, bones = ("ElbowRight", "WristRight"), {("ElbowRight", "WristRight"): 0.195}
    offsets = {**SURFACE_OFFSETS, "ElbowRight": SURFACE_OFFSETS["SpineShoulder"],
               "WristRight": SURFACE_OFFSETS["ShoulderRight"]}        # the same depths as above
    out = lift_sequence(t, uv, frames, CAM, joints, bones, LiftParams(surface_offsets=offsets))
    assert list(out.state[:, 1]) == [TRACKED, INFERRED, INFERRED]
    near, _ = ray_sphere_roots(*uv[2, 1], out.positions[2, 0], 0.195, CAM)
    assert out.positions[2, 1, 2] == pytest.approx(near, abs=1e-9)


def test_limbs_of_the_wrong_shape_raise():
    with pytest.raises(ValueError, match=r"limbs: expected \(1, 3\)"):
        lift_frame(np.array([[220.0, 215.0]]), _scene(), CAM, ("WristRight",), limbs=np.zeros((2, 3)))


def test_depth_candidates_match_the_clusters_of_a_plain_numpy_reading():
    # reference: the patch's valid depths sorted, cut where neighbours differ by more than the
    # cluster gap, each cluster of min_support pixels its median (of the measured pixels when
    # min_support of them are); the candidates must carry exactly those values
    params = LiftParams()
    rng = np.random.default_rng(11)
    h = params.patch // 2
    for trial in range(40):
        depth = np.zeros((424, 512), np.uint16)
        u, v = 200.0 + trial, 150.0 + trial
        patch = rng.choice([0, 1800, 1830, 2400, 2420, 3100], size=(2 * h + 1, 2 * h + 1)).astype(np.uint16)
        patch += rng.integers(0, 15, patch.shape).astype(np.uint16) * (patch > 0)
        depth[int(v) - h:int(v) + h + 1, int(u) - h:int(u) + h + 1] = patch
        measured = rng.random(depth.shape) < 0.7
        got = depth_candidates(depth, u, v, params, measured)
        window = depth[int(v) - h:int(v) + h + 1, int(u) - h:int(u) + h + 1]
        seen = measured[int(v) - h:int(v) + h + 1, int(u) - h:int(u) + h + 1]
        ok = window > 0
        order = np.argsort(window[ok], kind="stable")
        vals, meas = window[ok][order] / 1000.0, seen[ok][order]
        cuts = np.flatnonzero(np.diff(vals) > params.cluster_gap) + 1
        want = []
        for c, m in zip(np.split(vals, cuts), np.split(meas, cuts)):
            if c.size >= params.min_support:
                want.append((float(np.median(c[m] if m.sum() >= params.min_support else c)), int(m.sum())))
        assert [(c.depth, c.measured) for c in got] == want
