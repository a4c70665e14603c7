"""The servo chapter on equal terms: every design through the core comparison protocol.

One problem for every candidate (:func:`problem`):

* **Tasks** (:data:`TASKS`): rest-to-rest moves :class:`Move`. Tuning: X log-spaced over
  [0.1, 6] (7 moves) at h = 0.05 on the nominal plant. Held out: other moves (among them
  the goal moves 0.2, 0.5, 1, 2, 5), the sampling periods 0.02 and 0.01, the plant time
  constant 0.8 and 1.2 (model 1), and the actuator gain 0.8 and 1.2 (model 1).
* **Indices** per task and noise seed (:func:`evaluate`): ``settling`` t_s / T* without
  noise (T* of the plant that runs), ``overshoot`` (fraction of X, without noise),
  ``gap`` (t_s less the settling-time bound rounded up to the sample grid, in samples),
  ``noisy settling`` (t_s / T* under sensor noise of std 0.005 on position and velocity,
  one run per seed), ``activity`` (total variation of u over the last 5 time units of the
  noisy run) and ``offset`` (steady-state error / X without noise).
* **Constraints**, the same for every candidate: |u| <= 1 (the loop saturates), overshoot
  <= 2 % on every task (``max``), and the activity at rest <= 0.5 as the median over the
  tasks and the 20 noise seeds. The load constraint is imposed on **no** candidate; the
  load study (:func:`load_table`) reports every candidate's settling under a constant
  load, and the flips table imposes it on all.
* **Objective**: the worst ``settling`` over the tasks (``max``), the chapter's score.

Candidates (:func:`candidates`): four two-stage designs (the paper's structure without
look-ahead; the book's, with look-ahead; the book's with a measurement filter on its PDI
and supervisor; and the named variant :data:`SAMPLED`, the filtered one whose first stage
is exact on the sample grid, :class:`~twostage.servo.method.SampledTimeOptimalLaw`) and
the single-stage rivals: filtered PD, filtered PID with an
integration zone, filtered PID with back-calculation, minimum-time feedforward plus a
filtered PD(I), PTOS, and an MPC with |u| <= 1 and a Kalman filter built with CasADi
(:class:`twostage.servo.mpc.MPC`). Every one has a parameter space and is tuned by
:func:`twostage.contest.tune` with the same budget and seed; the tuned parameters ship
as package data (``data/tuned.json``, :func:`tuned`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import partial
from importlib import resources

import numpy as np
import pandas as pd

from .. import _validate as v
from .. import contest as ct
from .method import FAIR_PD, TWO_STAGE, TWO_STAGE_LOOKAHEAD, SaturatedPD
from .model import TAU, H, minimum_time_analytic, settling_time_bound
from .mpc import MPC, MPC_DEFAULT
from .rivals import FILTERED_PD, PTOS, PTOS_GAINS, FilteredPD, FilteredPID, MinTimeFeedforward
from .search import (
    ACTIVITY_MAX,
    LOAD,
    LOAD_ERROR_MAX,
    NOISE_STD,
    OVERSHOOT_MAX,
    SEEDS,
    BatchTwoStage,
)
from .studies import step_responses

__all__ = ["Move", "Design", "TASKS", "TUNING_X", "HELD_X", "GOAL_X", "LOAD", "LOAD_X",
           "OVERSHOOT_MAX", "ACTIVITY_MAX", "FAIL_RATIO", "BUDGET", "SEED", "MARGIN",
           "evaluate", "problem", "candidates", "tuned", "tune_all", "comparison",
           "TUNED_PATH", "STUDY_PATH", "INDICES", "COSTS", "SAMPLED", "results_table",
           "goals_table", "goals_overview",
           "load_table", "range_table", "pairs_table", "equal_terms", "Study", "study",
           "load_study", "contest_study", "cell"]

#: Tuning moves: log-spaced over [0.1, 6].
TUNING_X = tuple(float(x) for x in np.round(np.geomspace(0.1, 6.0, 7), 4))
#: Held-out moves at h = 0.05 (the goal moves among them).
HELD_X = (0.15, 0.2, 0.3, 0.5, 1.0, 2.0, 5.0)
#: Moves of the goals: within two samples of the sampled bound at X >= 0.5, within
#: 1.5 T* and 2 % overshoot at X = 0.1 and 0.2.
GOAL_X = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
#: Moves of the sampling and mismatch tasks.
ROBUST_X = (0.2, 1.0, 5.0)
#: Moves of the load study (the load is the chapter's :data:`~twostage.servo.search.LOAD`).
LOAD_X = (0.2, 0.5, 1.0, 5.0)
#: The offset allowed under the load when the flips impose the load constraint on all.
#: The constraint set, the same for every candidate: OVERSHOOT_MAX and ACTIVITY_MAX of
#: :mod:`twostage.servo.search` (2 %, 0.5), and LOAD_ERROR_MAX (0.2 %) in the flips.
#: A run past this many T* counts as a failure.
FAIL_RATIO = 1.5
#: One tuner for all: differential evolution, this budget of evaluations and seed. One
#: evaluation (7 tuning moves, one clean run and 20 noisy runs each) costs 0.13-0.4 s of
#: CPU for the linear designs and the two-stage twins, about 1.3 s for the MPC and 2 s
#: for the sampled-law variant: 300 evaluations of all eleven is about 30 min of one core,
#: the most this shared machine affords (issue 31; 100 before).
BUDGET = 300
SEED = 0
#: Verdict margin on the relative paired gain in settling time.
MARGIN = 0.05
REST_WINDOW = 5.0
#: Upper edges of the bands of X that share a run length.
_BANDS = (0.5, 2.0, 6.0)

TUNED_PATH = "data/tuned.json"
#: The feedforward candidate's name (the page refers to it).
FEEDFORWARD = "min-time feedforward + filtered PD(I)"
#: The named variant whose first stage is exact on the sample grid (issue 31, item 3).
SAMPLED = "two-stage, sampled law"
#: The paper's rival (its linear controller of Fig. 6), a candidate tuned like the others:
#: chapter 5 judges the paper's claim against it.
PAPER_RIVAL = "PD (the paper's linear controller)"


@dataclass(frozen=True)
class Move:
    """A rest-to-rest move of size X: sampling period, plant time constant, actuator gain, load.

    The model of every model-based design is the nominal servo (tau = 1, gain 1).

    Examples
    --------
    >>> Move(1.0, tau=1.2).label
    'X = 1, tau 1.2'
    """

    X: float
    h: float = H
    tau: float = TAU
    gain: float = 1.0
    load: float = 0.0

    @property
    def label(self):
        """Short description of what differs from the nominal task."""
        extra = [f"h = {self.h:g}" if self.h != 0.05 else "",
                 f"tau {self.tau:g}" if self.tau != 1.0 else "",
                 f"gain {self.gain:g}" if self.gain != 1.0 else "",
                 f"load {self.load:g}" if self.load else ""]
        return ", ".join([f"X = {self.X:g}", *[e for e in extra if e]])

    @property
    def T_star(self):
        """Minimum time of the plant that runs: tau T*(X / (gain tau))."""
        return minimum_time_analytic(-self.X / self.gain, tau=self.tau)

    @property
    def bound(self):
        """The settling-time bound of that plant rounded up to the sample grid."""
        b = settling_time_bound(self.X / self.gain, tau=self.tau)
        return math.ceil(b / self.h - 1e-9) * self.h

    @property
    def band(self):
        """The band of X the task runs in: 0 (X <= 0.5), 1 (<= 2), 2 (<= 6), 3 (larger)."""
        return int(np.searchsorted(_BANDS, self.X))

    def t_final(self):
        """Run length: 4 T* (12 T* under a load: integrals are slow) of the band's largest
        move, plus the rest window. A property of the task alone (not of the tasks it
        runs with), so a task's result does not depend on its batch."""
        top = _BANDS[self.band] if self.band < len(_BANDS) else self.X
        T = minimum_time_analytic(-top / self.gain, tau=self.tau)
        return (12.0 if self.load else 4.0) * T + REST_WINDOW


