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
                   model and no prediction (:class:`.layer.SlowBiasLayer`).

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

from .. import _validate as v
from ..pid import DiscretePID
from ..simulate import LinearPlant, simulate_batch
from ..supervisor import SupervisoryLayer
from .layer import ESTIMATES, PredictiveLayer, SlowBiasLayer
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
    U_LIMITS,
    WARMUP,
    WindupPlant,
    disturbance_family,
    validate_disturbance,
    validate_limits,
)

__all__ = ["LoopRun", "LOOPS", "LABELS", "BIAS_GAIN", "compare", "compare_family",
           "fit_layer_models", "results_table", "paper_claims", "robustness_runs",
           "robustness_table",
           "anti_windup_table", "reachable_shift"]

#: The four loops compared, in table order.
LOOPS = ("pid", "anti_windup", "two_stage", "slow_bias")
#: Reader names of the loops.
LABELS = {"pid": "PID", "anti_windup": "PID + anti-windup", "two_stage": "two-stage (AR)",
          "slow_bias": "slow bias (no model)"}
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
         Tt=None, offset=None):
    """Run one loop kind on the batch D (B, n); returns (BatchResult, integrals, record).

    `offset` (shape (B,)) shifts the setpoint the PID sees by a constant, from rest.
    """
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
    pid = DiscretePID(params, dt=dt, anti_windup=anti_windup, Tt=None if per_member else Tt,
                      u0=u_rest - D[:, 0])
    if per_member:               # one tracking time per member: the update h / Tt (u - v)
        pid.Tt = np.asarray(Tt, dtype=float)      # broadcasts over the batch (sweeps)
    pid = _Recorder(pid)
    ctrl = pid if layer is None else SupervisoryLayer(pid, layer, every=every, window=2 * every)
    res = simulate_batch(LinearPlant(plant.state_space), ctrl, (n - 1) * dt, dt=dt, x0=x0,
                         reference=reference, disturbance=D, u_limits=u_limits)
    record = None if layer is None else ctrl.record()
    return res, np.array(pid.integrals).T, record


def fit_layer_models(training, *, plant=PLANT, model_gain=None, every=10, max_order=20,
                     criterion="bic", order=None, estimate="observer", dt=DT,
                     u_limits=U_LIMITS, setpoint=SETPOINT):
    """Fit the layer's AR model on training records (one model per record).

    The anti-windup loop runs on each training record; its log gives the disturbance
    estimate (Kalman filter with the model gain) or, for ``estimate="measured"``, the
    record itself is used. The estimate is averaged over the layer's periods, its mean is
    removed, the order is chosen by the criterion (or fixed by `order`) and the roots are
    kept inside the unit circle (:meth:`ARModel.stabilised`).

    Returns
    -------
    list of ARModel
    """
    D = _stack(np.atleast_2d(training), "training")
    model = plant if model_gain is None else plant.with_gain(model_gain)
    if estimate == "measured":
        dh = D
    else:
        y, u = _training_log(D.tobytes(), D.shape, (plant.gain, plant.T1, plant.T2), dt,
                             tuple(u_limits), float(setpoint))
        dh = np.atleast_2d(estimate_disturbance(y, u, model, dt=dt))
    slow = block_means(dh, every)
    models = []
    for row in slow:
        if order is None:
            models.append(select_order(row, max_order=max_order, criterion=criterion,
                                       demean=True).stabilised())
        else:
            mean = float(np.mean(row))
            a = fit_ar(row - mean, order)
            models.append(ARModel(coefficients=a, order=order, criterion="fixed",
                                  scores=np.full(order, np.nan), sigma2=np.nan,
                                  mean=mean).stabilised())
    return models


@functools.lru_cache(maxsize=16)
def _training_log(data, shape, plant_key, dt, u_limits, setpoint):
    """The anti-windup loop on training records: (y, u), each (B, n); cached by content.

    The log does not depend on the layer's model gain, order or period, so the studies
    that vary those reuse it (the arrays are returned read-only).
    """
    D = np.frombuffer(data).reshape(shape)
    plant = WindupPlant(*plant_key)
    res, _, _ = _run(D, plant=plant, params=simc_pid(plant), anti_windup="clamping", dt=dt,
                     u_limits=u_limits, setpoint=setpoint)
    y, u = res.y.copy(), res.u.copy()
    y.flags.writeable = u.flags.writeable = False
    return y, u


