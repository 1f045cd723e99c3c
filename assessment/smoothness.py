"""Smoothness and velocity-peak measures of one movement's speed profile.

- ``sparc``: spectral arc length (SPARC), Balasubramanian, Melendez-Calderon, Roby-Brami and
  Burdet, "On the analysis of movement smoothness", JNER 12:112 (2015), eq. 3-4: the arc length
  of the normalised Fourier magnitude spectrum of the speed, over the band ``[0, ω_c]`` where
  ``ω_c = min(fc, the highest frequency whose magnitude ≥ amplitude_threshold)``, with ``fc`` =
  10 Hz, amplitude threshold 0.05 and zero padding to ``2^(ceil(log2 N) + 4)`` points.
- ``ldlj``: log dimensionless jerk from the speed (Balasubramanian et al. 2015, sec. "Dimensionless
  jerk"; Melendez-Calderon, Shirota and Balasubramanian, "Estimating movement smoothness from
  inertial measurement units", Front. Bioeng. Biotechnol. 8:558771 (2021), eq. 5):
  ``LDLJ = -ln( (t2 - t1)^3 / v_peak^2 · ∫ (d²v/dt²)² dt )``.
- ``velocity_peaks``: the number of velocity peaks as in the stroke kinematics core set (Schwarz
  et al., JNER 19:1 (2022), after Murphy et al. 2011): a peak counts when the speed rises by more
  than 20 mm/s from a local minimum to the next local maximum, and counted peaks are at least
  150 ms apart; by default the 20 mm/s are asked on both sides of a peak (see ``velocity_peaks``).

All functions take a uniformly sampled speed (N,) in m/s and the sample rate in Hz; none modifies
its input.
"""

from __future__ import annotations

import numpy as np

SPARC_CUTOFF_HZ = 10.0
"""Hz, the upper bound ``fc`` of SPARC's adaptive band (Balasubramanian et al. 2015)."""
SPARC_AMPLITUDE_THRESHOLD = 0.05
"""Normalised magnitude below which the spectrum's tail is left out of the arc length."""
SPARC_PADDING = 4
"""Zero padding: the FFT has ``2^(ceil(log2 N) + SPARC_PADDING)`` points."""
PEAK_RISE_MPS = 0.020
"""m/s, rise from a local minimum to the next maximum for that maximum to count as a peak."""
PEAK_SEPARATION_S = 0.150
"""s, least time between two counted velocity peaks."""


