"""The paper's whole fusion scheme (section 3): support matrix, fallback, Bayesian fusion.

At every update, with each sensor's reading of the wrist position at the same instant (rate
aligned by eq. 17) and σ from a rolling window of that sensor's own recent readings:

1. confidence distances ``d_ij`` (eq. 18-21, per axis; or the 3-D chi-square distance);
2. the support matrix ``r_ij`` (eq. 22) and each sensor's support (its column mean);
3. valid/failed flags with hysteresis (a failed sensor returns only after agreeing again for
   ``recover_samples`` updates); a sensor that did not report is failed;
4. two or more valid sensors are fused by eq. 24-25 with the prior ``N(x, P)``; a single valid
   sensor alone gives the value (the paper: "the IMU alone gives the fused value for that
   stretch"). When no sensor is valid (with two sensors a disagreement does not say which one
   failed) the ``fallback`` rule picks one: by default the reporting sensor nearest the prior
   mean (the previous fused value), or a fixed sensor index.

Every decision is kept in ``decisions_`` (a ``DecisionLog`` of ``ConfidenceDecision``, each
record's arrays made when the log is first read after it) and as arrays by ``decision_arrays()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import erf

from ._checks import as_column, as_spd
from .bayesian import BayesianFusion
from .confidence import RollingStd, chi2_cdf
from .decision_log import DecisionLog
from .support import DEFAULT_THRESHOLDS, FailureHysteresis, check_thresholds, support_value

_SQRT2 = math.sqrt(2.0)  # the same double as np.sqrt(2.0) in eq. 21


@dataclass(slots=True)
class ConfidenceDecision:
    """One update's consistency test, for plotting (a record: not to be modified).

    Attributes
    ----------
    step : index of the update (0, 1, ...), counting skipped ones.
    readings : (S, 3) m, readings as used (NaN for a sensor that did not report).
    sigma : (S, 3) m, rolling σ of each sensor.
    distances : (A, S, S) confidence distances (A = 3 axes for ``method="paper"``, 1 for "chi2").
    support_matrix : (A, S, S) eq. 22.
    support : (A, S) each sensor's support.
    valid : (A, S) bool, flags after hysteresis.
    used : (3, S) bool, sensors fused on each axis.
    """

    step: int
    readings: np.ndarray
    sigma: np.ndarray
    distances: np.ndarray
    support_matrix: np.ndarray
    support: np.ndarray
    valid: np.ndarray
    used: np.ndarray


def _decision_record(step: int, n: int, readings: list, sigma: list, distances: list, r: list, supp: list,
                     valid: list, used: list) -> ConfidenceDecision:
    """A ``ConfidenceDecision`` from one update's flat lists (layouts as in ``ConfidenceFusion.update``),
    its arrays cut from one float and one bool array."""
    axes = len(supp) // n
    floats = np.array(readings + sigma + distances + r + supp)
    bools = np.array(valid + used, dtype=bool)
    k, mat = 3 * n, axes * n * n
    return ConfidenceDecision(
        step,
        floats[:k].reshape(n, 3),
        floats[k: 2 * k].reshape(n, 3),
        floats[2 * k: 2 * k + mat].reshape(axes, n, n),
        floats[2 * k + mat: 2 * k + 2 * mat].reshape(axes, n, n),
        floats[2 * k + 2 * mat:].reshape(axes, n),
        bools[: axes * n].reshape(axes, n),
        bools[axes * n:].reshape(3, n),
    )


@lru_cache(maxsize=4096)
def _bool_row(flags: tuple[bool, ...]) -> np.ndarray:
    """A read-only bool array of ``flags``, shared by every update with the same flags."""
    arr = np.array(flags, dtype=bool)
    arr.flags.writeable = False
    return arr


@lru_cache(maxsize=1024)
def _layout(n: int, axes: int, reported: tuple[bool, ...], r_silent: float) -> tuple:
    """Index plan of one consistency test, by which of the n sensors reported (flat layouts as in
    ``ConfidenceFusion.update``): the ordered pairs (i, j) of reporting sensors, i != j; the flat
    index of each pair on each axis (axis-major, pairs in order); distance and support templates
    (A·S·S,) (distance 0 on a reporting sensor's diagonal, NaN elsewhere; support 1 on the
    diagonal, ``r_silent`` elsewhere); for each sensor and axis the support entries of the other
    reporting sensors, in sensor order. The returned lists are templates: copy, never modify."""
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j and reported[i] and reported[j]]
    pair_index = [(a * n + i) * n + j for a in range(axes) for i, j in pairs]
    d = [0.0 if i == j and reported[i] else math.nan for _ in range(axes) for i in range(n) for j in range(n)]
    r = [1.0 if i == j else r_silent for _ in range(axes) for i in range(n) for j in range(n)]
    support_index = [[(a * n + i) * n + j for i in range(n) if i != j and reported[i] and reported[j]]
                     for a in range(axes) for j in range(n)]
    return pairs, pair_index, d, r, support_index


class ConfidenceFusion(BayesianFusion):
    """The paper's confidence-distance fusion as a filterpy-style filter.

    Parameters
    ----------
    n_sensors : S (2 for IMU + Kinect: sensor 0 the IMU, sensor 1 the Kinect, by default).
    window : readings in each sensor's rolling σ window (the paper's "neighbouring samples").
    sigma_floor : m, lower bound on σ, so a sensor at rest never has σ = 0.
    thresholds : (ε1, ε, ε2) of eq. 22.
    method : ``"paper"`` per-axis eq. 18-21 and per-axis decisions; ``"chi2"`` the 3-D
        chi-square distance (covariance diag(σ²)) and one decision for all axes.
    recover_samples : hysteresis length, updates.
    fallback : ``"nearest-prior"`` (default): when none is valid, the reporting sensor whose
        reading is nearest the prior mean on that axis; or a sensor index used alone then (the
        paper's "when the IMU drifts, Kinect alone" is ``fallback=1``).
    anchor_sensor : None (the paper) or the index of a sensor whose readings are good only up to
        an offset (a dead-reckoned IMU track); its offset is re-set so that its reading equals the
        fused output at every update where it reported and another sensor was used, so only its
        increments matter while it stands alone. Named variant ("anchored"), not the paper's method.
    q, dt, x0, P0 : as ``BayesianFusion``. ``P`` is kept diagonal (per-axis fusion).

    Notes
    -----
    ``update(z, R=None, H=None)``: ``z`` (3S,) stacked readings, a NaN block for a sensor that did
    not report. By default each reading's variance is its rolling σ² (the paper); an explicit
    ``R`` (3S, 3S) uses its diagonal instead. ``H`` must be the stacked identity if given.
    """

    def __init__(self, n_sensors: int = 2, window: int = 10, sigma_floor: float = 0.005,
                 thresholds: tuple[float, float, float] = DEFAULT_THRESHOLDS, method: str = "paper",
                 recover_samples: int = 5, fallback: int | str = "nearest-prior", anchor_sensor: int | None = None,
                 q: float = 0.05, dt: float = 1 / 30, x0: np.ndarray | None = None, P0: np.ndarray | float = 1.0) -> None:
        super().__init__(n_sensors=n_sensors, R=sigma_floor**2, q=q, dt=dt, x0=x0, P0=P0)
        if self.n_sensors < 2:
            raise ValueError("n_sensors: the consistency test needs at least two sensors")
        if method not in ("paper", "chi2"):
            raise ValueError(f"method: expected 'paper' or 'chi2', got {method!r}")
        check_thresholds(*thresholds)
        if not sigma_floor > 0:
            raise ValueError(f"sigma_floor: must be > 0 m, got {sigma_floor}")
        if fallback != "nearest-prior" and not isinstance(fallback, (int, np.integer)):
            raise ValueError(f"fallback: expected 'nearest-prior' or a sensor index, got {fallback!r}")
        self.fallback = fallback
        for name, idx in (("fallback", None if fallback == "nearest-prior" else fallback), ("anchor_sensor", anchor_sensor)):
            if idx is not None and not 0 <= idx < self.n_sensors:
                raise ValueError(f"{name}: sensor index must be in 0..{self.n_sensors - 1}, got {idx}")
        self.window, self.sigma_floor, self.thresholds = int(window), float(sigma_floor), tuple(thresholds)
        self.method, self.recover_samples, self.anchor_sensor = method, int(recover_samples), anchor_sensor
        self.P = np.diag(np.diag(self.P))
        axes = 3 if method == "paper" else 1
        self._sigma = [RollingStd(self.window, self.sigma_floor) for _ in range(self.n_sensors)]
        self._last_sigma = [self.sigma_floor] * (3 * self.n_sensors)  # (S·3,) sensor-major, as z
        tile = np.tile(np.arange(3), self.n_sensors)
        self._tile_index = 3 * tile[:, None] + tile[None, :]  # P.take(it) = H P Hᵀ, H the stacked identity
        self._hysteresis = FailureHysteresis(axes * self.n_sensors, 0.5, self.recover_samples)
        self._r_silent = support_value(1.0, *self.thresholds)  # eq. 22 for a pair with a silent sensor
        self._rows_index = [a * self.n_sensors + s for s in range(self.n_sensors) for a in range(3)]
        self._axis_entries = [[(a * self.n_sensors + s, 3 * s + a) for s in range(self.n_sensors)] for a in range(3)]
        self.offset_ = np.zeros(3)
        self.decisions_ = DecisionLog(_decision_record)
        self._step = 0

    def update(self, z: np.ndarray | None, R: np.ndarray | float | None = None, H: np.ndarray | None = None) -> None:
        """Consistency test, then eq. 24-25 on the sensors judged valid (see the class docstring).

        The per-update work runs on flat lists of Python floats (S sensors x 3 axes: a few dozen
        numbers, where numpy's per-call cost would dominate), with the same operations in the
        same summation order as the array forms in ``confidence`` and ``support``, so the numbers
        are the same. Flat layouts: readings, σ, variances ``[3 s + a]`` (as z); distances and
        supports ``[(a S + i) S + j]``; sensor supports and flags ``[a S + s]``.
        """
        step, self._step = self._step, self._step + 1
        if z is None:
            self._skip_update()
            return
        try:
            if H is not None and not np.array_equal(np.asarray(H, dtype=float), self.H):
                raise ValueError("H: ConfidenceFusion fuses direct position readings; H must be the stacked identity")
            zc = as_column(z, self.dim_z, "z", allow_nan=True)  # a new array: kept as self.z
            rd = zc[:, 0].tolist()  # readings (S·3,)
            reported = self._reported(rd)
            if not any(reported):  # nobody reported: a skipped update
                self._skip_update()
                self.z = zc
                return
            var_R = None if R is None else np.diag(as_spd(R, self.dim_z, "R")).tolist()
        except ValueError:  # bad input leaves the read-outs of a skipped update
            self._reset_innovation()
            raise
        n = self.n_sensors
        anchor = self.anchor_sensor
        if anchor is not None:
            k, off = 3 * anchor, self.offset_.tolist()
            rd[k: k + 3] = [rd[k] + off[0], rd[k + 1] + off[1], rd[k + 2] + off[2]]
        sg = self._last_sigma
        for s in range(n):
            if reported[s]:
                sg[3 * s: 3 * s + 3] = self._sigma[s].push(rd[3 * s: 3 * s + 3])
        sg = list(sg)
        var = [v * v for v in sg] if var_R is None else var_R

        distances, r, supp, valid = self._consistency(rd, sg, reported)
        per_axis = len(supp) == 3 * n
        x_prior = self.x[:, 0].tolist()
        used = []
        everyone = all(reported)
        for a in range(3):
            base = a * n if per_axis else 0
            row = valid[base: base + n]
            if not everyone:
                row = [v and rep for v, rep in zip(row, reported)]
            if not any(row):
                row[self._fallback_sensor(a, rd, reported, x_prior)] = True
            used += row

        dim_z = self.dim_z
        self.z = zc
        p_prior = self.P.diagonal().tolist()
        S = self.P.take(self._tile_index)  # H P Hᵀ for the stacked identity H, then + diag(var)
        S.ravel()[:: dim_z + 1] = [pa + v for pa, v in zip(p_prior * n, var)]
        self.S = S
        rows = [used[k] for k in self._rows_index]  # used (3·S,) axis-major to rows (S·3,) sensor-major
        self._rows = _bool_row(tuple(rows))
        self.y = np.array([v - m if on else 0.0 for v, m, on in zip(rd, x_prior * n, rows)]).reshape(dim_z, 1)
        x_new, p_new = self._fuse_axes(rd, var, used, x_prior, p_prior)
        self.x = np.array(x_new).reshape(3, 1)
        P = np.zeros((3, 3))
        P.ravel()[::4] = p_new
        self.P = P
        if anchor is not None and reported[anchor]:  # a silent anchor keeps its offset
            offset = self.offset_.tolist()
            for a in range(3):
                if any(used[a * n + s] for s in range(n) if s != anchor):
                    offset[a] += x_new[a] - rd[3 * anchor + a]
            self.offset_[:] = offset
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.decisions_.append_fields(step, n, rd, sg, distances, r, supp, valid, used)  # built when read

    def _fuse_axes(self, readings: list, var: list, used: list, x: list, p: list) -> tuple[list, list]:
        """Per axis: eq. 24-25 over the used sensors with the prior ``N(x, diag P)``, or the one
        used sensor's reading and variance alone. readings, var: (S·3,); used: (3·S,); x, p: (3,)
        prior mean and variances. Returns the posterior mean (3,) and variances (3,).

        Sums run in sensor order (numpy's order for fewer than 8 sensors)."""
        x_new, p_new = [], []
        for a, entries in enumerate(self._axis_entries):  # (flag index in used, index in readings)
            info, weighted, count, last = 0.0, 0.0, 0, 0
            for u, k in entries:
                if used[u]:
                    w = 1.0 / var[k]
                    info += w
                    weighted += w * readings[k]
                    count, last = count + 1, k
            if count == 1:
                x_new.append(readings[last])
                p_new.append(var[last])
            else:
                prior_info = 1.0 / p[a]
                info += prior_info
                x_new.append((weighted + x[a] * prior_info) / info)
                p_new.append(1.0 / info)
        return x_new, p_new

    def _fallback_sensor(self, axis: int, readings: list, reported: list, x: list) -> int:
        """The sensor used alone on ``axis`` when no sensor is valid there (readings (S·3,),
        x the prior mean (3,))."""
        if self.fallback != "nearest-prior" and reported[int(self.fallback)]:
            return int(self.fallback)
        best, best_gap = -1, math.inf
        for s, on in enumerate(reported):
            if not on:
                continue
            if self.method == "chi2":  # one decision for all axes: nearest in 3-D
                d0, d1, d2 = (readings[3 * s + a] - x[a] for a in range(3))
                gap = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            else:
                gap = abs(readings[3 * s + axis] - x[axis])
            if gap < best_gap:  # the first of equal gaps, as np.argmin
                best, best_gap = s, gap
        return best

    def _consistency(self, rd: list, sg: list, reported: list) -> tuple[list, list, list, list]:
        """Distances and support matrices (A·S·S,), supports and hysteresis flags (A·S,), A = 3
        axes for "paper", 1 for "chi2"; NaN distances for pairs with a sensor that did not report."""
        axes = 3 if self.method == "paper" else 1
        pairs, pair_index, d, r, support_index = _layout(self.n_sensors, axes, tuple(reported), self._r_silent)
        if axes == 3:
            # eq. 18-21: d_ij = erf(|x_j - x_i| / (√2 σ_i)), every ordered pair on every axis at once
            args = [abs(rd[3 * j + a] - rd[3 * i + a]) / (_SQRT2 * sg[3 * i + a]) for a in range(3) for i, j in pairs]
        else:
            # the 3-D distance: chi-square CDF of the squared Mahalanobis distance, covariance diag(σ_i²)
            args = []
            for i, j in pairs:
                m2 = 0.0
                for a in range(3):
                    white = (rd[3 * j + a] - rd[3 * i + a]) / math.sqrt(sg[3 * i + a] * sg[3 * i + a])
                    m2 += white * white
                args.append(m2)
        if not all(map(math.isfinite, args)):
            raise ValueError("readings or their rolling sigma hold NaN or inf; pass only finite readings")
        values = (erf(np.array(args)) if axes == 3 else chi2_cdf(np.array(args), 3)).tolist()
        eps1, eps, eps2 = self.thresholds
        d, r = d[:], r[:]  # copies of the templates
        for idx, dist in zip(pair_index, values):
            d[idx] = dist
            r[idx] = support_value(dist, eps1, eps, eps2)
        # a sensor's support over the *other sensors that reported*; alone, nobody disagrees
        supp = []
        for entries in support_index:
            if entries:
                total = 0.0
                for idx in entries:
                    total += r[idx]
                supp.append(total / len(entries))
            else:
                supp.append(1.0)
        threshold, n = self._hysteresis.threshold, self.n_sensors
        valid = self._hysteresis.step([v >= threshold and reported[k % n] for k, v in enumerate(supp)])
        return d, r, supp, valid

    def decision_arrays(self) -> dict[str, np.ndarray]:
        """Every recorded decision, each field stacked along a first axis of length decisions_.count."""
        return self.decisions_.arrays()


__all__ = ["ConfidenceFusion", "ConfidenceDecision"]