def _tasks():
    held = [Move(x) for x in HELD_X]
    held += [Move(x, h=h) for h in (0.02, 0.01) for x in ROBUST_X]
    held += [Move(x, tau=t) for t in (0.8, 1.2) for x in ROBUST_X]
    held += [Move(x, gain=g) for g in (0.8, 1.2) for x in ROBUST_X]
    return ct.TaskSet("moves X in [0.1, 6], h, tau and gain varied",
                      tuning=tuple(Move(x) for x in TUNING_X), held_out=tuple(held))


TASKS = _tasks()


class Design:
    """A candidate's parameters bound to its controller family: ``make(h)`` builds one.

    Examples
    --------
    >>> d = Design("filtered PD", {"Kp": 4.0, "Kd": 2.4, "Tf": 0.2})
    >>> type(d.make(0.05)).__name__
    'FilteredPD'
    """

    def __init__(self, family, params):
        if family not in _FACTORIES:
            raise ValueError(f"family must be one of {sorted(_FACTORIES)}, got {family!r}")
        self.family = family
        self.params = dict(params)

    def make(self, h):
        """A fresh controller for sampling period h."""
        return _FACTORIES[self.family](v.positive(h, "h", what="sampling period"),
                                       **self.params)


def _two_stage(h, *, Kp, Kd, Ki, e_small, e_ratio, v_small, v_ratio, lookahead=0.0, Tf=0.0,
               sampled=False):
    return BatchTwoStage(Kp=Kp, Ki=Ki, Kd=Kd, e_small=e_small, e_large=e_small * e_ratio,
                         v_small=v_small, v_large=v_small * v_ratio, lookahead=lookahead,
                         dt=h, Tf=Tf, sampled=sampled)


