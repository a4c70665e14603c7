"""Steady-state detection from the LB600 settings T_s and δ (paper Sec. 2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["Detection", "detect_steady_state", "READINGS"]

#: Readings of the paper's steady-state definition implemented by `detect_steady_state`.
READINGS = ("band", "window", "endpoint")


@dataclass(frozen=True, eq=False)
class Detection:
    """Outcome of :func:`detect_steady_state`.

    Attributes
    ----------
    fired : bool
        Whether steady state was declared inside the record.
    index : int or None
        Sample at which it was declared (the autotuner stops here).
    time : float or None
        t[index] (s).
    armed_time : float or None
        Time at which the detector was armed (departure of at least δ from the
        baseline, or `t_start` when `require_departure` is False).
    anchor_time : float or None
        Start of the T_s interval that satisfied the test (s).
    baseline : float
        Pre-step output level the departure is measured from.
    """

    fired: bool
    index: int | None
    time: float | None
    armed_time: float | None
    anchor_time: float | None
    baseline: float


def detect_steady_state(t, y, *, stabilization_time, deviation, t_start=0.0, reading="band",
                        require_departure=True, baseline=None):
    """Declare steady state as the LB600 does, from its settings T_s and δ.

    The paper (Sec. 2) says: *the controller treats the plant as being in steady
    state if the output does not change by more than δ % within T_s seconds*
    ("wartość sygnału wyjściowego nie zmieni się więcej niż o 2 % w czasie
    pięciuset sekund"). This sentence leaves open *against what* the change is
    measured, and whether a flat output in the dead time counts. The readings:

    ``"band"`` (default)
        A timer with a ±δ band. When armed, the band is centred on the current
        sample y_a. Whenever a sample leaves it, |y_k − y_a| > δ, the band is
        re-centred on y_k and the timer restarts. Steady state is declared at
        the first sample with t_k − t_a ≥ T_s and no exit since t_a. This is how a
        PLC would code "no change of more than δ within T_s".
    ``"window"``
        A sliding window: declared at the first armed sample with
        max − min of y over [t_k − T_s, t_k] ≤ δ (the window may reach back
        before the arming instant).
    ``"endpoint"``
        Only the two ends of the window are compared:
        |y_k − y(t_k − T_s)| ≤ δ.

    With ``require_departure=True`` (default) the detector is armed only once
    the output has moved by at least δ from the pre-step `baseline`,
    |y_k − baseline| ≥ δ. Without it, any T_s shorter than the dead time is
    "satisfied" by the flat output before the response starts.

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Sampling instants (s, strictly increasing) and measured output (% of range).
    stabilization_time : float
        T_s, czas stabilizacji (s), positive.
    deviation : float
        δ, uchyb stabilizacji (% of range), positive.
    t_start : float
        Time the test starts: the input step t_p (s).
    reading : {"band", "window", "endpoint"}
    require_departure : bool
    baseline : float, optional
        Pre-step level; default the mean of y over t ≤ t_start (or y[0]).

    Returns
    -------
    Detection

    References
    ----------
    .. [1] P. Obstawski, "Badanie procedury samostrojenia cyfrowego regulatora PID",
       Pomiary Automatyka Kontrola, 2013 (``obstawski2013lb600``).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 1.0)
    >>> y = np.minimum(t, 8.0)                 # ramp 1 %/s, flat from t = 8 s
    >>> d = detect_steady_state(t, y, stabilization_time=3.0, deviation=1.0)
    >>> d.armed_time, d.anchor_time, d.time    # armed at y = 1; band re-centred at 3, 5, 7
    (1.0, 7.0, 10.0)
    """
    t, y = _record(t, y)
    T_s = v.positive(stabilization_time, "stabilization_time", what="T_s, s")
    delta = v.positive(deviation, "deviation", what="δ, % of range")
    t_start = v.real(t_start, "t_start", what="step time t_p, s")
    reading = v.choice(reading, "reading", READINGS)
    if not isinstance(require_departure, bool):
        raise TypeError(f"require_departure must be a bool, got {require_departure!r}")
    before = t <= t_start + 1e-12
    if baseline is None:
        baseline = float(np.mean(y[before])) if np.any(before) else float(y[0])
    else:
        baseline = v.real(baseline, "baseline", what="pre-step level")
    after = np.flatnonzero(t >= t_start - 1e-12)           # the timer may start at the step
    none = Detection(False, None, None, None, None, baseline)
    if after.size == 0:
        return none
    if require_departure:
        moved = after[np.abs(y[after] - baseline) >= delta]
        if moved.size == 0:
            return none
        armed = int(moved[0])
    else:
        armed = int(after[0])
    eps = 1e-9 * max(1.0, T_s)
    n = t.size
    if reading == "band":
        anchor = armed
        for k in range(armed + 1, n):
            if abs(y[k] - y[anchor]) > delta:
                anchor = k                                  # left the band: restart timer
            elif t[k] - t[anchor] >= T_s - eps:
                return Detection(True, k, float(t[k]), float(t[armed]), float(t[anchor]),
                                 baseline)
        return Detection(False, None, None, float(t[armed]), None, baseline)
    lo = np.searchsorted(t, t - T_s - eps, side="left") if reading == "window" else None
    for k in range(armed, n):
        if t[k] - t[0] < T_s - eps:
            continue                                        # not yet T_s of history
        if reading == "window":
            seg = y[lo[k]:k + 1]
            ok = seg.max() - seg.min() <= delta
            j = int(lo[k])
        else:
            j = int(np.argmin(np.abs(t - (t[k] - T_s))))
            ok = abs(y[k] - y[j]) <= delta
        if ok:
            return Detection(True, k, float(t[k]), float(t[armed]), float(t[j]), baseline)
    return Detection(False, None, None, float(t[armed]), None, baseline)


def _record(t, y):
    t = v.vector(t, "t", what="sampling instants, s")
    y = v.vector(y, "y", what="output record")
    if t.size != y.size:
        raise ValueError(f"t and y must have the same length, got {t.size} and {y.size}")
    if t.size < 2:
        raise ValueError(f"the record is too short to identify: need at least 2 samples, "
                         f"got {t.size}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, y
