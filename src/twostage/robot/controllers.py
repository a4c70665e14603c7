"""The two stages and their supervisor (the method of the chapter).

Stage 1, :class:`ApproachController`, plans at every call: it scores a grid of
candidate entry points on the route by the exposure of the straight leg to
each, plus the remaining route length, and steers towards the best. It is
deliberately the expensive controller (a grid of M candidates times K
quadrature points per leg). Stage 2, :class:`RouteFollower`, is a cheap linear
law ω = -k_y p_y - k_ψ ψ (saturated), good near the route and useless far
from it: with a large offset it saturates and the robot circles forever.
The supervisor (:func:`make_supervisor`) weighs them on the distance to the
route, in structure 1a or 1b of :cite:`leszczynski2two` (:func:`make_structure`).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _validate as v
from ..supervisor import (
    CrispSwitch,
    FuzzyBlend,
    GatedStructure,
    ParallelStructure,
    SigmoidBlend,
    ramp_down,
    ramp_up,
)
from .model import ContaminationField, RobotParameters, _wrap, route_distance

__all__ = ["SUPERVISORS", "ApproachController", "RouteFollower", "DirectController",
           "make_supervisor", "make_structure"]


#: Supervisor kinds understood by :func:`make_supervisor`.
SUPERVISORS = ("crisp", "fuzzy", "sigmoid", "sigmoid-cutoff")
#: The chapter's blending zone [NEAR, FAR] on the distance to the route (m): within NEAR
#: only the follower acts, beyond FAR only the approach controller (Sec. "The design step").
NEAR = 2.0
FAR = 6.0



class ApproachController:
    """Stage 1: steer towards the least-exposed entry point on the route.

    Parameters
    ----------
    field : ContaminationField
    params : RobotParameters
    candidates : int
        M, entry points tried on the route ahead of the robot.
    quadrature : int
        K, points per straight leg used to integrate the exposure.
    horizon : float
        How far ahead along the route candidates are placed (m).
    exposure_weight : float
        Metres of route one unit of exposure is worth.
    gain : float
        Heading-error gain of the steering law (1/s).
    """

    def __init__(self, field, params=None, *, candidates=60, quadrature=40, horizon=30.0,
                 exposure_weight=20.0, gain=2.0):
        self.field = field
        self.params = params or RobotParameters()
        self.candidates = v.integer(candidates, "candidates", minimum=1)
        self.quadrature = v.integer(quadrature, "quadrature", minimum=2)
        self.horizon = v.positive(horizon, "horizon", what="m")
        self.exposure_weight = v.nonnegative(exposure_weight, "exposure_weight")
        self.gain = v.positive(gain, "gain", what="1/s")
        self._s = np.linspace(0.0, 1.0, self.quadrature)
        # entry_point's constant arrays, made once (it runs at every sample): the candidate
        # offsets, the legs' p_y profile and the trapezoid rule's steps (np.trapezoid's d)
        self._offsets = np.linspace(2.0, self.horizon, self.candidates)
        self._fall = (1.0 - self._s)[None, :]
        self._ds = np.diff(self._s)[None, :]
        self._increasing = bool(np.all(np.diff(self._offsets) >= 0))

    def entry_point(self, px, py):
        """Best entry point x_e on the route for a robot at (px, py)."""
        xe = np.minimum(px + self._offsets, self.params.goal)
        if self._increasing:
            # the legs past the first to x_e = goal repeat it exactly, and np.argmin takes
            # the first of equal costs: those legs cannot change the choice, skip them
            xe = xe[:int(np.searchsorted(xe, self.params.goal)) + 1]
        dx = xe - px
        lx = np.multiply(dx[:, None], self._s[None, :])
        np.add(px, lx, out=lx)                                  # (M, K) leg samples
        ly = py * self._fall                                    # (1, K): p_y along every leg
        length = np.hypot(dx, py)
        if isinstance(self.field, ContaminationField):
            c = self.field.on_grid(lx, ly)                      # the same values, faster
        else:
            c = self.field(lx, ly)
        # np.trapezoid(c, self._s, axis=1), written out with its own operations in place
        mid = np.add(c[:, 1:], c[:, :-1])
        np.multiply(self._ds, mid, out=mid)
        np.divide(mid, 2.0, out=mid)
        exposure = mid.sum(axis=1) * length
        cost = length + self.params.goal - xe + self.exposure_weight * exposure
        return float(xe[int(np.argmin(cost))])

    def __call__(self, r, y):
        px, py, psi = y
        xe = self.entry_point(px, py)
        desired = math.atan2(-py, xe - px)
        return self.gain * _wrap(desired - psi)



class RouteFollower:
    """Stage 2: linear route following ω = -k_y p_y - k_ψ ψ, saturated at ω_max.

    Near the route the closed loop is linear, with characteristic polynomial
    s² + k_ψ s + k_y V (gains chosen for ζ ≈ 0.9, ω_n ≈ 0.55 rad/s by default).
    """

    def __init__(self, params=None, *, k_y=0.3, k_psi=1.0):
        self.params = params or RobotParameters()
        self.k_y = v.positive(k_y, "k_y", what="1/(m s)")
        self.k_psi = v.positive(k_psi, "k_psi", what="1/s")

    def __call__(self, r, y):
        """Turn rate for one output y = (p_x, p_y, ψ), or a batch y of shape (B, 3)."""
        m = self.params.max_turn_rate
        if isinstance(y, tuple):          # one sample as floats: np.clip's values, no arrays
            w = -self.k_y * y[1] - self.k_psi * _wrap(y[2])
            return float(-m if w < -m else m if w > m else w)
        y = np.asarray(y, dtype=float)
        w = -self.k_y * y[..., 1] - self.k_psi * _wrap(y[..., 2])
        w = np.clip(w, -m, m)
        return float(w) if w.ndim == 0 else w


class DirectController:
    """The classic single controller: steer straight at the goal, ignoring the route.

    ω = k (atan2(-p_y, x_goal - p_x) - ψ), saturated: the shortest path, which
    crosses whatever contamination lies on the straight line. It is the
    "classic controller" the paper contrasts with the two-stage one.
    """

    def __init__(self, params=None, *, gain=2.0):
        self.params = params or RobotParameters()
        self.gain = v.positive(gain, "gain", what="1/s")

    def __call__(self, r, y):
        px, py, psi = y
        desired = math.atan2(-py, self.params.goal - px)
        m = self.params.max_turn_rate
        return min(max(self.gain * _wrap(desired - psi), -m), m)



def make_supervisor(kind="fuzzy", *, near=NEAR, far=FAR):
    """The supervisor O on the distance to the route, of a given kind.

    Weights are ordered (approach, follow). Within `near` metres of the route
    only the follower acts; beyond `far` only the approach controller.

    Parameters
    ----------
    kind : {"crisp", "fuzzy", "sigmoid", "sigmoid-cutoff"}
        "crisp" switches at (near + far)/2; "fuzzy" blends linearly between
        `near` and `far`; "sigmoid" blends with a sigmoid centred at
        (near + far)/2 and width (far - near)/8; "sigmoid-cutoff" zeroes
        weights below 1 %.
    near, far : float
        The edges of the blending zone (m), 0 <= near < far.

    References
    ----------
    .. [1] L. Leszczyński and J. Pułaczewski, "Dwuetapowe algorytmy sterowania",
       Pomiary Automatyka Robotyka (``leszczynski2two``).
    """
    kind = v.choice(kind, "kind", SUPERVISORS)
    near = v.nonnegative(near, "near", what="m")
    far = v.positive(far, "far", what="m")
    if not near < far:
        raise ValueError(f"near must be less than far, got near={near!r}, far={far!r}")
    mid = 0.5 * (near + far)
    if kind == "crisp":
        return CrispSwitch(route_distance, [mid], order=(1, 0))
    if kind == "fuzzy":
        return FuzzyBlend(route_distance, [ramp_up(near, far), ramp_down(near, far)])
    cutoff = 0.01 if kind == "sigmoid-cutoff" else 0.0
    # SigmoidBlend weighs (low z, high z); with z = -distance that is (approach, follow).
    return SigmoidBlend(lambda r, y: -route_distance(r, y), -mid, (far - near) / 8,
                        cutoff=cutoff)



def make_structure(structure="1b", kind="fuzzy", *, field=None, params=None, near=NEAR,
                   far=FAR):
    """Approach and follow controllers under a supervisor, as structure 1a or 1b.

    References
    ----------
    .. [1] L. Leszczyński and J. Pułaczewski, "Dwuetapowe algorytmy sterowania",
       Pomiary Automatyka Robotyka (``leszczynski2two``).
    """
    structure = v.choice(structure, "structure", ("1a", "1b"))
    params = params or RobotParameters()
    field = field if field is not None else ContaminationField()
    controllers = [ApproachController(field, params), RouteFollower(params)]
    supervisor = make_supervisor(kind, near=near, far=far)
    if structure == "1a":
        return ParallelStructure(controllers, supervisor)
    return GatedStructure(controllers, supervisor)
