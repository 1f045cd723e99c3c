"""Wahba / Kabsch rotation between frames (preprocessing.frame_alignment) on vectors with known rotation."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbtrack.preprocessing.frame_alignment import rotation_angle, wahba_rotation

R_TRUE = Rotation.from_euler("zyx", [35, -20, 10], degrees=True).as_matrix()


def test_noise_free_vectors_give_the_rotation_exactly():
    a = np.random.default_rng(0).normal(size=(50, 3))
    fit = wahba_rotation(a, a @ R_TRUE.T)
    assert rotation_angle(fit.rotation, R_TRUE) < 1e-9  # exact data: only round-off remains
    assert fit.condition > 0.3 and fit.reliable


def test_noisy_vectors_error_matches_the_stated_uncertainty():
    rng = np.random.default_rng(1)
    errors, stds = [], []
    for _ in range(200):
        a = rng.normal(size=(40, 3))
        b = a @ R_TRUE.T + rng.normal(0, 0.1, (40, 3))
        fit = wahba_rotation(a, b)
        errors.append(rotation_angle(fit.rotation, R_TRUE))
        stds.append(fit.angle_std)
    # for an isotropic spread the error angle's RMS is sqrt(sum of the three per-axis variances);
    # 25 % covers the Monte-Carlo spread of 200 draws and the small-angle approximation
    predicted = np.sqrt(np.mean(np.sum(np.square(stds), axis=1)))
    assert np.sqrt(np.mean(np.square(errors))) == pytest.approx(predicted, rel=0.25)


def test_one_axis_motion_cannot_fix_the_rotation_about_that_axis():
    rng = np.random.default_rng(2)
    axis = np.array([0.0, 0.6, 0.8])
    a = rng.normal(size=(100, 1)) * axis + rng.normal(0, 1e-3, (100, 3))
    fit = wahba_rotation(a, a @ R_TRUE.T)
    assert fit.condition < 0.01
    assert not fit.reliable and any("condition" in p for p in fit.problems)
    assert abs(fit.weakest_axis @ axis) > 0.99  # the undetermined rotation is about the motion axis


def test_planar_motion_still_fixes_the_rotation():
    rng = np.random.default_rng(3)
    a = np.zeros((80, 3))
    a[:, :2] = rng.normal(size=(80, 2))     # only in the x-y plane: rank 2 is enough
    fit = wahba_rotation(a, a @ R_TRUE.T)
    assert rotation_angle(fit.rotation, R_TRUE) < 1e-9
    assert fit.condition > 0.2


def test_result_is_a_proper_rotation_even_when_a_reflection_fits_better():
    rng = np.random.default_rng(4)
    a = rng.normal(size=(30, 3))
    mirror = np.diag([1.0, 1.0, -1.0])
    fit = wahba_rotation(a, a @ mirror.T)
    assert np.linalg.det(fit.rotation) == pytest.approx(1.0)
    assert fit.singular_values[2] < 0  # the signed third singular value records the reflection


def test_bad_input_and_caller_arrays():
    a = np.ones((5, 3))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        wahba_rotation(a, np.ones((5, 2)))
    with pytest.raises(ValueError, match="at least 2"):
        wahba_rotation(np.full((3, 3), np.nan), np.ones((3, 3)))
    b = np.random.default_rng(5).normal(size=(5, 3))
    before = b.copy()
    wahba_rotation(b, b)
    np.testing.assert_array_equal(b, before)


def _smooth_regressors(rng, n, p):
    """(n, 3, p) regressors that vary slowly along the samples, as a sensor's orientation does."""
    t = np.linspace(0, 1, n)[:, None, None]
    return np.sin(2 * np.pi * (t * rng.uniform(0.5, 2, (1, 3, p)) + rng.uniform(0, 1, (1, 3, p))))


