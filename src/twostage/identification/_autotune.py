"""The LB600 autotune step test: step, wait for steady state, fit (paper Sec. 2)."""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..simulate import simulate_loop
from ._detect import Detection, detect_steady_state
from ._fit import TangentFit, TwoPointFit, tangent_fit, two_point_fit
from .model import FOPDT, REFERENCE_MODEL  # noqa: F401  (REFERENCE_MODEL: doctests)
from .tank import LabTank

__all__ = ["StepTest", "autotune", "METHODS"]

#: Identification methods of the LB600 (paper Sec. 2).
METHODS = ("tangent", "two-point")


@dataclass(frozen=True, eq=False)
class StepTest:
    """One run of the LB600 autotune identification.

    Attributes
    ----------
    model : FOPDT
        Identified model.
    t : ndarray, shape (n,)
        Sampling instants of the whole simulated record (s).
    y : ndarray, shape (n,)
        Measured output (with noise), % of range.
    y_true : ndarray, shape (n,)
        Noise-free output.
    u : ndarray, shape (n,)
        Manipulated variable (%), before the transport delay.
    t_step : float
        t_p (s).
    du : float
        Step Δu (%).
    detection : Detection
        Where steady state was declared; the record used is ``t <= detection.time``.
    method : str
        "tangent" or "two-point".
    fit : TangentFit or TwoPointFit
        The construction, for plotting.
    """

    model: FOPDT
    t: np.ndarray
    y: np.ndarray
    y_true: np.ndarray
    u: np.ndarray
    t_step: float
    du: float
    detection: Detection
    method: str
    fit: TangentFit | TwoPointFit

    @property
    def used(self):
        """Boolean mask of the samples the identification used."""
        return self.t <= self.detection.time + 1e-12


class _StepInput:
    """Open-loop manual output: u0 before t_step, u0 + du after (needs_time controller)."""

    needs_time = True

    def __init__(self, u0, du, t_step):
        self.u0, self.du, self.t_step = u0, du, t_step

    def __call__(self, t, r, y):
        return self.u0 + (self.du if t >= self.t_step - 1e-12 else 0.0)


def autotune(plant, *, stabilization_time, deviation, method="tangent", du=10.0, level=50.0,
             dt=0.2, t_pre=10.0, t_max=400.0, noise_std=0.0, seed=None, reading="band",
             require_departure=True, dead_time="standard", smoothing=0.0, final="last"):
    """Run the LB600 autotune identification on a simulated plant.

    The procedure (paper Sec. 2): the loop is brought to steady state at the
    operating point and switched to manual; the manipulated variable is raised
    by Δu; the controller waits until the output is steady under (T_s, δ)
    (:func:`detect_steady_state`); the record up to that instant is fitted by the
    chosen method.

    Parameters
    ----------
    plant : FOPDT or twostage.identification.LabTank
        An FOPDT (simulated exactly: ZOH for the lag, exact delay buffer; the
        output is ``level`` + deviation) or the nonlinear laboratory tank.
    stabilization_time, deviation : float
        T_s (s) and δ (% of range), the LB600 settings.
    method : {"tangent", "two-point"}
        Ziegler–Nichols tangent or Cohen–Coon two-point identification.
    du : float
        Step of the manipulated variable (%); the LB600 raises it, so du > 0.
    level : float
        Operating point (% level) where the test starts in steady state.
    dt : float
        Sampling period of the controller (s); the delay must be a multiple.
    t_pre : float
        Time in steady state before the step (s); t_p = t_pre.
    t_max : float
        Give up (ValueError) if steady state is not declared by t_max (s).
    noise_std : float
        Std of white measurement noise (% of range); see
        :data:`twostage.identification.LABORATORY_NOISE_STD`.
    seed : int, optional
        Noise seed.
    reading, require_departure
        Passed to :func:`detect_steady_state`.
    dead_time : {"standard", "printed"}
        Eq. (3) form for the two-point method.
    smoothing : float
        Moving-average width (s) for the tangent method.
    final : {"last", "mean"}
        How the record is cut: the final level is the last sample ("last",
        default) or the mean over the T_s interval that satisfied the test ("mean").

    Returns
    -------
    StepTest

    Raises
    ------
    ValueError
        If du is not positive, noise_std is negative, the step leaves the 0–100 %
        range, or the response never settles by t_max.

    Notes
    -----
    The simulation starts *in* the steady state at `level` (the approach to the
    operating point, step 1 of the procedure, is not simulated). An FOPDT plant's
    record is written in closed form (exactly the samples that
    :func:`twostage.simulate.simulate_loop` gives, same noise draws); the tank is
    simulated by ``simulate_loop`` with its coil delay as the exact buffer.

    References
    ----------
    .. [1] P. Obstawski, "Badanie procedury samostrojenia cyfrowego regulatora PID",
       Pomiary Automatyka Kontrola, 2013 (``obstawski2013lb600``).

    Examples
    --------
    >>> r = autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=6.0)
    >>> round(r.detection.time - r.t_step, 1), round(r.model.gain, 3)
    (49.2, 0.83)
    """
    T_s = v.positive(stabilization_time, "stabilization_time", what="T_s, s")
    delta = v.positive(deviation, "deviation", what="δ, % of range")
    method = v.choice(method, "method", METHODS)
    final = v.choice(final, "final", ("last", "mean"))
    du = v.real(du, "du", what="step of the manipulated variable, %")
    if not du > 0:
        raise ValueError(f"du must be positive: the LB600 autotuner raises the manipulated "
                         f"variable (step of the wrong sign), got {du!r}")
    level = v.in_range(level, "level", 0.0, 100.0, closed=(False, False), what="%")
    dt = v.positive(dt, "dt", what="sampling period, s")
    t_pre = v.positive(t_pre, "t_pre", what="time before the step, s")
    t_max = v.positive(t_max, "t_max", what="longest test, s")
    noise_std = v.nonnegative(noise_std, "noise_std", what="measurement noise std, % of range")
    if isinstance(plant, LabTank):
        u0 = plant.operating_point(level)
        if u0 + du > 100.0:
            raise ValueError(f"du={du!r} takes the pump drive to {u0 + du:.4g} % > 100 %")
        t, y_true, y, u = _tank_record(plant, level, du, dt, t_pre, t_max, noise_std, seed)
    elif isinstance(plant, FOPDT):
        t, y_true, y, u = _fopdt_record(plant, level, du, dt, t_pre, t_max, noise_std, seed)
    else:
        raise TypeError(f"plant must be an FOPDT or a LabTank, got {type(plant).__name__}")
    det = detect_steady_state(t, y, stabilization_time=T_s, deviation=delta,
                              t_start=t_pre, reading=reading,
                              require_departure=require_departure)
    if not det.fired:
        raise ValueError(f"the response never settled: no steady state under T_s={T_s!r} s, "
                         f"deviation={delta!r} % within t_max={t_max!r} s after the step")
    cut = slice(0, det.index + 1)
    y_final = None
    if final == "mean":
        y_final = float(np.mean(y[(t >= det.anchor_time - 1e-12) & (t <= det.time + 1e-12)]))
    if method == "tangent":
        fit = tangent_fit(t[cut], y[cut], t_pre, du, smoothing=smoothing, y_final=y_final)
    else:
        fit = two_point_fit(t[cut], y[cut], t_pre, du, dead_time=dead_time, y_final=y_final)
    return StepTest(fit.model, t, y, y_true, u, t_pre, du, det, method, fit)


