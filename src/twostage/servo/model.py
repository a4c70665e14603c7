"""The normalised position servo (paper eq. 3), its phase trajectories and switching curve.

The plant is written once, as :func:`servo_rhs` with the operations namespace
of :mod:`twostage.symbolic`, so the sampled-data simulator (numpy) and the
minimum-time optimiser (CasADi) integrate the same equations.

Notation
--------
=========  ==========================================  =============  ==========
package    paper                                       unit           equation
=========  ==========================================  =============  ==========
``x``      x, position (the controlled angle alpha)    normalised     (3)
``y``      y, velocity dx/dtau                         normalised     (3)
``u``      u, control, ``|u| <= u_max``                normalised     (3)
``tau``    time constant of the motor (1 in (3))       normalised     (3)
``gamma``  switching curve, here ``x = -gamma(y)``     normalised     (5)
=========  ==========================================  =============  ==========

Sign convention. The state is (position x, velocity y) and the target is the
origin; a move of size X starts at (-X, 0). Integrating (4) through the origin
gives the curve x = -sgn(y) (|y| - ln(1 + |y|)): the *negative* of the paper's
gamma in (5) (see :func:`switching_curve`).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.special import lambertw

from .. import _validate as v
from ..simulate import NonlinearPlant
from ..symbolic import NUMPY

__all__ = ["TAU", "U_MAX", "H", "servo_rhs", "servo_output", "servo_plant", "switching_curve",
           "switching_function", "phase_trajectory", "minimum_time_analytic",
           "settling_time_bound", "optimal_move", "OptimalMove"]

#: The motor's time constant in the normalised eq. (3) of the paper (time unit = tau).
TAU = 1.0
#: The control limit of eq. (3), |u| <= U_MAX (normalised).
U_MAX = 1.0
#: The chapter's sampling period h (time units): every sampled controller's default.
H = 0.05


def servo_rhs(x, u, ops=NUMPY, *, tau=TAU):
    """Right-hand side of paper eq. (3): d(x, y)/dt = (y, (u - y) / tau).

    Parameters
    ----------
    x : array_like
        State (position, velocity), shape (2,) or (B, 2) (numpy), or a (2, 1)
        CasADi SX/MX.
    u : array_like
        Control, shape (1,), (B, 1) or a CasADi scalar.
    ops : namespace
        :data:`twostage.symbolic.NUMPY` (default) or :data:`twostage.symbolic.CASADI`.
    tau : float
        Time constant of the motor; 1 in the normalised eq. (3). The mismatch
        study runs plants with ``tau = 0.8`` and ``1.2`` against a model with 1.

    Examples
    --------
    >>> servo_rhs(np.array([0.0, 0.5]), np.array([1.0]))
    array([0.5, 0.5])
    """
    position, velocity = ops.unpack(x)
    (control,) = ops.unpack(u)
    return ops.pack(velocity, (control - velocity) / tau)        # paper eq. (3)


def servo_output(x):
    """Measured output: position and velocity, both (the supervisor needs the velocity)."""
    return np.asarray(x, dtype=float)


def _gained_rhs(x, u, ops=NUMPY, *, tau=TAU, gain=1.0):
    """servo_rhs with the actuator gain `gain` on the control."""
    return servo_rhs(x, u * gain, ops, tau=tau)


def servo_plant(*, tau=TAU, substeps=4, gain=1.0):
    """The servo as a :class:`twostage.simulate.NonlinearPlant` (RK4, `substeps` per sample).

    Parameters
    ----------
    tau : float
        Plant time constant (1 = the nominal model of eq. 3).
    gain : float
        Actuator gain: the motor receives gain * u (1 = nominal; the model assumes 1).
    substeps : int
        RK4 sub-intervals per sampling period. The input is constant over a hold
        interval and the plant is linear there, so the RK4 error per step is
        O((h/substeps)^5): 4 substeps at h = 0.05 give ~1e-10 (tested against the
        exact solution).

    Returns
    -------
    twostage.simulate.NonlinearPlant
    """
    tau = v.positive(tau, "tau", what="plant time constant")
    gain = v.positive(gain, "gain", what="actuator gain")
    rhs = (functools.partial(servo_rhs, tau=tau) if gain == 1.0 else
           functools.partial(_gained_rhs, tau=tau, gain=gain))
    return NonlinearPlant(rhs, servo_output, np.zeros(2), substeps=substeps)


def switching_curve(y, *, u_max=U_MAX, tau=TAU):
    """Position on the switching curve at velocity `y`: the trajectories of (4) through 0.

    .. math:: x = -\\operatorname{sgn}(y)\\,\\tau\\,u_{\\max}
              \\left(\\frac{|y|}{u_{\\max}} - \\ln\\left(1 + \\frac{|y|}{u_{\\max}}\\right)\\right)

    For y > 0 it is the u = -u_max trajectory that ends at the origin, for y < 0
    the u = +u_max one. With tau = u_max = 1 this is -gamma(y) of paper eq. (5):
    the paper's curve has the opposite sign.

    Examples
    --------
    >>> round(float(switching_curve(0.5)), 12)
    -0.094534891892
    """
    u_max = v.positive(u_max, "u_max", what="control limit |u| <= u_max")
    tau = v.positive(tau, "tau", what="model time constant")
    return _switching_curve(y, u_max, tau)


def _switching_curve(y, u_max, tau):
    """:func:`switching_curve` without its checks: for laws that checked u_max and tau
    once, and call this at every sample."""
    a = np.abs(np.asarray(y, dtype=float)) / u_max
    return -np.sign(y) * tau * u_max * (a - np.log1p(a))         # (4) through (0, 0)


def switching_function(x, y, *, u_max=U_MAX, tau=TAU):
    """s = x - switching_curve(y): negative left of the curve (u = +u_max), positive right."""
    return np.asarray(x, dtype=float) - switching_curve(y, u_max=u_max, tau=tau)


def phase_trajectory(x0, y0, u, y):
    """Position x along the phase trajectory of (3) from (x0, y0) with constant u = +-1 (eq. 4).

    Parameters
    ----------
    x0, y0 : float
        Start of the trajectory.
    u : {+1, -1}
        The control held constant.
    y : array_like
        Velocities at which to evaluate x; between y0 and the asymptote y = u.

    Examples
    --------
    >>> float(phase_trajectory(0.0, 0.0, 1, -0.5))
    0.09453489189183562
    """
    if u not in (1, -1):
        raise ValueError(f"u must be +1 or -1 (bang-bang control of eq. 4), got {u!r}")
    x0 = v.real(x0, "x0")
    y0 = v.real(y0, "y0")
    y = np.asarray(y, dtype=float)
    if u == 1:
        return x0 + (y0 - y) - np.log((1 - y) / (1 - y0))        # paper eq. (4), u = +1
    return x0 + (y0 - y) + np.log((1 + y) / (1 + y0))            # paper eq. (4), u = -1


def minimum_time_analytic(x0, y0=0.0, *, tau=TAU):
    """Minimum time from (x0, y0) to the origin for the servo with |u| <= 1.

    One switch on the curve. Left of the curve (s < 0) the control is +1 until the
    velocity y1 = sqrt(1 - (1 - y0) e^(x0 + y0)), then -1 (right of it, by symmetry):

    .. math:: T = \\ln\\frac{1 - y_0}{1 - y_1} + \\ln(1 + y_1),

    which for a rest-to-rest move of size X (x0 = -X, y0 = 0) is
    T*(X) = X + 2 ln(1 + sqrt(1 - e^(-X))). A time constant tau rescales time and
    position (t' = t / tau, x' = x / tau): T_tau(x0, y0) = tau T_1(x0 / tau, y0).

    Parameters
    ----------
    x0, y0 : float
        Start; |y0| < 1 (the velocity the servo can hold at |u| = 1).
    tau : float
        Time constant of the plant (1 in eq. 3).

    Examples
    --------
    >>> round(minimum_time_analytic(-1.0), 6)
    2.170077
    """
    x0 = v.real(x0, "x0", what="start position")
    y0 = v.real(y0, "y0", what="start velocity")
    if not math.isfinite(x0):
        raise ValueError(f"x0 must be finite, got {x0!r}")
    if not abs(y0) < 1:
        raise ValueError(f"y0 must satisfy |y0| < 1 (the velocity limit of eq. 3), got {y0!r}")
    tau = v.positive(tau, "tau", what="plant time constant")
    if tau != 1.0:
        return tau * minimum_time_analytic(x0 / tau, y0)
    s = float(switching_function(x0, y0))
    if s > 0:                                                     # mirror (x, y, u) -> -(x, y, u)
        x0, y0 = -x0, -y0
    q = min(1.0, (1.0 - y0) * math.exp(x0 + y0))                 # 1 - y1^2
    y1 = math.sqrt(1.0 - q)
    # 1 - y1 = q / (1 + y1): no cancellation (1 - y1 rounds to 0 for moves beyond ~37)
    return math.log((1.0 - y0) * (1.0 + y1) / q) + math.log1p(y1)


def _stopping_distance_inverse(c):
    """The velocity y > 0 whose braking distance at u = -1, y - ln(1 + y), is c > 0.

    With z = 1 + y: z e^(-z) = e^(-(1 + c)), z > 1, so z = -W_(-1)(-e^(-(1 + c))) on
    the lower branch of Lambert's W (scipy.special.lambertw): closed form, no root search.
    """
    return float(-1.0 - lambertw(-math.exp(-1.0 - c), k=-1).real)


def _accelerating_time(distance):
    """The time t > 0 in which u = +1 from rest covers `distance` > 0: t - 1 + e^(-t) = d.

    With q = t - (1 + d): q e^q = -e^(-(1 + d)), q in (-1, 0), so q = W_0(-e^(-(1 + d))).
    """
    return float(1.0 + distance + lambertw(-math.exp(-1.0 - distance)).real)   # W_0


def settling_time_bound(X, *, band=0.02, tau=TAU):
    r"""Shortest time in which ANY control |u| <= 1 can settle a move of size X in the band.

    A lower bound on the settling time of every controller, sampled or not: the
    position must be in [X (1 - band), X (1 + band)] from t_s on. In the error
    coordinates of :func:`switching_curve` (target 0, start (-X, 0), half-width
    w = band X), the states from which *some* admissible control keeps |x| <= w for
    ever are, for y >= 0, those with x >= -w and x + (y - ln(1 + y)) <= w (brake
    at u = -1 and stop inside). Along any trajectory with y >= 0,

    .. math:: \frac{d}{dt}\bigl(x + y - \ln(1 + y)\bigr) = \frac{y (1 + u)}{1 + y} \ge 0,

    so the trajectory can never cross the braking curve back into that set: it
    must enter through the edge x = -w with y <= y_c, where y_c - ln(1 + y_c) = 2w.
    Below the braking curve the fastest velocity profile is u = +1 and then the
    braking curve itself, so the bound is the time of the time-optimal move to
    (w, 0) less the braking time from the corner (-w, y_c), ln(1 + y_c); or, when
    the u = +1 arc from rest meets the edge before it meets the braking curve
    (large X), the time of that arc to x = -w.

    Parameters
    ----------
    X : float
        Move size (> 0).
    band : float
        Half-width of the settling band as a fraction of X (0.02: the 2 % band).
    tau : float
        Plant time constant (time and position scale with it).

    Returns
    -------
    float

    Examples
    --------
    >>> round(settling_time_bound(5.0) / minimum_time_analytic(-5.0), 3)
    0.926
    """
    X = v.positive(X, "X", what="move size")
    band = v.positive(band, "band", what="half-width of the settling band (fraction of X)")
    if not band < 1:
        raise ValueError(f"band must be below 1 (a fraction of X), got {band!r}")
    tau = v.positive(tau, "tau", what="plant time constant")
    if tau != 1.0:
        return tau * settling_time_bound(X / tau, band=band)
    w = band * X
    y_c = _stopping_distance_inverse(2.0 * w)          # corner (-w, y_c) of the safe set
    y_1 = math.sqrt(1.0 - math.exp(-(X + w)))          # switch velocity of the move to (w, 0)
    if y_c < y_1:                                      # the braking curve reaches the edge
        return minimum_time_analytic(-(X + w)) - math.log1p(y_c)
    return _accelerating_time(X - w)                    # u = +1 from rest to x = -w


class OptimalMove:
    """The analytic time-optimal rest-to-rest move of size X (u = +1, then -1).

    Attributes
    ----------
    X : float
        Move size (start (-X, 0), target the origin).
    T : float
        Minimum time T*(X).
    t_switch : float
        Switch time -ln(1 - y1).
    y_switch : float
        Velocity at the switch, sqrt(1 - e^(-X)).
    """

    def __init__(self, X):
        self.X = v.positive(X, "X", what="move size")
        self.y_switch = math.sqrt(-math.expm1(-self.X))
        self.t_switch = -math.log1p(-self.y_switch)
        self.T = self.X + 2.0 * math.log1p(self.y_switch)

    def state(self, t):
        """Position and velocity at times t (array), shape (2, n): the start before 0, at
        rest in the origin after T."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.T)
        t1 = self.t_switch
        s = np.maximum(t - t1, 0.0)                              # time since the switch
        y_acc = -np.expm1(-np.minimum(t, t1))                    # u = +1 from rest
        x_acc = -self.X + np.minimum(t, t1) - y_acc
        y = np.where(t <= t1, y_acc, -1.0 + (1.0 + self.y_switch) * np.exp(-s))   # u = -1
        x = x_acc + (-s + (1.0 + self.y_switch) * -np.expm1(-s))  # the second term is 0 at s = 0
        return np.stack([x, y])

    def control(self, t):
        """Optimal control at times t: +1 before the switch, -1 after, 0 at rest."""
        t = np.asarray(t, dtype=float)
        return np.where(t < self.t_switch, 1.0, np.where(t < self.T, -1.0, 0.0))


def optimal_move(X):
    """The analytic time-optimal move of size X (see :class:`OptimalMove`)."""
    return OptimalMove(X)
