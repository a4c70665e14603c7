"""The robot and its task: unicycle kinematics, the route, the contamination field.

Our model, which the paper :cite:`leszczynski2two` leaves open:

* a unicycle moving at constant speed V with turn rate ω, |ω| <= ω_max
  (Siciliano et al. :cite:`siciliano2009robotics`, Sec. 11.2)::

      dp_x/dt = V cos ψ,   dp_y/dt = V sin ψ,   dψ/dt = ω

* the route is the p_x axis (p_y = 0), travelled in +x towards the goal;
* contamination is a sum of Gaussian plumes c(p) beside the route; the
  exposure of a run is the integral of c along the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as v
from ..simulate import NonlinearPlant

__all__ = ["RobotParameters", "ContaminationField", "robot_plant", "unicycle_step",
           "route_distance", "START", "T_FINAL", "SUBSTEPS"]

#: The chapter's start (p_x, p_y, ψ) (m, m, rad): 16 m off the route, facing along it.
START = (4.0, 16.0, 0.0)
#: The chapter's simulation horizon (s): the runs stop at the goal or here.
T_FINAL = 80.0


@dataclass(frozen=True, eq=False)
class RobotParameters:
    """Robot and task constants (our choice; the paper gives none).

    Attributes
    ----------
    speed : float
        Forward speed V (m/s).
    max_turn_rate : float
        ω_max (rad/s); the minimum turning radius is V / ω_max.
    goal : float
        p_x of the goal on the route (m).
    dt : float
        Controller sampling period (s).
    """

    speed: float = 1.0
    max_turn_rate: float = 0.5
    goal: float = 40.0
    dt: float = 0.1

    def __post_init__(self):
        v.positive(self.speed, "speed", what="forward speed, m/s")
        v.positive(self.max_turn_rate, "max_turn_rate", what="rad/s")
        v.real(self.goal, "goal")
        v.positive(self.dt, "dt", what="sampling period, s")



@dataclass(frozen=True, eq=False)
class ContaminationField:
    """Contamination c(p) = sum_j a_j exp(-|p - q_j|^2 / (2 s_j^2)).

    Attributes
    ----------
    centers : ndarray, shape (m, 2)
        Plume centres q_j (m).
    amplitudes : ndarray, shape (m,)
        Peak values a_j.
    spreads : ndarray, shape (m,)
        Plume radii s_j (m).
    """

    centers: np.ndarray = field(default_factory=lambda: np.array(
        [[8.0, 9.0], [18.0, 14.0], [26.0, 6.0], [12.0, -10.0]]))
    amplitudes: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.8, 1.2, 0.9]))
    spreads: np.ndarray = field(default_factory=lambda: np.array([3.5, 4.0, 3.0, 4.0]))

    def __call__(self, px, py):
        """Evaluate c at points (px, py), broadcasting over arrays."""
        px = np.asarray(px, dtype=float)[..., None]
        py = np.asarray(py, dtype=float)[..., None]
        d2 = (px - self.centers[:, 0]) ** 2 + (py - self.centers[:, 1]) ** 2
        return np.sum(self.amplitudes * np.exp(-d2 / (2 * self.spreads ** 2)), axis=-1)

    def on_grid(self, px, py):
        """c at the points (px, py) broadcast to one grid: :meth:`__call__`'s values.

        The planner's fast path (it evaluates a grid of legs at every call): the plumes are
        computed in place on an (m, ...) stack and added one after the other. The
        element-wise operations are :meth:`__call__`'s, and numpy's sum over a last axis
        shorter than 8 adds in order too, so the values are the same to the bit; with 8
        plumes or more (pairwise summation) this is :meth:`__call__` itself.

        Examples
        --------
        >>> f = ContaminationField()
        >>> px, py = np.linspace(0, 30, 6)[:, None], np.linspace(-5, 15, 4)[None, :]
        >>> bool(np.array_equal(f.on_grid(px, py), f(px, py)))
        True
        """
        px, py = np.asarray(px, dtype=float), np.asarray(py, dtype=float)
        m = self.amplitudes.shape[0]
        if not 1 <= m < 8:
            return self(px, py)
        shape = np.broadcast(px, py).shape
        if px.shape != shape:
            px = np.broadcast_to(px, shape)
        col = (m,) + (1,) * len(shape)                   # plume constants against the grid
        # every plume at once, in place: (m, *grid) without temporaries
        d2 = np.subtract(px, self.centers[:, 0].reshape(col))
        np.multiply(d2, d2, out=d2)                      # ** 2
        np.add(d2, np.square(py - self.centers[:, 1].reshape(col)), out=d2)
        np.divide(d2, -(2 * self.spreads ** 2).reshape(col), out=d2)  # -d2/den is d2/-den
        np.exp(d2, out=d2)
        np.multiply(d2, self.amplitudes.reshape(col), out=d2)
        total = d2[0].copy()
        for term in d2[1:]:                              # in order, as numpy's short sum
            np.add(total, term, out=total)
        return total



#: RK4 sub-intervals per sampling period of :func:`robot_plant` (and :func:`unicycle_step`).
SUBSTEPS = 2


def robot_plant(params=None, *, x0=START):
    """The unicycle as a :class:`~twostage.simulate.NonlinearPlant`; y = (p_x, p_y, ψ)."""
    p = params or RobotParameters()
    V = p.speed

    def rhs(x, u):           # a single state (3,) or a batch (B, 3)
        psi = x[..., 2]
        if x.ndim == 1:      # the same values as the batch line, without np.stack's cost
            return np.array([V * np.cos(psi), V * np.sin(psi), u[0]])
        return np.stack([V * np.cos(psi), V * np.sin(psi), u[..., 0]], axis=-1)

    return NonlinearPlant(rhs=rhs, output=lambda x: x.copy(), x0=np.asarray(x0, dtype=float),
                          substeps=SUBSTEPS)


def unicycle_step(params=None):
    """``step(px, py, psi, u) -> (px, py, psi)``: one sampling period of :func:`robot_plant`.

    The fast path of the chapter's loops (a run is thousands of steps of a 3-state
    model): the very operations of :meth:`~twostage.simulate.NonlinearPlant.stepper` (RK4,
    :data:`SUBSTEPS` sub-intervals, u held) on Python floats instead of (3,) arrays, in
    the same order, so the states are the same to the bit: numpy's float64 + and * are
    IEEE double's, as Python's are, and its cos and sin give math's values (on this
    numpy; tests/test_robot.py checks the steps against the simulator's).

    Examples
    --------
    >>> p = RobotParameters()
    >>> x = np.array(START)
    >>> a = robot_plant(p).stepper(p.dt)(x, np.array([0.3]))
    >>> unicycle_step(p)(*START, 0.3) == tuple(a.tolist())
    True
    """
    p = params or RobotParameters()
    V, n = p.speed, SUBSTEPS
    h = p.dt / n
    half, sixth = 0.5 * h, h / 6.0
    cos, sin = math.cos, math.sin

    def step(px, py, psi, u):
        for _ in range(n):                 # simulate._rk4 with robot_plant's rhs, per state
            a1, b1 = V * cos(psi), V * sin(psi)
            psi2 = psi + half * u
            a2, b2 = V * cos(psi2), V * sin(psi2)
            a3, b3 = a2, b2                # stage 3's ψ is stage 2's: psi + (h/2) u again
            psi4 = psi + h * u
            a4, b4 = V * cos(psi4), V * sin(psi4)
            px = px + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            py = py + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            psi = psi + sixth * (u + 2.0 * u + 2.0 * u + u)
        return px, py, psi

    return step



def route_distance(r, y):
    """The supervisor's feature: distance |p_y| from the route (m)."""
    return abs(y[1])



def _wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi
