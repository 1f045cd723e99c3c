"""Harness plugin ``assessment``: movement-metric errors of a track against the truth's, and the summary tables."""

import numpy as np
import pandas as pd
import pytest

from limbtrack.evaluation.assessment_scoring import (USABLE, assessment_error, assessment_ranking, assessment_table,
                                                     summary_lines)
from limbtrack.evaluation.estimator_runs import EstimatorResult
from limbtrack.evaluation.fusion_runner import FusionInputs
from limbtrack.evaluation.harness_scenarios import Case
from limbtrack.evaluation.metrics import METRICS, score
from limbtrack.evaluation.summary import aggregate
from limbtrack.sensors import Trajectory

from test_assessment import reaches


def _case(t_truth, truth_pos, dense=True):
    t_imu = np.linspace(0.0, 1.0, 11)
    m = 10
    inputs = FusionInputs(t_imu=t_imu, lin_acc=np.zeros((11, 3)), rest=np.zeros(11, bool), imu_pos=np.zeros((11, 3)),
                          t_kinect=np.linspace(0.0, 0.9, m), kinect_pos=np.zeros((m, 3)), kinect_state=np.full(m, 2, np.int8))
    return Case(scenario="hand", seed=0, group="synthetic", inputs=inputs, imu_tracks={"zupt": None, "paper": None},
                truth_t=np.asarray(t_truth, float), truth_pos=np.asarray(truth_pos, float), dense_truth=dense,
                occlusions=(), artefact=np.zeros(m, np.uint8), alignment="identity")


@pytest.fixture(scope="module")
def session():
    t, pos, v_peak = reaches(n=4)
    t_dense = np.arange(0, t[-1], 0.001)  # a 1 kHz truth, as the synthetic scenarios have
    dense = np.stack([np.interp(t_dense, t, pos[:, a]) for a in range(3)], axis=1)
    return t, pos, _case(t_dense, dense)


def test_plugin_is_registered_and_exact_on_the_truth_itself(session):
    t, pos, case = session
    assert "assessment" in METRICS
    out = score(case, EstimatorResult("truth", Trajectory(t=t, pos=pos)), ["assessment"])
    assert out["assess_found_pct"] == 100.0 and out["assess_spurious_pct"] == 0.0
    # the truth on its own 100 Hz grid: the same samples up to the 1 kHz interpolation (< 1e-3 relative)
    assert out["assess_peak_speed_err_pct"] < 0.1 and out["assess_sparc_abs_err"] < 1e-3
    assert out["assess_n_peaks_correct_pct"] == 100.0
    assert out["assess_window_peak_speed_err_pct"] < 0.1


def test_scaled_track_gives_its_scale_as_peak_speed_error(session):
    t, pos, case = session
    out = assessment_error(case, EstimatorResult("scaled", Trajectory(t=t, pos=1.1 * pos)))
    assert out["assess_peak_speed_err_pct"] == pytest.approx(10.0, abs=0.1)  # 1.1 x the path in the same time
    assert out["assess_path_length_err_pct"] == pytest.approx(10.0, abs=0.1)
    assert out["assess_sparc_abs_err"] < 1e-3  # SPARC is scale-free


def test_missed_and_spurious_movements(session):
    t, pos, case = session
    flat = pos.copy()
    third = (t > 5.0) & (t < 7.2)
    flat[third] = pos[np.flatnonzero(third)[0] - 1]  # the third reach never happens on the track...
    flat[np.flatnonzero(third)[-1] + 1:] -= pos[np.flatnonzero(third)[-1] + 1] - pos[np.flatnonzero(third)[0] - 1]
    out = assessment_error(case, EstimatorResult("missing", Trajectory(t=t, pos=flat)))
    assert out["assess_found_pct"] == 75.0 and out["assess_spurious_pct"] == 0.0
    jittery = pos.copy()
    bump = (t > 0.1) & (t < 0.6)  # 0.4 s of rest before the first reach: more than min_rest_s
    jittery[bump] += np.array([0.05, 0, 0]) * np.sin(np.pi * (t[bump] - 0.1) / 0.5)[:, None]
    out = assessment_error(case, EstimatorResult("extra", Trajectory(t=t, pos=jittery)))
    assert out["assess_found_pct"] == 100.0 and out["assess_spurious_pct"] == 25.0  # one bump in the first rest


