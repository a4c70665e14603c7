"""The documented tuning searches of the servo chapter (run in tests and the benchmark).

Every search scores a candidate by the *worst* settling ratio t_s / T*(X) over the
step sizes X of the results table, at the chapter's sampling period h = 0.05,
under the same constraints for every controller:

* the actuator limit |u| <= 1 (the loop's saturation);
* overshoot <= `overshoot_max` (2 %) on every move, without noise;
* control activity at rest (total variation of u over the last 5 time units)
  <= `activity_max` (0.5) with sensor noise of std 0.005 on position and
  velocity, as the *mean over the 20 noise seeds* :data:`SEEDS` on every move (one
  seed is not a statistic: seed to seed the activity of one controller spreads by
  about +-0.1), and for the two-stage controller also <= 0.1 without noise.

The two-stage controller meets two more, which the chapter asks of it and not of
the PD baseline: a smooth hand-over (the fuzzy gate strictly between 0 and 1 on at
least 5 samples of every move) and no steady-state error under a constant load of
0.05 (which the baseline, a PD, cannot meet: it rests with the offset 0.05 / K_p).

:func:`search_pd` grids (K_p, K_d) of the saturated PD; run without the noise
constraint it gives the high-gain PD, with it the paper's *fair linear baseline*.
:func:`search_rival` grids the stronger single-stage rivals of
:mod:`twostage.servo.rivals`: the PD on filtered measurements (its filter time
constant searched too, and a reference prefilter for 2-DOF shaping) and PTOS.
:func:`search_two_stage` grids the supervisor thresholds, the PDI's integral gain
and the time-optimal law's look-ahead (2,160 candidates), with K_p,
K_d of the PDI fixed to the fair baseline's (at rest the two-stage controller *is*
its PDI, so it inherits the baseline's calm under noise).

The noise constraint costs 20 runs per move and candidate, so it is judged lazily:
in the order of the score, on the candidates that meet every noise-free constraint,
until one passes (no later candidate could win). The result is the one a full
evaluation of the grid would give.

The two-stage grid runs every candidate in one batch through
:class:`BatchTwoStage`, a vectorised twin of :func:`twostage.servo.method.two_stage`
with one parameter set per batch member (structure 1b's gating is not needed to
score a candidate: a gate of 0 multiplies a finite output). The tests check that
the twin and the real structure give the same responses for the chosen set.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import _validate as v
from .method import (
    SampledTimeOptimalLaw,
    SaturatedPD,
    TimeOptimalLaw,
    TwoStageGains,
    _split,
)
from .model import H
from .rivals import PTOS, FilteredPD, lowpass_coefficient
from .studies import STEP_SIZES, step_responses

__all__ = ["SearchResult", "search_pd", "search_two_stage", "search_rival", "BatchTwoStage",
           "evaluate", "ensemble_activity", "gains_from", "TWO_STAGE_GRID", "FAIR_PD_GRID",
           "HIGH_GAIN_PD_GRID", "FILTERED_PD_GRID", "SHAPED_PD_GRID", "PTOS_GRID", "SEEDS",
           "RIVALS"]

NOISE_STD = 0.005
#: Noise seeds of the ensemble every noise constraint is judged on (mean over them).
SEEDS = tuple(range(20))
#: Constant load of the load test (in units of the control limit).
LOAD = 0.05
#: Samples with 0 < o_PDI < 1 that every move must show (5 h = 0.25 time units).
BLEND_MIN = 5
#: Overshoot limit on every move (fraction of X).
OVERSHOOT_MAX = 0.02
#: Activity at rest: limit with sensor noise, and (two-stage) without it.
ACTIVITY_MAX = 0.5
ACTIVITY_QUIET = 0.1
#: Steady-state error limit under the load (fraction of X).
LOAD_ERROR_MAX = 0.002

#: The chapter's two-stage grid (2,160 candidates; lookahead in time units).
TWO_STAGE_GRID = {"Ki": (0.0, 0.05, 0.1, 0.2, 0.3), "e_small": (0.01, 0.02, 0.03),
                  "e_large": (0.05, 0.1, 0.2), "v_small": (0.01, 0.02, 0.03),
                  "v_large": (0.1, 0.2, 0.3, 0.5), "lookahead": (0.0, 0.05, 0.1, 0.15)}
#: The rivals' grids (:func:`search_rival`): filtered PD, filtered PD with a reference
#: prefilter (2-DOF), and PTOS with the same measurement filter.
FILTERED_PD_GRID = {"Kp": (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0),
                    "Kd": (0.8, 1.2, 1.6, 2.0, 2.4, 2.8, 3.2, 3.6),
                    "Tf": (0.05, 0.1, 0.15, 0.2, 0.25, 0.3), "Tr": (0.0,)}
SHAPED_PD_GRID = {"Kp": (3.0, 4.0, 5.0, 6.0, 8.0), "Kd": (1.6, 2.0, 2.4, 2.8, 3.2),
                  "Tf": (0.1, 0.15, 0.2, 0.25), "Tr": (0.0, 0.05, 0.1, 0.2, 0.4)}
PTOS_GRID = {"k1": (2.0, 3.0, 4.0, 5.0, 6.0, 8.0), "k2": (1.2, 1.6, 2.0, 2.4, 2.8, 3.2),
             "alpha": (0.7, 0.8, 0.9, 1.0), "Tf": (0.1, 0.15, 0.2, 0.25)}
#: Rival name -> (controller class, parameter names) for :func:`search_rival`.
RIVALS = {"filtered": (FilteredPD, ("Kp", "Kd", "Tf", "Tr")),
          "ptos": (PTOS, ("k1", "k2", "alpha", "Tf"))}
#: The chapter's saturated-PD grids: (Kp axis, Kd axis).
FAIR_PD_GRID = (tuple(np.round(np.linspace(0.2, 2.0, 19), 3)),
                tuple(np.round(np.linspace(0.0, 1.0, 26), 3)))
HIGH_GAIN_PD_GRID = (tuple(np.linspace(8.0, 30.0, 23)), tuple(np.linspace(3.0, 8.0, 26)))


@dataclass(frozen=True, eq=False)
class SearchResult:
    """Outcome of a grid search.

    Attributes
    ----------
    best : dict
        Parameters of the feasible candidate with the smallest worst ratio.
    worst_ratio : float
        Its max over X of t_s / T*(X).
    table : pandas.DataFrame
        Every candidate: parameters, worst ratio, max overshoot, max activity, feasible.
    """

    best: dict
    worst_ratio: float
    table: pd.DataFrame


def evaluate(controller, n_candidates, *, X, h, noise_std=0.0, seed=0, load=0.0):
    """Worst ratio, overshoot, activity and steady-state error of n candidates (one batch).

    `controller` is a batch controller for n_candidates * len(X) members, candidate
    major (member i*len(X) + j = candidate i, move X[j]). Every candidate sees the
    same sensor noise on move j (the noise of a single candidate's run with `seed`).
    """
    sizes = np.tile(np.asarray(X, dtype=float), n_candidates)
    # every candidate meets the same noise on move j: the stream step_responses(.., X,
    # seed=seed) gives its member j (not the stream of its place in the batch)
    seeds = [np.random.SeedSequence(seed, spawn_key=(j,)) for _ in range(n_candidates)
             for j in range(len(X))]
    runs = step_responses(controller, sizes, h=h, noise_std=noise_std, seed=seeds, load=load)
    shape = (n_candidates, len(X))

    def worst(name):
        return np.array([getattr(r, name) for r in runs]).reshape(shape).max(axis=1)

    return (worst("ratio"), worst("overshoot"), worst("activity"),
            worst("steady_state_error"))


def ensemble_activity(factory, params, *, X, h, noise_std=NOISE_STD, seeds=SEEDS):
    """Activity at rest of n candidates on every move under every noise seed (one batch).

    Parameters
    ----------
    factory : callable
        ``factory(**params)`` -> a batch controller, every parameter a (B,) array.
    params : mapping of str to (n,) arrays
        One value per candidate.
    X : sequence of float
        Move sizes.
    seeds : sequence of int
        Noise seeds: move j under seed s draws the noise of ``step_responses(.., X,
        seed=s)``'s member j, whatever the candidate.

    Returns
    -------
    ndarray, shape (n, len(X), len(seeds))
    """
    X = np.asarray(X, dtype=float)
    seeds = tuple(v.integer(s, "seeds") for s in seeds)
    if not seeds:
        raise ValueError("seeds must hold at least one seed, got an empty sequence")
    n = len(next(iter(params.values())))
    reps = len(X) * len(seeds)
    ctrl = factory(**{k: np.repeat(np.asarray(val, dtype=float), reps)
                      for k, val in params.items()})
    sizes = np.tile(np.repeat(X, len(seeds)), n)
    streams = [np.random.SeedSequence(s, spawn_key=(j,)) for _ in range(n)
               for j in range(len(X)) for s in seeds]
    runs = step_responses(ctrl, sizes, h=h, noise_std=noise_std, seed=streams)
    return np.array([r.activity for r in runs]).reshape(n, len(X), len(seeds))


def _noise_check(table, names, nominal_ok, check, *, activity_max, chunk=16):
    """Judge the noise constraint lazily, in the order of the score, until one passes.

    Candidates are taken in the order :func:`_best` ranks them (worst ratio, then the
    grid order) among those that meet every noise-free constraint; once a chunk holds a
    candidate whose *mean over the seeds* of the activity at rest is within
    `activity_max` on every move, no later candidate can win, and the rest stay unchecked.
    Adds the columns "mean activity (noise)" (the largest over X of the mean over the
    seeds), "max activity (noise)" (the largest over X and seeds: the spread),
    "noise checked" and "feasible".
    """
    table["mean activity (noise)"] = np.nan
    table["max activity (noise)"] = np.nan
    table["noise checked"] = False
    order = table[nominal_ok].sort_values(["worst ratio", *names], kind="stable").index
    for start in range(0, len(order), chunk):
        idx = order[start:start + chunk]
        act = check(table.loc[idx, names])                    # (n, nX, nseeds)
        mean = act.mean(axis=2).max(axis=1)
        table.loc[idx, "mean activity (noise)"] = mean
        table.loc[idx, "max activity (noise)"] = act.max(axis=(1, 2))
        table.loc[idx, "noise checked"] = True
        if np.any(mean <= activity_max):
            break
    table["feasible"] = (nominal_ok & table["noise checked"]
                         & (table["mean activity (noise)"] <= activity_max))
    return table


def search_pd(Kp, Kd, *, X=STEP_SIZES, h=H, overshoot_max=OVERSHOOT_MAX, activity_max=None,
              noise_std=NOISE_STD, seeds=SEEDS):
    """Grid search of the saturated PD u = sat(K_p e - K_d y) (the paper's linear controller).

    Parameters
    ----------
    Kp, Kd : sequence of float
        Grid axes.
    overshoot_max : float
        Overshoot limit on every move (no noise).
    activity_max : float or None
        Limit on the mean over `seeds` of the activity at rest under sensor noise
        `noise_std`, on every move; None: no noise constraint (the high-gain PD).
    seeds : sequence of int
        The noise ensemble (default seeds 0-19).

    Returns
    -------
    SearchResult
        The table's noise columns are NaN where the constraint was not needed (see
        :func:`_noise_check`).
    """
    overshoot_max = v.positive(overshoot_max, "overshoot_max")
    grid = np.array(list(itertools.product(np.asarray(Kp, float), np.asarray(Kd, float))))
    nx = len(X)
    ctrl = SaturatedPD(np.repeat(grid[:, 0], nx), np.repeat(grid[:, 1], nx))
    ratio, over, _, _ = evaluate(ctrl, len(grid), X=X, h=h)
    table = pd.DataFrame({"Kp": grid[:, 0], "Kd": grid[:, 1], "worst ratio": ratio,
                          "max overshoot": over})
    ok = pd.Series(over <= overshoot_max, index=table.index)
    if activity_max is None:
        table["mean activity (noise)"] = np.nan
        table["max activity (noise)"] = np.nan
        table["noise checked"] = False
        table["feasible"] = ok
    else:
        activity_max = v.positive(activity_max, "activity_max")
        _noise_check(table, ["Kp", "Kd"], ok, lambda c: ensemble_activity(
            SaturatedPD, {"Kp": c["Kp"].to_numpy(), "Kd": c["Kd"].to_numpy()}, X=X, h=h,
            noise_std=noise_std, seeds=seeds), activity_max=activity_max)
    return _best(table, ["Kp", "Kd"])


def search_rival(kind, grid, *, X=STEP_SIZES, h=H, overshoot_max=OVERSHOOT_MAX,
                 activity_max=ACTIVITY_MAX, noise_std=NOISE_STD, seeds=SEEDS):
    """Grid search of a single-stage rival (:mod:`twostage.servo.rivals`), same constraints.

    The constraints of the fair PD (:func:`search_pd` with `activity_max`): overshoot
    <= `overshoot_max` on every move without noise, and the mean over `seeds` of the
    activity at rest under noise <= `activity_max` on every move. Score: the worst ratio.

    Parameters
    ----------
    kind : {"filtered", "ptos"}
        :class:`~twostage.servo.rivals.FilteredPD` (axes ``Kp, Kd, Tf, Tr``) or
        :class:`~twostage.servo.rivals.PTOS` (axes ``k1, k2, alpha, Tf``).
    grid : mapping
        One sequence per axis (see :data:`FILTERED_PD_GRID`, :data:`PTOS_GRID`).

    Returns
    -------
    SearchResult
    """
    if kind not in RIVALS:
        raise ValueError(f"kind must be one of {tuple(RIVALS)}, got {kind!r}")
    cls, names = RIVALS[kind]
    missing = [n for n in names if n not in grid]
    if missing:
        raise ValueError(f"grid must have the axes {names} for kind {kind!r}, missing {missing}")
    overshoot_max = v.positive(overshoot_max, "overshoot_max")
    activity_max = v.positive(activity_max, "activity_max")
    cand = pd.DataFrame(list(itertools.product(*(np.asarray(grid[n], float) for n in names))),
                        columns=list(names))

    def factory(**p):
        return cls(**p, dt=h)

    nx = len(X)
    ctrl = factory(**{n: np.repeat(cand[n].to_numpy(), nx) for n in names})
    runs = step_responses(ctrl, np.tile(np.asarray(X, dtype=float), len(cand)), h=h)
    ratio = np.array([r.ratio for r in runs]).reshape(len(cand), nx)
    cand["worst ratio"] = ratio.max(axis=1)
    cand["mean ratio"] = ratio.mean(axis=1)
    cand["max overshoot"] = np.array([r.overshoot for r in runs]).reshape(
        len(cand), nx).max(axis=1)
    ok = cand["max overshoot"] <= overshoot_max
    # ties of the worst ratio (one move decides it) go to the better mean over the moves
    _noise_check(cand, ["mean ratio", *names], ok, lambda c: ensemble_activity(
        factory, {n: c[n].to_numpy() for n in names}, X=X, h=h, noise_std=noise_std,
        seeds=seeds), activity_max=activity_max)
    return _best(cand, ["mean ratio", *names], params=list(names))


class BatchTwoStage:
    """Vectorised twin of :func:`twostage.servo.method.two_stage`: parameters per member.

    Every parameter is a (B,) array (or a scalar). The supervisor's gate is the
    product of the two left shoulders, as the rule base of
    :func:`twostage.servo.method.supervisor_rules` computes it. With ``Tf > 0`` the PDI
    and the gate see the measurements through the first-order low-pass of
    :class:`~twostage.servo.rivals.FilteredPD` (the same filter the rivals get); the
    time-optimal law keeps the raw ones (a lag would delay its switch). With
    ``sampled=True`` the first stage is
    :class:`~twostage.servo.method.SampledTimeOptimalLaw` (exact on the sample grid; the
    look-ahead must then be 0: that law needs none).
    """

    def __init__(self, *, Kp, Ki, Kd, e_small, e_large, v_small, v_large, lookahead, dt=H,
                 Tf=0.0, sampled=False):
        self.p = {k: np.asarray(val, dtype=float) for k, val in dict(
            Kp=Kp, Ki=Ki, Kd=Kd, e_small=e_small, e_large=e_large, v_small=v_small,
            v_large=v_large, lookahead=lookahead).items()}
        self.dt = dt
        self.a = lowpass_coefficient(Tf, dt)
        self.sampled = bool(sampled)
        if sampled:
            if np.any(self.p["lookahead"] != 0):
                raise ValueError(f"lookahead must be 0 with sampled=True (the sampled law "
                                 f"needs none), got {lookahead!r}")
            self.laws = {0.0: SampledTimeOptimalLaw(dt=dt)}
        else:
            self.laws = {d: TimeOptimalLaw(lookahead=d) for d in np.unique(self.p["lookahead"])}
        self.reset()

    def reset(self):
        """Integral states, filter states and blend counts to zero."""
        self.z = 0.0
        self.blending = 0
        self.state = None

    def __call__(self, r, y):
        p = self.p
        x, vel = _split(y)
        if np.any(self.a < 1):      # Tf > 0: the PDI and the gate see filtered (x, y)
            if self.state is None:
                self.state = (x.copy(), vel.copy())
            xf, vf = self.state
            xf, vf = xf + self.a * (x - xf), vf + self.a * (vel - vf)
            self.state = (xf, vf)
            x, vel = xf, vf
        e = np.asarray(r, dtype=float) - x
        # np.minimum(np.maximum(.)) is np.clip(., 0, 1), value for value, without its overhead
        mu_e = np.minimum(np.maximum((p["e_large"] - np.abs(e)) / (p["e_large"] - p["e_small"]),
                                     0.0), 1.0)
        mu_v = np.minimum(np.maximum((p["v_large"] - np.abs(vel)) / (p["v_large"] - p["v_small"]),
                                     0.0), 1.0)
        o = mu_e * mu_v
        self.blending = self.blending + ((o > 0) & (o < 1))       # samples inside the zone
        if self.sampled:       # the sampled law only where its gate is open (1b skips it)
            u_to = np.zeros(np.shape(o))
            need = np.flatnonzero(np.reshape(o, -1) < 1)
            if need.size:
                rr = np.broadcast_to(np.asarray(r, dtype=float), np.shape(o)).reshape(-1)
                u_to.reshape(-1)[need] = self.laws[0.0](rr[need],
                                                        np.reshape(y, (-1, 2))[need])
        elif len(self.laws) == 1:      # one look-ahead for all: np.select would copy u_to
            (law,) = self.laws.values()
            u_to = law(r, y)
        else:                  # each member's own look-ahead (every member matches one law)
            u_to = np.select([p["lookahead"] == d for d in self.laws],
                             [law(r, y) for law in self.laws.values()])
        u_pdi = p["Kp"] * e + p["Ki"] * self.z - p["Kd"] * vel
        free = ((np.abs(u_pdi) < 1.0) | (np.sign(e) != np.sign(u_pdi))) & (o > 0)
        self.z = self.z + np.where(free, e * self.dt, 0.0)
        return (1 - o) * u_to + o * u_pdi


def search_two_stage(grid, *, Kp, Kd, X=STEP_SIZES, h=H, overshoot_max=OVERSHOOT_MAX,
                     activity_max=ACTIVITY_MAX, activity_quiet=ACTIVITY_QUIET,
                     blend_min=BLEND_MIN, load=LOAD, load_error_max=LOAD_ERROR_MAX,
                     noise_std=NOISE_STD, seeds=SEEDS):
    """Grid search of the two-stage controller's thresholds, K_i and look-ahead.

    Every candidate runs every move nominal and with a constant load, and (lazily, see
    :func:`_noise_check`) under sensor noise for every seed of `seeds`. It is feasible
    when, on every move,

    * nominal: overshoot <= `overshoot_max`, activity at rest <= `activity_quiet`,
      and the supervisor's gate o_PDI lies strictly between 0 and 1 on at least
      `blend_min` samples (the blend is smooth: the hand-over takes several samples
      instead of acting as a switch);
    * with noise: the mean over the seeds of the activity at rest <= `activity_max`;
    * with the load: steady-state error <= `load_error_max` (a fraction of X). A
      PD rests with the offset load / K_p, so this asks for the integral (K_i > 0).

    The best candidate has the smallest worst ratio t_s / T* over the nominal moves.

    Parameters
    ----------
    grid : mapping
        Axes ``Ki, e_small, e_large, v_small, v_large, lookahead`` (lookahead in time
        units, the same at every h); candidates with e_small >= e_large or v_small >=
        v_large are skipped.
    Kp, Kd : float
        PDI gains (the fair baseline's).

    Returns
    -------
    SearchResult
        ``best`` holds the TwoStageGains fields and ``lookahead`` (time units).
    """
    blend_min = v.integer(blend_min, "blend_min", minimum=0)
    load = v.real(load, "load")
    names = ("Ki", "e_small", "e_large", "v_small", "v_large", "lookahead")
    rows = [c for c in itertools.product(*(np.asarray(grid[n], float) for n in names))
            if c[1] < c[2] and c[3] < c[4]]
    cand = pd.DataFrame(rows, columns=names)
    nx = len(X)

    def factory(**p):
        return BatchTwoStage(Kp=Kp, Kd=Kd, dt=h, **p)

    params = {n: np.repeat(cand[n].to_numpy(), nx) for n in names}
    nominal = factory(**params)
    ratio, over, quiet, _ = evaluate(nominal, len(cand), X=X, h=h)
    blend = nominal.blending.reshape(len(cand), nx).min(axis=1)
    _, _, _, loaded = evaluate(factory(**params), len(cand), X=X, h=h, load=load)
    cand["worst ratio"] = ratio
    cand["max overshoot"] = over
    cand["max activity"] = quiet
    cand["min blend samples"] = blend
    cand["max error (load)"] = loaded
    ok = ((cand["max overshoot"] <= overshoot_max) & (cand["max activity"] <= activity_quiet)
          & (cand["min blend samples"] >= blend_min)
          & (cand["max error (load)"] <= load_error_max))
    _noise_check(cand, list(names), ok, lambda c: ensemble_activity(
        factory, {n: c[n].to_numpy() for n in names}, X=X, h=h, noise_std=noise_std,
        seeds=seeds), activity_max=activity_max)
    return _best(cand, list(names))


def _best(table, names, params=None):
    """Smallest worst ratio; ties (settling times are sample instants) by `names` in order.

    `params` (default `names`) are the columns returned as ``best``."""
    ok = table[table["feasible"]]
    if ok.empty:
        raise ValueError("no candidate of the grid meets the constraints; widen the grid")
    row = ok.sort_values(["worst ratio", *names]).iloc[0]        # lexicographic: stable
    return SearchResult(best={n: float(row[n]) for n in (names if params is None else params)},
                        worst_ratio=float(row["worst ratio"]), table=table)


def gains_from(best, *, Kp, Kd):
    """TwoStageGains and look-ahead (time units) from a two-stage search's ``best``."""
    return TwoStageGains(Kp=Kp, Ki=best["Ki"], Kd=Kd, e_small=best["e_small"],
                         e_large=best["e_large"], v_small=best["v_small"],
                         v_large=best["v_large"]), best["lookahead"]