def compare_family(disturbances, *, training=None, ar=None, plant=PLANT, true_plant=None,
                   model_gain=None, every=10, horizon=40, max_order=20, criterion="bic",
                   order=None, estimate="observer", reading="duration", lead=None,
                   anti_windup="clamping", Tt=None, bias_gain=BIAS_GAIN, t_start=WARMUP,
                   dt=DT, u_limits=U_LIMITS, setpoint=SETPOINT, loops=LOOPS):
    """Run the four loops on several disturbance records at once (one batch per loop).

    Parameters are those of :func:`compare`; `disturbances` is a sequence of 1-D arrays
    of one length, `training` a sequence of the same number of records (or None), and
    `ar` one ARModel for every member or a sequence of one per record (overrides
    `training`). `loops` runs a subset of :data:`LOOPS` only (the studies reuse the loops
    a scenario does not change).

    Returns
    -------
    list of dict
        One ``{"pid", "anti_windup", "two_stage", "slow_bias"}`` mapping of
        :class:`LoopRun` per record (only the keys in `loops`), all scored from `t_start`.
    """
    D = _stack(disturbances, "d")
    u_limits = validate_limits(u_limits)
    every = v.integer(every, "every", minimum=1, what="sampling ratio of the layer, > 0")
    horizon = v.integer(horizon, "horizon", minimum=1, what="prediction horizon, layer samples")
    v.choice(estimate, "estimate", ESTIMATES)
    v.choice(reading, "reading", READINGS)
    loops = tuple(v.choice(name, "loops", LOOPS) for name in loops)
    t_start = v.nonnegative(t_start, "t_start", what="start of the scoring window, s")
    if t_start > (D.shape[1] - 1) * dt:
        raise ValueError(f"t_start must lie inside the record (0 .. {(D.shape[1] - 1) * dt:g} "
                         f"s), got {t_start!r}")
    true_plant = plant if true_plant is None else true_plant
    model = plant if model_gain is None else plant.with_gain(model_gain)
    params = simc_pid(plant)
    if "two_stage" not in loops:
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
        models = fit_layer_models(T, plant=plant, model_gain=model_gain, every=every,
                                  max_order=max_order, criterion=criterion, order=order,
                                  estimate=estimate, dt=dt, u_limits=u_limits,
                                  setpoint=setpoint)
    warm = max(1, math.ceil(t_start / (every * dt) - 1e-9))      # layer samples in t_start
    layer = None if not models else _layer(models, model, D, dt, every, horizon, u_limits,
                                           setpoint, reading, lead, estimate, warm)
    bias = None if "slow_bias" not in loops else SlowBiasLayer(
        bias_gain, every=every, reach=reachable_shift(model, u_limits, setpoint))
    runs = {}
    for name in loops:
        aw = "none" if name == "pid" else anti_windup
        lay = {"two_stage": layer, "slow_bias": bias}.get(name)
        runs[name] = _run(D, plant=true_plant, params=params, anti_windup=aw, dt=dt,
                          u_limits=u_limits, setpoint=setpoint, layer=lay, every=every, Tt=Tt)
    trace = None if layer is None else layer.trace()
    out = []
    for i in range(D.shape[0]):
        member = {}
        for name in loops:
            res, integrals, record = runs[name]
            two = name == "two_stage"
            member[name] = _loop_run(name, res, i, integrals[i], u_limits, dt, true_plant.gain,
                                     None if record is None else record.correction_fast[i],
                                     _member_trace(trace, i) if two else None,
                                     models[i] if two else None, t_start=t_start, K=params.K)
        out.append(member)
    return out


def reachable_shift(model, u_limits, setpoint):
    """Setpoint shifts the actuator can hold at rest: K_p [u_min, u_max] - y^zad."""
    low, high = validate_limits(u_limits)
    return model.gain * low - setpoint, model.gain * high - setpoint


