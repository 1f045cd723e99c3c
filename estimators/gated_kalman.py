"""Gated Kalman filter: chi-square innovation gating, Kinect tracking state as a prior on R,
and the IMU's zero-velocity events as pseudo-measurements.

On top of ``KalmanBaseline``:

- **Innovation gate.** For a Kinect position with innovation ``y = z - H x⁻`` and
  ``S = H P⁻ Hᵀ + R``, the squared Mahalanobis distance ``m² = yᵀ S⁻¹ y`` is chi-square with 3
  degrees of freedom when the model holds. With ``γ = F⁻¹_χ²(gate_probability; 3)``:
  ``gate="hard"`` rejects the measurement when ``m² > γ``; ``gate="soft"`` accepts it with
  ``R`` inflated by ``m²/γ`` (so the inflated innovation sits on the gate: a robust update).
  After ``reacquire_after`` consecutive rejections the next measurement is taken with inflated
  ``R`` (soft), so a filter whose prediction drifted out of the gate is not locked out.
- **Tracking state as a prior on R.** ``update(z, state=...)``: Kinect's state 2 (tracked)
  keeps ``R``, 1 (inferred) multiplies it by ``inferred_scale``, 0 (not tracked) skips.
- **Stale samples.** A Kinect position bit-for-bit equal to the previous one is a frozen joint
  (the tracker repeating its last output; real positions always carry fresh noise): with
  ``skip_repeats`` it is skipped (``"stale"``).
- **Zero-velocity pseudo-measurements.** ``update_zero_velocity()`` fuses ``v = 0`` with
  σ = ``zupt_std`` (m/s) when the IMU's zero-velocity detector reports rest.

Every gate and zero-velocity decision is appended to ``decisions_`` (a ``DecisionLog`` of
``GateDecision``; ``decisions_.records`` the list) and is available as arrays from
``decision_arrays()``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from ._checks import as_column, as_spd
from .decision_log import DecisionLog, gate_decision_arrays
from .kalman import KalmanBaseline

TRACKED, INFERRED, NOT_TRACKED = 2, 1, 0
"""Kinect joint tracking states (the Kinect SDK's numbering)."""

ACTIONS = ("accept", "reject", "inflate", "reacquire", "skip-state", "zero-velocity", "stale")
"""Codes of ``GateDecision.action``; ``decision_arrays()['action']`` indexes this tuple."""


@dataclass(slots=True)
class GateDecision:
    """One measurement decision (a record: not to be modified).

    Attributes
    ----------
    step : number of ``predict`` calls so far (the IMU sample index in a run).
    action : one of ``ACTIONS``.
    m2 : squared Mahalanobis distance of the innovation (NaN when skipped by state).
    threshold : the gate γ.
    r_scale : factor applied to R (1 accepted as is, inf rejected).
    state : Kinect tracking state given with the measurement (-1 when none or zero velocity).
    """

    step: int
    action: str
    m2: float
    threshold: float
    r_scale: float
    state: int


class GatedKalman(KalmanBaseline):
    """``KalmanBaseline`` with innovation gating, state-dependent R and zero-velocity updates.

    Parameters (beyond ``KalmanBaseline``'s)
    ----------------------------------------
    gate : ``"hard"``, ``"soft"`` or None (no gating).
    gate_probability : probability mass inside the gate (γ from the chi-square quantile, 3 dof).
    reacquire_after : consecutive rejections after which a measurement is taken (soft).
    inferred_scale : R multiplier for an inferred joint (state 1); 9 = three times the σ.
    skip_repeats : skip a position identical to the previous one (a frozen joint).
    zupt_std : m/s, σ of the zero-velocity pseudo-measurement.
    """

    def __init__(self, dt: float = 0.01, accel_std: float = 0.1, meas_std: float = 0.006,
                 estimate_bias: bool = True, gate: str | None = "hard", gate_probability: float = 0.999,
                 reacquire_after: int = 10, inferred_scale: float = 9.0, zupt_std: float = 0.01,
                 skip_repeats: bool = True, **kwargs) -> None:
        super().__init__(dt=dt, accel_std=accel_std, meas_std=meas_std, estimate_bias=estimate_bias, **kwargs)
        if gate not in ("hard", "soft", None):
            raise ValueError(f"gate: expected 'hard', 'soft' or None, got {gate!r}")
        if not 0.0 < gate_probability < 1.0:
            raise ValueError(f"gate_probability: must be in (0, 1), got {gate_probability}")
        for name, val in (("inferred_scale", inferred_scale), ("zupt_std", zupt_std)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {val}")
        if int(reacquire_after) < 1:
            raise ValueError(f"reacquire_after: must be >= 1, got {reacquire_after}")
        self.gate, self.gate_probability = gate, float(gate_probability)
        self.threshold = float(chi2.ppf(self.gate_probability, 3))
        self.reacquire_after, self.inferred_scale = int(reacquire_after), float(inferred_scale)
        self.zupt_std = float(zupt_std)
        self.skip_repeats = bool(skip_repeats)
        self._last_z = [np.nan] * 3  # previous Kinect position as floats (stale-sample test)
        self.H_vel = np.zeros((3, self.dim_x))
        self.H_vel[np.arange(3), self.vel_index] = 1.0
        self.R_vel = np.eye(3) * self.zupt_std**2
        self.decisions_ = DecisionLog()
        self._rejections = 0
        self._steps = 0

    def predict(self, u: np.ndarray | None = None, B: np.ndarray | None = None, F: np.ndarray | None = None,
                Q: np.ndarray | float | None = None, dt: float | None = None) -> None:
        """``KalmanBaseline.predict``; counts steps for the decision record."""
        super().predict(u=u, B=B, F=F, Q=Q, dt=dt)
        self._steps += 1

    def _record(self, action: str, m2: float, r_scale: float, state: int) -> None:
        self.decisions_.append(GateDecision(self._steps, action, float(m2), self.threshold, float(r_scale), int(state)))

    def update(self, z: np.ndarray | None, R: np.ndarray | float | None = None, H: np.ndarray | None = None,
               state: int | None = None) -> None:
        """Gated update with a Kinect position ``z`` (3,) m and its tracking ``state`` (0/1/2).

        ``z=None`` or ``state=0`` skips (the latter is recorded as ``"skip-state"``).
        """
        if z is None:
            super().update(None)
            return
        st = -1 if state is None else int(state)
        if st not in (-1, NOT_TRACKED, INFERRED, TRACKED):
            raise ValueError(f"state: expected 0 (not tracked), 1 (inferred) or 2 (tracked), got {state}")
        if st == NOT_TRACKED:
            super().update(None)
            self._record("skip-state", np.nan, np.inf, st)
            return
        zc = as_column(z, 3, "z")
        z_values = zc.ravel().tolist()  # compared as Python floats: cheaper than an array test
        repeated = z_values == self._last_z
        self._last_z = z_values
        if self.skip_repeats and repeated:
            super().update(None)
            self._record("stale", np.nan, np.inf, st)
            return
        R0 = self.R if R is None else as_spd(R, 3, "R")
        Hm = self.H if H is None else self._check_H(H)
        if st == INFERRED:
            R0 = R0 * self.inferred_scale
        y = zc - Hm @ self.x
        HPHt = Hm @ self.P @ Hm.T
        S = HPHt + R0
        SI = self.inv(S)
        m2 = float((y.T @ SI @ y).item())
        action, scale = "accept", 1.0
        if self.gate is not None and m2 > self.threshold:
            if self.gate == "soft":
                action = "inflate"
            elif self._rejections + 1 > self.reacquire_after:
                action = "reacquire"
            else:
                action = "reject"
            if action != "reject":
                # R·s with s chosen so yᵀ (HPHᵀ + sR)⁻¹ y ≈ γ; m²/γ bounds it from above
                scale = m2 / self.threshold
        if action == "reject":
            self._rejections += 1
            super().update(None)
            self._record(action, m2, np.inf, st)
            return
        self._rejections = 0
        if scale != 1.0:
            R0 = R0 * scale
            S, SI = HPHt + R0, None
        self._update_with(zc, y, S, R0, Hm, SI)
        self._record(action, m2, scale, st)

    def update_zero_velocity(self, R: np.ndarray | float | None = None, record: bool = True) -> None:
        """Fuse the pseudo-measurement ``v = 0`` (3,) m/s with ``R_vel`` (or ``R``, m²/s²).

        Call it at IMU samples the zero-velocity detector marks as rest. ``y``, ``S``, ``K``
        and the likelihood read-outs then refer to this update. ``record=False`` leaves it out
        of ``decisions_`` (for a replay of steps already recorded).
        """
        R = self.R_vel if R is None else as_spd(R, 3, "R")
        H = self.H_vel
        y = -H @ self.x
        S = H @ self.P @ H.T + R
        self._update_with(np.zeros((3, 1)), y, S, R, H)
        if record:
            self._record("zero-velocity", float((y.T @ self.SI @ y).item()), 1.0, -1)

    def batch_filter(self, zs: list, us: list | np.ndarray | None = None, dts: np.ndarray | None = None,
                     Rs: list | None = None, saver: object | None = None, states: np.ndarray | None = None,
                     rests: np.ndarray | None = None, **_filterpy_only: object):
        """``KalmanBaseline.batch_filter`` with per-step Kinect ``states`` (n,) and zero-velocity
        flags ``rests`` (n,) bool (a zero-velocity update follows the step's Kinect update)."""
        n = len(zs)
        for name, seq in (("states", states), ("rests", rests)):
            if seq is not None and len(seq) != n:
                raise ValueError(f"{name}: has {len(seq)} entries but zs has {n}; give one per step")
        extras = {"states": states, "rests": rests}
        return super().batch_filter(zs, us=us, dts=dts, Rs=Rs, saver=saver, _extras=extras, **_filterpy_only)

    def _batch_update(self, k: int, z: np.ndarray | None, R: np.ndarray | None, extras: dict) -> None:
        states, rests = extras.get("states"), extras.get("rests")
        self.update(z, R=R, state=None if states is None else states[k])
        if rests is not None and rests[k]:
            self.update_zero_velocity()

    def decision_arrays(self) -> dict[str, np.ndarray]:
        """``decisions_`` as arrays: step, action (index into ``ACTIONS``), m2, threshold, r_scale, state."""
        return gate_decision_arrays(self.decisions_, ACTIONS)


__all__ = ["GatedKalman", "GateDecision", "ACTIONS"]
