"""Least-squares FOPDT / SOPDT identification of a step record (the rival of paper Figs. 1–2).

The tangent and two-point methods take the last sample of the truncated record as the
final value, so a record cut before the response settles gives a gain and time constant
that are too small by the unfinished fraction of the rise. A least-squares fit of the
model's whole step response to every sample of the same record extrapolates the final
value instead (Åström and Hägglund 2006, Sec. 2.7, fit of a model to a step response).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .. import _validate as v
from ..tuning import SOPDT, sopdt_case, sopdt_unit_step
from ._fit import _step_record, tangent_fit
from .model import FOPDT, REFERENCE_MODEL  # noqa: F401  (REFERENCE_MODEL: doctests)

__all__ = ["LeastSquaresFit", "identify_least_squares", "LSQ_MODELS"]

#: Model structures :func:`identify_least_squares` fits.
LSQ_MODELS = ("FOPDT", "SOPDT")


@dataclass(frozen=True, eq=False)
class LeastSquaresFit:
    """A least-squares step-response fit with its uncertainty.

    Attributes
    ----------
    model : FOPDT or SOPDT
        The fitted model (:class:`twostage.tuning.FOPDT` or :class:`twostage.tuning.SOPDT`).
    gain, time_constant, delay : float
        The fields of the FOPDT that :func:`identify_tangent` returns (for an SOPDT,
        `time_constant` is the larger time constant T1).
    baseline : float
        Fitted pre-step level y_0 (%).
    std_errors : dict
        Standard error of each parameter (keys ``"baseline"``, ``"gain"``,
        ``"time_constant"``, [``"time_constant2"``,] ``"delay"``), from the Jacobian at
        the optimum: cov = s^2 (J^T J)^{-1}, s^2 = SSR/(n - p). Infinite where J^T J
        is singular (the parameter is not determined by the record).
    covariance : ndarray
        That covariance matrix, in the order of `std_errors`.
    residual_std : float
        s, the residual standard deviation (% of range): the noise level if the model
        fits.
    n_samples : int
        Samples used (the whole record passed, before and after the step).
    success : bool
    message : str
        From scipy.optimize.least_squares (of the best start).
    """

    model: object
    baseline: float
    std_errors: dict
    covariance: np.ndarray
    residual_std: float
    n_samples: int
    success: bool
    message: str

    @property
    def gain(self):
        return self.model.gain

    @property
    def time_constant(self):
        return self.model.time_constant

    @property
    def delay(self):
        return self.model.delay

    def relative_errors(self, reference):
        """Relative errors (%) of (delay, time_constant, gain), as FOPDT.relative_errors."""
        if not isinstance(reference, FOPDT):
            raise TypeError(f"reference must be an FOPDT, got {type(reference).__name__}")
        return FOPDT(self.gain, self.time_constant, self.delay).relative_errors(reference)


def _fopdt_rows(P, s, du):
    """FOPDT step responses at s = t - t_p, one row per parameter row (y0, k, T, L) of P."""
    y0, k, T, L = (P[:, i, None] for i in range(4))
    tau = np.maximum(s - L, 0.0)
    return y0 + k * du * (1.0 - np.exp(-tau / T))


def _sopdt_rows(P, s, du):
    """SOPDT step responses at s = t - t_p, one row per parameter row (y0, k, T1, r, L).

    T2 = r T1 with 0 <= r <= 1 (no T1 <-> T2 swap). The same unit step as
    :meth:`twostage.tuning.SOPDT.step_response` (``tuning.sopdt_unit_step``), without
    building (and validating) an SOPDT per evaluation of the residual (speed).
    """
    T1, T2 = P[:, 2], P[:, 3] * P[:, 2]
    case = sopdt_case(T1, T2)                           # SOPDT.step_response's forms
    if np.any(case != case[0]):                         # mixed forms: row by row
        return np.concatenate([_sopdt_rows(P[i:i + 1], s, du) for i in range(len(P))])
    y0, k, T1, T2, L = P[:, 0, None], P[:, 1, None], T1[:, None], T2[:, None], P[:, 4, None]
    tau = np.maximum(s - L, 0.0)
    return y0 + k * du * sopdt_unit_step(tau, T1, T2, case[0])


#: scipy's relative step of the "2-point" finite-difference Jacobian (float64).
_FD_STEP = np.finfo(np.float64).eps ** 0.5


def _forward_differences(rows, x, lo, hi):
    """Jacobian of ``rows(x[None])[0]`` by scipy's default "2-point" scheme, bit for bit.

    The steps, their flips and cuts at the bounds and the quotients of
    ``scipy.optimize.approx_derivative(fun, x, method="2-point", bounds=(lo, hi))``,
    in its order of operations and memory layout, with the residuals at the perturbed
    points evaluated as rows of one array (speed: the fit spends most of its time in
    scipy's per-point overhead otherwise). Equality with scipy's own is tested.
    """
    n = x.size
    h = _FD_STEP * ((x >= 0).astype(float) * 2 - 1) * np.maximum(1.0, np.abs(x))
    lower, upper = x - lo, hi - x                   # _adjust_scheme_to_bounds, 1-sided
    violated = ((x + h) < lo) | ((x + h) > hi)
    fitting = np.abs(h) <= np.maximum(lower, upper)
    h[violated & fitting] *= -1
    forward = (upper >= lower) & ~fitting
    h[forward] = upper[forward] / 1
    backward = (upper < lower) & ~fitting
    h[backward] = -lower[backward] / 1
    X = np.repeat(x[None, :], n + 1, axis=0)       # row 0: x itself (f0)
    X[np.arange(1, n + 1), np.arange(n)] = x + h
    F = rows(X)
    dx = (x + h) - x
    return ((F[1:] - F[0]) / dx[:, None]).T         # scipy's J_transposed.T


def identify_least_squares(t, y, *, t_step, du, model="FOPDT", starts=None):
    """Fit an FOPDT or SOPDT step response to the record by nonlinear least squares.

    Minimises ``sum_i (y_i - y_0 - k Δu h(t_i - t_p - T_0))^2`` over the baseline
    y_0, gain k, time constant(s) and dead time T_0 (h the unit step response of
    ``1/(T s + 1)`` or ``1/((T1 s + 1)(T2 s + 1))``), with
    ``scipy.optimize.least_squares`` (trust-region reflective, bounds T > 0,
    T_0 >= 0, 0 <= T2 <= T1). Unlike :func:`identify_tangent` and
    :func:`identify_two_point`, the final value is a parameter, not the last sample.

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Record (s, %), strictly increasing t, with at least one sample at or before
        the step.
    t_step : float
        Time of the input step t_p (s).
    du : float
        Input step Δu, nonzero.
    model : {"FOPDT", "SOPDT"}
    starts : sequence of float, optional
        Multipliers of the time-constant start (from the tangent construction); the
        best of the local fits is kept (default (0.5, 1, 2, 4, 8): a truncated record
        makes the tangent's T_Z short by the unfinished fraction).

    Returns
    -------
    LeastSquaresFit

    Raises
    ------
    ValueError
        Bad record (as for :func:`identify_tangent`), bad `model`.

    References
    ----------
    .. [1] K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA, 2006, Sec. 2.7
       (``astrom2006advanced``).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 40.0, 0.2)       # cut at 30 s after the step: 36 % of the rise
    >>> y = 50 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    >>> fit = identify_least_squares(t, y, t_step=10.0, du=10.0)
    >>> fit.model
    FOPDT(gain=1.7, time_constant=64.5, delay=6)
    """
    model = v.choice(model, "model", LSQ_MODELS)
    t, y, t_step, du, y0, y_end, k0 = _step_record(t, y, t_step, du, None)
    starts = (0.5, 1.0, 2.0, 4.0, 8.0) if starts is None else tuple(
        v.positive(s, "starts[i]", what="time-constant multiplier") for s in starts)
    if not starts:
        raise ValueError("starts must hold at least one multiplier, got ()")
    span = float(t[-1] - t_step)
    try:                                   # the tangent construction gives the start
        tf = tangent_fit(t, y, t_step, du, smoothing=0.0, monotone_tolerance=1.0).model
        T_start, L_start = max(tf.time_constant, 1e-3 * span), min(tf.delay, 0.9 * span)
    except ValueError:
        T_start, L_start = span / 3.0, 0.0
    scale_y = max(abs(y_end - y0), 1e-12)
    s_rel = t - t_step                     # the curves' t - t_p, computed once

    def residuals(P, rows):                # one row of residuals per parameter row of P
        return (rows(P, s_rel, du) - y) / scale_y

    best = None
    for m in starts:
        T0 = T_start * m
        k_start = (y_end - y0) / du / max(1.0 - math.exp(-max(span - L_start, 0.0) / T0), 1e-3)
        if model == "FOPDT":
            x0 = [y0, k_start, T0, L_start]
            lo = [-np.inf, -np.inf, 1e-6 * span, 0.0]
            hi = [np.inf, np.inf, np.inf, span]
            rows = _fopdt_rows
        else:
            x0 = [y0, k_start, T0, 0.2, max(0.5 * L_start, 0.0)]
            lo = [-np.inf, -np.inf, 1e-6 * span, 0.0, 0.0]
            hi = [np.inf, np.inf, np.inf, 1.0, span]
            rows = _sopdt_rows
        lo, hi = np.array(lo), np.array(hi)
        inside = 1e-9 * (1.0 + np.abs(np.where(np.isfinite(lo), lo, 0.0)))
        x0 = np.minimum(np.maximum(x0, lo + inside), np.where(np.isfinite(hi), hi - inside, hi))
        r = least_squares(lambda p, rows=rows: residuals(p[None, :], rows)[0], x0,
                          jac=lambda p, rows=rows, lo=lo, hi=hi: _forward_differences(
                              lambda P: residuals(P, rows), p, lo, hi),
                          bounds=(lo, hi), method="trf", x_scale="jac",
                          xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)
        if best is None or r.cost < best.cost:
            best = r
    p = best.x
    n, q = t.size, p.size
    ssr = 2.0 * best.cost * scale_y ** 2
    s2 = ssr / max(n - q, 1)
    J = best.jac * scale_y                 # d residual / d p, in % per unit of p
    names = ["baseline", "gain", "time_constant", "delay"]
    if model == "SOPDT":
        # from (y0, k, T1, r, L) to (y0, k, T1, T2 = r T1, L): J_new = J_old M^{-1}
        M = np.eye(5)
        M[3, 2], M[3, 3] = p[3], p[2]      # dT2 = r dT1 + T1 dr
        names = ["baseline", "gain", "time_constant", "time_constant2", "delay"]
        try:
            J = J @ np.linalg.inv(M)
        except np.linalg.LinAlgError:
            J = np.full_like(J, np.nan)
    JTJ = J.T @ J
    try:
        cov = s2 * np.linalg.inv(JTJ)
        if not np.all(np.isfinite(cov)) or np.linalg.cond(JTJ) > 1e14:
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        cov = np.full((q, q), np.inf)
    std = dict(zip(names, np.sqrt(np.abs(np.diag(cov))).tolist(), strict=True))
    if model == "FOPDT":
        fitted = FOPDT(float(p[1]), float(p[2]), float(p[3]))
    else:
        fitted = SOPDT(float(p[1]), float(p[2]), float(p[2] * p[3]), float(p[4]))
    return LeastSquaresFit(fitted, float(p[0]), std, cov, math.sqrt(s2), n,
                           bool(best.success), str(best.message))
