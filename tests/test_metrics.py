"""Metric plugins against hand-derived cases: a truth, an estimate with a known error, known decisions."""

import numpy as np
import pytest
from scipy.stats import chi2

from limbtrack.evaluation.estimator_runs import EstimatorResult
from limbtrack.evaluation.fusion_runner import FusionInputs
from limbtrack.evaluation.harness_scenarios import Case
from limbtrack.evaluation.metrics import METRICS, nees_bounds, paired, score
from limbtrack.sensors import Trajectory


def _case(t_truth, truth_pos, dense=True, occlusions=(), artefact=None, m=10):
    t_imu = np.linspace(0.0, 1.0, 11)
    t_kin = np.linspace(0.0, 0.9, m)
    inputs = FusionInputs(t_imu=t_imu, lin_acc=np.zeros((11, 3)), rest=np.zeros(11, bool), imu_pos=np.zeros((11, 3)),
                          t_kinect=t_kin, kinect_pos=np.zeros((m, 3)), kinect_state=np.full(m, 2, np.int8))
    return Case(scenario="hand", seed=0, group="synthetic", inputs=inputs, imu_tracks={"zupt": None, "paper": None},
                truth_t=np.asarray(t_truth, float), truth_pos=np.asarray(truth_pos, float), dense_truth=dense,
                occlusions=tuple(occlusions), artefact=np.zeros(m, np.uint8) if artefact is None else artefact,
                alignment="identity")


def _line(t):
    return np.stack([0.1 * t, 0.2 * t, 1.0 + 0 * t], axis=1)


def test_constant_offset_gives_its_norm_as_rmse_max_and_final_error():
    t = np.linspace(0.0, 1.0, 1001)
    case = _case(t, _line(t))
    t_est = np.linspace(0.0, 1.0, 11)
    offset = np.array([0.003, 0.004, 0.0])  # 3-4-5 mm
    result = EstimatorResult("x", Trajectory(t=t_est, pos=_line(t_est) + offset))
    values = score(case, result)
    # the truth is linear, so its interpolation at the estimate times is exact up to rounding
    assert values["rmse_mm"] == pytest.approx(5.0, abs=1e-9)
    assert values["rmse_x_mm"] == pytest.approx(3.0, abs=1e-9)
    assert values["rmse_y_mm"] == pytest.approx(4.0, abs=1e-9)
    assert values["rmse_z_mm"] == pytest.approx(0.0, abs=1e-9)
    assert values["max_error_mm"] == pytest.approx(5.0, abs=1e-9)
    assert values["final_error_mm"] == pytest.approx(5.0, abs=1e-9)
    assert "occluded_rmse_mm" not in values  # no occlusion in the case: left out, not NaN
    assert "nees_mean" not in values and "cost_us_per_sample" not in values


def test_occluded_error_uses_only_the_samples_inside_the_occlusions():
    t = np.linspace(0.0, 1.0, 1001)
    case = _case(t, _line(t), occlusions=[(0.45, 0.75)])
    t_est = np.linspace(0.0, 1.0, 11)
    pos = _line(t_est)
    pos[5:8, 0] += 0.010  # 10 mm at t = 0.5, 0.6, 0.7: exactly the occluded samples
    values = score(case, EstimatorResult("x", Trajectory(t=t_est, pos=pos)))
    assert values["occluded_rmse_mm"] == pytest.approx(10.0, abs=1e-9)
    assert values["rmse_mm"] == pytest.approx(np.sqrt(3 * 100 / 11), abs=1e-9)


def test_sparse_truth_is_met_by_interpolating_the_estimate():
    t_truth = np.array([0.25, 0.55, 2.0])  # the last is outside the estimate: not scored
    case = _case(t_truth, _line(t_truth), dense=False)
    t_est = np.linspace(0.0, 1.0, 11)
    p = paired(case, EstimatorResult("x", Trajectory(t=t_est, pos=_line(t_est) + [0.0, 0.0, 0.002])))
    np.testing.assert_allclose(p.t, [0.25, 0.55])
    np.testing.assert_allclose(p.error, [[0, 0, 0.002]] * 2, atol=1e-12)


def test_gaps_in_a_dense_truth_are_not_scored():
    t = np.linspace(0.0, 1.0, 101)
    truth = _line(t)
    truth[40:61] = np.nan  # an optical gap from 0.4 to 0.6 s
    case = _case(t, truth)
    t_est = np.linspace(0.0, 1.0, 11)
    p = paired(case, EstimatorResult("x", Trajectory(t=t_est, pos=_line(t_est))))
    assert not np.any((p.t > 0.35) & (p.t < 0.65))
    assert p.t.size == 8


