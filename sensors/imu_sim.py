"""A MEMS IMU simulator driven by datasheet terms.

Measurement model, per sample k, in the sensor frame (s):

    f_s = R_s←e (a_e - g_e),   g_e = [0, 0, -9.80665] m/s²   (specific force; +g on "up" at rest)
    ω_s = R_s←b ω_b                                           (R_s←b: inverse mounting rotation)
    y_acc = clip_q( G_acc f_s + b_acc[k] + n_acc[k] )
    y_gyr = clip_q( G_gyr ω_s + b_gyr[k] + n_gyr[k] )

with
- ``G = I + diag(scale error) + cross-axis terms``: the scale-factor error and the axis
  misalignment drawn once per run;
- ``b = turn-on bias + bias instability + random walk``: a constant drawn at power-on, a
  first-order Gauss-Markov process (stationary std ``*_bias_instability``, correlation time
  ``bias_correlation_time``) and a Wiener process (``*_random_walk``, unit/√s);
- ``n`` white noise with the datasheet noise density ``N`` (one-sided amplitude spectral
  density, unit/√Hz): with the noise bandwidth at the Nyquist frequency its per-sample standard
  deviation is σ = N·√(fs/2), and its Allan deviation at averaging time τ is σ/√(fs·τ);
- ``clip_q``: saturation at the full-scale range and rounding to the LSB of an ``adc_bits`` ADC
  (LSB = range / 2^(bits-1)).

Datasheet ± tolerances (turn-on bias, scale factor, cross-axis) are read as 3σ bounds: draws are
normal with σ = bound/3 and clipped at the bound. Samples are taken at ``k/fs`` plus Gaussian
timing jitter; the recording carries the nominal stamps, ``ImuTruth.t`` the true instants.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from limbtrack.preprocessing.rotations import from_rotation, to_rotation

from .presets import resolve_spec
from .model import ImuRecording, Motion
from .motion_sampling import check_rate_below_truth, continuous_quat, sample_motion
from .noise import gauss_markov, generators, random_walk, white
from .validation import STANDARD_GRAVITY, check_numeric_fields

G = STANDARD_GRAVITY
DEG = np.pi / 180.0
UG = 1e-6 * G
"""One micro-g in m/s²."""

GRAVITY_EARTH = np.array([0.0, 0.0, -STANDARD_GRAVITY])
"""The gravity vector in the earth frame (z up), m/s²."""

_SALT = 0x1A1
_STREAMS = ("mounting", "jitter", "acc_gain", "gyr_gain", "acc_turn_on", "gyr_turn_on",
            "acc_instability", "gyr_instability", "acc_walk", "gyr_walk", "acc_white", "gyr_white")


@dataclass(frozen=True)
class ImuSpec:
    """Datasheet terms of a 6-axis IMU, in SI units.

    Attributes
    ----------
    name : part name.
    reference : the datasheet the figures come from.
    acc_noise_density : m/s²/√Hz, accelerometer white-noise density (one-sided).
    gyr_noise_density : rad/s/√Hz, gyroscope rate-noise density (one-sided).
    acc_turn_on_bias, gyr_turn_on_bias : m/s², rad/s; ± bound (3σ) of the power-on offset.
    acc_bias_instability, gyr_bias_instability : m/s², rad/s; stationary std of the
        Gauss-Markov bias term.
    bias_correlation_time : s, correlation time of that term.
    acc_random_walk, gyr_random_walk : m/s²/√s, rad/s/√s; bias random-walk coefficient K
        (bias variance grows as K²·t).
    acc_scale_error, gyr_scale_error : fraction; ± bound (3σ) of the sensitivity error.
    acc_cross_axis, gyr_cross_axis : fraction; ± bound (3σ) of each off-diagonal gain term.
    acc_range, gyr_range : m/s², rad/s; full-scale range (symmetric).
    adc_bits : ADC word length (the LSB is range / 2^(bits-1)).
    jitter : s, standard deviation of the sample-instant jitter.
    mounting_tilt : rad, angle of the sensor-to-wrist mounting rotation about a random axis.
    """

    name: str
    reference: str
    acc_noise_density: float
    gyr_noise_density: float
    acc_turn_on_bias: float
    gyr_turn_on_bias: float
    acc_bias_instability: float
    gyr_bias_instability: float
    acc_random_walk: float
    gyr_random_walk: float
    acc_scale_error: float
    gyr_scale_error: float
    acc_cross_axis: float
    gyr_cross_axis: float
    acc_range: float
    gyr_range: float
    adc_bits: int = 16
    bias_correlation_time: float = 100.0
    jitter: float = 0.0
    mounting_tilt: float = 0.0

    def __post_init__(self) -> None:
        check_numeric_fields(self, "ImuSpec", skip=("name", "reference"), non_negative=True)
        for key in ("acc_range", "gyr_range", "bias_correlation_time"):
            if getattr(self, key) <= 0:
                raise ValueError(f"{key}: must be positive, got {getattr(self, key)!r}")
        if int(self.adc_bits) != self.adc_bits or not 2 <= self.adc_bits <= 32:
            raise ValueError(f"adc_bits: expected an integer word length 2-32, got {self.adc_bits!r}")

    @property
    def acc_lsb(self) -> float:
        """Accelerometer resolution, m/s² per LSB."""
        return self.acc_range / 2 ** (self.adc_bits - 1)

    @property
    def gyr_lsb(self) -> float:
        """Gyroscope resolution, rad/s per LSB."""
        return self.gyr_range / 2 ** (self.adc_bits - 1)

    def white_noise_std(self, fs: float) -> tuple[float, float]:
        """Per-sample white-noise std (acc m/s², gyr rad/s) at rate ``fs``: N·√(fs/2)."""
        return self.acc_noise_density * np.sqrt(fs / 2), self.gyr_noise_density * np.sqrt(fs / 2)


IMU_PRESETS: dict[str, ImuSpec] = {
    # InvenSense MPU-6000/MPU-6050 Product Specification, PS-MPU-6000A-00 Rev. 3.4 (2013-08-19),
    # section 6 "Electrical Characteristics" (VDD 2.375-3.46 V, TA = 25 °C):
    # section 6.1 "Gyroscope Specifications" (p. 12 of 52): FS_SEL=2 full-scale range ±1000 °/s,
    #   sensitivity scale factor 32.8 LSB/(°/s); ADC word length 16 bits; sensitivity scale factor
    #   tolerance -3 % min / +3 % max (25 °C); cross-axis sensitivity ±2 %; initial ZRO tolerance
    #   ±20 °/s (25 °C); rate noise spectral density 0.005 °/s/√Hz (at 10 Hz, stated for FS_SEL=0).
    # section 6.2 "Accelerometer Specifications" (p. 13 of 52): AFS_SEL=2 full-scale range ±8 g,
    #   sensitivity scale factor 4,096 LSB/g; ADC word length 16 bits; (sensitivity) initial
    #   calibration tolerance ±3 %; cross-axis sensitivity ±2 %; zero-g output initial calibration
    #   tolerance ±50 mg (X, Y) and ±80 mg (Z), typical after MSL3 preconditioning (note 1) -- ±50 mg
    #   is used for all three axes; power spectral density 400 µg/√Hz (at 10 Hz, AFS_SEL=0, ODR 1 kHz).
    # The noise densities are stated for the ±2 g / ±250 °/s settings; using them at ±8 g / ±1000 °/s
    # (the setting of the UTD-MHAD wearable recordings) assumes the noise does not grow with range.
    # The ± tolerances are read as 3σ bounds (module docstring); the datasheet gives no σ for them.
    # Bias instability, bias random walk and jitter are not specified in the datasheet; the values
    # below are assumptions of the order reported in Allan-variance studies of consumer MEMS parts.
    "mpu6050": ImuSpec(
        name="mpu6050",
        reference="InvenSense PS-MPU-6000A-00 Rev 3.4, sections 6.1-6.2",
        acc_noise_density=400 * UG,
        gyr_noise_density=0.005 * DEG,
        acc_turn_on_bias=50e-3 * G,
        gyr_turn_on_bias=20 * DEG,
        acc_bias_instability=60 * UG,           # assumed (not in the datasheet)
        gyr_bias_instability=5 * DEG / 3600,    # assumed (not in the datasheet): 5 °/h
        acc_random_walk=2e-4,                   # assumed (not in the datasheet), m/s²/√s
        gyr_random_walk=3e-5,                   # assumed (not in the datasheet), rad/s/√s
        acc_scale_error=0.03,
        gyr_scale_error=0.03,
        acc_cross_axis=0.02,
        gyr_cross_axis=0.02,
        acc_range=8 * G,
        gyr_range=1000 * DEG,
        jitter=0.5e-3,                          # assumed: host-side timestamping of a 100 Hz stream
    ),
    # InvenSense MPU-9150 Product Specification PS-MPU-9150A-00 Rev. 4.3 (2013-09-18) is taken to
    # carry the MPU-6050 figures (same accelerometer and gyroscope die). Only the document's identity
    # has been checked; its gyroscope and accelerometer tables have not been read against these values.
    # Bosch Sensortec BMI160 data sheet, BST-BMI160-DS000-07 Rev. 0.8 (2015-02-10).
    # Checked against the text of that revision:
    #   - 16-bit digital triaxial accelerometer and gyroscope (p. 2, key features);
    #   - hardware sensor time with 39 µs resolution (Table 11 "Sensor time" and section 2.3.2,
    #     p. 17);
    #   - a 4-g accelerometer range setting exists (register (0x5A-0x5E) INT_LOWHIGH, p. 68);
    #     at 16 bits it gives 2^15 / 4 = 8192 LSB/g, the LSB computed by ``acc_lsb``.
    # NOT checked against the datasheet (its section 1 specification table, entered as Table 1,
    # was not available in readable form); these remain the originally entered typical values:
    #   - accelerometer output noise density 180 µg/√Hz and zero-g offset ±40 mg: the same two
    #     figures appear in a copy of Bosch's BMI160 product page; a third-party comparison table
    #     gives 150 µg/√Hz instead;
    #   - gyroscope output noise density 0.007 °/s/√Hz: a third-party comparison table gives
    #     0.008 °/s/√Hz; no primary text seen;
    #   - gyroscope zero-rate offset ±3 °/s: quoted on the Bosch Sensortec community forum as the
    #     datasheet's value for "TA=25°C, fast offset compensation"; a third-party table lists it as
    #     ±3 °/s typical, ±10 °/s maximum;
    #   - sensitivity tolerance ±0.5 % (acc) and ±1 % (gyr), cross-axis sensitivity ±1 % (acc, gyr),
    #     the ±500 °/s range with 65.6 LSB/(°/s) (``gyr_lsb`` gives 2^15 / 500 = 65.536): no source seen.
    # A reply in a Bosch Sensortec community thread states that Bosch's typical values are 1σ and
    # min/max values 3σ; the simulator reads every ± figure as a 3σ bound, so if these are typical
    # (1σ) figures the drawn offsets and gain errors are about three times too narrow. Left as is
    # until the datasheet table is read.
    # Bias instability and random walk are not in the datasheet; assumed lower than the MPU-6050's
    # in proportion to the part's lower white noise.
    "bmi160": ImuSpec(
        name="bmi160",
        reference="Bosch BST-BMI160-DS000-07 Rev 0.8 (table 1 figures not verified against the text)",
        acc_noise_density=180 * UG,             # unverified
        gyr_noise_density=0.007 * DEG,          # unverified
        acc_turn_on_bias=40e-3 * G,             # unverified
        gyr_turn_on_bias=3 * DEG,               # unverified
        acc_bias_instability=40 * UG,           # assumed (not in the datasheet)
        gyr_bias_instability=3 * DEG / 3600,    # assumed (not in the datasheet): 3 °/h
        acc_random_walk=1e-4,                   # assumed (not in the datasheet), m/s²/√s
        gyr_random_walk=2e-5,                   # assumed (not in the datasheet), rad/s/√s
        acc_scale_error=0.005,                  # unverified
        gyr_scale_error=0.01,                   # unverified
        acc_cross_axis=0.01,                    # unverified
        gyr_cross_axis=0.01,                    # unverified
        acc_range=4 * G,
        gyr_range=500 * DEG,                    # unverified
        jitter=0.0,                             # hardware sensor time, 39 µs resolution (section 2.3.2)
    ),
}
IMU_PRESETS["mpu9150"] = replace(IMU_PRESETS["mpu6050"], name="mpu9150",
                                 reference="InvenSense PS-MPU-9150A-00 Rev 4.3 (MPU-6050 figures assumed, not checked)")


@dataclass(frozen=True)
class ImuTruth:
    """The truth at the IMU's sample instants (N,), for oracles and error analysis.

    Attributes
    ----------
    t : (N,) s, the true sample instants (jitter included); the recording carries ``k/fs``.
    pos, vel : (N, 3) m, m/s, earth frame.
    lin_acc : (N, 3) m/s², earth-frame linear acceleration (gravity removed).
    quat : (N, 4) sensor-to-earth orientation [w, x, y, z] (mounting tilt included).
    acc_bias, gyr_bias : (N, 3) realised biases (turn-on + instability + random walk), sensor frame.
    mounting : (4,) sensor-to-wrist-body rotation [w, x, y, z].
    acc_gain, gyr_gain : (3, 3) realised gain matrices (scale-factor error and misalignment).
    specific_force, rate : (N, 3) error-free sensor-frame readings (m/s², rad/s).
    """

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    lin_acc: np.ndarray
    quat: np.ndarray
    acc_bias: np.ndarray
    gyr_bias: np.ndarray
    mounting: np.ndarray
    acc_gain: np.ndarray | None = None
    gyr_gain: np.ndarray | None = None
    specific_force: np.ndarray | None = None
    rate: np.ndarray | None = None


def resolve_imu_spec(preset: str | ImuSpec, **overrides: float) -> ImuSpec:
    """The ``ImuSpec`` for a preset name (or spec) with field overrides applied."""
    return resolve_spec(preset, IMU_PRESETS, ImuSpec, "IMU", "simulate_imu", **overrides)


def simulate_imu(motion: Motion, preset: str | ImuSpec = "bmi160", fs: float = 100.0,
                 seed: int = 0, **overrides: float) -> tuple[ImuRecording, ImuTruth]:
    """Simulate a wrist IMU riding on ``motion`` (the truth of its point, earth frame).

    Parameters
    ----------
    motion : ground truth, finer than ``fs`` (scenarios are 1 kHz).
    preset : a key of ``IMU_PRESETS`` or an ``ImuSpec``.
    fs : Hz, output data rate.
    seed : non-negative integer; the same seed gives the same recording.
    **overrides : ``ImuSpec`` fields to replace, e.g. ``gyr_turn_on_bias=0.0``.

    Returns
    -------
    (ImuRecording, ImuTruth): the readings (acc m/s² incl. gravity, gyr rad/s, sensor frame, at
    nominal stamps ``t0 + k/fs``, ``saturated`` flags) and the truth at the true instants.
    """
    spec = resolve_imu_spec(preset, **overrides)
    check_rate_below_truth(motion, fs, "IMU")
    t0, t_end = float(motion.t[0]), float(motion.t[-1])
    n = int(np.floor((t_end - t0) * fs + 1e-9)) + 1
    if n < 2:
        raise ValueError(f"motion: {t_end - t0:.4f} s is too short for two samples at {fs:g} Hz")
    rng = generators(seed, _SALT, _STREAMS)
    stamps = t0 + np.arange(n) / fs
    jitter = np.clip(white(rng["jitter"], n, spec.jitter, 1)[:, 0], -0.45 / fs, 0.45 / fs)
    instants = np.clip(stamps + jitter, t0, t_end)
    truth = sample_motion(motion, instants)

    mounting = _mounting_rotation(rng["mounting"], spec.mounting_tilt)
    # rotation matrices (composed in numpy: faster than Rotation products for long records)
    sensor_to_earth = to_rotation(truth.quat).as_matrix() @ mounting.as_matrix()
    specific_force = np.einsum("nji,nj->ni", sensor_to_earth, truth.acc - GRAVITY_EARTH)  # R_s←e (a - g)
    rate = truth.gyr @ mounting.as_matrix()  # rows: R_s←b ω_b with R_s←b = mountingᵀ

    dt = np.diff(instants)
    acc_std, gyr_std = spec.white_noise_std(fs)
    acc_gain = _gain_matrix(rng["acc_gain"], spec.acc_scale_error, spec.acc_cross_axis)
    gyr_gain = _gain_matrix(rng["gyr_gain"], spec.gyr_scale_error, spec.gyr_cross_axis)
    acc_bias = (_bounded_normal(rng["acc_turn_on"], spec.acc_turn_on_bias, 3)
                + gauss_markov(rng["acc_instability"], n, 1 / fs, spec.acc_bias_instability, spec.bias_correlation_time)
                + random_walk(rng["acc_walk"], dt, spec.acc_random_walk))
    gyr_bias = (_bounded_normal(rng["gyr_turn_on"], spec.gyr_turn_on_bias, 3)
                + gauss_markov(rng["gyr_instability"], n, 1 / fs, spec.gyr_bias_instability, spec.bias_correlation_time)
                + random_walk(rng["gyr_walk"], dt, spec.gyr_random_walk))
    acc_raw = specific_force @ acc_gain.T + acc_bias + white(rng["acc_white"], n, acc_std)
    gyr_raw = rate @ gyr_gain.T + gyr_bias + white(rng["gyr_white"], n, gyr_std)
    acc, acc_sat = quantise(acc_raw, spec.acc_range, spec.adc_bits)
    gyr, gyr_sat = quantise(gyr_raw, spec.gyr_range, spec.adc_bits)

    recording = ImuRecording(t=stamps, acc=acc, gyr=gyr, fs=fs, saturated=acc_sat | gyr_sat,
                             name=f"{spec.name} {motion.name}".strip())
    imu_truth = ImuTruth(
        t=instants, pos=truth.pos, vel=truth.vel, lin_acc=truth.acc,
        quat=continuous_quat(from_rotation(Rotation.from_matrix(sensor_to_earth))), acc_bias=acc_bias,
        gyr_bias=gyr_bias,
        mounting=from_rotation(mounting), acc_gain=acc_gain, gyr_gain=gyr_gain,
        specific_force=specific_force, rate=rate,
    )
    return recording, imu_truth


def quantise(values: np.ndarray, full_scale: float, bits: int) -> tuple[np.ndarray, np.ndarray]:
    """Saturate ``values`` (N, 3) at ±``full_scale`` and round to the LSB of a ``bits``-bit ADC.

    Returns the quantised values and a (N,) flag for samples where any axis hit the range.
    """
    lsb = full_scale / 2 ** (bits - 1)
    codes = np.clip(np.round(values / lsb), -(2 ** (bits - 1)), 2 ** (bits - 1) - 1)
    saturated = np.any(np.abs(values) >= full_scale, axis=1)
    return codes * lsb, saturated


def _bounded_normal(rng: np.random.Generator, bound: float, size: int | tuple[int, ...]) -> np.ndarray:
    """Normal draws with σ = bound/3, clipped at ±bound (a datasheet ± tolerance read as 3σ)."""
    if bound <= 0:
        return np.zeros(size)
    return np.clip(rng.normal(0.0, bound / 3.0, size), -bound, bound)


def _gain_matrix(rng: np.random.Generator, scale_error: float, cross_axis: float) -> np.ndarray:
    """I + diag(scale errors) + off-diagonal cross-axis terms, (3, 3)."""
    gain = np.eye(3) + np.diag(_bounded_normal(rng, scale_error, 3))
    off = ~np.eye(3, dtype=bool)
    gain[off] += _bounded_normal(rng, cross_axis, 6)
    return gain


def _mounting_rotation(rng: np.random.Generator, tilt: float) -> Rotation:
    """A rotation by ``tilt`` rad about a random axis (identity for zero tilt)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return Rotation.from_rotvec(axis * tilt)
