"""Sine-wave identification of one frequency-response point (paper eqs. 18–26, Fig. 2).

The plant is driven open-loop by u = u0 + U_0 sin(ω_n t) (switch SB in position
"2" of the paper's Fig. 1); a least-squares fit over whole periods gives
G(jω_n) = (Y_0/U_0) e^{jφ} (eq. 21) of :cite:`bucz2010sine`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..simulate import LoopResult, simulate_loop
from ._lti import experiment_plant, float_plant, float_signals

__all__ = ["SineFit", "fit_sine", "SineExperiment", "sine_experiment"]


@dataclass(frozen=True, eq=False)
class SineFit:
    """Least-squares fit y ≈ c + Y_0 sin(ω t + φ) over whole periods.

    Attributes
    ----------
    amplitude : float
        Y_0 (eq. 20).
    phase : float
        φ in radians, in (-π, π].
    offset : float
        Constant c (the operating point).
    periods : int
        Whole periods used.
    start : float
        Start of the fitting window (s).
    residual_std : float
        Standard deviation of the fit residual (noise estimate).
    """

    amplitude: float
    phase: float
    offset: float
    periods: int
    start: float
    residual_std: float

    @property
    def phasor(self):
        """Y_0 e^{jφ}."""
        return self.amplitude * complex(math.cos(self.phase), math.sin(self.phase))



def fit_sine(t, y, omega, *, periods=None, min_periods=2):
    """Fit c + a sin(ωt) + b cos(ωt) to the last whole periods of a record.

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Sample times (s, increasing) and output samples.
    omega : float
        Known excitation frequency ω_n (rad/s).
    periods : int, optional
        Whole periods to fit, counted back from the end of the record; default
        all whole periods the record holds.
    min_periods : int
        Fewest whole periods accepted (default 2).

    Returns
    -------
    SineFit
        With Y_0 = sqrt(a² + b²) and φ = atan2(b, a), since
        a sin ωt + b cos ωt = Y_0 sin(ωt + φ).

    Raises
    ------
    ValueError
        If the record holds fewer whole periods than `min_periods` or `periods`, or
        if its samples do not determine c, a and b (fewer than 3 in the window, or
        a sampling that aliases ω, such as exactly 2 samples per period).

    Notes
    -----
    Over whole periods the regressors 1, sin ωt and cos ωt are (nearly)
    orthogonal, so the estimate is unbiased by the offset and the noise
    averages out: the standard deviation of a and b is about σ sqrt(2/n).

    References
    ----------
    .. [1] Š. Bucz, L. Marič, L. Harsányi and V. Veselý, "A simple robust PID controller
       design method based on sine wave identification of the uncertain plant", Journal
       of Electrical Engineering, 2010 (``bucz2010sine``).

    Examples
    --------
    >>> t = np.arange(0, 10, 0.01)
    >>> f = fit_sine(t, 3 + 2 * np.sin(2 * t - 0.5), 2.0)
    >>> round(f.amplitude, 9), round(f.phase, 9), round(f.offset, 9), f.periods
    (2.0, -0.5, 3.0, 3)
    """
    t = v.vector(t, "t", what="sample times, s")
    y = v.vector(y, "y", length=t.size, what="output samples")
    omega = v.positive(omega, "omega", what="excitation frequency, rad/s")
    min_periods = v.integer(min_periods, "min_periods", minimum=1)
    if t.size < 3:
        raise ValueError(f"t must hold at least 3 samples for the 3 unknowns c, a, b, "
                         f"got {t.size}")
    T = 2 * math.pi / omega
    dt = float(np.median(np.diff(t)))
    available = int(math.floor((t[-1] - t[0] + dt) / T + 1e-9))
    if periods is not None:
        periods = v.integer(periods, "periods", minimum=1)
    wanted = available if periods is None else periods
    if available < max(min_periods, wanted):
        raise ValueError(f"too few periods for the sine fit: the record spans {available} whole "
                         f"periods of 2*pi/omega = {T:.4g} s, need at least "
                         f"{max(min_periods, wanted)}")
    start = t[-1] + dt - wanted * T                       # window [start, end) of whole periods
    sel = t >= start - 1e-9 * T
    ts, ys = t[sel], y[sel]
    X = np.column_stack([np.ones_like(ts), np.sin(omega * ts), np.cos(omega * ts)])
    coef, _, rank, _ = np.linalg.lstsq(X, ys, rcond=None)
    if rank < 3:
        raise ValueError(f"the samples do not determine the sine at omega={omega!r}: the "
                         f"{wanted}-period window holds {ts.size} samples of rank {rank}; "
                         f"sample more than twice per period 2*pi/omega = {T:.4g} s")
    c, a, b = coef
    residual = ys - X @ coef
    return SineFit(amplitude=float(math.hypot(a, b)), phase=float(math.atan2(b, a)),
                   offset=float(c), periods=int(wanted), start=float(ts[0]),
                   residual_std=float(np.std(residual)))



@dataclass(frozen=True, eq=False)
class SineExperiment:
    """One sine-wave identification (paper Fig. 2): G(jω_n) = (Y_0/U_0) e^{jφ} (eq. 21).

    Attributes
    ----------
    point : complex
        Estimated G(jω_n).
    omega : float
        ω_n (rad/s).
    amplitude : float
        U_0.
    fit : SineFit
        The output fit.
    loop : LoopResult
        The run (u = bias + U_0 sin ω_n t is `loop.u`).
    """

    point: complex
    omega: float
    amplitude: float
    fit: SineFit
    loop: LoopResult



def sine_experiment(plant, omega, *, amplitude, bias=0.0, disturbance=0.0, dt=0.01,
                    settle_periods=4, fit_periods=6, noise_std=0.0, seed=None):
    """Inject u = u0 + U_0 sin(ω_n t) into `plant` and estimate G(jω_n) by a sine fit.

    The plant starts in the steady state for the bias `bias` (switch SB in
    position "2" of the paper's Fig. 1). After `settle_periods` periods of
    transient, the last `fit_periods` whole periods of the sampled, noisy
    output are fitted by :func:`fit_sine`. The input goes through the
    zero-order hold of the digital loop, so the point found includes the hold's
    half-sample delay e^{-jω h/2}, exactly as the digital PID will see it.

    Parameters
    ----------
    plant : control.LTI
        One input, or two (control, disturbance).
    omega : float
        Excitation frequency ω_n (rad/s); the paper's (26) takes it in
        (0.3 ω_c, ω_c).
    amplitude : float
        U_0 > 0.
    bias, disturbance : float
        Operating input u0 and constant disturbance (second input).
    dt : float
        Sampling period (s).
    settle_periods, fit_periods : int
        Periods to wait out and to fit.
    noise_std, seed :
        Measurement noise standard deviation and seed.

    Returns
    -------
    SineExperiment

    Raises
    ------
    ValueError
        For fit_periods < 2 ("too few periods") or bad arguments.

    References
    ----------
    .. [1] Š. Bucz, L. Marič, L. Harsányi and V. Veselý, "A simple robust PID controller
       design method based on sine wave identification of the uncertain plant", Journal
       of Electrical Engineering, 2010 (``bucz2010sine``).
    """
    omega = v.positive(omega, "omega", what="excitation frequency omega_n, rad/s")
    amplitude = v.positive(amplitude, "amplitude", what="sine amplitude U_0")
    bias = v.real(bias, "bias", what="operating input u0")
    settle_periods = v.integer(settle_periods, "settle_periods", minimum=0)
    fit_periods = v.integer(fit_periods, "fit_periods")
    if fit_periods < 2:                                   # the one lower bound (fit_sine's)
        raise ValueError(f"too few periods for the sine fit: fit_periods must be >= 2, "
                         f"got {fit_periods}")
    sys, channel, u_ss = experiment_plant(plant, bias, disturbance)
    x0 = np.linalg.solve(np.asarray(sys.A), -np.asarray(sys.B) @ u_ss)
    T = 2 * math.pi / omega
    t_final = (settle_periods + fit_periods) * T
    args = (sys, lambda r, y: r, t_final)                                   # u = r: open loop
    kwargs = {"dt": dt, "reference": lambda t: bias + amplitude * math.sin(omega * t),
              "disturbance": disturbance, "disturbance_channel": channel, "x0": x0,
              "noise_std": v.nonnegative(noise_std, "noise_std", what="measurement noise std"),
              "seed": seed}
    loop = _open_loop(*args, **kwargs)
    if loop is None:                  # a non-finite sample: the general loop raises the error
        loop = simulate_loop(*args, **kwargs)
    fit = fit_sine(loop.t, loop.y_measured, omega, periods=fit_periods)   # >= 2 (checked)
    return SineExperiment(point=fit.phasor / amplitude, omega=omega,             # eq. (21)
                          amplitude=amplitude, fit=fit, loop=loop)


def _open_loop(sys, controller, t_final, *, dt, reference, disturbance, disturbance_channel,
               x0, noise_std, seed):
    """:func:`simulate_loop` of the open-loop experiment u = r on Python floats.

    The same run, bit for bit (tests/test_sinewave_studies.py compares every array), in a
    tenth of the time (:func:`._lti.float_plant`). Returns None if a state is not finite.
    """
    x, step, output = float_plant(sys, dt)
    x = np.asarray(x0, dtype=float).tolist()
    t, r, d, noise = float_signals(t_final, dt, reference, disturbance, noise_std, seed)
    n = t.size
    X, Y, YM = np.empty((len(x), n)), np.empty(n), np.empty(n)
    on_plant = disturbance_channel == "plant"
    for k, (rk, dk) in enumerate(zip(r.tolist(), d.tolist(), strict=True)):
        y = output(x)
        X[:, k], Y[k] = x, y
        YM[k] = y if noise is None else y + noise[k]
        if k == n - 1:
            break
        x = step(x, (rk, dk) if on_plant else (rk + dk,))       # the input channel: u + d
        if not all(map(math.isfinite, x)):
            return None
    return LoopResult(t=t, r=r, y=Y, y_measured=YM, v=r.copy(), u=r.copy(), d=d, x=X, dt=dt)
