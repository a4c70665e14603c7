"""The plant, its actuator limit, the disturbance family and the static model (paper eq. 7).

The paper's third example (Leszczyński and Pułaczewski :cite:`leszczynski2two`,
"Sterowanie w otoczeniu ograniczeń sterowania") gives no numbers: a *linear plant with
input limits*, a PID with experimentally chosen settings, and a large, persistent,
quasi-periodic disturbance. We choose the smallest plant that shows every effect:

* a second-order lag ``G(s) = K_p / ((T_1 s + 1)(T_2 s + 1))`` (normalised units). One
  lag would make the derivative action pointless; two lags give the PID something to do
  and a closed loop that settles within a few seconds, i.e. within one sampling period
  of the supervisory layer, which is the paper's condition for its static model (7);
* the disturbance acts at the plant input, ``y = G (u + d)``: that is the disturbance of
  eq. (7), where a control ``u_p = y_zad / K_p - d_p`` exactly compensates it;
* the actuator is limited to ``[-1, 1]`` and the setpoint ``y_zad = 1`` needs
  ``u = 0.5`` at rest, so the actuator works in the upper half of its range. The
  disturbance swings are large enough to drive the control to the *upper* limit (as in
  the paper's Fig. 7) but not to the lower one; with symmetric headroom the errors of the
  two limits would cancel in the mean and there would be no mean error to reduce.

Notation

==========  ========================================  ======  ===================
name        symbol                                    unit    source
==========  ========================================  ======  ===================
gain        static gain K_p                           y / u   paper eq. (7)
T1, T2      plant time constants T_1, T_2             s       this book
u_limits    actuator limits [u_min, u_max]            u       paper Fig. 7
setpoint    setpoint y^zad                            y       paper eq. (7)
d           input disturbance d(k)                    u       paper eq. (7)
u_p         control that compensates d, eq. (7)       u       paper eq. (7)
==========  ========================================  ======  ===================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from .. import _validate as v

__all__ = ["WindupPlant", "PLANT", "U_LIMITS", "SETPOINT", "DT", "T_FINAL",
           "WARMUP", "DRAW_STEP", "DisturbanceSpec", "FAMILY", "disturbance_family",
           "disturbance_ensemble", "quasi_periodic",
           "static_control", "validate_disturbance", "validate_limits"]

#: Actuator limits (normalised units).
U_LIMITS = (-1.0, 1.0)
#: Setpoint y^zad (normalised units).
SETPOINT = 1.0
#: The PID's sampling period h (s).
DT = 0.2
#: Length of every run (s).
T_FINAL = 600.0
#: Warm-up before the scoring window (s): every loop and setting is scored on t >= WARMUP,
#: and the AR layer gathers its history (40 periods of 2 s) during it.
WARMUP = 80.0
#: Seeds of draw j of member i: FAMILY[i].seed + DRAW_STEP * j (draw 0 is the family).
DRAW_STEP = 10


@dataclass(frozen=True, eq=False)
class WindupPlant:
    """The chapter's plant ``G(s) = gain / ((T1 s + 1)(T2 s + 1))``, input disturbance.

    Attributes
    ----------
    gain : float
        Static gain K_p (paper eq. 7).
    T1, T2 : float
        Time constants (s), ``T1 >= T2 > 0``.
    """

    gain: float = 2.0
    T1: float = 2.0
    T2: float = 0.5

    def __post_init__(self):
        v.positive(self.gain, "gain", what="static gain K_p")
        v.positive(self.T1, "T1", what="time constant, s")
        v.positive(self.T2, "T2", what="time constant, s")

    @property
    def transfer_function(self):
        """G(s) as a :class:`control.TransferFunction`."""
        return control.tf([self.gain], [self.T1 * self.T2, self.T1 + self.T2, 1.0])

    @property
    def state_space(self):
        """G(s) as a :class:`control.StateSpace` (the realisation the simulator uses)."""
        return control.ss(self.transfer_function)

    def steady_state(self, u):
        """State at rest under a constant total input ``u + d = u`` (shape (nx,))."""
        sys = self.state_space
        return -np.linalg.solve(np.asarray(sys.A), np.asarray(sys.B)[:, 0]) * float(u)

    def discrete(self, dt):
        """Exact zero-order-hold matrices (A, B, C) at the sampling period `dt`."""
        dt = v.positive(dt, "dt", what="sampling period, s")
        d = control.c2d(self.state_space, dt, method="zoh")
        return np.asarray(d.A), np.asarray(d.B)[:, 0], np.asarray(d.C)[0]

    def with_gain(self, gain):
        """The same plant with another static gain (for the +-20 % robustness study)."""
        return WindupPlant(gain=gain, T1=self.T1, T2=self.T2)


#: The chapter's plant.
PLANT = WindupPlant()


@dataclass(frozen=True, eq=False)
class DisturbanceSpec:
    """One member of the disturbance family (see :func:`quasi_periodic`).

    Attributes
    ----------
    amplitude : float
        Amplitude A of the fundamental (u units); ``|d| <= 1.55 A``.
    period : float
        Period of the fundamental (s).
    seed : int
        Seed of the random phases (:func:`numpy.random.default_rng`).
    label : str
        Short name used in tables.
    """

    amplitude: float
    period: float
    seed: int
    label: str


#: The chapter's family: three amplitudes by two periods. Every member drives the control
#: to the upper limit (u_p > 1 where d < -0.5) and none to the lower one (|d| <= 1.4 < 1.5).
FAMILY = tuple(
    DisturbanceSpec(a, p, 100 + i, f"A = {a:g}, T = {p:g} s")
    for i, (a, p) in enumerate([(0.6, 40.0), (0.75, 40.0), (0.9, 40.0),
                                (0.6, 80.0), (0.75, 80.0), (0.9, 80.0)]))

# Quasi-periodic shape: a fundamental and two incommensurate harmonics (ratios irrational,
# so the sum never repeats exactly). Relative amplitudes and frequency ratios.
_SHAPE = ((1.0, 1.0), (0.35, (1.0 + math.sqrt(5.0)) / 2.0), (0.2, math.sqrt(7.0)))


def quasi_periodic(t, *, amplitude, period, seed, noise_std=0.0, noise_seed=None):
    """Evaluate a quasi-periodic disturbance of the family's shape on the times `t`.

    Parameters
    ----------
    t : array_like
        Sample times (s).
    amplitude : float
        Amplitude A of the fundamental (u units).
    period : float
        Period of the fundamental (s).
    seed : int
        Seed of the component phases.
    noise_std : float, optional
        Standard deviation of an added white component (u units), seeded by `noise_seed`.
    noise_seed : int or sequence of int, optional
        Seed of that component (any numpy seed). Default: the stream
        ``default_rng([seed, 1])``, which no phase stream ``default_rng(seed')`` of
        another member or draw can equal (the earlier default ``seed + 1`` was the
        phase seed of the next member, so the two shared one random stream).

    Returns
    -------
    ndarray
        d(t), same shape as `t`.

    Notes
    -----
    .. math:: d(t) = A \\sum_{i=1}^{3} c_i
              \\cos\\!\\left(\\frac{2\\pi \\rho_i t}{T} + \\varphi_i\\right)

    with :math:`(c_i, \\rho_i) = (1, 1), (0.35, (1+\\sqrt 5)/2), (0.2, \\sqrt 7)` and seeded
    phases :math:`\\varphi_i`: zero mean, :math:`|d| \\le 1.55 A`, never exactly periodic
    (the frequency ratios are irrational). Sampled, a sum of three sinusoids is exactly an
    AR(6) process (each sinusoid is a pair of poles on the unit circle).
    """
    t = np.asarray(t, dtype=float)
    amplitude = v.positive(amplitude, "amplitude", what="disturbance amplitude")
    period = v.positive(period, "period", what="fundamental period, s")
    noise_std = v.nonnegative(noise_std, "noise_std", what="std of the added white component")
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(_SHAPE))
    d = np.zeros_like(t)
    for (c, rho), phi in zip(_SHAPE, phases, strict=True):
        d += c * np.cos(2.0 * np.pi * rho * t / period + phi)
    d *= amplitude
    if noise_std > 0:
        rng = np.random.default_rng([seed, 1] if noise_seed is None else noise_seed)
        d = d + rng.normal(0.0, noise_std, t.shape)
    return d


def disturbance_family(*, t_final=T_FINAL, dt=DT, record="run", noise_std=0.0):
    """The chapter's disturbances, sampled at the PID's period.

    Parameters
    ----------
    t_final : float
        Length of each record (s); samples k = 0 .. t_final/dt.
    dt : float
        Sampling period (s), the PID's.
    record : {"run", "training"}
        "run": the records the loops are compared on. "training": another record of
        the same processes (other phases, the same frequencies), on which the AR models
        are fitted.
    noise_std : float
        Standard deviation of an added seeded white component (robustness study).

    Returns
    -------
    tuple of ndarray
        One 1-D array per member of :data:`FAMILY`, in that order.

    Examples
    --------
    >>> family = disturbance_family()
    >>> len(family), family[0].shape
    (6, (3001,))
    """
    record = v.choice(record, "record", ("run", "training"))
    t_final = v.positive(t_final, "t_final", what="record length, s")
    dt = v.positive(dt, "dt", what="sampling period, s")
    t = np.arange(int(math.floor(t_final / dt + 1e-9)) + 1) * dt
    offset = 0 if record == "run" else 1000
    return tuple(quasi_periodic(t, amplitude=s.amplitude, period=s.period, seed=s.seed + offset,
                                noise_std=noise_std) for s in FAMILY)


def disturbance_ensemble(n_draws=20, *, record="run", t_final=T_FINAL, dt=DT, noise_std=0.0):
    """Every member of the family drawn `n_draws` times (other random phases).

    Parameters
    ----------
    n_draws : int
        Draws per member (>= 1). Draw j of member i has the phase seed
        ``FAMILY[i].seed + DRAW_STEP * j`` (+1000 for the training record), so draw 0 is
        :func:`disturbance_family` and the seeds never collide (6 members < DRAW_STEP).
    record, t_final, dt, noise_std
        As in :func:`disturbance_family`.

    Returns
    -------
    ndarray, shape (n_draws, 6, n)
        d of draw j, member i at the PID's samples.

    Examples
    --------
    >>> e = disturbance_ensemble(3, t_final=10.0)
    >>> e.shape, bool(np.array_equal(e[0], np.vstack(disturbance_family(t_final=10.0))))
    ((3, 6, 51), True)
    """
    n_draws = v.integer(n_draws, "n_draws", minimum=1, what="draws per member")
    record = v.choice(record, "record", ("run", "training"))
    t_final = v.positive(t_final, "t_final", what="record length, s")
    dt = v.positive(dt, "dt", what="sampling period, s")
    t = np.arange(int(math.floor(t_final / dt + 1e-9)) + 1) * dt
    offset = 0 if record == "run" else 1000
    return np.array([[quasi_periodic(t, amplitude=s.amplitude, period=s.period,
                                     seed=s.seed + offset + DRAW_STEP * j, noise_std=noise_std)
                      for s in FAMILY] for j in range(n_draws)])


def static_control(setpoint, d_predicted, *, gain):
    """Control that compensates the disturbance in steady state (paper eq. 7).

    .. math:: u_p(k) = \\frac{1}{K_p}\\, y^{zad}(k) - d_p(k)

    Parameters
    ----------
    setpoint : float or ndarray
        y^zad(k), broadcast against `d_predicted`.
    d_predicted : ndarray
        Predicted disturbance d_p(k).
    gain : float
        Static gain K_p of the model (keyword-only).

    Returns
    -------
    ndarray
        u_p(k).

    Examples
    --------
    >>> float(static_control(1.0, np.array(-0.7), gain=2.0))
    1.2
    """
    gain = v.positive(gain, "gain", what="static gain K_p")
    setpoint = np.asarray(setpoint, dtype=float)
    return setpoint / gain - np.asarray(d_predicted, dtype=float)     # paper eq. (7)


def validate_disturbance(d, name="d"):
    """Return `d` as a 1-D float array, refusing NaN and infinity by name."""
    try:
        arr = np.asarray(d, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be a 1-D array of real numbers (the disturbance at "
                        f"the PID's sampling period), got {type(d).__name__}") from err
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"{name} must be a 1-D array with at least 2 samples (the "
                         f"disturbance at the PID's sampling period), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name} must be finite at every sample (the disturbance), got "
                         f"{arr[bad[0]]!r} at index {int(bad[0])} ({bad.size} bad samples)")
    return arr


def validate_limits(u_limits, name="u_limits"):
    """Return (u_min, u_max) with u_min < u_max, or raise ValueError naming `name`."""
    if u_limits is None:
        raise ValueError(f"{name} must be a (lower, upper) pair of actuator limits, got None")
    try:
        low, high = u_limits
        low, high = float(low), float(high)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name} must be a (lower, upper) pair of actuator limits, "
                         f"got {u_limits!r}") from err
    if not (math.isfinite(low) and math.isfinite(high)) or not low < high:
        raise ValueError(f"{name} must satisfy lower < upper (actuator limits), "
                         f"got ({low!r}, {high!r})")
    return low, high