def test_sparse_truth_and_short_tracks_give_nothing_or_a_zero(session):
    t, pos, case = session
    sparse = _case(t[::50], pos[::50], dense=False)
    assert assessment_error(sparse, EstimatorResult("x", Trajectory(t=t, pos=pos))) == {}
    keep = (t > 1.0) & (t < 1.1)  # 10 samples inside the first reach: too short to filter
    assert assessment_error(case, EstimatorResult("short", Trajectory(t=t[keep], pos=pos[keep]))) == {}
    keep = t < 2.5  # holds the first reach, thinned to 10 Hz: too slow for the 6 Hz filter
    out = assessment_error(case, EstimatorResult("slow", Trajectory(t=t[keep][::10], pos=pos[keep][::10])))
    assert out == {"assess_found_pct": 0.0}


def _tidy():
    rows = []
    for seed in (0, 1):
        for est, sparc, speed, found in (("fused", 0.02, 3.0, 100.0), ("kinect", 0.5, 25.0, 50.0), ("imu", 0.2, 8.0, 100.0)):
            rows += [("s1", seed, est, "assess_sparc_abs_err", sparc), ("s1", seed, est, "assess_peak_speed_err_pct", speed),
                     ("s1", seed, est, "assess_found_pct", found), ("s1", seed, est, "rmse_mm", 1.0)]
        rows += [("s2", seed, "fused", "assess_found_pct", 0.0), ("s2", seed, "kinect", "assess_found_pct", 100.0),
                 ("s2", seed, "kinect", "assess_sparc_abs_err", 0.05), ("s2", seed, "kinect", "assess_peak_speed_err_pct", 5.0)]
    return pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"])


def test_tables_rank_by_sparc_error_and_mark_usable():
    agg = aggregate(_tidy())
    table = assessment_table(agg, "s1")
    assert list(table.estimator) == ["fused", "imu", "kinect"]
    assert list(table.usable) == ["✓", "✗", "✗"]  # imu: SPARC error 0.2 > 0.1; kinect: 50 % found
    assert USABLE["sparc_abs_err"] == 0.1 and USABLE["peak_speed_err_pct"] == 10.0
    ranking = assessment_ranking(agg).set_index("estimator")
    # s1 ranks fused 1, imu 2, kinect 3; s2: kinect 1, fused and imu (no value) share the last places (2.5)
    assert ranking.loc["fused", "mean rank SPARC err"] == f"{(1 + 2.5) / 2:.2f}"
    assert ranking.loc["kinect", "mean rank SPARC err"] == f"{(3 + 1) / 2:.2f}"
    assert ranking.loc["fused", "usable on"] == "1/2" and ranking.loc["kinect", "usable on"] == "1/2"
    text = "\n".join(summary_lines(agg, ["s1", "s2"]))
    assert "## Movement metrics against the truth's" in text and "### s1: movement metrics" in text
    assert "|ΔSPARC|" not in text  # no bare pipes inside a markdown cell
    assert summary_lines(aggregate(_tidy()[lambda f: f.metric == "rmse_mm"]), ["s1"]) == []


def test_tables_mark_the_offline_tracks_and_the_one_recommended_for_assessment():
    from limbtrack.evaluation.assessment_scoring import ASSESSMENT_TRACK, track_label

    assert ASSESSMENT_TRACK == "robust-rts"
    assert track_label("robust-rts") == "robust-rts (offline, recommended for assessment)"
    assert track_label("robust") == "robust (causal, recommended live)"
    assert track_label("kinect-interp") == "kinect-interp (offline)" and track_label("gated-kalman-rts").endswith("(offline)")
    assert track_label("kinect-hold") == "kinect-hold" and track_label("gated-kalman") == "gated-kalman"
    rows = [("s", seed, est, "assess_sparc_abs_err", v) for seed in (0, 1) for est, v in (("robust-rts", 0.01), ("robust", 0.1))]
    table = assessment_table(aggregate(pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"])), "s")
    assert list(table.estimator) == ["robust-rts (offline, recommended for assessment)", "robust (causal, recommended live)"]