def _layer(models, model, D, dt, every, horizon, u_limits, setpoint, reading, lead, estimate,
           warm):
    """One PredictiveLayer for the batch (coefficients zero-padded to a common order).

    `warm` is the warm-up in layer samples (t_start / period, whatever the order).
    """
    p = max(m.order for m in models)
    coefficients = np.vstack([np.pad(m.coefficients, (0, p - m.order)) for m in models])
    return PredictiveLayer(coefficients, mean=np.array([m.mean for m in models]), plant=model,
                            dt=dt, every=every, horizon=horizon, u_limits=u_limits,
                            setpoint=setpoint, reading=reading, lead=lead, estimate=estimate,
                            disturbance=D if estimate == "measured" else None,
                            warmup=max(warm, p))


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
    """Run the PID, the PID with anti-windup, the two-stage controller and the slow bias on `d`.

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
        Gain g of the slow-bias layer per layer period (:data:`BIAS_GAIN`).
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
        ``{"pid": LoopRun, "anti_windup": LoopRun, "two_stage": LoopRun,
        "slow_bias": LoopRun}``, every run scored from the same ``t_start``.

    Raises
    ------
    ValueError
        For a disturbance with NaN or infinity, limits with lower >= upper, or a
        non-positive sampling ratio `every` (each named in the message).

    Examples
    --------
    >>> from twostage.windup import disturbance_family
    >>> runs = compare(disturbance_family(t_final=200.0)[0])
    >>> sorted(runs), bool(runs["two_stage"].u.max() <= 1.0)
    (['anti_windup', 'pid', 'slow_bias', 'two_stage'], True)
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


def _summary(label, runs, reference=None):
    if reference is not None:                         # the anti-windup runs the scenario reuses
        runs = [{**ref, **m} for ref, m in zip(reference, runs, strict=True)]
    aw = np.array([m["anti_windup"].mean_error for m in runs])
    ts = np.array([m["two_stage"].mean_error for m in runs])
    return {"scenario": label,
            "mean error, anti-windup": float(np.mean(aw)),
            "mean error, two-stage": float(np.mean(ts)),
            "|mean error|, two-stage": float(np.mean(np.abs(ts))),
            "MSE, anti-windup": float(np.mean([m["anti_windup"].mse for m in runs])),
            "MSE, two-stage": float(np.mean([m["two_stage"].mse for m in runs])),
            "|mean error| lower": f"{int(np.sum(np.abs(ts) < np.abs(aw)))} of {len(runs)}"}


def robustness_runs(nominal=None, *, noise_std=0.05, gain_error=0.2, source=0,
                    estimate="observer"):
    """The runs behind :func:`robustness_table`, one family batch per scenario (draw 0).

    Scenarios: nominal; AR fitted on member `source` only and used on all; a seeded white
    component of std `noise_std` on every record (training and run); the layer's static
    gain K_p off by -`gain_error` and +`gain_error` (the plant is unchanged), with the
    disturbance estimated and measured. `nominal` (compare_family on the family with its
    training records and the same `estimate`) is reused when given.

    Returns
    -------
    dict
        Scenario label -> list of :func:`compare` mappings (the scenario's loops only;
        the others are those of "nominal").
    """
    family, training = disturbance_family(), disturbance_family(record="training")
    if nominal is None:
        nominal = compare_family(family, training=training, estimate=estimate)
    runs = {"nominal": nominal}
    one = fit_layer_models([training[source]], estimate=estimate)[0]
    runs[f"AR fitted on {FAMILY[source].label} only"] = compare_family(
        family, ar=one, loops=("two_stage",), estimate=estimate)
    noisy = disturbance_family(noise_std=noise_std)
    noisy_tr = disturbance_family(record="training", noise_std=noise_std)
    runs[f"white component, std {noise_std:g}"] = compare_family(
        noisy, training=noisy_tr, loops=("anti_windup", "two_stage"), estimate=estimate)
    for how in (estimate, "measured" if estimate == "observer" else "observer"):
        for sign in (-1, 1):
            g = PLANT.gain * (1 + sign * gain_error)
            runs[f"model K_p {sign * 100 * gain_error:+.0f} %, {how} d"] = compare_family(
                family, training=training, model_gain=g, loops=("two_stage",), estimate=how)
    return runs


def robustness_table(nominal=None, *, scenarios=None, **kwargs):
    """The family table's averages under the robustness tests (one draw, six records).

    `scenarios` is the output of :func:`robustness_runs` (computed from `nominal` and
    `kwargs` if not given). Averages over the family; the last column counts the members
    where the two-stage controller has the smaller |mean error|. ``attrs["noisy_orders"]``
    holds the AR orders BIC chose on the noisy records, ``attrs["members"]`` the
    two-stage mean error of every member per scenario (DataFrame).
    """
    scenarios = robustness_runs(nominal, **kwargs) if scenarios is None else scenarios
    nominal = scenarios["nominal"]
    rows = [_summary(label, runs, None if "anti_windup" in runs[0] else nominal)
            for label, runs in scenarios.items()]
    out = pd.DataFrame(rows).set_index("scenario")
    noisy = next(label for label in scenarios if label.startswith("white component"))
    out.attrs["noisy_orders"] = [m["two_stage"].ar.order for m in scenarios[noisy]]
    out.attrs["members"] = pd.DataFrame(
        {k: [m["two_stage"].mean_error for m in v] for k, v in scenarios.items()},
        index=[s.label for s in FAMILY])
    return out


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
