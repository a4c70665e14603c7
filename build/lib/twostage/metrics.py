"""Step-response and control-effort figures, one definition for the whole book.

All three functions work on one record (y of shape (n,)) or a batch (y of shape
(B, n), time on the last axis, as in :class:`twostage.simulate.BatchResult`).

=================  =====================================================  =========
function           definition                                             unit
=================  =====================================================  =========
settling_time      first t_j with |y_k - y_ss| <= band |y_ss - y_0| for   s
                   every k >= j (to the end of the record)
overshoot          max(0, max_k s (y_k - y_ss)) / |y_ss - y_0|,           fraction
                   s = sign(y_ss - y_0)
total_variation    sum_k |u_{k+1} - u_k|                                  unit of u
=================  =====================================================  =========

Here y_ss is the `target` and y_0 the `initial` value (default y[..., 0]). The
settling time is a sample instant: on a grid of period h it lies in
[T_s, T_s + h) where T_s is the continuous-time settling time.
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as v

__all__ = ["settling_time", "overshoot", "total_variation"]


def _record(t, y):
    t = v.vector(t, "t", what="sample times, s")
    try:
        y = np.asarray(y, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"y must be array-like of real numbers, got {type(y).__name__}") from err
    if y.ndim not in (1, 2) or y.shape[-1] != t.size:
        raise ValueError(f"y must have shape (n,) or (B, n) with n = len(t) = {t.size}, "
                         f"got {y.shape}")
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must hold at least two strictly increasing sample times")
    if not np.all(np.isfinite(y)):
        raise ValueError("y must be finite (trim a stopped batch member with "
                         "BatchResult.member)")
    return t, y


def _step(y, target, initial):
    """Target and initial value as (B, 1) / (1,)-broadcastable arrays, and the step size."""
    batch = y.shape[:-1]
    target = np.broadcast_to(np.asarray(target, dtype=float), batch)[..., None]
    y0 = y[..., :1] if initial is None else np.broadcast_to(
        np.asarray(initial, dtype=float), batch)[..., None]
    size = target - y0
    if not np.all(np.isfinite(size)):
        raise ValueError("target and initial must be finite")
    if np.any(size == 0):
        raise ValueError("target - initial must be non-zero (the step size defines the band "
                         "and the overshoot fraction)")
    return target, size


def settling_time(t, y, target, *, band=0.02, initial=None):
    """Time after which the response stays inside a band around its target.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s), strictly increasing.
    y : array_like, shape (n,) or (B, n)
        Response(s).
    target : float or array_like of shape (B,)
        Final value y_ss.
    band : float
        Half-width of the band as a fraction of the step |y_ss - y_0| (0.02: 2 %).
    initial : float or array_like of shape (B,), optional
        Initial value y_0 (default: y[..., 0]).

    Returns
    -------
    float or ndarray of shape (B,)
        The first sample time t_j with |y_k - y_ss| <= band |y_ss - y_0| for all
        k >= j; ``math.inf`` if the last sample is outside the band.

    Raises
    ------
    ValueError
        If the shapes disagree, y is not finite, band is not in (0, 1) or the
        step size is zero.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> round(settling_time(t, 1 - np.exp(-t), 1.0), 2)        # -ln(0.02) = 3.912
    3.92

    References
    ----------
    .. [1] K. J. Åström and R. M. Murray, *Feedback Systems*, 2nd ed.,
       Princeton University Press, 2021, Sec. 5.3 (settling time, overshoot).
    """
    t, y = _record(t, y)
    band = v.in_range(band, "band", 0.0, 1.0, what="fraction of the step",
                      closed=(False, False))
    target, size = _step(y, target, initial)
    outside = np.abs(y - target) > band * np.abs(size)
    last = np.where(outside.any(axis=-1), t.size - 1 - np.argmax(outside[..., ::-1], axis=-1),
                    -1)                                          # last sample outside the band
    ts = np.where(last >= t.size - 1, math.inf, t[np.minimum(last + 1, t.size - 1)])
    return float(ts) if ts.ndim == 0 else ts


def overshoot(t, y, target, *, initial=None):
    """Largest excursion beyond the target, as a fraction of the step size.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s).
    y : array_like, shape (n,) or (B, n)
        Response(s).
    target : float or array_like of shape (B,)
        Final value y_ss.
    initial : float or array_like of shape (B,), optional
        Initial value y_0 (default: y[..., 0]).

    Returns
    -------
    float or ndarray of shape (B,)
        max(0, max_k s (y_k - y_ss)) / |y_ss - y_0| with s = sign(y_ss - y_0):
        0 for a response that never passes its target.

    Raises
    ------
    ValueError
        As :func:`settling_time`.

    Examples
    --------
    >>> overshoot([0, 1, 2, 3], [0.0, 1.25, 0.875, 1.0], 1.0)
    0.25
    >>> overshoot([0, 1, 2], [[2.0, 0.5, 1.0], [0.0, 0.5, 1.0]], 1.0)   # a downward step
    array([0.5, 0. ])
    """
    t, y = _record(t, y)
    target, size = _step(y, target, initial)
    beyond = np.max(np.sign(size) * (y - target), axis=-1)
    out = np.maximum(beyond, 0.0) / np.abs(size[..., 0])
    return float(out) if out.ndim == 0 else out


def total_variation(u, axis=-1):
    """Total variation sum |u_{k+1} - u_k| of a control signal (control effort).

    Parameters
    ----------
    u : array_like
        Signal(s); at least two samples along `axis`.
    axis : int
        Time axis (default last, as in every result of :mod:`twostage.simulate`).

    Returns
    -------
    float or ndarray
        The sum over `axis`.

    Raises
    ------
    ValueError
        If u has fewer than two samples along `axis` or is not finite.

    Examples
    --------
    >>> total_variation([0.0, 1.0, -1.0, -1.0])
    3.0

    References
    ----------
    .. [1] S. Skogestad, "Simple analytic rules for model reduction and PID
       controller tuning", Journal of Process Control 13, 291-309 (2003)
       (TV as the measure of input usage).
    """
    try:
        u = np.asarray(u, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"u must be array-like of real numbers, got {type(u).__name__}") from err
    axis = v.integer(axis, "axis")
    if u.ndim == 0 or not -u.ndim <= axis < u.ndim or u.shape[axis] < 2:
        raise ValueError(f"u must have at least two samples along axis {axis}, got shape "
                         f"{u.shape}")
    if not np.all(np.isfinite(u)):
        raise ValueError("u must be finite")
    out = np.sum(np.abs(np.diff(u, axis=axis)), axis=axis)
    return float(out) if out.ndim == 0 else out
