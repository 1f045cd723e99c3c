"""NEES and NIS on cases with known answers, and the Kalman estimators' consistency on the
simulated scenarios."""

import numpy as np
import pytest
from scipy.stats import chi2

from limbtrack.estimators import average_nees_inside, chi2_bounds, nees, nis
from limbtrack.evaluation.fusion_runner import run_fusion, simulated_case


def test_nees_hand_case():
    # error (1, 0, 0) against P = diag(4, 1, 1): 1/4; error (0, 2, 0) against identity: 4
    assert nees(np.array([1.0, 0, 0]), np.zeros(3), np.diag([4.0, 1, 1])) == pytest.approx(0.25, abs=1e-15)
    out = nees(np.array([[1.0, 0, 0], [0, 2.0, 0]]), np.zeros((2, 3)), np.stack([np.diag([4.0, 1, 1]), np.eye(3)]))
    np.testing.assert_allclose(out, [0.25, 4.0], atol=1e-15)


def test_nees_of_correctly_drawn_errors_averages_dim_x():
    # errors drawn from N(0, P): the mean NEES over 4000 draws must sit inside its 99.9 % chi-square interval
    rng = np.random.default_rng(7)
    A = rng.normal(size=(3, 3))
    P = A @ A.T + 0.1 * np.eye(3)
    err = rng.multivariate_normal(np.zeros(3), P, size=4000)
    mean, lo, hi, inside = average_nees_inside(nees(err, np.zeros_like(err), P), 3, 4000, 0.999)
    assert inside and lo < 3.0 < hi
    # and an over-confident covariance (P / 4) puts it far outside
    assert not average_nees_inside(nees(err, np.zeros_like(err), P / 4), 3, 4000, 0.999)[3]


def test_nis_accepts_filterpy_column_vectors():
    y = np.array([[1.0], [2.0]])
    assert nis(y, np.diag([1.0, 4.0])) == pytest.approx(2.0, abs=1e-15)
    ys = np.stack([y, 2 * y])
    np.testing.assert_allclose(nis(ys, np.stack([np.eye(2)] * 2)), [5.0, 20.0], atol=1e-12)


def test_chi2_bounds_hand_values():
    lo, hi = chi2_bounds(3, 1, 0.95)
    assert lo == pytest.approx(chi2.ppf(0.025, 3), abs=1e-12) and hi == pytest.approx(chi2.ppf(0.975, 3), abs=1e-12)
    lo, hi = chi2_bounds(3, 50, 0.95)
    assert lo == pytest.approx(chi2.ppf(0.025, 150) / 50, abs=1e-12) and lo < 3 < hi


def test_bad_input():
    with pytest.raises(ValueError, match="positive definite"):
        nees(np.ones(3), np.zeros(3), -np.eye(3))
    with pytest.raises(ValueError, match="NaN"):
        nees(np.array([np.nan, 0, 0]), np.zeros(3), np.eye(3))
    with pytest.raises(ValueError, match=">= 1"):
        chi2_bounds(0, 1)


SEEDS = range(5)


@pytest.mark.parametrize("estimator, scenario", [
    ("gated-kalman", "z-line-occlusion"),
    ("gated-kalman", "wrist-raise"),
    ("kalman", "wrist-raise"),
    ("kalman", "z-line"),
])
def test_scenario_average_nees_inside_chi2_bounds(estimator, scenario):
    # Position NEES (3 dof) at every IMU output, averaged per run, over 5 seeds. The samples of one
    # run are correlated in time, so the bounds count each run as one chi-square(3) value: the
    # conservative interval chi2(15)/5 at 95 %, i.e. [1.25, 5.50]. The plain Kalman filter has no
    # outlier rejection, so it is checked only where the Kinect has no occlusion.
    means = []
    for seed in SEEDS:
        case = simulated_case(scenario, seed, orientation="oracle")
        traj = run_fusion(estimator, case.inputs).trajectory
        means.append(nees(case.truth_at(traj.t), traj.pos, traj.cov).mean())
    mean, lo, hi, inside = average_nees_inside(np.array(means), 3, len(means), 0.95)
    assert inside, f"average NEES {mean:.2f} outside [{lo:.2f}, {hi:.2f}]"


def test_plain_kalman_is_inconsistent_under_occlusion_and_gating_fixes_it():
    # the same seed: accepting the Kinect's confident jumps blows the plain filter's NEES up
    case = simulated_case("z-line-occlusion", 0, orientation="oracle")
    plain = run_fusion("kalman", case.inputs).trajectory
    gated = run_fusion("gated-kalman", case.inputs).trajectory
    e_plain = nees(case.truth_at(plain.t), plain.pos, plain.cov).mean()
    e_gated = nees(case.truth_at(gated.t), gated.pos, gated.cov).mean()
    assert e_plain > chi2_bounds(3, 1, 0.99)[1] > e_gated
