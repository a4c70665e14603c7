"""Expert examples for Wang–Mendel learning: optimal trajectories to the dock.

The paper says the example trajectories come "from an expert or another working
controller". Ours come from a trajectory optimisation (CasADi, IPOPT) of the very
map of :func:`twostage.truck.model.step`, from the 14 starting states of Wang
and Mendel :cite:`wang1992fuzzy`:

.. math::

    \\min_{\\theta_0 \\dots \\theta_{N-1}} \\sum_{k=1}^{N}
        \\Big[(x_k - 10)^2 + \\big(w_\\varphi (\\varphi_k - 90)\\big)^2\\Big]
        + \\lambda \\sum_{k=0}^{N-1} \\theta_k^2
    \\quad\\text{s.t. eq. (1)},\\ |\\theta_k| \\le 40,\\ 0 \\le x_k \\le 20,

with N = 60 steps, w_phi = 1/15 per degree (15 deg of heading cost as much as
one unit of position, close to the weighting 0.0267 of eq. 2) and a small
lambda = 1e-3 per deg^2. The heading is the unwrapped state, so a start at 270
deg turns through 180 deg, one at -90 deg through 0 deg. Every pair
(x_k, phi_k, theta_k) up to the sample where the truck is parked is one example.

Solving the 14 problems takes a few seconds, so the pairs ship in
``data/expert_examples.npz``; :func:`write_examples` regenerates that file and a
test regenerates one trajectory and compares it with the file.

The public Wang–Mendel examples
-------------------------------
:func:`wang_mendel_examples` reads the 14 desired trajectories (239 pairs) that
reproductions of Wang and Mendel (1992) publish as ``tb1.dat`` ... ``tb14.dat``
(vendored unchanged from ``yrajneesh17/Generating-Fuzzy-Rules-by-Learning-from-Examples-``,
see ``data/README.md``): the examples the paper's authors most likely used. Every
data file is package data, read through :mod:`importlib.resources`.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass
from importlib import resources

import casadi
import numpy as np

from .. import _validate as v
from ..symbolic import CASADI
from .model import PHI_RANGE, TARGET, THETA_MAX, X_RANGE, simulate, step, wrap_heading

__all__ = [
    "WANG_MENDEL_STARTS", "ExpertTrajectory", "ExpertExamples", "optimise_trajectory",
    "expert_examples", "load_examples", "write_examples", "DATA_FILE",
    "examples_from_controller", "WangMendelExamples", "wang_mendel_examples",
    "WANG_MENDEL_FILES",
]

#: The 14 starting states (x, phi in deg) of Wang & Mendel (1992), as the issue lists them.
WANG_MENDEL_STARTS = ((1, 0), (1, 90), (1, -90), (7, 0), (7, 90), (7, 180), (7, -90),
                      (13, 0), (13, 90), (13, 180), (13, 270), (19, 90), (19, 180), (19, 270))

#: Where :func:`write_examples` writes (the source tree); readers use importlib.resources.
DATA_FILE = pathlib.Path(__file__).with_name("data") / "expert_examples.npz"

#: The 14 trajectory files of the public Wang–Mendel examples, in the order of the starts.
WANG_MENDEL_FILES = tuple(f"tb{i}.dat" for i in range(1, 15))


def _data(name):
    """A data file of this package (a Traversable; works from a wheel or a zip too)."""
    return resources.files(__package__).joinpath("data", name)

_PARKED = (0.05, 0.5)     # |x - 10| and |phi - 90| (deg) below which the truck is parked


@dataclass(frozen=True, eq=False)
class ExpertTrajectory:
    """One optimised trajectory.

    Attributes
    ----------
    x, y, phi : ndarray, shape (N + 1,)
        States (phi unwrapped, deg), starting at y = 0.
    theta : ndarray, shape (N,)
        Steering angles (deg).
    cost : float
        Optimal objective value.
    parked : int
        First sample at which |x - 10| < 0.05 and |phi - 90| < 0.5 deg (N if never).
    success : bool
        Whether IPOPT converged.
    message : str
        IPOPT's return status.
    """

    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    cost: float
    parked: int
    success: bool
    message: str


@dataclass(frozen=True, eq=False)
class ExpertExamples:
    """Example pairs (x, phi) -> theta for Wang–Mendel learning.

    Attributes
    ----------
    x, phi, theta : ndarray, shape (m,)
        The pairs; phi wrapped into [-90, 270) deg, theta in deg.
    y : ndarray, shape (m,)
        y of each pair's state (not an input of the rules; for the figures).
    start : ndarray of int, shape (m,)
        Index into `starts` of the trajectory each pair comes from.
    starts : tuple of (float, float)
        The starting states.
    """

    x: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    y: np.ndarray
    start: np.ndarray
    starts: tuple

    def __len__(self):
        return self.x.size


def _guess(x0, phi0, steps):
    """Initial guess: a rollout of a simple heading law (keeps IPOPT in the right basin)."""
    state, xs, us = np.array([x0, 0.0, phi0]), [], []
    for _ in range(steps):
        target = 90.0 - np.clip(6.0 * (10.0 - state[0]), -45.0, 45.0)
        u = float(np.clip(0.5 * (state[2] - target), -THETA_MAX, THETA_MAX))
        xs.append(state)
        us.append(u)
        state = step(state, np.array([u]))
    xs.append(state)
    return np.array(xs).T, np.array(us)


def optimise_trajectory(x0, phi0, *, steps=60, weight_phi=1.0 / 15.0, weight_theta=1e-3,
                        check=True):
    """Optimal steering from (x0, phi0) to the dock state (10, 90 deg) (CasADi + IPOPT).

    Parameters
    ----------
    x0, phi0 : float
        Start (phi0 in deg, unwrapped: 270 turns through 180 deg).
    steps : int
        Horizon N.
    weight_phi : float
        w_phi, per degree of heading error.
    weight_theta : float
        lambda, per deg^2 of steering.
    check : bool
        Raise RuntimeError if IPOPT does not converge (default).

    Returns
    -------
    ExpertTrajectory
    """
    x0 = v.in_range(x0, "x0", *X_RANGE)
    phi0 = v.in_range(phi0, "phi0", *PHI_RANGE)
    steps = v.integer(steps, "steps", minimum=2, what="horizon")
    weight_phi = v.positive(weight_phi, "weight_phi")
    weight_theta = v.nonnegative(weight_theta, "weight_theta")
    opti = casadi.Opti()
    X = opti.variable(3, steps + 1)
    U = opti.variable(1, steps)
    opti.subject_to(X[:, 0] == casadi.vertcat(x0, 0.0, phi0))
    cost = 0
    for k in range(steps):
        opti.subject_to(X[:, k + 1] == step(X[:, k], U[:, k], CASADI))    # eq. (1)
        cost += ((X[0, k + 1] - TARGET[0]) ** 2 + (weight_phi * (X[2, k + 1] - TARGET[1])) ** 2
                 + weight_theta * U[0, k] ** 2)
    opti.subject_to(opti.bounded(-THETA_MAX, U, THETA_MAX))
    opti.subject_to(opti.bounded(X_RANGE[0], X[0, :], X_RANGE[1]))
    opti.minimize(cost)
    guess_x, guess_u = _guess(x0, phi0, steps)
    opti.set_initial(X, guess_x)
    opti.set_initial(U, guess_u[None, :])
    # bound_relax_factor = 0: the map clips theta at +-40; IPOPT must not step past it
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "max_iter": 1000, "bound_relax_factor": 0.0})
    try:
        sol = opti.solve()
        ok, Xv, Uv = True, sol.value(X), np.atleast_1d(sol.value(U))
        value = float(sol.value(cost))
    except RuntimeError as err:
        if check:
            raise RuntimeError(f"IPOPT did not converge from start ({x0}, {phi0}): {err}") from err
        ok, Xv, Uv = False, opti.debug.value(X), np.atleast_1d(opti.debug.value(U))
        value = float(opti.debug.value(cost))
    status = str(opti.stats()["return_status"])
    near = (np.abs(Xv[0] - TARGET[0]) < _PARKED[0]) & (np.abs(Xv[2] - TARGET[1]) < _PARKED[1])
    parked = int(np.argmax(near)) if near.any() else steps
    return ExpertTrajectory(x=Xv[0].copy(), y=Xv[1].copy(), phi=Xv[2].copy(),
                            theta=Uv.reshape(-1).copy(), cost=value, parked=parked, success=ok,
                            message=status)


def expert_examples(starts=WANG_MENDEL_STARTS, **options):
    """Optimise from every start and collect the example pairs (a few seconds).

    Each trajectory contributes its pairs (x_k, phi_k, theta_k) for k up to and
    including the first parked sample (so the parked state (10, 90) -> ~0 appears
    once per trajectory, not as a long tail).

    Parameters
    ----------
    starts : sequence of (x0, phi0)
    **options
        Passed to :func:`optimise_trajectory`.

    Returns
    -------
    ExpertExamples
    """
    starts = tuple((float(a), float(b)) for a, b in starts)
    if not starts:
        raise ValueError("starts must hold at least one (x0, phi0) pair, got none")
    xs, ys, ps, ts, idx = [], [], [], [], []
    for i, (x0, phi0) in enumerate(starts):
        traj = optimise_trajectory(x0, phi0, **options)
        n = min(traj.parked + 1, traj.theta.size)
        xs.append(traj.x[:n])
        ys.append(traj.y[:n])
        ps.append(traj.phi[:n])
        ts.append(traj.theta[:n])
        idx.append(np.full(n, i))
    return ExpertExamples(x=np.concatenate(xs), phi=wrap_heading(np.concatenate(ps)),
                          theta=np.concatenate(ts), y=np.concatenate(ys),
                          start=np.concatenate(idx), starts=starts)


def examples_from_controller(controller, starts=WANG_MENDEL_STARTS, *, max_steps=60):
    """Example pairs recorded from another working controller (the paper's alternative).

    Each start is simulated up to the dock line (or `max_steps`); every sample
    (x_k, phi_k, theta_k) becomes a pair, x clipped to [0, 20].

    Examples
    --------
    >>> from twostage.truck.method import geometric_controller
    >>> ex = examples_from_controller(geometric_controller(), [(10.0, 90.0)])
    >>> len(ex), float(abs(ex.theta).max())
    (31, 0.0)
    """
    starts = tuple((float(a), float(b)) for a, b in starts)
    if not starts:
        raise ValueError("starts must hold at least one (x0, phi0) pair, got none")
    x0, phi0 = np.array(starts).T
    run = simulate(controller, x0, phi0, max_steps=max_steps)
    ok = np.isfinite(run.x) & np.isfinite(run.theta)
    start = np.broadcast_to(np.arange(len(starts))[:, None], ok.shape)[ok]
    return ExpertExamples(x=np.clip(run.x[ok], *X_RANGE), phi=wrap_heading(run.phi[ok]),
                          theta=run.theta[ok], y=run.y[ok], start=start.copy(), starts=starts)


def write_examples(path=DATA_FILE, **options):
    """Regenerate the shipped example file (``data/expert_examples.npz``)."""
    ex = expert_examples(**options)
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, x=ex.x, phi=ex.phi, theta=ex.theta, y=ex.y, start=ex.start,
             starts=np.array(ex.starts, dtype=float))
    return ex


def load_examples(path=None):
    """The shipped expert examples (from the 14 Wang–Mendel starts).

    Parameters
    ----------
    path : path-like, optional
        Read this file instead of the package's ``data/expert_examples.npz``.

    Examples
    --------
    >>> ex = load_examples()
    >>> len(ex.starts), bool(np.all(np.abs(ex.theta) <= 40.0 + 1e-9))
    (14, True)
    """
    source = _data(DATA_FILE.name) if path is None else pathlib.Path(path)
    with source.open("rb") as handle, np.load(handle) as data:
        starts = tuple((float(a), float(b)) for a, b in data["starts"])
        return ExpertExamples(x=data["x"].copy(), phi=data["phi"].copy(),
                              theta=data["theta"].copy(), y=data["y"].copy(),
                              start=data["start"].astype(int),
                              starts=starts)


@dataclass(frozen=True, eq=False)
class WangMendelExamples:
    """The public Wang–Mendel example pairs: 14 desired trajectories, 239 pairs.

    Unpacks as ``x, phi, theta = wang_mendel_examples()``.

    Attributes
    ----------
    x : ndarray, shape (239,)
        Position of the rear of the truck.
    phi : ndarray, shape (239,)
        Heading (deg) as in the files, *not* wrapped: the trajectories from 270 deg
        run 270 -> 90, those from -90 deg run -90 -> 90.
    theta : ndarray, shape (239,)
        Steering angle (deg) the expert applied in that state.
    trajectory : ndarray of int, shape (239,)
        Index 0 ... 13 of the file (``tb1.dat`` ... ``tb14.dat``) each pair comes from.
    """

    x: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    trajectory: np.ndarray

    def __iter__(self):
        return iter((self.x, self.phi, self.theta))

    def __len__(self):
        return self.x.size

    @property
    def starts(self):
        """(x, phi) of the first pair of every trajectory: the 14 starts (deg)."""
        first = np.r_[0, np.flatnonzero(np.diff(self.trajectory)) + 1]
        return tuple((float(self.x[i]), float(self.phi[i])) for i in first)


def wang_mendel_examples():
    """The public Wang–Mendel training data (package data, 14 files, 239 pairs).

    Returns
    -------
    WangMendelExamples
        Unpacks as ``(x, phi, theta)``; ``.trajectory`` tells the file of each pair.

    Notes
    -----
    Each file ``tb<k>.dat`` holds one desired trajectory as rows
    ``x  phi(deg)  theta(deg)``, from one of the 14 starts of Wang and Mendel
    :cite:`wang1992fuzzy` to the dock, each ending parked (eps_c < 0.4 of eq. 2).
    The rows were written with eq. (1) and b = 4 but rounded and smoothed by hand:
    the first step of ``tb1.dat``, (1, 0 deg) with theta = -19 deg, turns the
    heading by arcsin(2 sin 19 deg / 4) = 9.37 deg, the second row's 9.37 deg,
    while other steps depart from eq. (1) by up to a unit of x. Source, licence
    and columns: ``data/README.md``.

    Examples
    --------
    >>> x, phi, theta = wang_mendel_examples()
    >>> len(x), float(phi.min()), float(phi.max())
    (239, -90.0, 270.0)
    >>> wang_mendel_examples().starts[:3]
    ((1.0, 0.0), (1.0, 90.0), (1.0, -90.0))
    """
    xs, ps, ts, idx = [], [], [], []
    for k, name in enumerate(WANG_MENDEL_FILES):
        with _data(name).open("r") as handle:
            rows = np.loadtxt(handle, ndmin=2)
        if rows.shape[1] != 3:
            raise ValueError(f"{name} must hold three columns (x, phi, theta), got "
                             f"{rows.shape[1]}")
        xs.append(rows[:, 0])
        ps.append(rows[:, 1])
        ts.append(rows[:, 2])
        idx.append(np.full(rows.shape[0], k))
    return WangMendelExamples(x=np.concatenate(xs), phi=np.concatenate(ps),
                              theta=np.concatenate(ts), trajectory=np.concatenate(idx))
