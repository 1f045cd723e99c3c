"""The offline smoothers (``<estimator>-rts``) leave out the IMU samples the live pipeline's fault
detector distrusts, as the causal filters do."""

import numpy as np
from dataclasses import replace

from limbtrack.evaluation.fusion_runner import pipeline_imu_flags, run_offline
from limbtrack.evaluation.harness_scenarios import build_case
from limbtrack.evaluation.fault_scenarios import FAULT_WINDOW


def rms_mm(case, inputs) -> float:
    traj, _ = run_offline("robust", inputs, smooth=True, **case.extras.get("robust_params", {}))
    err = np.linalg.norm(traj.pos - case.truth_at(traj.t), axis=1)
    return 1e3 * float(np.sqrt(np.nanmean(err**2)))


def test_robust_rts_leaves_out_the_taps_the_pipeline_distrusts():
    case = build_case("faults-imu-tap", 0)
    assert case.inputs.imu_ok is None  # the case leaves the judgement to the pipeline's own detector
    ok = pipeline_imu_flags(case.inputs)
    a, b = FAULT_WINDOW
    t = case.inputs.t_imu
    # three knocks of 119 m/s² at a, a + 0.3 and a + 0.6 s, each with its hold: every distrusted sample
    # lies in the fault window (the shock and its ring), none outside
    assert (~ok).sum() >= 3 and np.all((t[~ok] >= a) & (t[~ok] <= a + 0.7))
    trusted = replace(case.inputs, imu_ok=np.ones(t.size, dtype=bool))
    # measured 1.8 mm with the flags, 31.6 mm (207 mm at worst) integrating the knocks: the smoother
    # stays within the 3 mm of a fault-free reach-return case's robust-rts (about 2 mm)
    assert rms_mm(case, case.inputs) < 3.0
    assert rms_mm(case, trusted) > 10.0


def test_flags_given_with_the_inputs_are_kept():
    case = build_case("faults-imu-tap", 0)
    given = np.ones(case.inputs.t_imu.size, dtype=bool)
    given[:5] = False
    np.testing.assert_array_equal(pipeline_imu_flags(replace(case.inputs, imu_ok=given)), given)
    assert pipeline_imu_flags(replace(case.inputs, imu_acc=None)) is None