_FACTORIES = {
    "two-stage": _two_stage,
    "two-stage, sampled law": partial(_two_stage, sampled=True),
    "PD": lambda h, **p: SaturatedPD(p["Kp"], p["Kd"]),
    "filtered PD": lambda h, **p: FilteredPD(p["Kp"], p["Kd"], p["Tf"], dt=h),
    "filtered PID, zone": lambda h, **p: FilteredPID(p["Kp"], p["Kd"], p["Tf"], p["Ki"],
                                                     zone=p["zone"], dt=h),
    "filtered PID, back-calculation": lambda h, **p: FilteredPID(
        p["Kp"], p["Kd"], p["Tf"], p["Ki"], Tt=p["Tt"], dt=h),
    "feedforward": lambda h, **p: MinTimeFeedforward(p["Kp"], p["Kd"], p["Tf"], p["Ki"],
                                                     limit=p["limit"], zone=p["zone"], dt=h),
    "PTOS": lambda h, **p: PTOS(p["k1"], p["k2"], p["alpha"], Tf=p["Tf"], dt=h),
    "MPC": lambda h, **p: MPC(dt=h, noise_std=NOISE_STD, **p),
}


def _streams(task, seeds):
    key = [round(1e4 * task.X), round(1e4 * task.h), round(1e3 * task.tau),
           round(1e3 * task.gain), round(1e3 * task.load)]
    return [np.random.SeedSequence([int(s), *key]) for s in seeds]


def _groups(tasks):
    """Tasks run together: same h, plant, load and band of X (so the same run length)."""
    groups = {}
    for i, t in enumerate(tasks):
        groups.setdefault((t.h, t.tau, t.gain, t.load, t.band), []).append(i)
    return groups