def test_a_linear_nuisance_is_fitted_with_the_rotation():
    rng = np.random.default_rng(6)
    n = 200
    a = rng.normal(size=(n, 3))
    g = _smooth_regressors(rng, n, 3)
    beta = np.array([0.3, -0.2, 0.1])
    b = (a + np.einsum("nkp,p->nk", g, beta)) @ R_TRUE.T + rng.normal(0, 0.01, (n, 3))
    fit = wahba_rotation(a, b, regressors=g, regressor_std=1.0)
    plain = wahba_rotation(a, b)
    # noise 0.01 per component over 200 pairs: the stated uncertainties are about 0.05 deg and
    # 0.001; 4 sigma leaves room for the draw
    assert np.degrees(rotation_angle(fit.rotation, R_TRUE)) < 4 * fit.angle_std_deg
    np.testing.assert_array_less(np.abs(fit.nuisance - beta), 4 * fit.nuisance_std)
    # left out, the nuisance tilts the rotation far beyond that
    assert rotation_angle(plain.rotation, R_TRUE) > 10 * rotation_angle(fit.rotation, R_TRUE)


def test_a_nuisance_the_data_cannot_see_stays_at_its_prior():
    rng = np.random.default_rng(7)
    n = 100
    a = rng.normal(size=(n, 3))
    g = _smooth_regressors(rng, n, 2)
    g[:, :, 1] = 0.0  # the second parameter has no effect on any vector
    b = (a + 0.2 * g[:, :, 0]) @ R_TRUE.T + rng.normal(0, 0.01, (n, 3))
    fit = wahba_rotation(a, b, regressors=g, regressor_std=[0.5, 0.3])
    assert fit.nuisance[1] == 0.0  # nothing pulls it from the prior's mean (exactly: its column is zero)
    assert fit.nuisance_std[1] == pytest.approx(0.3, rel=1e-6)  # posterior = prior
    assert fit.nuisance[0] == pytest.approx(0.2, abs=4 * fit.nuisance_std[0])


def test_a_nuisance_that_mimics_a_rotation_widens_the_stated_uncertainty():
    # G_i beta = beta x a_i is, to first order, a rotation of a_i by beta: the data fix only
    # R exp([beta]x), so the rotation's marginal uncertainty about every axis is the prior's
    # std combined with the data's (hand-derived: sqrt(prior^2 + data^2))
    rng = np.random.default_rng(8)
    n = 300
    a = rng.normal(size=(n, 3))
    g = np.zeros((n, 3, 3))
    for k in range(3):
        g[:, :, k] = np.cross(np.eye(3)[k], a)  # column k: e_k x a_i
    b = a @ R_TRUE.T + rng.normal(0, 0.01, (n, 3))
    prior = 0.02  # rad
    plain = wahba_rotation(a, b)
    fit = wahba_rotation(a, b, regressors=g, regressor_std=prior)
    expected = np.sqrt(prior**2 + plain.angle_std**2)
    np.testing.assert_allclose(np.sort(fit.angle_std), np.sort(expected), rtol=0.05)  # 5 %: second-order terms
    assert fit.angle_std_deg > 5 * plain.angle_std_deg


def test_regressors_need_a_prior_and_matching_shapes():
    a = np.random.default_rng(9).normal(size=(10, 3))
    with pytest.raises(ValueError, match="regressor_std"):
        wahba_rotation(a, a, regressors=np.zeros((10, 3, 2)))
    with pytest.raises(ValueError, match="regressor_std"):
        wahba_rotation(a, a, regressors=np.zeros((10, 3, 2)), regressor_std=0.0)
    with pytest.raises(ValueError, match=r"\(10, 3, P\)"):
        wahba_rotation(a, a, regressors=np.zeros((10, 2)), regressor_std=1.0)


def test_angle_bound_matches_the_chi_square_quantiles():
    # hand-derived: one dominant axis gives the normal's 95 % point 1.96 sigma; three equal axes
    # the chi-square(3) point sqrt(7.815) = 2.795 sigma (the Satterthwaite form is exact for both)
    from limbtrack.preprocessing.frame_alignment import RotationFit
    one = RotationFit(rotation=np.eye(3), singular_values=np.ones(3), condition=1.0,
                      angle_std=np.radians([0.0, 0.0, 1.0]), weakest_axis=np.array([0, 0, 1.0]), residual_rms=0.0, n=10)
    assert one.angle_bound_deg(0.95) == pytest.approx(1.960, abs=1e-3)
    iso = replace(one, angle_std=np.radians([1.0, 1.0, 1.0]))
    assert iso.angle_bound_deg(0.95) == pytest.approx(2.795, abs=1e-3)
    assert replace(one, angle_std=np.array([0.0, 0.0, np.inf])).angle_bound_deg() == np.inf
    with pytest.raises(ValueError, match="confidence"):
        one.angle_bound_deg(1.5)

