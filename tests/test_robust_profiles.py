"""Sensor noise profiles (estimators.robust_profiles): what each recording format fuses with."""

import math

import pytest

from limbtrack.estimators import GatedKalman, RobustFusion
from limbtrack.estimators.robust_profiles import ROBUST_PROFILES, estimator_profile, robust_profile
from limbtrack.evaluation.commands.recordings import RECORDING_FORMATS
from limbtrack.evaluation.harness_scenarios import BROAD_ROBUST_PARAMS, UTD_ROBUST_PARAMS


def test_every_format_names_a_known_profile_and_the_harness_uses_the_same_values():
    assert {f.profile for f in RECORDING_FORMATS.values()} <= set(ROBUST_PROFILES)
    assert RECORDING_FORMATS["utd-mhad"].profile == "utd-mhad" and RECORDING_FORMATS["csv"].profile == "default"
    assert UTD_ROBUST_PARAMS == robust_profile("utd-mhad") and BROAD_ROBUST_PARAMS == robust_profile("broad")


def test_profile_parameters_build_the_filter_they_name():
    for name in ROBUST_PROFILES:
        f = RobustFusion(**robust_profile(name))
        for key, value in robust_profile(name).items():
            assert getattr(f, key) == value


def test_rotation_prior_comes_from_the_calibration_and_other_estimators_get_nothing():
    params = estimator_profile(RobustFusion, "utd-mhad", rotation_std_deg=5.0)
    assert params["accel_std"] == 10.0 and params["rotation_std0"] == pytest.approx(math.radians(5.0), rel=1e-12)
    assert "rotation_std0" not in estimator_profile(RobustFusion, "default")
    assert estimator_profile(GatedKalman, "utd-mhad", 5.0) == {}
    robust_profile("utd-mhad")["accel_std"] = 0.0  # a copy: the profile itself is read only
    assert robust_profile("utd-mhad")["accel_std"] == 10.0
    with pytest.raises(ValueError, match="utd-mhad"):
        robust_profile("kinect-v3")
