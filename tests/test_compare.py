"""The harness: tidy table, values against a hand computation, executors giving one table, bad input."""

import numpy as np
import pandas as pd
import pytest

from limbtrack import evaluation
from limbtrack.evaluation.compare import COLUMNS, check_seeds, compare
from limbtrack.evaluation.fusion_runner import kinect_only
from limbtrack.evaluation.estimator_runs import run_estimator
from limbtrack.evaluation.harness_scenarios import build_case

SCENARIO = "x-move-bmi160"
TIMING = ("cost_us_per_sample", "latency_mean_ms", "latency_max_ms")
"""Wall-clock metrics, which differ between runs by nature."""


@pytest.fixture(scope="module")
def serial_table():
    return compare([SCENARIO], ["kinect-hold", "gated-kalman", "confidence"], seeds=[0, 1], workers=1)


def test_tidy_columns_one_row_per_value(serial_table):
    assert tuple(serial_table.columns) == COLUMNS
    assert set(serial_table.scenario) == {SCENARIO}
    assert set(serial_table.seed) == {0, 1}
    assert set(serial_table.estimator) == {"kinect-hold", "gated-kalman", "confidence"}
    assert not serial_table.duplicated(["scenario", "seed", "estimator", "metric"]).any()
    assert np.all(np.isfinite(serial_table.value))


def test_kinect_hold_rmse_matches_a_hand_computation(serial_table):
    case = build_case(SCENARIO, 1)
    hold = kinect_only(case.inputs, "hold")
    truth = case.truth_at(hold.t)
    by_hand = 1000 * np.sqrt(np.mean(np.sum((hold.pos - truth) ** 2, axis=1)))
    row = serial_table.query("seed == 1 and estimator == 'kinect-hold' and metric == 'rmse_mm'")
    assert row.value.item() == pytest.approx(by_hand, rel=1e-12)


def test_the_harness_function_is_the_package_contract():
    assert evaluation.compare is compare


def test_process_pool_gives_the_same_table(serial_table):
    pooled = compare([SCENARIO], ["kinect-hold", "gated-kalman", "confidence"], seeds=[0, 1], workers=2)
    a = serial_table[~serial_table.metric.isin(TIMING)].reset_index(drop=True)
    b = pooled[~pooled.metric.isin(TIMING)].reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b)  # seeded tasks: identical wherever they run


def test_dask_cluster_gives_the_same_table(serial_table):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        table = compare([SCENARIO], ["kinect-hold", "gated-kalman", "confidence"], seeds=[0, 1],
                        scheduler=cluster.scheduler_address)
    a = serial_table[~serial_table.metric.isin(TIMING)].reset_index(drop=True)
    b = table[~table.metric.isin(TIMING)].reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b)


def test_progress_bar_counts_every_task(tmp_path):
    import io

    stream = io.StringIO()
    compare([SCENARIO], ["kinect-hold"], seeds=[0, 1], workers=1, progress=stream)
    text = stream.getvalue()
    assert "1/2" in text and "2/2" in text and text.endswith("\n")


def test_a_method_that_cannot_run_is_reported_not_fatal():
    # the paper's IMU method needs a rest at both ends; UTD-MHAD trials start moving
    table = compare(["utd-a9_s1_t1"], ["imu-paper", "kinect-hold"], seeds=[0], workers=1)
    assert set(table.estimator) == {"kinect-hold"}
    assert any("imu-paper" in p and "rest" in p for p in table.attrs["problems"])


def test_unknown_scenario_lists_the_valid_names():
    with pytest.raises(ValueError, match=r"unknown name 'x-mov'.*x-move-bmi160"):
        compare(["x-mov"])


def test_unknown_estimator_lists_the_valid_names():
    with pytest.raises(ValueError, match=r"unknown name\(s\) .ekf.*confidence, confidence-kinect-fallback, confidence-paper-imu, bayesian"):
        compare([SCENARIO], ["ekf"])


@pytest.mark.parametrize("seeds", [0, -1, [], [-2], "abc", True])
def test_bad_seeds(seeds):
    with pytest.raises(ValueError, match="seeds"):
        check_seeds(seeds)


def test_seed_count_and_list():
    assert check_seeds(3) == (0, 1, 2)
    assert check_seeds([4, 2, 4]) == (4, 2)