def _tank_record(tank, level, du, dt, t_pre, t_max, noise_std, seed):
    """The record :func:`twostage.simulate.simulate_loop` gives for the tank's step test.

    The loop is open (the manual output ignores the measurement), so the noise never
    reaches the plant: the noise-free run is the same for every seed, δ and T_s, and is
    simulated once (:func:`_tank_run`); the noise is then drawn and added exactly as
    ``simulate_loop`` draws and adds it (same generator, shape and order). Equality
    with ``simulate_loop`` is tested.
    """
    t, y_true, u = (a.copy() for a in _tank_run(dataclasses.astuple(tank), level, du, dt,
                                                t_pre, t_max))
    if noise_std > 0:                      # simulate_loop: one (n, ny) draw, ny = 1
        y = y_true + np.random.default_rng(seed).normal(0.0, noise_std, (t.size, 1))[:, 0]
    else:
        y = y_true.copy()
    return t, y_true, y, u


@functools.lru_cache(maxsize=32)
def _tank_run(fields, level, du, dt, t_pre, t_max):
    """Noise-free (t, y, u) of the tank's step test (`fields`: the LabTank's, hashable)."""
    tank = LabTank(*fields)
    u0 = tank.operating_point(level)
    res = simulate_loop(tank.plant(level), _StepInput(u0, du, t_pre), t_pre + t_max, dt=dt,
                        delay=tank.delay, u_initial=u0)
    for a in (res.t, res.y, res.u):
        a.flags.writeable = False          # shared by every call: copied on the way out
    return res.t, res.y, res.u


def _fopdt_record(model, level, du, dt, t_pre, t_max, noise_std, seed):
    """The record :func:`twostage.simulate.simulate_loop` gives for an FOPDT step, in closed form.

    With a zero-order hold and an exact delay buffer the sampled step response of
    an FOPDT *is* its continuous step response at the samples, so there is
    nothing to integrate; the noise is drawn exactly as ``simulate_loop`` draws it
    (same generator, same order). 20x faster; equality is tested.
    """
    m = model.delay / dt
    if abs(m - round(m)) > 1e-9 * max(1.0, m):
        raise ValueError(f"delay must be a whole multiple of dt for an exact buffer, "
                         f"got delay={model.delay!r}, dt={dt!r} (ratio {m:.6g})")
    n = int(math.floor((t_pre + t_max) / dt + 1e-9)) + 1
    t = np.arange(n) * dt
    k_step = int(np.argmax(t >= t_pre - 1e-12))               # first sample of the new u
    u = np.where(np.arange(n) >= k_step, du, 0.0)
    y_true = level + model.step_response(t, t_step=t[k_step], du=du)
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, noise_std, n) if noise_std > 0 else np.zeros(n)
    return t, y_true, y_true + noise, u