def _speed(speed: np.ndarray, fs: float, least: int = 3) -> np.ndarray:
    v = np.asarray(speed, dtype=float)
    if v.ndim != 1 or v.size < least:
        raise ValueError(f"speed: need a 1-D profile of at least {least} samples, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError("speed: the profile holds NaN or inf; assess only the finite stretch of a track")
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs: the sample rate must be a positive number of Hz, got {fs!r}")
    return v


def magnitude_spectrum(signal: np.ndarray, fs: float, padding: int = SPARC_PADDING) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies (F,) Hz, magnitudes (F,) normalised to their maximum) of ``signal`` (N,) or
    (N, D) at ``fs`` Hz, zero-padded to ``2^(ceil(log2 N) + padding)`` points; for (N, D) the
    magnitude is the root of the power summed over the D columns (a vector's spectrum)."""
    x = np.asarray(signal, dtype=float)
    x2 = x.reshape(x.shape[0], -1)
    _speed(x2[:, 0], fs)
    if not np.all(np.isfinite(x2)):
        raise ValueError("signal: holds NaN or inf; assess only the finite stretch of a track")
    n_fft = int(2 ** (np.ceil(np.log2(x2.shape[0])) + padding))
    magnitude = np.sqrt(np.sum(np.abs(np.fft.rfft(x2, n_fft, axis=0)) ** 2, axis=1))
    if magnitude.max() <= 0:
        raise ValueError("signal: zero everywhere; a spectrum needs a movement")
    return np.arange(n_fft // 2 + 1) * (fs / n_fft), magnitude / magnitude.max()


def sparc_band(speed: np.ndarray, fs: float, cutoff_hz: float = SPARC_CUTOFF_HZ,
               amplitude_threshold: float = SPARC_AMPLITUDE_THRESHOLD, padding: int = SPARC_PADDING
               ) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies (B,) Hz, normalised magnitudes (B,)) of the band SPARC measures (``sparc``):
    the zero-padded magnitude spectrum of ``speed`` (N,) m/s at ``fs`` Hz over ``[0, ω_c]``, ``ω_c``
    the last frequency at most ``cutoff_hz`` whose magnitude is at least ``amplitude_threshold``."""
    freq, magnitude = magnitude_spectrum(speed, fs, padding)
    band = freq <= cutoff_hz
    f_sel, m_sel = freq[band], magnitude[band]
    above = np.flatnonzero(m_sel >= amplitude_threshold)
    return f_sel[above[0]: above[-1] + 1], m_sel[above[0]: above[-1] + 1]


def band_edge(signal: np.ndarray, fs: float, cutoff_hz: float = SPARC_CUTOFF_HZ,
              amplitude_threshold: float = SPARC_AMPLITUDE_THRESHOLD, padding: int = SPARC_PADDING) -> float:
    """Hz, the last frequency at most ``cutoff_hz`` where the normalised magnitude spectrum
    (``magnitude_spectrum``) of ``signal`` (N,) or (N, D) is at least ``amplitude_threshold``: for
    a speed, the edge of SPARC's band; ``assessment.segmentation`` step 5 takes it of the velocity."""
    freq, magnitude = magnitude_spectrum(signal, fs, padding)
    above = np.flatnonzero((magnitude >= amplitude_threshold) & (freq <= cutoff_hz))
    return float(freq[above[-1]]) if above.size else 0.0


def sparc(speed: np.ndarray, fs: float, cutoff_hz: float = SPARC_CUTOFF_HZ,
          amplitude_threshold: float = SPARC_AMPLITUDE_THRESHOLD, padding: int = SPARC_PADDING) -> float:
    """Spectral arc length (dimensionless, negative; closer to 0 is smoother).

    speed : (N,) m/s, uniformly sampled at ``fs`` Hz. Returns
    ``-Σ sqrt((Δf / (f_c))² + (Δ|V̂|)²)`` over the retained band of the magnitude spectrum
    ``|V̂(f)| = |V(f)| / |V(0)|`` (Balasubramanian et al. 2015, eq. 3-4), where the band runs from
    0 Hz to the last frequency below ``cutoff_hz`` whose magnitude is at least
    ``amplitude_threshold``, and ``f_c`` is that band's width.

    Sampling effects: the zero padding sets the frequency resolution (fs / 2^(ceil(log2 N)+4)),
    so the value depends slightly on N; a Gaussian profile exp(-5 t²) on t in [-1, 1) at 100 Hz
    gives -1.41403 (the reference value of the SPARC authors' code). The adaptive band makes SPARC
    jump where a sidelobe of the spectrum crosses the amplitude threshold (the minimum-jerk
    profile's first, 0.041 at 2.22/T Hz): a minimum-jerk profile cut at 10 % of its peak, or with
    1 mm of position noise 10 of 1000 reaches of 0.2 m in 0.5-2 s (``benchmarks/assessment.py``
    section 2), gives about -1.51 instead of -1.40.
    """
    f_sel, m_sel = sparc_band(speed, fs, cutoff_hz, amplitude_threshold, padding)
    width = f_sel[-1] - f_sel[0]
    if width <= 0:
        return 0.0
    return float(-np.sum(np.sqrt((np.diff(f_sel) / width) ** 2 + np.diff(m_sel) ** 2)))


def ldlj(speed: np.ndarray, fs: float) -> float:
    """Log dimensionless jerk from the speed profile (dimensionless, negative; closer to 0 is smoother).

    speed : (N,) m/s at ``fs`` Hz, the whole movement from onset to offset. The speed's second
    derivative (the jerk's tangential part, m/s³) is taken by second-order differences
    (``np.gradient`` twice, second-order one-sided at the ends) and integrated by the trapezoid
    rule over ``t2 - t1 = (N - 1) / fs``.

    Sampling effects: for a minimum-jerk profile the closed form is ``-ln(720 / 1.875²)`` =
    -5.3220; sampled at 100 Hz over 1 s (101 samples) this gives -5.3158 (the end differences
    dominate the 0.006 gap; first-order ends would give -5.24).
    """
    v = _speed(speed, fs, least=5)
    peak = float(np.max(np.abs(v)))
    if peak <= 0:
        raise ValueError("speed: the profile is zero everywhere; LDLJ needs a movement")
    dt = 1.0 / fs
    d2v = np.gradient(np.gradient(v, dt, edge_order=2), dt, edge_order=2)
    duration = (v.size - 1) * dt
    integral = float(np.trapezoid(d2v**2, dx=dt)) if hasattr(np, "trapezoid") else float(np.trapz(d2v**2, dx=dt))
    if integral <= 0:
        raise ValueError("speed: the profile has no curvature (constant or linear); LDLJ is undefined")
    return float(-np.log(duration**3 / peak**2 * integral))


def _turning_points(v: np.ndarray) -> np.ndarray:
    """Indices of the first sample, every local extremum (plateaus by their first sample) and the last sample."""
    slope = np.sign(np.diff(v))
    nz = np.flatnonzero(slope != 0)
    turns = nz[1:][slope[nz[1:]] != slope[nz[:-1]]] if nz.size > 1 else np.zeros(0, dtype=int)
    return np.unique(np.concatenate([[0], turns, [v.size - 1]])).astype(int)


def velocity_peaks(speed: np.ndarray, fs: float, rise_mps: float = PEAK_RISE_MPS,
                   separation_s: float = PEAK_SEPARATION_S, sides: int = 2) -> np.ndarray:
    """Indices (P,) of the counted velocity peaks of one movement's speed (N,) m/s at ``fs`` Hz.

    ``sides=1`` is the rule of Murphy et al. 2011 as written: a local maximum counts when the
    speed rose into it by more than ``rise_mps`` from the lowest speed since the previous counted
    peak (or the movement's start). ``sides=2`` (the default) also asks the speed to fall back by
    more than ``rise_mps`` after it (or by the movement's end) before the next peak: a shoulder on
    a flank that never falls back is part of the next peak, not a sub-movement. With 1 mm of
    position noise at 100 Hz and one 6 Hz filter for every movement, the one-sided rule finds two
    peaks in 226 of 2000 minimum-jerk reaches of 0.3-0.5 m in 0.5-2 s (noise shoulders on the
    flanks of the slow ones), the two-sided rule in 11; with each movement's own cut-off (the
    segmentation's default) neither finds any (``benchmarks/assessment.py`` section 2, with and
    without ``--band-factor 0``).
    In both, a peak less than ``separation_s`` after the previous counted one is merged with it
    (the higher one kept).
    """
    v = _speed(speed, fs, least=1)
    if sides not in (1, 2):
        raise ValueError(f"sides: 1 (rise only) or 2 (rise and fall), got {sides!r}")
    if v.size < 3:
        return np.zeros(0, dtype=int)
    peaks: list[int] = []

    def confirm(k: int) -> None:
        if peaks and (k - peaks[-1]) / fs < separation_s:
            if v[k] > v[peaks[-1]]:
                peaks[-1] = k
        else:
            peaks.append(k)

    low = float(v[0])
    candidate = -1  # index of the highest speed since the rise, while a peak awaits its fall
    for k in _turning_points(v):
        x = float(v[k])
        if candidate < 0:
            low = min(low, x)
            if x - low > rise_mps:
                if sides == 1:
                    confirm(k)
                    low = x
                else:
                    candidate = k
        elif x > v[candidate]:
            candidate = k
        elif v[candidate] - x > rise_mps:
            confirm(candidate)
            candidate, low = -1, x
        if sides == 1 and peaks and peaks[-1] != k and x > v[peaks[-1]] and (k - peaks[-1]) / fs < separation_s:
            peaks[-1] = k  # still rising within the separation: the peak moves up
    if candidate >= 0 and sides == 2 and v[candidate] - v[-1] > rise_mps:
        confirm(candidate)
    return np.asarray(peaks, dtype=int)


def n_velocity_peaks(speed: np.ndarray, fs: float, rise_mps: float = PEAK_RISE_MPS,
                     separation_s: float = PEAK_SEPARATION_S, sides: int = 2) -> int:
    """The number of velocity peaks (``velocity_peaks``) of one movement's speed."""
    return int(velocity_peaks(speed, fs, rise_mps, separation_s, sides).size)


__all__ = ["sparc", "sparc_band", "magnitude_spectrum", "band_edge", "ldlj", "velocity_peaks", "n_velocity_peaks", "SPARC_CUTOFF_HZ", "SPARC_AMPLITUDE_THRESHOLD",
           "SPARC_PADDING", "PEAK_RISE_MPS", "PEAK_SEPARATION_S"]