def test_bad_workers():
    with pytest.raises(ValueError, match="workers"):
        compare([SCENARIO], ["kinect-hold"], seeds=1, workers=0)


def test_an_unexpected_failure_is_reported_and_the_rest_still_runs(monkeypatch):
    import importlib

    harness = importlib.import_module("limbtrack.evaluation.compare")  # the module (evaluation.compare is the function)

    real = harness.run_estimator

    def flaky(name, case, **kw):
        if name == "kalman":
            raise RuntimeError("singular matrix")
        return real(name, case, **kw)

    monkeypatch.setattr(harness, "run_estimator", flaky)
    table = compare([SCENARIO], ["kalman", "kinect-hold"], seeds=[0], workers=1)
    assert set(table.estimator) == {"kinect-hold"}
    assert table.attrs["problems"] == [f"{SCENARIO} seed 0 kalman: RuntimeError: singular matrix"]


def test_kinect_interp_bridges_a_real_hold_out_by_linear_interpolation():
    case = build_case("utd-a9_s1_t1", 0)
    inp = case.inputs
    kept = np.all(np.isfinite(inp.kinect_pos), axis=1)
    bridge = np.stack([np.interp(case.truth_t, inp.t_kinect[kept], inp.kinect_pos[kept, a]) for a in range(3)], axis=1)
    by_hand = 1000 * np.sqrt(np.mean(np.sum((bridge - case.truth_pos) ** 2, axis=1)))
    table = compare(["utd-a9_s1_t1"], ["kinect-interp"], seeds=[0], workers=1)
    # the estimate is sampled at the IMU times (50 Hz) and interpolated again at the held-out
    # Kinect times: piecewise linear either way, so the two agree to the IMU grid's rounding
    assert table.query("metric == 'rmse_mm'").value.item() == pytest.approx(by_hand, rel=0.02)


def test_paper_pipeline_fuses_the_papers_imu_track():
    from limbtrack.evaluation.estimator_runs import run_estimator

    case = build_case(SCENARIO, 0)
    whole = run_estimator("confidence-paper-imu", case)
    causal = run_estimator("confidence", case)
    track = lambda name, t: np.array([np.interp(t, case.inputs.t_imu, case.imu_tracks[name][:, a]) for a in range(3)])  # noqa: E731
    for i in (len(whole.decision_t) // 2, -1):
        reading = whole.estimator.decisions_.records[i].readings[0]  # the IMU's reading in that decision
        t = whole.decision_t[i]
        # eq. 17 interpolates the IMU track linearly at the Kinect time: the paper's track, exactly
        np.testing.assert_allclose(reading, track("paper", t), atol=1e-12)
        assert np.abs(reading - track("zupt", t)).max() > 1e-3  # the two tracks differ by millimetres there
    assert not np.allclose(whole.trajectory.pos, causal.trajectory.pos)
    with pytest.raises(ValueError, match="needs a rest at both ends"):
        run_estimator("confidence-paper-imu", build_case("utd-a9_s1_t1", 0))


def test_the_kinect_fallback_reading_takes_the_kinect_on_mutual_disagreement():
    # wrist-raise: the ZUPT IMU track drifts during the raise, so the two sensors stop supporting
    # each other; only ConfidenceFusion(fallback=1) separates the variant from the default
    case = build_case("wrist-raise-bmi160", 0)
    default = run_estimator("confidence", case)
    variant = run_estimator("confidence-kinect-fallback", case)
    assert variant.estimator.fallback == 1 and default.estimator.fallback == "nearest-prior"
    arrays = variant.estimator.decision_arrays()
    kinect_reported = np.isfinite(arrays["readings"][:, 1, :])           # (D, 3)
    mutual = ~arrays["valid"].any(axis=2) & kinect_reported              # no sensor valid on that axis
    assert mutual.sum() > 10  # the case exercises the rule (counted, not assumed)
    used = arrays["used"][mutual]                                        # (n, sensors)
    assert used[:, 1].all() and not used[:, 0].any()
    # the default keeps the reading nearest its prior there, which is not always the Kinect
    d_used = default.estimator.decision_arrays()["used"]
    d_mutual = ~default.estimator.decision_arrays()["valid"].any(axis=2)
    assert d_used[d_mutual][:, 0].any()
