"""inverse_3x3 against numpy on hand-made and random matrices."""

import numpy as np
import pytest

from limbtrack.estimators.small_linalg import inverse_3x3


def test_matches_numpy_and_is_an_inverse():
    rng = np.random.default_rng(0)
    cases = [np.diag([4.0, 2.0, 0.5]), np.array([[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]])]
    cases += [rng.normal(size=(3, 3)) for _ in range(50)]
    cases += [(lambda a: a @ a.T + 1e-6 * np.eye(3))(rng.normal(size=(3, 3)) * 1e-3) for _ in range(20)]  # tiny SPD, mm² scale
    for m in cases:
        inv = inverse_3x3(m)
        # relative to the matrix's conditioning: a backward-stable inverse's residual is ~cond * eps
        tol = 1e-12 * np.linalg.cond(m)
        np.testing.assert_allclose(inv @ m, np.eye(3), atol=tol)
        np.testing.assert_allclose(inv, np.linalg.inv(m), rtol=0, atol=tol * np.abs(np.linalg.inv(m)).max())
    np.testing.assert_array_equal(inverse_3x3(np.diag([4.0, 2.0, 0.5])), np.diag([0.25, 0.5, 2.0]))


def test_singular_and_non_finite_raise():
    for m in (np.zeros((3, 3)), np.array([[1.0, 2, 3], [2, 4, 6], [0, 0, 1]]), np.full((3, 3), np.nan)):
        with pytest.raises(np.linalg.LinAlgError, match="singular"):
            inverse_3x3(m)