def test_nees_of_a_known_error_and_covariance():
    t = np.linspace(0.0, 1.0, 1001)
    case = _case(t, _line(t))
    t_est = np.linspace(0.0, 1.0, 11)
    sigma = 0.002
    error = np.zeros((11, 3))
    error[:, 0] = sigma * np.arange(11) / 2  # NEES_k = (k/2)², k = 0..10
    cov = np.tile(np.eye(3) * sigma**2, (11, 1, 1))
    values = score(case, EstimatorResult("x", Trajectory(t=t_est, pos=_line(t_est) + error, cov=cov)))
    expected = (np.arange(11) / 2) ** 2
    assert values["nees_mean"] == pytest.approx(expected.mean() / 3, rel=1e-9)
    lo, hi = chi2.ppf(0.025, 3), chi2.ppf(0.975, 3)
    assert values["nees_in_95"] == pytest.approx(np.mean((expected >= lo) & (expected <= hi)))


def test_nis_normalised_by_each_updates_dof():
    case = _case(np.linspace(0, 1, 11), _line(np.linspace(0, 1, 11)))
    result = EstimatorResult("x", Trajectory(t=np.linspace(0, 1, 11), pos=_line(np.linspace(0, 1, 11))),
                             nis=np.array([3.0, 12.0, 0.0]), nis_dof=np.array([3, 6, 3]))
    values = score(case, result)
    assert values["nis_mean"] == pytest.approx((1.0 + 2.0 + 0.0) / 3)
    # 3 (dof 3) and 12 (dof 6) lie inside their 95 % intervals; 0 lies below chi2(3)'s 2.5 % point
    assert values["nis_in_95"] == pytest.approx(2 / 3)


def test_rejection_precision_and_recall_against_injected_outliers():
    # samples: 0-1 clean, 2 frozen, 3 jump, 4 inferred-noisy, 5 lost (never judged), 6-9 clean
    artefact = np.array([0, 0, 2, 3, 4, 1, 0, 0, 0, 0], np.uint8)
    case = _case(np.linspace(0, 1, 11), _line(np.linspace(0, 1, 11)), artefact=artefact)
    decided = np.ones(10, bool)
    decided[5] = False
    rejected = np.zeros(10, bool)
    rejected[[2, 3, 7]] = True  # two true outliers caught, one clean sample rejected, sample 4 missed
    result = EstimatorResult("x", Trajectory(t=np.linspace(0, 1, 11), pos=_line(np.linspace(0, 1, 11))),
                             decided=decided, rejected=rejected)
    values = score(case, result)
    assert values["rejection_precision"] == pytest.approx(2 / 3)
    assert values["rejection_recall"] == pytest.approx(2 / 3)


def test_cost_and_latency():
    case = _case(np.linspace(0, 1, 11), _line(np.linspace(0, 1, 11)))
    result = EstimatorResult("x", Trajectory(t=np.linspace(0, 1, 11), pos=_line(np.linspace(0, 1, 11))),
                             wall_s=0.02, samples=100, latency=np.array([0.010, 0.030]))
    values = score(case, result, ["cost"])
    assert values == pytest.approx({"cost_us_per_sample": 200.0, "latency_mean_ms": 20.0, "latency_max_ms": 30.0})


def test_nees_bounds_shrink_with_runs_and_bracket_one():
    lo1, hi1 = nees_bounds(1)
    lo50, hi50 = nees_bounds(50)
    assert lo1 < lo50 < 1.0 < hi50 < hi1
    # chi2(150) / 150 has its 95 % interval at about 1 ± 1.96 sqrt(2/150)
    assert hi50 - 1.0 == pytest.approx(1.96 * np.sqrt(2 / 150), rel=0.1)


def test_unknown_metric_lists_the_valid_ones():
    case = _case(np.linspace(0, 1, 11), _line(np.linspace(0, 1, 11)))
    with pytest.raises(ValueError, match="valid ones are rmse"):
        score(case, EstimatorResult("x", Trajectory(t=np.linspace(0, 1, 11), pos=_line(np.linspace(0, 1, 11)))), ["bogus"])
    assert list(METRICS)[:3] == ["rmse", "max_error", "occluded"]
