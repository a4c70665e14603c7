"""Seed ensembles: the four loops, the rivals without prediction, and the synthesis numbers.

One random draw of the family decides nothing: every member (A, T) is drawn
:data:`N_DRAWS` times (other random phases, :func:`.model.disturbance_ensemble`), every
loop runs on all draws as one batch, and every loop is scored over the same window
t >= t_start. On top of the four loops of :func:`.studies.compare` the study runs the
rivals that need no model and the variants of the layer:

``"oracle"``    a constant setpoint offset per record, tuned in-sample (secant on the
                offset) so that the mean error over the window is zero: the bound on
                what any static shift can do, not a controller one could build;
``"Tt=x"``      back-calculation with tracking time T_t = x s (a one-stage knob between
                anti-windup and the plain PID);
``"bias=g"``    the slow-bias layer at gain g (the rule's gain is :data:`.studies.BIAS_GAIN`);
``"lead=x"``    the layer with eq. (8) read as t_r <= t_z, t_z = x s fixed; the printed
                t_r <= t_z - t_r at t_z = 2x is the same run (t_r <= t_z / 2).

:func:`synthesis` condenses the study into what a cross-chapter comparison needs.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import _validate as v
from .method import simc_pid
from .model import (
    DT,
    FAMILY,
    PLANT,
    SETPOINT,
    T_FINAL,
    U_LIMITS,
    WARMUP,
    disturbance_ensemble,
)
from .studies import BIAS_GAIN, LABELS, LOOPS, _loop_run, _run, compare_family

__all__ = ["N_DRAWS", "TT_SWEEP", "LEADS", "BIAS_SWEEP", "Scores", "EnsembleStudy",
           "ensemble_study", "oracle_offsets", "seed_table", "counts_table", "Synthesis",
           "synthesis", "DESIGNER_NEEDS"]

#: Draws per member of the family (random phases).
N_DRAWS = 20
#: Tracking times of the back-calculation sweep (s).
TT_SWEEP = (2.0, 5.0, 10.0, 20.0, 40.0, 80.0)
#: Fixed look-aheads t_z of the reading t_r <= t_z (s); the printed reading at 2 t_z.
LEADS = (2.0, 4.0, 6.0, 8.0, 12.0, 20.0, 40.0)
#: Gains of the slow-bias sweep (per 2 s period).
BIAS_SWEEP = (0.02, 0.05, 0.1, 0.2)

#: What the designer must know or have for each loop.
DESIGNER_NEEDS = {
    "pid": "PID settings only",
    "anti_windup": "PID settings and the actuator limits (the 'if ... else' condition)",
    "Tt": "as anti-windup, plus one tracking time T_t",
    "slow_bias": "the layer's period, one integral gain and the reachable setpoint range",
    "two_stage": "the static gain K_p (eq. 7, the observer, the correction), a plant model "
                 "for the observer, a training record for the AR fit, the order search, the "
                 "limits, a layer period over which the loop settles",
    "oracle": "the whole disturbance record in advance (a bound, not a controller)",
}


@dataclass(frozen=True, eq=False)
class Scores:
    """Window metrics of one loop setting on the ensemble, arrays of shape (n_draws, 6).

    Attributes
    ----------
    name, label : str
        Key in :attr:`EnsembleStudy.scores` and reader name.
    mean_error, mse, iae, saturated, peak, kick : ndarray
        :class:`.studies.LoopRun` metrics over the window (kick in u units).
    clipped : ndarray of bool or None
        Whether the layer's correction was clipped to the reachable range at least once
        (two-stage settings only).
    """

    name: str
    label: str
    mean_error: np.ndarray
    mse: np.ndarray
    iae: np.ndarray
    saturated: np.ndarray
    peak: np.ndarray
    kick: np.ndarray
    clipped: np.ndarray = None

    @property
    def abs_error(self):
        """|mean error| per record, shape (n_draws, 6)."""
        return np.abs(self.mean_error)

    def family(self, metric):
        """The family average of `metric` per draw, shape (n_draws,)."""
        return np.mean(getattr(self, metric), axis=-1)


@dataclass(frozen=True, eq=False)
class EnsembleStudy:
    """The loops and their variants on every draw of the family (see the module doc).

    Attributes
    ----------
    n_draws : int
        Draws per member.
    t_start : float
        Start of the scoring window (s), the same for every entry.
    scores : dict of str -> Scores
        Keys "pid", "anti_windup", "two_stage", "slow_bias", "oracle", "Tt=x",
        "bias=g", "lead=x" (see the module doc).
    sweeps : dict of str -> tuple
        The values of the "Tt", "bias" and "lead" sweeps.
    orders : ndarray of int, shape (n_draws, 6)
        The AR orders BIC chose.
    offsets : ndarray, shape (n_draws, 6)
        The oracle's constant setpoint offsets.
    family : list of dict
        Draw 0 (the chapter's family): the :func:`.studies.compare` mapping of each member.
    labels : tuple of str
        The members' names.
    """

    n_draws: int
    t_start: float
    scores: dict
    sweeps: dict
    orders: np.ndarray
    offsets: np.ndarray
    family: list
    labels: tuple = field(default_factory=lambda: tuple(s.label for s in FAMILY))


def _scores(name, label, runs, shape):
    def arr(f):
        return np.array([f(r) for r in runs], dtype=float).reshape(shape)
    clipped = None
    if runs[0].layer is not None:
        clipped = np.array([bool(np.any(r.layer.active & (
            np.abs(r.layer.delta_r - r.gain * r.layer.delta_u) > 1e-12))) for r in runs]
        ).reshape(shape)
    return Scores(name=name, label=label, mean_error=arr(lambda r: r.mean_error),
                  mse=arr(lambda r: r.mse), iae=arr(lambda r: r.iae),
                  saturated=arr(lambda r: r.saturated), peak=arr(lambda r: r.peak),
                  kick=arr(lambda r: r.kick), clipped=clipped)


def oracle_offsets(disturbances, *, t_start=WARMUP, tol=2e-5, max_iter=12, plant=PLANT,
                   dt=DT, u_limits=U_LIMITS, setpoint=SETPOINT):
    """The constant setpoint offset per record that zeroes the window's mean error.

    The anti-windup PID runs with the setpoint y^zad + c (constant, from rest) and the
    error is measured against y^zad; c is found per record by the secant method on
    c -> mean error over t >= t_start, all records in one batch per iteration (the mean
    error falls monotonically with c: a higher setpoint raises y wherever the actuator is
    free). In-sample: it knows the whole record, so it bounds what a static shift can do.

    Returns
    -------
    offsets : ndarray, shape (B,)
    runs : list of LoopRun
        The anti-windup loop at those offsets (name "oracle").
    """
    D = np.atleast_2d(np.asarray(disturbances, dtype=float))
    tol = v.positive(tol, "tol", what="tolerance on the mean error")
    max_iter = v.integer(max_iter, "max_iter", minimum=1, what="secant iterations")
    params = simc_pid(plant)

    def mean_errors(c):
        res, integ, _ = _run(D, plant=plant, params=params, anti_windup="clamping", dt=dt,
                             u_limits=u_limits, setpoint=setpoint, offset=c)
        runs = [_loop_run("oracle", res, i, integ[i], u_limits, dt, plant.gain, None, None,
                          None, t_start=t_start, K=params.K, offset=c[i])
                for i in range(D.shape[0])]
        return np.array([r.mean_error for r in runs]), runs

    c0 = np.zeros(D.shape[0])
    e0, runs = mean_errors(c0)
    free = np.array([1.0 - r.saturated for r in runs])
    c1 = e0 / free                  # first step: y follows the shift where u is not at a limit
    for _ in range(max_iter):
        e1, runs = mean_errors(c1)
        if np.max(np.abs(e1)) < tol:
            break
        step = c1 - c0
        slope = np.where(step != 0, (e1 - e0) / np.where(step != 0, step, 1.0), -free)
        slope = np.where(slope < -1e-3, slope, -free)        # a falling curve; guard flat steps
        c2 = c1 - e1 / slope
        # safeguard: where c0 and c1 bracket the root, stay inside the bracket (regula falsi
        # can overshoot on a kinked curve); a converged record keeps its offset
        lo, hi = np.minimum(c0, c1), np.maximum(c0, c1)
        bracket = np.sign(e0) != np.sign(e1)
        c2 = np.where(bracket & ((c2 <= lo) | (c2 >= hi)), 0.5 * (lo + hi), c2)
        c2 = np.where(np.abs(e1) < tol, c1, c2)
        keep = np.abs(e1) <= np.abs(e0)            # the better of the two ends anchors the next
        c0, e0 = np.where(keep | bracket, c1, c0), np.where(keep | bracket, e1, e0)
        c1 = c2
    else:
        warnings.warn(f"oracle_offsets: |mean error| {np.max(np.abs(e1)):.2e} > tol = {tol:g} "
                      f"after {max_iter} secant steps", stacklevel=2)
    return c1, runs


def _flat(runs, key):
    return [m[key] for m in runs]


def ensemble_study(n_draws=N_DRAWS, *, tt_sweep=TT_SWEEP, leads=LEADS, bias_sweep=BIAS_SWEEP,
                   t_start=WARMUP, t_final=T_FINAL):
    """Run every loop and variant on `n_draws` draws of each family member.

    Parameters
    ----------
    n_draws : int
        Draws per member (>= 1; 20 in the chapter).
    tt_sweep, leads, bias_sweep : sequence of float
        The back-calculation tracking times (s), the look-aheads t_z of the reading
        t_r <= t_z (s) and the slow-bias gains swept.
    t_start : float
        Start of the common scoring window (s).
    t_final : float
        Length of every record (s; 600 in the chapter).

    Returns
    -------
    EnsembleStudy

    Examples
    --------
    >>> study = ensemble_study(1, tt_sweep=(40.0,), leads=(12.0,), bias_sweep=(0.05,),
    ...                        t_final=160.0)
    >>> study.scores["two_stage"].mse.shape, sorted(study.scores)[:3]
    ((1, 6), ['Tt=40', 'anti_windup', 'bias=0.05'])
    """
    n_draws = v.integer(n_draws, "n_draws", minimum=1, what="draws per member")
    D = disturbance_ensemble(n_draws, t_final=t_final)
    T = disturbance_ensemble(n_draws, record="training", t_final=t_final)
    shape = D.shape[:2]
    D, T = D.reshape(-1, D.shape[-1]), T.reshape(-1, T.shape[-1])
    B = D.shape[0]
    runs = compare_family(D, training=T, t_start=t_start, loops=("anti_windup", "two_stage"))
    # the plain PID is back-calculation with T_t = inf (the tracking term is then exactly
    # 0), and the slow bias is its sweep at the rule's gain: one batch each
    tts = (np.inf,) + tuple(tt_sweep)
    r = _flat(compare_family(np.tile(D, (len(tts), 1)), loops=("anti_windup",),
                             anti_windup="back-calculation", Tt=np.repeat(tts, B),
                             t_start=t_start), "anti_windup")
    gains = tuple(bias_sweep) + (() if BIAS_GAIN in bias_sweep else (BIAS_GAIN,))
    rb = _flat(compare_family(np.tile(D, (len(gains), 1)), loops=("slow_bias",),
                              bias_gain=np.repeat(gains, B), t_start=t_start), "slow_bias")
    rule = gains.index(BIAS_GAIN)
    for i, member in enumerate(runs):
        member["pid"] = dataclasses.replace(r[i], name="pid")
        member["slow_bias"] = rb[rule * B + i]
    scores = {name: _scores(name, LABELS[name], _flat(runs, name), shape) for name in LOOPS}
    for i, tt in enumerate(tt_sweep, start=1):
        scores[f"Tt={tt:g}"] = _scores(f"Tt={tt:g}", f"back-calculation, T_t = {tt:g} s",
                                       r[i * B:(i + 1) * B], shape)
    for i, gain in enumerate(bias_sweep):
        scores[f"bias={gain:g}"] = _scores(f"bias={gain:g}", f"slow bias, g = {gain:g}",
                                           rb[i * B:(i + 1) * B], shape)
    models = [m["two_stage"].ar for m in runs]
    orders = np.array([m.order for m in models]).reshape(shape)
    offsets, oracle = oracle_offsets(D, t_start=t_start)
    scores["oracle"] = _scores("oracle", "oracle offset (in-sample)", oracle, shape)
    if leads:
        lead = np.repeat(np.asarray(leads, dtype=float), B)
        r = _flat(compare_family(np.tile(D, (len(leads), 1)), ar=models * len(leads),
                                 reading="horizon", lead=lead, loops=("two_stage",),
                                 t_start=t_start), "two_stage")
        for i, tz in enumerate(leads):
            scores[f"lead={tz:g}"] = _scores(f"lead={tz:g}", f"eq. (8) with t_r <= {tz:g} s",
                                             r[i * B:(i + 1) * B], shape)
    return EnsembleStudy(n_draws=n_draws, t_start=float(t_start), scores=scores,
                         sweeps={"Tt": tuple(tt_sweep), "bias": tuple(bias_sweep),
                                 "lead": tuple(leads)},
                         orders=orders, offsets=offsets.reshape(shape),
                         family=runs[:shape[1]])


def _rounded(x, digits):
    """`x` rounded to `digits` decimals, with -0 printed as 0 (a sign below the last digit
    is round-off, e.g. the oracle's zero mean error)."""
    return round(float(x), digits) + 0.0


def _pm(x, digits=4):
    x = np.asarray(x, dtype=float)
    sd = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
    return f"{_rounded(np.mean(x), digits):+.{digits}f} ± {_rounded(sd, digits):.{digits}f}"


def _pm_abs(x, digits=4):
    x = np.asarray(x, dtype=float)
    sd = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
    return f"{_rounded(np.mean(x), digits):.{digits}f} ± {_rounded(sd, digits):.{digits}f}"


def seed_table(study, names=("pid", "anti_windup", "two_stage", "slow_bias", "oracle"), *,
               metric="mean_error", digits=4):
    """Per member, mean ± standard deviation over the draws of one metric, per loop.

    Parameters
    ----------
    study : EnsembleStudy
    names : sequence of str
        Keys of ``study.scores`` (columns, by their labels).
    metric : {"mean_error", "abs_error", "mse", "saturated", "peak", "kick"}
        The metric ("saturated" in %).
    digits : int
        Decimals printed.

    Returns
    -------
    DataFrame
        Index "disturbance" (the members and a last row "family", the family average
        per draw), one column per loop, cells "mean ± sd" over the draws.
    """
    metric = v.choice(metric, "metric", ("mean_error", "abs_error", "mse", "saturated",
                                         "peak", "kick"))
    fmt = _pm if metric == "mean_error" else _pm_abs
    rows = {}
    for j, label in enumerate(list(study.labels) + ["family"]):
        row = {}
        for name in names:
            x = getattr(study.scores[name], metric) * (100.0 if metric == "saturated" else 1.0)
            row[study.scores[name].label] = fmt(x[:, j] if j < len(study.labels)
                                                else x.mean(axis=1), digits)
        rows[label] = row
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "disturbance"
    return out


def counts_table(study, pairs=(("two_stage", "anti_windup"), ("two_stage", "slow_bias"),
                               ("slow_bias", "anti_windup"))):
    """How often one loop beats another: per member over the draws, and per seed ensemble.

    For each pair (a, b): on how many of the n_draws draws of each member a has the
    smaller |mean error| and the smaller MSE than b, and, per seed ensemble (one draw of
    all six members), the number of members k of 6 where a has the smaller |mean error|,
    summarised over the draws as median (min - max).

    Returns
    -------
    DataFrame
        Index "disturbance" (members, then "per ensemble: k of 6"); two columns per pair.
    """
    n = study.n_draws
    cols = {}
    for a, b in pairs:
        sa, sb = study.scores[a], study.scores[b]
        name = f"{_short(a)} < {_short(b)}"
        lower_abs = sa.abs_error < sb.abs_error                 # (n_draws, 6)
        lower_mse = sa.mse < sb.mse
        k_abs, k_mse = lower_abs.sum(axis=1), lower_mse.sum(axis=1)
        cols[f"|ē|: {name}"] = [f"{int(c)} of {n}" for c in lower_abs.sum(axis=0)] + [
            f"{int(np.median(k_abs)):d} ({int(k_abs.min())}-{int(k_abs.max())}) of 6"]
        cols[f"MSE: {name}"] = [f"{int(c)} of {n}" for c in lower_mse.sum(axis=0)] + [
            f"{int(np.median(k_mse)):d} ({int(k_mse.min())}-{int(k_mse.max())}) of 6"]
    out = pd.DataFrame(cols, index=list(study.labels) + ["per ensemble, median (range)"])
    out.index.name = "disturbance"
    return out


def _short(name):
    return {"two_stage": "two-stage", "anti_windup": "anti-windup", "slow_bias": "slow bias",
            "pid": "PID", "oracle": "oracle"}.get(name, name)


@dataclass(frozen=True, eq=False)
class Synthesis:
    """The two-stage controller against its rivals, condensed (see :func:`synthesis`).

    Attributes
    ----------
    rival : str
        Key of the strongest rival without a model in ``study.scores``.
    gain_abs_error, gain_mse : (float, float)
        Rival minus two-stage of the family-mean |mean error| and MSE: mean and standard
        deviation over the draws (positive: the two-stage controller is better).
    table : DataFrame
        One row per loop (two-stage, the rivals, the oracle bound): family-mean |mean
        error|, MSE, share of time at the limit (%), output peak, largest P-kick (u),
        each mean and standard deviation over the draws, and what the designer needs.
    costs : dict
        Two-stage and rival: time at the limit (%), output peak, P-kick (family means),
        and the members whose correction was clipped (of 6 x n_draws).
    designer_needs : dict
        :data:`DESIGNER_NEEDS`.
    n_draws : int
        Draws per member.
    """

    rival: str
    gain_abs_error: tuple
    gain_mse: tuple
    table: pd.DataFrame
    costs: dict
    designer_needs: dict
    n_draws: int


def _rivals(study):
    return ["pid", "anti_windup", "slow_bias"] + [f"Tt={t:g}" for t in study.sweeps["Tt"]]


def synthesis(study=None):
    """The two-stage controller against its strongest rival without a model (for chapter 5).

    Parameters
    ----------
    study : EnsembleStudy, optional
        The chapter's study (default: :func:`ensemble_study` with its defaults, 20 draws).

    Returns
    -------
    Synthesis
        The strongest rival is chosen by a rule stated here: among the loops without a
        model (plain PID, anti-windup, back-calculation at each swept T_t, slow bias at
        :data:`.studies.BIAS_GAIN`), those whose family-mean |mean error| is no larger
        than the two-stage controller's, the one with the lowest family-mean MSE; if
        none qualifies, the one with the lowest family-mean |mean error|. The gains are
        rival minus two-stage (positive: the two-stage controller is better), mean and
        standard deviation over the draws of the family averages.

    Examples
    --------
    >>> s = synthesis(ensemble_study(1, tt_sweep=(40.0,), leads=(), bias_sweep=(),
    ...                              t_final=160.0))
    >>> s.rival in ("pid", "anti_windup", "slow_bias", "Tt=40"), s.table.index[0]
    (True, 'two-stage (AR)')
    """
    study = ensemble_study() if study is None else study
    sc = study.scores
    two = sc["two_stage"]
    target = float(np.mean(two.family("abs_error")))
    rivals = _rivals(study)
    fam = {n: (float(np.mean(sc[n].family("abs_error"))), float(np.mean(sc[n].family("mse"))))
           for n in rivals}
    ok = [n for n in rivals if fam[n][0] <= target]
    rival = min(ok, key=lambda n: fam[n][1]) if ok else min(rivals, key=lambda n: fam[n][0])

    def gain(metric):
        diff = sc[rival].family(metric) - two.family(metric)
        return (float(np.mean(diff)), float(np.std(diff, ddof=1)) if diff.size > 1 else 0.0)

    rows = []
    for n in ["two_stage"] + rivals + ["oracle"]:
        s = sc[n]
        key = "Tt" if n.startswith("Tt=") else n
        rows.append({"loop": s.label,
                     "|mean error|": _pm_abs(s.family("abs_error")),
                     "MSE": _pm_abs(s.family("mse")),
                     "at limit (%)": _pm_abs(100 * s.family("saturated"), 1),
                     "output peak": _pm_abs(s.family("peak"), 2),
                     "P-kick (u)": _pm_abs(s.family("kick"), 2),
                     "designer needs": DESIGNER_NEEDS[key]})
    table = pd.DataFrame(rows).set_index("loop")
    costs = {"at limit (%)": (100 * float(np.mean(two.saturated)),
                              100 * float(np.mean(sc[rival].saturated))),
             "output peak": (float(np.mean(two.peak)), float(np.mean(sc[rival].peak))),
             "largest output peak": (float(np.max(two.peak)), float(np.max(sc[rival].peak))),
             "P-kick (u)": (float(np.mean(two.kick)), float(np.mean(sc[rival].kick))),
             "records with a clipped correction": (int(two.clipped.sum()), two.clipped.size)}
    return Synthesis(rival=rival, gain_abs_error=gain("abs_error"), gain_mse=gain("mse"),
                     table=table, costs=costs, designer_needs=dict(DESIGNER_NEEDS),
                     n_draws=study.n_draws)