def evaluate(design, tasks, seeds):
    """Every index of :mod:`this module <twostage.servo.equal>` on tasks x seeds.

    Per group of tasks (same h, plant, load and band of X) two batches: one noise-free
    run per task and one noisy run per task and seed (seed s on a task draws
    ``SeedSequence([s, key of the task])``, whatever the candidate: paired noise). A
    task already run for the same design and seeds is read from a cache.

    A run that has not settled (or not shown that it stays settled) before the rest
    window is *censored*: its settling time is the start of the rest window, at least
    3 T* of the task's band, so it is a failure (past 1.5 T*) whatever the rule, and its
    value stays finite for the medians, IQRs and paired differences.

    Returns
    -------
    dict
        index name -> ndarray (len(tasks), len(seeds)); the noise-free indices repeat
        along the seeds.
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    tasks, seeds = tuple(tasks), tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("seeds must hold at least one seed, got none")
    for t in tasks:
        if not isinstance(t, Move):
            raise TypeError(f"tasks must be Move instances, got {type(t).__name__}")
    key = (design.family, tuple(sorted(design.params.items())), seeds)
    missing = tuple(dict.fromkeys(t for t in tasks if (key, t) not in _CACHE))
    if missing:
        fresh = _evaluate(design, missing, seeds)
        if len(_CACHE) > _CACHE_SIZE:
            _CACHE.clear()
        for i, t in enumerate(missing):
            _CACHE[(key, t)] = {k: a[i] for k, a in fresh.items()}
    rows = [_CACHE[(key, t)] for t in tasks]
    return {k: np.array([r[k] for r in rows]) for k in INDICES}


#: The indices :func:`evaluate` returns.
INDICES = ("settling", "overshoot", "gap", "noisy settling", "activity", "offset")
#: Results by (design, seeds, task): a task of a design is run once (the flips and the
#: tables re-read it); every run is deterministic, so a cached row equals a fresh one.
_CACHE = {}
_CACHE_SIZE = 50_000


def _evaluate(design, tasks, seeds):
    n, m = len(tasks), len(seeds)
    out = {k: np.full((n, m), np.nan) for k in INDICES}
    for (h, tau, gain, load, _), idx in _groups(tasks).items():
        X = [tasks[i].X for i in idx]
        t_final = tasks[idx[0]].t_final()
        kw = dict(h=h, mismatch=tau, gain=gain, load=load, t_final=t_final,
                  rest_window=REST_WINDOW)
        clean = step_responses(design.make(h), X, **kw)
        seed_list = [s for i in idx for s in _streams(tasks[i], seeds)]
        noisy = step_responses(design.make(h), np.repeat(X, m), noise_std=NOISE_STD,
                               seed=seed_list, **kw)
        end = t_final - REST_WINDOW                  # censoring time: no later t_s is shown
        for j, i in enumerate(idx):
            r, t = clean[j], tasks[i]
            ts = min(r.settling_time, end)
            out["settling"][i] = ts / r.T_star
            out["overshoot"][i] = r.overshoot
            out["gap"][i] = (ts - t.bound) / h
            out["offset"][i] = r.steady_state_error
            runs = noisy[j * m:(j + 1) * m]
            out["noisy settling"][i] = [min(q.settling_time, end) / q.T_star for q in runs]
            out["activity"][i] = [q.activity for q in runs]
    return out


def _fails(limit):
    return lambda value: np.asarray(value) > limit


def problem(*, overshoot_max=OVERSHOOT_MAX, activity_max=ACTIVITY_MAX, seeds=SEEDS):
    """The one problem of every candidate (see the module docstring).

    Examples
    --------
    >>> p = problem()
    >>> [c.index for c in p.constraints], p.objective.aggregate
    (['overshoot', 'activity'], 'max')
    """
    indices = (
        ct.Index("settling", unit="T*", better="lower", failure=_fails(FAIL_RATIO)),
        ct.Index("overshoot", unit="fraction of X", better="lower"),
        ct.Index("gap", unit="samples", better="lower", failure=_fails(2.0)),
        ct.Index("noisy settling", unit="T*", better="lower", failure=_fails(FAIL_RATIO)),
        ct.Index("activity", unit="total variation", better="lower"),
        ct.Index("offset", unit="fraction of X", better="lower"))
    constraints = (ct.Constraint("overshoot", upper=overshoot_max, aggregate="max"),
                   ct.Constraint("activity", upper=activity_max, aggregate="median"))
    return ct.Problem("servo moves on equal terms", evaluate, indices=indices,
                      constraints=constraints,
                      objective=ct.Objective("settling", aggregate="max"),
                      seeds=tuple(seeds))


P = ct.Parameter


def _filter_space():
    return [P("Kp", 0.5, 20.0, scale="log"), P("Kd", 0.1, 10.0, scale="log"),
            P("Tf", 0.02, 0.4, scale="log")]


def _two_stage_space(*, lookahead, filtered):
    ps = [P("Kp", 0.2, 10.0, scale="log"), P("Kd", 0.05, 5.0, scale="log"),
          P("Ki", 0.0, 1.0), P("e_small", 0.002, 0.05, scale="log"),
          P("e_ratio", 1.5, 20.0, scale="log"), P("v_small", 0.002, 0.05, scale="log"),
          P("v_ratio", 1.5, 50.0, scale="log")]
    if lookahead:
        ps.append(P("lookahead", 0.0, 0.2))
    if filtered:
        ps.append(P("Tf", 0.02, 0.4, scale="log"))
    return ct.Space(ps)


_BOOK = {"Kp": TWO_STAGE.Kp, "Kd": TWO_STAGE.Kd, "Ki": TWO_STAGE.Ki,
         "e_small": TWO_STAGE.e_small, "e_ratio": TWO_STAGE.e_large / TWO_STAGE.e_small,
         "v_small": TWO_STAGE.v_small, "v_ratio": TWO_STAGE.v_large / TWO_STAGE.v_small}

#: Candidate name -> (family, space, default parameters, note).
_CANDIDATES = {
    "two-stage (paper's structure)": (
        "two-stage", _two_stage_space(lookahead=False, filtered=False), dict(_BOOK),
        "the paper's: switching law without look-ahead, unfiltered PDI"),
    "two-stage (book)": (
        "two-stage", _two_stage_space(lookahead=True, filtered=False),
        {**_BOOK, "lookahead": TWO_STAGE_LOOKAHEAD}, "the book's: with look-ahead"),
    "two-stage, filtered PDI": (
        "two-stage", _two_stage_space(lookahead=True, filtered=True),
        {**_BOOK, "Kp": FILTERED_PD[0], "Kd": FILTERED_PD[1], "Ki": 0.0,
         "lookahead": TWO_STAGE_LOOKAHEAD, "Tf": FILTERED_PD[2]},
        "the book's with the rivals' measurement filter (and its PD gains as the start) "
        "on its PDI and supervisor"),
    SAMPLED: (
        "two-stage, sampled law", _two_stage_space(lookahead=False, filtered=True),
        {**_BOOK, "Kp": FILTERED_PD[0], "Kd": FILTERED_PD[1], "Ki": 0.0, "Tf": FILTERED_PD[2]},
        "a named variant: the filtered-PDI design whose first stage is exact on the sample "
        "grid (lands on the switching curve and on the target at sample instants; "
        ":class:`~twostage.servo.method.SampledTimeOptimalLaw`), no look-ahead"),
    PAPER_RIVAL: (
        "PD", ct.Space([P("Kp", 0.2, 20.0, scale="log"), P("Kd", 0.05, 10.0, scale="log")]),
        dict(zip(("Kp", "Kd"), FAIR_PD, strict=True)),
        "the paper's rival (Fig. 6): PD on the raw measurements, saturated by the loop"),
    "filtered PD": (
        "filtered PD", ct.Space(_filter_space()),
        dict(zip(("Kp", "Kd", "Tf"), FILTERED_PD, strict=True)), "PD on filtered measurements"),
    "filtered PID, integration zone": (
        "filtered PID, zone", ct.Space([*_filter_space(), P("Ki", 0.01, 5.0, scale="log"),
                                        P("zone", 0.002, 0.1, scale="log")]),
        {"Kp": 5.0, "Kd": 3.2, "Tf": 0.25, "Ki": 0.8, "zone": 0.01},
        "integrates only while |e| < zone"),
    "filtered PID, back-calculation": (
        "filtered PID, back-calculation",
        ct.Space([*_filter_space(), P("Ki", 0.01, 5.0, scale="log"),
                  P("Tt", 0.05, 5.0, scale="log")]),
        {"Kp": 5.0, "Kd": 3.2, "Tf": 0.25, "Ki": 0.8, "Tt": 1.0},
        "anti-windup by back-calculation"),
    FEEDFORWARD: (
        "feedforward", ct.Space([*_filter_space(), P("Ki", 0.0, 2.0),
                                 P("zone", 0.002, 0.1, scale="log"),
                                 P("limit", 0.8, 1.0)]),
        {"Kp": 4.0, "Kd": 2.4, "Tf": 0.2, "Ki": 0.0, "zone": 0.02, "limit": 0.95},
        "the model's minimum-time plan at a reduced limit, feedback on its error"),
    "PTOS": (
        "PTOS", ct.Space([P("k1", 0.5, 20.0, scale="log"), P("k2", 0.1, 10.0, scale="log"),
                          P("alpha", 0.5, 1.0), P("Tf", 0.02, 0.4, scale="log")]),
        dict(zip(("k1", "k2", "alpha", "Tf"), PTOS_GAINS, strict=True)),
        "proximate time-optimal servo (Workman)"),
    "MPC (CasADi QP, Kalman filter)": (
        "MPC", ct.Space([P("rho", 1e-4, 1e-1, scale="log"), P("w_y", 1e-3, 1.0, scale="log"),
                         P("q_d", 1e-4, 1e-1, scale="log")]),
        dict(MPC_DEFAULT), "|u| <= 1 in the QP, offset-free (disturbance state)"),
}


def candidates():
    """Every candidate of the comparison, by name (two-stage designs' names say so).

    Examples
    --------
    >>> names = list(candidates())
    >>> sum("two-stage" in n for n in names), len(names)
    (4, 11)
    """
    out = {}
    for name, (family, space, default, note) in _CANDIDATES.items():
        kind = ct.TWO if "two-stage" in name else ct.SINGLE
        out[name] = ct.Candidate(name, kind, space, build=partial(Design, family),
                                 default=default, note=note)
    return out


def tuned():
    """The shipped tuned parameters {name: params} (``data/tuned.json``).

    Examples
    --------
    >>> sorted(tuned()) == sorted(candidates())
    True
    """
    path = resources.files("twostage.servo").joinpath(TUNED_PATH)
    return ct.load_tuned(str(path))


def tune_all(names=None, *, budget=BUDGET, seed=SEED):
    """Tune the candidates (all by default) with one tuner, budget and seed: {name: TuneResult}."""
    cands = candidates()
    names = list(cands) if names is None else list(names)
    prob = problem()
    return {n: ct.tune(cands[n], prob, TASKS.tuning, budget=budget, seed=seed) for n in names}


def comparison(*, tasks=TASKS, prob=None, names=None, params=None):
    """The contest Comparison of the chapter (shipped tuned parameters unless given)."""
    cands = candidates()
    names = list(cands) if names is None else list(names)
    return ct.Comparison(name="servo moves", candidates=tuple(cands[n] for n in names),
                         problem=problem() if prob is None else prob, tasks=tasks,
                         index="settling", margin=MARGIN, relative=True, budget=BUDGET,
                         seed=SEED, seeds=tuple(SEEDS),
                         tuned=tuned() if params is None else params)


# --------------------------------------------------------------------------- the study
def _score(name, params, tasks, seeds=SEEDS, prob=None):
    return ct.score(candidates()[name], params, problem() if prob is None else prob,
                    tasks, seeds=tuple(seeds))


def results_table(outcome):
    """Per candidate on the held-out tasks x 20 seeds: distributions and constraints.

    Columns: family; settling t_s / T* without noise (median, IQR, worst, runs past
    1.5 T*); under noise (median, IQR, seeds past 1.5 T*); activity at rest (median over
    tasks and seeds); largest overshoot (%); feasible as tuned (the protocol's rule: both
    constraints on the tuning tasks) and whether both still hold on the held-out tasks.
    """
    rows = []
    prob = outcome.comparison.problem
    for name, sc in outcome.scores.items():
        vals = sc.values
        s = vals["settling"][:, 0]
        q = vals["noisy settling"]
        ok = (np.max(vals["overshoot"]) <= _limit(prob, "overshoot")
              and np.median(vals["activity"]) <= _limit(prob, "activity"))
        rows.append({
            "candidate": name,
            "family": "two-stage" if "two-stage" in name else "single stage",
            "t_s/T* median": np.median(s), "t_s/T* IQR": _iqr(s), "t_s/T* worst": np.max(s),
            "past 1.5 T*": int(np.sum(~(s <= FAIL_RATIO))),
            "noise: median": np.median(q), "noise: IQR": _iqr(q),
            "noise: past 1.5 T*": int(np.sum(~(q <= FAIL_RATIO))),
            "activity median": float(np.median(vals["activity"])),
            "max overshoot (%)": 100 * float(np.max(vals["overshoot"])),
            "feasible (tuning)": bool(outcome.feasible[name]),
            "constraints held out": bool(ok)})
    return pd.DataFrame(rows).set_index("candidate")


def _limit(prob, index):
    return next(c.upper for c in prob.constraints if c.index == index)


def _iqr(a):
    a = np.asarray(a, dtype=float).ravel()
    if not np.all(np.isfinite(np.percentile(a, [25, 75]))):
        return math.inf
    q25, q75 = np.percentile(a, [25, 75])
    return float(q75 - q25)


def goals_table(name, params=None):
    """The goals for one design on the nominal moves :data:`GOAL_X` at h = 0.05.

    Columns: t_s, the settling-time bound rounded up to the sample grid, the gap in
    samples, t_s / T*, overshoot (%), the goal and whether it is met: gap <= 2 samples for
    X >= 0.5; t_s / T* <= 1.5 and overshoot <= 2 % for X = 0.1 and 0.2.
    """
    params = tuned()[name] if params is None else params
    tasks = tuple(Move(x) for x in GOAL_X)
    vals = _score(name, params, tasks).values
    rows = []
    for i, t in enumerate(tasks):
        gap, ratio, over = vals["gap"][i, 0], vals["settling"][i, 0], vals["overshoot"][i, 0]
        if t.X >= 0.5:
            goal, met = "gap <= 2", gap <= 2 + 1e-9
        else:
            goal, met = "t_s/T* <= 1.5, overshoot <= 2 %", (ratio <= FAIL_RATIO
                                                            and over <= OVERSHOOT_MAX)
        rows.append({"X": t.X, "t_s": ratio * t.T_star, "sampled bound": t.bound,
                     "gap (samples)": gap, "t_s/T*": ratio, "overshoot (%)": 100 * over,
                     "goal": goal, "met": bool(met)})
    return pd.DataFrame(rows).set_index("X")


def goals_overview(names=None, params=None):
    """The goals of :func:`goals_table` for every candidate, one row each.

    Columns: t_s / T* at the small goal moves (goal <= 1.5, with overshoot <= 2 %), the
    gap in samples at the others (goal <= 2), and the number of goal moves met.
    """
    params = tuned() if params is None else params
    names = list(candidates()) if names is None else list(names)
    rows = {}
    for n in names:
        g = goals_table(n, params[n])
        row = {(f"X = {x:g}: t_s/T*" if x < 0.5 else f"X = {x:g}: gap"):
               float(g.loc[x, "t_s/T*" if x < 0.5 else "gap (samples)"]) for x in g.index}
        row["goals met"] = int(g["met"].sum())
        rows[n] = row
    return pd.DataFrame(rows).T.rename_axis("candidate")


def load_table(names=None, params=None):
    """Every candidate under the constant load :data:`LOAD` (no noise): t_s / T* and offset.

    A run that has not settled by 12 T* of the band (:meth:`Move.t_final`) shows inf.
    """
    params = tuned() if params is None else params
    names = list(candidates()) if names is None else list(names)
    tasks = tuple(Move(x, load=LOAD) for x in LOAD_X)
    rows = {}
    for n in names:
        vals = _score(n, params[n], tasks, seeds=(0,)).values
        rows[n] = {**{f"t_s/T*, X = {t.X:g}": vals["settling"][i, 0]
                      for i, t in enumerate(tasks)},
                   "worst offset (% of X)": 100 * float(np.max(vals["offset"]))}
    return pd.DataFrame(rows).T.rename_axis("candidate")


#: The held-out conditions of :func:`range_table`: label -> task filter.
CONDITIONS = {"nominal, h = 0.05": lambda t: (t.h, t.tau, t.gain) == (0.05, 1.0, 1.0),
              "h = 0.02": lambda t: t.h == 0.02, "h = 0.01": lambda t: t.h == 0.01,
              "tau 0.8": lambda t: t.tau == 0.8, "tau 1.2": lambda t: t.tau == 1.2,
              "gain 0.8": lambda t: t.gain == 0.8, "gain 1.2": lambda t: t.gain == 1.2}


def range_table(outcome):
    """Worst t_s / T* (no noise) of every candidate under each held-out condition."""
    rows = {}
    for name, sc in outcome.scores.items():
        s = sc.values["settling"][:, 0]
        rows[name] = {c: float(np.max(s[[f(t) for t in sc.tasks]]))
                      for c, f in CONDITIONS.items()}
    return pd.DataFrame(rows).T.rename_axis("candidate")


def pairs_table(outcome):
    """The verdict's pairs without noise: t_s / T* of both designs on every held-out task.

    The verdict's paired gain on a task is (rival - two-stage) / rival, seed by seed
    (without noise every seed gives the same pair).
    """
    two, rival = outcome.scores[outcome.two_stage], outcome.scores[outcome.rival]
    return pd.DataFrame({"two-stage t_s/T*": two.values["settling"][:, 0],
                         "rival t_s/T*": rival.values["settling"][:, 0]},
                        index=pd.Index([t.label for t in two.tasks], name="task"))


def _flip_changes(base):
    """The stated changes of the flips table (tuned parameters kept: not re-tuned)."""
    held = TASKS.held_out
    prob = base.problem
    load_tasks = tuple(Move(x, load=LOAD) for x in LOAD_X)
    offset = ct.Constraint("offset", upper=LOAD_ERROR_MAX, aggregate="max")
    load_prob = prob.with_(constraints=(*prob.constraints, offset))
    cands = {c.name: c for c in base.candidates}
    twos = tuple(c for c in base.candidates if c.family == ct.TWO)

    def only(*names):
        return lambda c: c.with_(candidates=(*twos, *(cands[n] for n in names)))

    return [
        ct.Change("index: noisy settling", "t_s / T* under sensor noise, seed by seed",
                  lambda c: c.with_(index="noisy settling")),
        ct.Change("index: gap to the bound", "samples past the sampled bound",
                  lambda c: c.with_(index="gap", relative=False, margin=1.0)),
        ct.Change("large moves only", "held-out X >= 0.5",
                  lambda c: c.with_(tasks=c.tasks.with_(
                      held_out=tuple(t for t in held if t.X >= 0.5)))),
        ct.Change("small moves only", "held-out X <= 0.3",
                  lambda c: c.with_(tasks=c.tasks.with_(
                      held_out=tuple(t for t in held if t.X <= 0.3)))),
        ct.Change("activity cap 0.3", "tightened from 0.5",
                  lambda c: c.with_(problem=prob.with_(constraints=(
                      prob.constraints[0], ct.Constraint("activity", upper=0.3,
                                                         aggregate="median"))))),
        ct.Change("activity cap 1.0", "loosened from 0.5",
                  lambda c: c.with_(problem=prob.with_(constraints=(
                      prob.constraints[0], ct.Constraint("activity", upper=1.0,
                                                         aggregate="median"))))),
        ct.Change("overshoot cap 5 %", "loosened from 2 %",
                  lambda c: c.with_(problem=prob.with_(constraints=(
                      ct.Constraint("overshoot", upper=0.05, aggregate="max"),
                      prob.constraints[1])))),
        ct.Change("load for all", f"held-out moves under the load {LOAD:g}, offset <= "
                  f"{100 * LOAD_ERROR_MAX:g} %",
                  lambda c: c.with_(problem=load_prob,
                                    tasks=c.tasks.with_(held_out=load_tasks))),
        ct.Change("rival: filtered PD", "the simplest rival",
                  only("filtered PD")),
        ct.Change("rival: MPC", "the model-based rival with the QP",
                  only("MPC (CasADi QP, Kalman filter)")),
    ]


def equal_terms():
    """The chapter's comparison: (contest Outcome, FlipTable), shipped tuned parameters.

    Runs every candidate on the held-out tasks under 20 noise seeds and every change
    of the flips table (about two minutes: the MPC dominates). The page reads the
    cached :func:`study` instead; a slow test re-derives it.
    """
    cmp = comparison()
    out = cmp.run()
    return out, ct.flip_table(cmp, _flip_changes(cmp), base=out)


@dataclass(frozen=True, eq=False)
class Study:
    """The tables of the equal-terms comparison (what the page prints).

    Attributes
    ----------
    two_stage, rival : str
        The best two-stage design and the strongest single-stage rival (contest rule).
    verdict : dict
        word, median, q25, q75, worst, wins, losses, n, margin, rule (settling, relative).
    results, goals, load, range, flips, params, pairs, goals_all : pandas.DataFrame
        :func:`results_table`, :func:`goals_table` of the best two-stage design,
        :func:`load_table`, :func:`range_table`, the flips table, the tuned parameters,
        :func:`pairs_table` and :func:`goals_overview` (every candidate).
    """

    two_stage: str
    rival: str
    verdict: dict
    results: pd.DataFrame
    goals: pd.DataFrame
    load: pd.DataFrame
    range: pd.DataFrame
    flips: pd.DataFrame
    params: pd.DataFrame
    pairs: pd.DataFrame

    goals_all: pd.DataFrame

    _FRAMES = ("results", "goals", "load", "range", "flips", "params", "pairs", "goals_all")

    def to_json(self):
        """The study as a JSON string (frames in pandas' "split" orientation)."""
        d = {"two_stage": self.two_stage, "rival": self.rival, "verdict": self.verdict}
        d.update({k: json.loads(getattr(self, k).to_json(orient="split"))
                  for k in self._FRAMES})
        return json.dumps(d, indent=1, sort_keys=True)

    @classmethod
    def from_json(cls, text):
        """Inverse of :meth:`to_json`."""
        d = json.loads(text)
        frames = {}
        for k in cls._FRAMES:
            f = d[k]
            frames[k] = pd.DataFrame(f["data"], index=f["index"], columns=f["columns"])
        return cls(two_stage=d["two_stage"], rival=d["rival"], verdict=d["verdict"], **frames)


STUDY_PATH = "data/equal_terms.json"


def _verdict_dict(vd):
    return {k: (float(getattr(vd, k)) if isinstance(getattr(vd, k), (float, np.floating))
                else getattr(vd, k))
            for k in ("word", "median", "q25", "q75", "worst", "wins", "losses", "n",
                      "margin", "rule")}


def study():
    """Run :func:`equal_terms` and every table (minutes); the page loads :func:`load_study`."""
    out, flips = equal_terms()
    params = tuned()
    frame = flips.to_frame()
    frame = frame.assign(**{"median gain": frame["median gain"].astype(float)})
    prm = pd.DataFrame({n: {"parameters": ", ".join(f"{k} {val:.3g}" for k, val in
                                                    sorted(p.items()))}
                        for n, p in params.items()}).T.rename_axis("candidate")
    return Study(two_stage=out.two_stage, rival=out.rival, verdict=_verdict_dict(out.verdict),
                 results=results_table(out), goals=goals_table(out.two_stage),
                 goals_all=goals_overview(),
                 load=load_table(), range=range_table(out), flips=frame, params=prm,
                 pairs=pairs_table(out))


def load_study():
    """The shipped :func:`study` (``data/equal_terms.json``)."""
    path = resources.files("twostage.servo").joinpath(STUDY_PATH)
    return Study.from_json(path.read_text())


def cell(value):
    """A table cell as the page prints it: 3 significant figures, text and flags as they are.

    Examples
    --------
    >>> cell(0.123456), cell(True), cell("ties"), cell(3)
    ('0.123', 'yes', 'ties', '3')
    """
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.3g}"


#: Evaluations per control step of each family, every evaluation counted (in words).
COSTS = {
    "two-stage": (3.0, "switching law 1 + PDI 1 + supervisor 1 (the batch twin computes "
                       "both stages; structure 1b skips a stage at gate 0)"),
    "two-stage, sampled law": (3.0, "sampled switching law 1 (a 2 x 2 dead-beat product, "
                                    "a bisection in the switching period only) + PDI 1 + "
                                    "supervisor 1"),
    "PD": (1.0, "PD: 1"),
    "filtered PD": (1.0, "filters and PD: 1"),
    "filtered PID, zone": (1.0, "filters and PID: 1"),
    "filtered PID, back-calculation": (1.0, "filters and PID: 1"),
    "feedforward": (2.0, "plan 1 (closed form) + feedback 1"),
    "PTOS": (1.0, "filters and the braking-curve law: 1"),
    "MPC": (2.0, "Kalman update 1 + QP solve 1 (qpOASES, 15 variables)"),
}


def contest_study(outcome=None, flips=None):
    """The chapter's claim as run, for chapter 5: a :class:`twostage.contest.Study`.

    Runs :func:`equal_terms` unless its outcome and flips are given. Costs are counted
    evaluations per step (:data:`COSTS`); seconds are measured on the page only.
    """
    if outcome is None or flips is None:
        outcome, flips = equal_terms()
    costs = {n: ct.Cost(evaluations=COSTS[_CANDIDATES[n][0]][0],
                        detail=COSTS[_CANDIDATES[n][0]][1]) for n in outcome.scores}
    return ct.Study(
        chapter="servo",
        claim="the two-stage design settles rest-to-rest moves faster than the strongest "
              "single-stage rival, under the same constraints",
        outcome=outcome, flips=flips, costs=costs,
        margin_reason="5 % of the settling time: about two samples at h = 0.05 on a unit "
                      "move (T* = 2.17), the resolution of a sampled settling time",
        bound="no |u| <= 1 controller settles before the bound of eq. (servo-bound), "
              "rounded up to the sample grid",
        paper_claim="about 20 % faster than the linear controller (Fig. 6)",
        paper_rival=PAPER_RIVAL, paper_design="two-stage (paper's structure)")
