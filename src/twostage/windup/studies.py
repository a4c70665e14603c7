"""The chapter's experiments: three loops on the disturbance family, tables, robustness.

Every study runs the members of the family as one batch (:func:`twostage.simulate.
simulate_batch`): the loop owns the actuator limit and feeds the applied control back
to the PID (``track``), so clamping and back-calculation act on the real saturation.
The three loops of the paper and the rival without a model:

``"pid"``          the PID without anti-windup (paper Fig. 7, first case);
``"anti_windup"``  the PID with the "if ... else" condition, i.e. conditional
                   integration (clamping; paper Fig. 7, second case);
``"two_stage"``    that PID under the supervisory layer of eqs. (7)-(8) (paper Fig. 8),
                   built on :class:`twostage.supervisor.SupervisoryLayer`;
``"slow_bias"``    that PID under a slow integrating layer at the same period with no
                   model and no prediction (:class:`.layer.SlowBiasLayer`);
``"perfect_prediction"``  the two-stage layer's rule, eqs. (7)-(8) with the same reading
                   and amplitude, fed the true future block means instead of the AR
                   prediction (an oracle: it separates the prediction from the rule);
``"slow_bias_predicted"`` the slow bias plus the AR layer's pre-charge, eq. (8) read as
                   t_r <= t_z with a short look-ahead t_z (:class:`.layer.
                   PrechargedBiasLayer`): the prediction on top of the slow stage.

Every loop is scored over the same window, t >= ``t_start`` (default :data:`.model.WARMUP`
= 80 s), whatever its settings: the AR layer's warm-up is that time too, so changing the
AR order or the layer's period does not move the window.

The AR model of the layer is fitted offline on a *training* record: the anti-windup
loop is run on another record of the same disturbance, the disturbance is estimated
from that log (or taken as measured), averaged over the layer's periods, and an AR
model of the order chosen by BIC is fitted by least squares.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from .. import _validate as v
from ..pid import DiscretePID
from ..simulate import LinearPlant, simulate_batch
from ..supervisor import SupervisoryLayer
from .layer import ESTIMATES, PrechargedBiasLayer, PredictiveLayer, SlowBiasLayer
from .method import (
    READINGS,
    ARModel,
    block_means,
    estimate_disturbance,
    fit_ar,
    select_order,
    simc_pid,
)
from .model import (
    DT,
    FAMILY,
    PLANT,
    SETPOINT,
    T_FINAL,
    U_LIMITS,
    WARMUP,
    WindupPlant,
    disturbance_ensemble,
    disturbance_family,
    validate_disturbance,
    validate_limits,
)

__all__ = ["LoopRun", "LOOPS", "ALL_LOOPS", "LABELS", "BIAS_GAIN", "PRECHARGE_LEAD",
           "compare", "compare_family",
           "fit_layer_models", "results_table", "paper_claims", "robustness_runs",
           "anti_windup_table", "reachable_shift"]

#: The four loops of the paper's comparison and its rival without a model, in table order.
LOOPS = ("pid", "anti_windup", "two_stage", "slow_bias")
#: Every loop :func:`compare` runs: LOOPS, then the two that separate prediction from rule.
ALL_LOOPS = LOOPS + ("perfect_prediction", "slow_bias_predicted")
#: Reader names of the loops.
LABELS = {"pid": "PID", "anti_windup": "PID + anti-windup", "two_stage": "two-stage (AR)",
          "slow_bias": "slow bias (no model)",
          "perfect_prediction": "eq. (8) fed the true future",
          "slow_bias_predicted": "slow bias + AR pre-charge"}
#: Look-ahead t_z of the pre-charge in "slow_bias_predicted" (s), the hand-picked default
#: (eq. 8 read as t_r <= t_z: correct during the last 6 s, three layer periods, before a
#: predicted saturation); the tuned value ships in ``data/tuned.json``.
PRECHARGE_LEAD = 6.0
#: Gain g of the slow-bias layer per 2 s period, by one rule for every member: the slow
#: loop's time constant h_L / g (with d(mean e)/d(shift) taken as 1) is 40 s, half the
#: warm-up, so that it has settled to e^-2 when the scoring window opens.
BIAS_GAIN = 2.0 / 40.0


@dataclass(frozen=True, eq=False)
class LoopRun:
    """One loop on one disturbance record.

    Attributes
    ----------
    name : str
        "pid", "anti_windup" or "two_stage".
    t : ndarray, shape (n,)
        Sample times (s).
    r : ndarray, shape (n,)
        The setpoint y^zad (the error is measured against it).
    r_pid : ndarray, shape (n,)
        The setpoint the PID acted on: y^zad + Δy^zad (equal to r without the layer).
    y : ndarray, shape (n,)
        Plant output.
    v, u : ndarray, shape (n,)
        PID request and applied (saturated) control.
    d : ndarray, shape (n,)
        Input disturbance.
    integral : ndarray, shape (n,)
        The PID's integral state I_k after each sample.
    u_limits : (float, float)
        Actuator limits.
    dt : float
        PID sampling period (s).
    mean_error, mse, iae : float
        Mean of e = r - y, mean of e^2, and sum |e| dt (s) over the scoring window
        t >= t_start.
    saturated : float
        Fraction of the window's samples at a limit.
    gain : float
        Static gain K_p of the simulated plant.
    t_start : float
        Start of the scoring window (s), the same for every loop of a comparison.
    peak : float
        Largest output y in the window.
    kick : float
        Largest proportional kick K |r_pid(k) - r_pid(k-1)| of a setpoint step in the
        window (u units; 0 without a layer).
    layer : LayerTrace or None
        The supervisory layer's evaluations (two-stage only).
    ar : ARModel or None
        The layer's AR model (two-stage only).
    """

    name: str
    t: np.ndarray
    r: np.ndarray
    r_pid: np.ndarray
    y: np.ndarray
    v: np.ndarray
    u: np.ndarray
    d: np.ndarray
    integral: np.ndarray
    u_limits: tuple
    dt: float
    mean_error: float
    mse: float
    iae: float
    saturated: float
    gain: float
    t_start: float = 0.0
    peak: float = math.nan
    kick: float = 0.0
    layer: object = None
    ar: object = None

    @property
    def window(self):
        """Boolean mask of the scoring window t >= t_start, shape (n,)."""
        return self.t >= self.t_start - 1e-9 * self.dt

    @property
    def e(self):
        """Control error r - y (against y^zad), shape (n,)."""
        return self.r - self.y

    @property
    def u_compensating(self):
        """The control that compensates d at rest, eq. (7) with the true d and K_p."""
        return self.r / self.gain - self.d


class _TrackedPID(DiscretePID):
    """DiscretePID whose integral update waits for :meth:`track`, which the loop always calls.

    In a batch some member is saturated at almost every sample, so the update that
    ``__call__`` makes with the PID's own output was made a second time by ``track`` with
    the applied control; here it is made once, from the same stored (I_k, e_k, v_k) and the
    applied control: the same integral, to the bit.
    """

    _deferred = False

    def __call__(self, r, y):
        self._deferred = True
        try:
            return super().__call__(r, y)
        finally:
            self._deferred = False

    def _integrate(self, u):
        if not self._deferred:
            super()._integrate(u)

    def track(self, u_applied):
        self._integrated_with = None            # no update made yet: track() makes it
        super().track(u_applied)


class _Recorder:
    """Wrap a batched DiscretePID and keep its integral state after every sample."""

    def __init__(self, pid):
        self.pid, self.integrals = pid, []

    def reset(self):
        self.pid.reset()
        self.integrals = []

    def __call__(self, r, y):
        return self.pid(r, y)

    def track(self, u_applied):
        self.pid.track(u_applied)
        self.integrals.append(np.array(self.pid.integral, dtype=float, copy=True))


def _stack(ds, name):
    rows = [validate_disturbance(d, name) for d in ds]
    if len({r.size for r in rows}) != 1:
        raise ValueError(f"{name} must hold records of one length, got "
                         f"{sorted({r.size for r in rows})}")
    return np.vstack(rows)


def _run(D, *, plant, params, anti_windup, dt, u_limits, setpoint, layer=None, every=1,
         Tt=None, offset=None, noise_std=0.0, noise_seeds=None, delay=0.0):
    """Run one loop kind on the batch D (B, n); returns (BatchResult, integrals, record).

    `offset` (shape (B,)) shifts the setpoint the PID sees by a constant, from rest.
    `noise_std` adds seeded white measurement noise (seeds `noise_seeds`, one per record;
    default ``[0, i]`` for record i), `delay` an input dead time (s, whole samples).
    """
    # one BLAS thread: the batch's products are small, and on a shared 2-core machine
    # OpenBLAS worker threads only spin on them (a 5 s run measured at 23 s)
    with threadpool_limits(1):
        return _run_batch(D, plant=plant, params=params, anti_windup=anti_windup, dt=dt,
                          u_limits=u_limits, setpoint=setpoint, layer=layer, every=every,
                          Tt=Tt, offset=offset, noise_std=noise_std, noise_seeds=noise_seeds,
                          delay=delay)


def _run_batch(D, *, plant, params, anti_windup, dt, u_limits, setpoint, layer, every, Tt,
               offset, noise_std=0.0, noise_seeds=None, delay=0.0):
    B, n = D.shape
    if offset is None:
        u_rest = setpoint / plant.gain
        x0 = np.tile(plant.steady_state(u_rest), (B, 1))
        reference = setpoint
    else:
        shifted = setpoint + np.asarray(offset, dtype=float)
        u_rest = shifted / plant.gain
        x0 = np.outer(u_rest, plant.steady_state(1.0))
        reference = np.repeat(shifted[:, None], n, axis=1)
    per_member = Tt is not None and np.ndim(Tt) > 0
    pid = _TrackedPID(params, dt=dt, anti_windup=anti_windup, Tt=None if per_member else Tt,
                      u0=u_rest - D[:, 0])
    if per_member:               # one tracking time per member: the update h / Tt (u - v)
        pid.Tt = np.asarray(Tt, dtype=float)      # broadcasts over the batch (sweeps)
    pid = _Recorder(pid)
    ctrl = pid if layer is None else SupervisoryLayer(pid, layer, every=every, window=2 * every)
    seeds = None
    if noise_std > 0:
        seeds = [[0, i] for i in range(B)] if noise_seeds is None else list(noise_seeds)
    res = simulate_batch(LinearPlant(plant.state_space), ctrl, (n - 1) * dt, dt=dt, x0=x0,
                         reference=reference, disturbance=D, u_limits=u_limits,
                         noise_std=noise_std, seed=seeds, delay=delay,
                         u_initial=float(np.mean(u_rest - D[:, 0])) if delay else 0.0)
    record = None if layer is None else ctrl.record()
    return res, np.array(pid.integrals).T, record


def fit_layer_models(training, *, plant=PLANT, model_gain=None, every=10, max_order=20,
                     criterion="bic", order=None, estimate="observer", dt=DT,
                     u_limits=U_LIMITS, setpoint=SETPOINT, true_plant=None, noise_std=0.0,
                     noise_seeds=None, delay=0.0):
    """Fit the layer's AR model on training records (one model per record).

    The anti-windup loop (its PID tuned for `plant`) runs on each training record with
    `true_plant` in the loop (default `plant`; the retraining of a gain-mismatch study),
    under the same measurement noise and dead time as the runs; its log gives the
    disturbance estimate (Kalman filter on the model gain, fed the measured output) or,
    for ``estimate="measured"``, the record itself is used. The estimate is averaged over
    the layer's periods, its mean is removed, the order is chosen by the criterion (or
    fixed by `order`) and the roots are kept inside the unit circle
    (:meth:`ARModel.stabilised`).

    Returns
    -------
    list of ARModel
    """
    with threadpool_limits(1):                  # thousands of small least-squares fits
        return _fit_layer_models(training, plant=plant, model_gain=model_gain, every=every,
                                 max_order=max_order, criterion=criterion, order=order,
                                 estimate=estimate, dt=dt, u_limits=u_limits,
                                 setpoint=setpoint, true_plant=true_plant,
                                 noise_std=noise_std, noise_seeds=noise_seeds, delay=delay)


def _plant_key(plant):
    return (plant.gain, plant.T1, plant.T2)


def _fit_layer_models(training, *, plant, model_gain, every, max_order, criterion, order,
                      estimate, dt, u_limits, setpoint, true_plant=None, noise_std=0.0,
                      noise_seeds=None, delay=0.0):
    D = _stack(np.atleast_2d(training), "training")
    model = plant if model_gain is None else plant.with_gain(model_gain)
    true_plant = plant if true_plant is None else true_plant
    if estimate == "measured":
        dh = D
    else:
        seeds = None if noise_seeds is None else tuple(map(tuple, np.atleast_2d(noise_seeds)))
        y, u = _training_log(D.tobytes(), D.shape, _plant_key(plant), dt, tuple(u_limits),
                             float(setpoint), _plant_key(true_plant), float(noise_std), seeds,
                             float(delay))
        dh = np.atleast_2d(estimate_disturbance(y, u, model, dt=dt))
    slow = block_means(dh, every)
    models = []
    for row in slow:
        if order is None:
            models.append(_selected(np.ascontiguousarray(row, dtype=float).tobytes(),
                                    max_order, criterion))
        else:
            mean = float(np.mean(row))
            a = fit_ar(row - mean, order)
            models.append(ARModel(coefficients=a, order=order, criterion="fixed",
                                  scores=np.full(order, np.nan), sigma2=np.nan,
                                  mean=mean).stabilised())
    return models


@functools.lru_cache(maxsize=4096)
def _selected(data, max_order, criterion):
    """The stabilised order-selected AR model of one record's layer samples (bytes `data`).

    Cached by value: the studies fit the same training records again (another loop kind,
    scenario or candidate on the same draws), a fifth of the page's fits.
    """
    return select_order(np.frombuffer(data), max_order=max_order, criterion=criterion,
                        demean=True).stabilised()


@functools.lru_cache(maxsize=32)
def _training_log(data, shape, plant_key, dt, u_limits, setpoint, true_key=None, noise_std=0.0,
                  noise_seeds=None, delay=0.0):
    """The anti-windup loop on training records: (y measured, u), each (B, n); cached.

    The PID is tuned for the plant `plant_key`, the loop runs on `true_key` (default the
    same). The log does not depend on the layer's model gain, order or period, so the
    studies that vary those reuse it (the arrays are returned read-only).
    """
    D = np.frombuffer(data).reshape(shape)
    plant = WindupPlant(*plant_key)
    true_plant = plant if true_key is None else WindupPlant(*true_key)
    res, _, _ = _run(D, plant=true_plant, params=simc_pid(plant), anti_windup="clamping",
                     dt=dt, u_limits=u_limits, setpoint=setpoint, noise_std=noise_std,
                     noise_seeds=None if noise_seeds is None else [list(s) for s in noise_seeds],
                     delay=delay)
    y, u = res.y_measured.copy(), res.u.copy()
    y.flags.writeable = u.flags.writeable = False
    return y, u


def compare_family(disturbances, *, training=None, ar=None, plant=PLANT, true_plant=None,
                   model_gain=None, every=10, horizon=40, max_order=20, criterion="bic",
                   order=None, estimate="observer", reading="duration", lead=None,
                   anti_windup="clamping", Tt=None, bias_gain=BIAS_GAIN, t_start=WARMUP,
                   dt=DT, u_limits=U_LIMITS, setpoint=SETPOINT, loops=ALL_LOOPS, scale=1.0,
                   precharge_lead=PRECHARGE_LEAD, noise_std=0.0, noise_seeds=None, delay=0.0):
    """Run the loops on several disturbance records at once (one batch per loop).

    Parameters are those of :func:`compare`; `disturbances` is a sequence of 1-D arrays
    of one length, `training` a sequence of the same number of records (or None), and
    `ar` one ARModel for every member or a sequence of one per record (overrides
    `training`). `loops` runs a subset of :data:`ALL_LOOPS` only (the studies reuse the
    loops a scenario does not change). `bias_gain`, `scale`, `lead` and `precharge_lead`
    may be arrays of one value per record (sweeps and tuning run as one batch).

    Returns
    -------
    list of dict
        One mapping loop name -> :class:`LoopRun` per record (the keys in `loops`), all
        scored from `t_start`.
    """
    D = _stack(disturbances, "d")
    u_limits = validate_limits(u_limits)
    every = v.integer(every, "every", minimum=1, what="sampling ratio of the layer, > 0")
    horizon = v.integer(horizon, "horizon", minimum=1, what="prediction horizon, layer samples")
    v.choice(estimate, "estimate", ESTIMATES)
    v.choice(reading, "reading", READINGS)
    loops = tuple(v.choice(name, "loops", ALL_LOOPS) for name in loops)
    t_start = v.nonnegative(t_start, "t_start", what="start of the scoring window, s")
    if t_start > (D.shape[1] - 1) * dt:
        raise ValueError(f"t_start must lie inside the record (0 .. {(D.shape[1] - 1) * dt:g} "
                         f"s), got {t_start!r}")
    true_plant = plant if true_plant is None else true_plant
    model = plant if model_gain is None else plant.with_gain(model_gain)
    params = simc_pid(plant)
    sim = {"noise_std": v.nonnegative(noise_std, "noise_std", what="measurement noise std"),
           "noise_seeds": noise_seeds, "delay": v.nonnegative(delay, "delay", what="dead time, s")}
    if not {"two_stage", "slow_bias_predicted"} & set(loops):
        models = []
    elif ar is not None:
        models = [ar] * D.shape[0] if isinstance(ar, ARModel) else list(ar)
        if not all(isinstance(m, ARModel) for m in models):
            raise TypeError(f"ar must be an ARModel (select_order) or a sequence of them, "
                            f"got {type(ar).__name__}")
        if len(models) != D.shape[0]:
            raise ValueError(f"ar must hold one ARModel per disturbance ({D.shape[0]}), "
                             f"got {len(models)}")
    else:
        T = D if training is None else _stack(training, "training")
        if T.shape[0] != D.shape[0]:
            raise ValueError(f"training must hold one record per disturbance "
                             f"({D.shape[0]}), got {T.shape[0]}")
        noise_seeds_train = None
        if noise_std > 0:        # the training record's noise: another stream than the run's
            noise_seeds_train = [[1, i] for i in range(T.shape[0])] if noise_seeds is None \
                else [list(np.atleast_1d(s)) + [1] for s in noise_seeds]
        models = fit_layer_models(T, plant=plant, model_gain=model.gain, every=every,
                                  max_order=max_order, criterion=criterion, order=order,
                                  estimate=estimate, dt=dt, u_limits=u_limits,
                                  setpoint=setpoint, true_plant=true_plant,
                                  noise_std=noise_std, noise_seeds=noise_seeds_train,
                                  delay=delay)
    warm = max(1, math.ceil(t_start / (every * dt) - 1e-9))      # layer samples in t_start
    reach = reachable_shift(model, u_limits, setpoint)
    layers = {}
    if models:
        def predictive(**kw):
            return _layer(models, model, D, dt, every, horizon, u_limits, setpoint, estimate,
                          warm, **kw)
        if "two_stage" in loops:
            layers["two_stage"] = predictive(reading=reading, lead=lead, scale=scale)
        if "slow_bias_predicted" in loops:        # the pre-charge: t_r <= t_z, K_p du
            layers["slow_bias_predicted"] = PrechargedBiasLayer(
                SlowBiasLayer(bias_gain, every=every, reach=reach),
                predictive(reading="horizon", lead=precharge_lead), reach=reach)
    if "perfect_prediction" in loops:              # the same rule, fed the true future
        layers["perfect_prediction"] = _layer(models or [_NO_AR] * D.shape[0], model, D, dt,
                                              every, horizon, u_limits, setpoint, "measured",
                                              warm, reading=reading, lead=lead, scale=scale,
                                              predictor="future")
    if "slow_bias" in loops:
        layers["slow_bias"] = SlowBiasLayer(bias_gain, every=every, reach=reach)
    runs = {}
    for name in loops:
        aw = "none" if name == "pid" else anti_windup
        runs[name] = _run(D, plant=true_plant, params=params, anti_windup=aw, dt=dt,
                          u_limits=u_limits, setpoint=setpoint, layer=layers.get(name),
                          every=every, Tt=Tt, **sim)
    traces = {name: lay.trace() for name, lay in layers.items() if hasattr(lay, "trace")}
    out = []
    for i in range(D.shape[0]):
        member = {}
        for name in loops:
            res, integrals, record = runs[name]
            trace = traces.get(name)
            ar_model = models[i] if name in ("two_stage", "slow_bias_predicted") else None
            member[name] = _loop_run(name, res, i, integrals[i], u_limits, dt, true_plant.gain,
                                     None if record is None else record.correction_fast[i],
                                     None if trace is None else _member_trace(trace, i),
                                     ar_model, t_start=t_start, K=params.K)
        out.append(member)
    return out


#: A placeholder model for the oracle layer when no AR model is fitted (it predicts nothing).
_NO_AR = ARModel(coefficients=np.zeros(1), order=1, criterion="fixed",
                 scores=np.full(1, np.nan), sigma2=np.nan, mean=0.0)


def reachable_shift(model, u_limits, setpoint):
    """Setpoint shifts the actuator can hold at rest: K_p [u_min, u_max] - y^zad."""
    low, high = validate_limits(u_limits)
    return model.gain * low - setpoint, model.gain * high - setpoint


def _layer(models, model, D, dt, every, horizon, u_limits, setpoint, estimate, warm, *,
           reading, lead, scale=1.0, predictor="ar"):
    """One PredictiveLayer for the batch (coefficients zero-padded to a common order).

    `warm` is the warm-up in layer samples (t_start / period, whatever the order).
    """
    p = max(m.order for m in models)
    coefficients = np.vstack([np.pad(m.coefficients, (0, p - m.order)) for m in models])
    measured = estimate == "measured" or predictor == "future"
    return PredictiveLayer(coefficients, mean=np.array([m.mean for m in models]), plant=model,
                            dt=dt, every=every, horizon=horizon, u_limits=u_limits,
                            setpoint=setpoint, reading=reading, lead=lead, estimate=estimate,
                            disturbance=D if measured else None,
                            warmup=max(warm, p), scale=scale, predictor=predictor)


def _member_trace(trace, i):
    return type(trace)(k=trace.k, u_predicted=trace.u_predicted[i], t_r=trace.t_r[i],
                       t_s=trace.t_s[i], delta_u=trace.delta_u[i], delta_r=trace.delta_r[i],
                       active=trace.active[i], d_slow=trace.d_slow[i], period=trace.period)


def _loop_run(name, res, i, integral, u_limits, dt, gain, correction, trace, ar, *, t_start,
              K, offset=None):
    r_pid = res.r[i] if correction is None else res.r[i] + correction
    r = res.r[i] if offset is None else res.r[i] - offset
    y, u = res.y[i], res.u[i]
    w = res.t >= t_start - 1e-9 * dt                                  # the scoring window
    e = (r - y)[w]
    at_limit = (u[w] <= u_limits[0]) | (u[w] >= u_limits[1])
    steps = np.abs(np.diff(r_pid))[w[1:]]
    return LoopRun(name=name, t=res.t, r=r, r_pid=r_pid, y=y, v=res.v[i], u=u, d=res.d[i],
                   integral=integral, u_limits=u_limits, dt=dt, mean_error=float(np.mean(e)),
                   mse=float(np.mean(e ** 2)), iae=float(np.sum(np.abs(e)) * dt),
                   saturated=float(np.mean(at_limit)), gain=gain, t_start=float(t_start),
                   peak=float(np.max(y[w])), kick=float(K * np.max(steps, initial=0.0)),
                   layer=trace, ar=ar)


def compare(d, **kwargs):
    """Run every loop of :data:`ALL_LOOPS` on `d`, all scored over one window.

    The PID, the PID with anti-windup, the two-stage controller (AR prediction and the
    rule of eqs. 7-8), the slow bias (no model), the same rule fed the true future
    (``"perfect_prediction"``: what a perfect predictor gives under the paper's rule) and
    the slow bias plus the AR layer's pre-charge (``"slow_bias_predicted"``: the
    prediction on top of the slow stage).

    Parameters
    ----------
    d : array_like, shape (n,)
        Input disturbance at the PID's sampling period (finite).
    training : array_like, shape (n_train,), optional
        Another record of the same disturbance process for the AR fit (default: `d`
        itself, an in-sample fit).
    ar : ARModel, optional
        Use this AR model instead of fitting one.
    bias_gain : float
        Gain g of the slow-bias layer per layer period (:data:`BIAS_GAIN`), also the bias
        of ``"slow_bias_predicted"``.
    scale : float
        Amplitude α of the two-stage correction α K_p Δu (1: the book's reading; 1 / K_p:
        the literal print of eq. 8); also used by ``"perfect_prediction"``.
    precharge_lead : float
        Look-ahead t_z (s) of the pre-charge of ``"slow_bias_predicted"``, eq. (8) read as
        t_r <= t_z (:data:`PRECHARGE_LEAD`).
    loops : sequence of str
        The loops to run (default :data:`ALL_LOOPS`).
    noise_std, noise_seeds, delay
        Seeded white measurement noise on y (std, one seed per record; the layer and the
        PID see the noisy output, the error is scored on the true one) and an input dead
        time (s, a whole number of PID samples), in the runs and the training log.
    t_start : float
        Start of the scoring window (s), the same for every loop (:data:`.model.WARMUP`);
        the AR layer's warm-up is t_start / (every dt) layer samples (at least the order).
    plant : WindupPlant
        The plant the PID is tuned for and the layer's model (default :data:`PLANT`).
    true_plant : WindupPlant, optional
        The plant simulated, if different from the model.
    model_gain : float, optional
        Static gain K_p of the layer's model (eqs. 7-8, the observer), if wrong.
    every : int
        Sampling ratio of the layer (10, as in the paper); must be positive.
    horizon : int
        Prediction horizon in layer samples (40, i.e. 80 s).
    max_order, criterion, order
        AR order choice: BIC over 1 .. max_order by default, or a fixed `order`.
    estimate : {"observer", "measured"}
        Disturbance estimated from the applied control and the output, or measured.
    reading, lead
        Reading of eq. (8) (:func:`twostage.windup.method.setpoint_correction`).
    anti_windup : {"clamping", "back-calculation"}
        Anti-windup of the loops with one (the paper's "if ... else" is clamping).
    Tt : float, optional
        Tracking time of back-calculation (s; default sqrt(Ti Td)).
    dt, u_limits, setpoint
        PID period (s), actuator limits (lower < upper) and y^zad.

    Returns
    -------
    dict
        Loop name -> :class:`LoopRun` (the keys of :data:`ALL_LOOPS`, or `loops`), every
        run scored from the same ``t_start``.

    Raises
    ------
    ValueError
        For a disturbance with NaN or infinity, limits with lower >= upper, or a
        non-positive sampling ratio `every` (each named in the message).

    Examples
    --------
    >>> from twostage.windup import disturbance_family
    >>> runs = compare(disturbance_family(t_final=200.0)[0])
    >>> list(runs)
    ['pid', 'anti_windup', 'two_stage', 'slow_bias', 'perfect_prediction', 'slow_bias_predicted']
    >>> bool(runs["two_stage"].u.max() <= 1.0)
    True
    >>> sorted({run.t_start for run in runs.values()})
    [80.0]
    """
    training = kwargs.pop("training", None)
    d = validate_disturbance(d, "d")
    tr = None if training is None else [validate_disturbance(training, "training")]
    return compare_family([d], training=tr, **kwargs)[0]


def results_table(runs, labels=None):
    """Mean error, MSE and IAE of every loop for every record (long-form DataFrame).

    Parameters
    ----------
    runs : list of dict
        The output of :func:`compare_family` (or a list of :func:`compare` outputs).
    labels : sequence of str, optional
        Record names (default the family's labels).
    """
    labels = [s.label for s in FAMILY] if labels is None else list(labels)
    rows = []
    for label, member in zip(labels, runs, strict=True):
        for name in LOOPS:
            run = member[name]
            rows.append({"disturbance": label, "controller": LABELS[name],
                         "mean error": run.mean_error, "MSE": run.mse, "IAE (s)": run.iae,
                         "at limit (%)": 100 * run.saturated})
    return pd.DataFrame(rows)


def paper_claims(runs):
    """The paper's two claims about Fig. 8, checked member by member.

    Returns a DataFrame: claim, what the paper says, on how many members it holds here.
    """
    n = len(runs)
    lower = sum(abs(m["two_stage"].mean_error) < abs(m["anti_windup"].mean_error) for m in runs)
    higher = sum(m["two_stage"].mse > m["anti_windup"].mse for m in runs)
    windup = sum(m["anti_windup"].iae < m["pid"].iae for m in runs)
    return pd.DataFrame([
        {"claim": "anti-windup removes the windup error (IAE lower than plain PID)",
         "paper": "yes (Fig. 7)", "this book": f"{windup} of {n} disturbances"},
        {"claim": "two-stage: |mean error| lower than PID + anti-windup",
         "paper": "yes (Fig. 8)", "this book": f"{lower} of {n} disturbances"},
        {"claim": "two-stage: MSE higher than PID + anti-windup",
         "paper": "yes (Fig. 8)", "this book": f"{higher} of {n} disturbances"},
    ]).set_index("claim")


def robustness_runs(*, n_draws=1, noise_std=0.05, gain_error=0.2, source=0,
                    estimate="observer", t_final=T_FINAL):
    """The runs behind the robustness scenarios, one batch of all records per scenario.

    The records are the `n_draws` draws of each member (:func:`.model.disturbance_ensemble`,
    draw-major: record 6 j + i is draw j of member i; draw 0 is the family). Scenarios
    (the plant and the PID stay the nominal ones throughout):

    * the AR model fitted on member `source` only (per draw, on that draw's training
      record) and used on all six members of the draw;
    * a seeded white component of std `noise_std` on every record (training and run);
      here the anti-windup loop is rerun too (its disturbance changed);
    * the disturbance measured instead of estimated (the other `estimate`), nominal K_p;
    * the layer's static gain K_p (eqs. 7-8, the observer) off by -`gain_error` and
      +`gain_error`, with the disturbance estimated and measured.

    The nominal loops are those of :func:`compare_family` on the same records (the
    chapter takes them from :func:`.ensemble.ensemble_study`).

    Parameters
    ----------
    n_draws : int
        Draws per member (1: the family only).
    noise_std, gain_error : float
        Std of the white component (u units) and relative error of the model gain.
    source : int
        Index of the member the shared AR model is fitted on.
    estimate : {"observer", "measured"}
        How the nominal layer knows the disturbance.
    t_final : float
        Length of every record (s).

    Returns
    -------
    dict
        Scenario label -> list (one per record) of :func:`compare` mappings holding
        "two_stage" (and "anti_windup" for the white component).
    """
    n_draws = v.integer(n_draws, "n_draws", minimum=1, what="draws per member")
    source = v.integer(source, "source", minimum=0, what="index of a family member")
    if source >= len(FAMILY):
        raise ValueError(f"source must index a family member (0 .. {len(FAMILY) - 1}), "
                         f"got {source}")
    gain_error = v.positive(gain_error, "gain_error", what="relative error of K_p, < 1")
    if gain_error >= 1:
        raise ValueError(f"gain_error must be < 1 (a positive model gain), got {gain_error}")
    v.choice(estimate, "estimate", ESTIMATES)
    n = len(FAMILY)

    def records(**kw):
        e = disturbance_ensemble(n_draws, t_final=t_final, **kw)
        return e.reshape(-1, e.shape[-1])
    family, training = records(), records(record="training")
    runs = {}
    ones = fit_layer_models(training[source::n], estimate=estimate)      # one per draw
    runs[f"AR fitted on {FAMILY[source].label} only"] = compare_family(
        family, ar=[m for m in ones for _ in range(n)], loops=("two_stage",), estimate=estimate)
    noisy, noisy_tr = records(noise_std=noise_std), records(record="training",
                                                             noise_std=noise_std)
    runs[f"white component, std {noise_std:g}"] = compare_family(
        noisy, training=noisy_tr, loops=("anti_windup", "two_stage"), estimate=estimate)
    other = "measured" if estimate == "observer" else "observer"
    runs[f"model K_p exact, {other} d"] = compare_family(
        family, training=training, loops=("two_stage",), estimate=other)
    for how in (estimate, other):
        for sign in (-1, 1):
            g = PLANT.gain * (1 + sign * gain_error)
            runs[f"model K_p {sign * 100 * gain_error:+.0f} %, {how} d"] = compare_family(
                family, training=training, model_gain=g, loops=("two_stage",), estimate=how)
    return runs


def anti_windup_table(clamping=None):
    """Side study: plain PID, clamping and back-calculation (default tracking time) compared.

    Averages of mean error, MSE and IAE over the family, with and without the layer.
    `clamping` (the nominal compare_family runs) is reused when given.
    """
    family, training = disturbance_family(), disturbance_family(record="training")
    if clamping is None:
        clamping = compare_family(family, training=training)
    rows = []
    for aw in ("clamping", "back-calculation"):
        runs = clamping if aw == "clamping" else compare_family(
            family, training=training, anti_windup=aw, loops=("anti_windup", "two_stage"))
        names = ("pid", "anti_windup", "two_stage") if aw == "clamping" else \
            ("anti_windup", "two_stage")
        for name in names:
            label = {"pid": "PID (no anti-windup)", "anti_windup": f"PID + {aw}",
                     "two_stage": f"two-stage on PID + {aw}"}[name]
            rows.append({"controller": label,
                         "mean error": float(np.mean([m[name].mean_error for m in runs])),
                         "MSE": float(np.mean([m[name].mse for m in runs])),
                         "IAE (s)": float(np.mean([m[name].iae for m in runs]))})
    return pd.DataFrame(rows).set_index("controller")
