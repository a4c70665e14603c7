"""Controllers of the servo chapter: bang-bang, saturated PD, PDI and the two-stage blend.

Every controller is called as ``controller(r, y)`` by
:func:`twostage.simulate.simulate_loop` / :func:`~twostage.simulate.simulate_batch`,
with r the target position and y the measured (position, velocity): shape (2,)
for one run, (B, 2) for a batch. Each returns the *request*; the loop owns the
limit |u| <= u_max (``u_limits``).

=======================  =============================================  ================
controller               law                                            paper
=======================  =============================================  ================
:class:`TimeOptimalLaw`  u = -u_max sgn(s), s = (x - r) - x_c(y)         eqs. (5)-(6),
                         (on the curve, s = 0: u = -u_max sgn(y))       corrected
:class:`SaturatedPD`     u = sat(K_p (r - x) - K_d y)                   (baseline)
:class:`PDI`             u = K_p e + K_i int e dt - K_d y               "regulator PDI"
:func:`two_stage`        structure 1b: o_TO u_TO + o_PDI u_PDI,          Fig. 6
                         o_PDI = mu_small(|e|) mu_small(|y|) (fuzzy)
=======================  =============================================  ================

The PDI's derivative acts on the *measured velocity* y (the servo measures it),
not on a differenced position: that is why it is not :class:`twostage.pid.DiscretePID`,
which differentiates its measurement.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..fuzzy import Partition, RuleBase, left_shoulder, right_shoulder
from ..supervisor import FuzzyBlend, GatedStructure
from .model import TAU, U_MAX, H, _switching_curve

__all__ = ["TimeOptimalLaw", "SampledTimeOptimalLaw", "zoh_model", "PaperLaw", "SaturatedPD",
           "PDI", "TwoStageGains",
           "TwoStageController", "servo_supervisor", "supervisor_rules", "two_stage", "TWO_STAGE",
           "TWO_STAGE_LOOKAHEAD", "FAIR_PD", "HIGH_GAIN_PD"]


def _split(y):
    y = np.asarray(y, dtype=float)
    if y.shape[-1] != 2:
        raise ValueError(f"y must hold (position, velocity) on its last axis, got shape {y.shape}")
    return y[..., 0], y[..., 1]


class TimeOptimalLaw:
    """The time-optimal switching law (paper eqs. 5-6 with the sign and inequality corrected).

    u = -u_max sgn(s) with s = (x - r) - x_c(y) and x_c the switching curve
    (:func:`twostage.servo.model.switching_curve`): +u_max left of the curve,
    -u_max right of it, and on the curve (s = 0) the control that follows it,
    -u_max sgn(y) (0 at the target itself). Stateless.

    Parameters
    ----------
    u_max : float
        Control limit the curve is built for (> 0).
    tau : float
        The *model's* time constant (1 in eq. 3); the plant's may differ.
    lookahead : float
        Prediction time d >= 0 (0: the plain law). With d > 0 the law switches
        already when the state, continued with the present control for d (first
        order: x + d y, y + d (u - y) / tau), would lie across the curve: a sampled
        law then switches up to d earlier instead of up to one period late.

    Examples
    --------
    >>> law = TimeOptimalLaw()
    >>> law(1.0, [0.0, 0.0]), law(1.0, [0.95, 0.5]), law(0.0, [0.0, 0.0])
    (1.0, -1.0, 0.0)
    """

    def __init__(self, *, u_max=U_MAX, tau=TAU, lookahead=0.0):
        self.u_max = v.positive(u_max, "u_max", what="control limit |u| <= u_max")
        self.tau = v.positive(tau, "tau", what="model time constant")
        self.lookahead = v.nonnegative(lookahead, "lookahead", what="prediction time")

    def _s(self, r, x, vel):
        # switching_function without re-checking u_max and tau (checked in __init__)
        return np.asarray(x - r, dtype=float) - _switching_curve(vel, self.u_max, self.tau)

    def __call__(self, r, y, members=None):
        x, vel = _split(y)
        r = np.asarray(r, dtype=float)
        s = self._s(r, x, vel)
        u = -self.u_max * np.where(s != 0, np.sign(s), np.sign(vel)) + 0.0   # (6), corrected
        if self.lookahead > 0:            # switch now if the state will cross within `lookahead`
            d = self.lookahead
            s_ahead = self._s(r, x + d * vel, vel + d * (u - vel) / self.tau)
            u = np.where(np.sign(s_ahead) == np.sign(s), u, -u)
        return float(u) if u.ndim == 0 else u


def zoh_model(h, *, tau=TAU):
    """Exact ZOH discretisation of eq. (3), z = (x, y), u held over a period h.

    z(h) = A z(0) + B u with A = [[1, tau (1 - q)], [0, q]], B = [h - tau (1 - q), 1 - q],
    q = exp(-h / tau).

    Examples
    --------
    >>> A, B = zoh_model(0.05)
    >>> round(float(A[1, 1]), 6), round(float(B[1]), 6)     # exp(-h), 1 - exp(-h)
    (0.951229, 0.048771)
    """
    h = v.positive(h, "h", what="sampling period")
    tau = v.positive(tau, "tau", what="model time constant")
    q = np.exp(-h / tau)
    return (np.array([[1.0, tau * (1 - q)], [0.0, q]]),
            np.array([h - tau * (1 - q), 1 - q]))


class SampledTimeOptimalLaw:
    """The time-optimal law made exact on the sample grid (a named variant, not the paper's).

    The plain law (:class:`TimeOptimalLaw`) can switch only at a sample instant, so a
    sampled loop switches up to one period late and lands beside the target; on a
    small move (T* of a few periods) the miss is of the size of the 2 % band. This
    law computes one held request per sample from the exact ZOH model
    (:func:`zoh_model`) instead:

    * **landing**: if the two-sample dead-beat requests (u_1, u_2) that bring the
      model's state exactly to the target, [A B, B] (u_1, u_2) = -A^2 (x - r, y),
      both lie within +-u_max, apply u_1;
    * **switch inside the period**: else, if the bang u = -u_max sgn(s) would carry the
      state across the switching curve before the next sample, apply the held u in
      [-u_max, u_max] whose next state lies on the curve (s is increasing in u:
      bisection to machine precision);
    * otherwise the bang u = -u_max sgn(s) (on the curve, -u_max sgn(y)).

    On the model a rest-to-rest move then follows the curve from a sample instant and
    stops on the target at a sample instant. Stateless; a batch runs member-wise.

    Parameters
    ----------
    dt : float
        Sampling period h (the model is discretised with it).
    u_max, tau : float
        The control limit and the *model's* time constant.

    Examples
    --------
    >>> law = SampledTimeOptimalLaw(dt=0.05)
    >>> law(1.0, [0.0, 0.0]), law(0.0, [0.0, 0.0])   # far: full drive; on target: rest
    (1.0, 0.0)
    """

    _NEWTON = 12              # safeguarded Newton steps: quadratic, well past 1e-15

    def __init__(self, *, dt, u_max=U_MAX, tau=TAU):
        self.dt = v.positive(dt, "dt", what="sampling period h")
        self.u_max = v.positive(u_max, "u_max", what="control limit |u| <= u_max")
        self.tau = v.positive(tau, "tau", what="model time constant")
        self.A, self.B = zoh_model(self.dt, tau=self.tau)
        self.land = np.linalg.inv(np.column_stack([self.A @ self.B, self.B])) @ (
            self.A @ self.A)

    def _s(self, x, y):
        """The switching function (:func:`~twostage.servo.model.switching_function`) and
        its slope along u for the next state x + B_x u, y + B_y u (no argument checks:
        called at every sample)."""
        a = np.abs(y) / self.u_max
        s = x + np.sign(y) * self.tau * self.u_max * (a - np.log1p(a))
        return s, self.B[0] + self.tau * a / (1 + a) * self.B[1]

    def _on_curve(self, zc, bang):
        """The held u in [-u_max, u_max] whose next state A z + B u lies on the curve
        (clipped to the bound when there is none). s is increasing in u, convex where the
        next velocity is positive and concave where it is negative, so Newton from the
        bang (s > 0 there for a rightward move, s < 0 for a leftward one) converges
        monotonically; the bracket guards the steps that cross y = 0."""
        bx, by = self.B
        lo = np.full(zc.shape[1], -self.u_max)
        hi = -lo
        u = bang.copy()
        for _ in range(self._NEWTON):
            f, df = self._s(zc[0] + bx * u, zc[1] + by * u)
            lo, hi = np.where(f < 0, u, lo), np.where(f < 0, hi, u)
            step = u - f / df
            u = np.where((step >= lo) & (step <= hi), step, 0.5 * (lo + hi))
        return u

    def __call__(self, r, y):
        x, vel = _split(y)
        z = np.stack(np.broadcast_arrays(x - np.asarray(r, dtype=float), vel)).reshape(2, -1)
        s = self._s(z[0], z[1])[0]
        bang = -self.u_max * np.where(s != 0, np.sign(s), np.sign(z[1]))
        nxt = self.A @ z
        s_bang = self._s(nxt[0] + self.B[0] * bang, nxt[1] + self.B[1] * bang)[0]
        u = bang
        cross = np.flatnonzero((s != 0) & (np.sign(s_bang) != np.sign(s)))
        if cross.size:            # the held u whose next state lies on the curve
            u = u.copy()
            u[cross] = self._on_curve(nxt[:, cross], bang[cross])
        dead = -(self.land @ z)                                 # (u_1, u_2)
        u = np.where(np.all(np.abs(dead) <= self.u_max, axis=0), dead[0], u) + 0.0
        return float(u[0]) if np.ndim(r) == 0 and np.ndim(x) == 0 else u.reshape(np.shape(x))


class PaperLaw:
    """The paper's law as printed (eqs. 5-6): u = +1 if gamma(y) - (x - r) > 0, else -1.

    gamma(y) = sgn(y) (|y| - ln(1 + |y|)) is the paper's curve (eq. 5), the mirror image
    of the true switching curve; the tie of eq. 6 is given to u = -1. Kept to show the
    slip in action (exercise 3.3): a rest-to-rest move accelerates past the target and
    brakes only at x - r = gamma(y). Stateless.

    Examples
    --------
    >>> PaperLaw()(1.0, [1.05, 0.5]), PaperLaw()(1.0, [1.1, 0.5])   # past the target
    (1.0, -1.0)
    """

    def __call__(self, r, y):
        x, vel = _split(y)
        a = np.abs(vel)
        gamma = np.sign(vel) * (a - np.log1p(a))                 # paper eq. (5) as printed
        u = np.where(gamma - (x - np.asarray(r, dtype=float)) > 0, 1.0, -1.0)   # eq. (6)
        return float(u) if u.ndim == 0 else u


class SaturatedPD:
    """u = K_p (r - x) - K_d y, saturated by the loop: a bang-bang law with a linear switch line.

    Gains may be (B,) arrays for a batch (one gain pair per member): the tuning
    searches run a whole grid in one :func:`~twostage.simulate.simulate_batch`.

    Examples
    --------
    >>> SaturatedPD(2.0, 0.5)(1.0, [0.25, 1.0])
    1.0
    """

    def __init__(self, Kp, Kd):
        self.Kp = np.asarray(Kp, dtype=float)
        self.Kd = np.asarray(Kd, dtype=float)
        if not (np.all(np.isfinite(self.Kp)) and np.all(self.Kp > 0)):
            raise ValueError(f"Kp must be positive and finite (proportional gain), got {Kp!r}")
        if not (np.all(np.isfinite(self.Kd)) and np.all(self.Kd >= 0)):
            raise ValueError(f"Kd must be non-negative and finite (velocity gain), got {Kd!r}")

    def __call__(self, r, y):
        x, vel = _split(y)
        u = self.Kp * (np.asarray(r, dtype=float) - x) - self.Kd * vel
        return float(u) if u.ndim == 0 else u


class PDI:
    """PDI: u = K_p e + K_i z - K_d y with z = sum of e h, on one run or a batch.

    Anti-windup by conditional integration: z advances only while the
    unsaturated request is inside +-u_max or the error drives it back.
    Under structure 1b the PDI is not called while its gate is 0, so z holds
    (the integral restarts where it stopped: bumpless).

    Parameters
    ----------
    Kp, Ki, Kd : float
        Gains (Kp > 0, Ki >= 0, Kd >= 0).
    dt : float
        Sampling period h.
    u_max : float
        The loop's limit (for the anti-windup test only).

    Notes
    -----
    In a batch the integral is a (B,) state. Structure 1b calls the PDI only for
    the members whose gate is positive, with the arguments sliced to them;
    :class:`TwoStageController` therefore passes the member indices as a third
    argument (``members``), sliced with the others, and the PDI updates z[members].

    Examples
    --------
    >>> c = PDI(0.5, 0.5, 0.2, dt=0.1)
    >>> round(c(1.0, [0.0, 0.0]), 3), round(c(1.0, [0.0, 0.0]), 3)
    (0.5, 0.55)
    """

    def __init__(self, Kp, Ki, Kd, *, dt, u_max=U_MAX):
        self.Kp = v.positive(Kp, "Kp", what="proportional gain")
        self.Ki = v.nonnegative(Ki, "Ki", what="integral gain")
        self.Kd = v.nonnegative(Kd, "Kd", what="velocity gain")
        self.dt = v.positive(dt, "dt", what="sampling period")
        self.u_max = v.positive(u_max, "u_max", what="control limit")
        self.reset()

    def reset(self, size=None):
        """Integral state z = 0 (a (size,) array for a batch)."""
        self.z = 0.0 if size is None else np.zeros(size)

    def __call__(self, r, y, members=None):
        x, vel = _split(y)
        e = np.asarray(r, dtype=float) - x
        z = self.z if members is None else self.z[members]
        u = self.Kp * e + self.Ki * z - self.Kd * vel
        free = (np.abs(u) < self.u_max) | (np.sign(e) != np.sign(u))   # conditional integration
        z = z + np.where(free, e * self.dt, 0.0)
        if members is None:
            self.z = z if np.ndim(z) else float(z)
        else:
            self.z[members] = z
        return float(u) if np.ndim(u) == 0 else u


@dataclass(frozen=True, eq=False)
class TwoStageGains:
    """Parameters of the two-stage controller (PDI gains and supervisor thresholds).

    Attributes
    ----------
    Kp, Ki, Kd : float
        PDI gains.
    e_small, e_large : float
        |e| <= e_small is fully "small", |e| >= e_large fully "large".
    v_small, v_large : float
        The same for the velocity |y|.
    """

    Kp: float
    Ki: float
    Kd: float
    e_small: float
    e_large: float
    v_small: float
    v_large: float

    def __post_init__(self):
        v.positive(self.Kp, "Kp")
        v.nonnegative(self.Ki, "Ki")
        v.nonnegative(self.Kd, "Kd")
        for lo, hi in (("e_small", "e_large"), ("v_small", "v_large")):
            a = v.nonnegative(getattr(self, lo), lo)
            b = v.positive(getattr(self, hi), hi)
            if not a < b:
                raise ValueError(f"{lo} must be < {hi} (edges of the blending zone), "
                                 f"got {a!r} and {b!r}")


def supervisor_rules(gains):
    """The supervisor's rule base: IF |e| small AND |y| small THEN PDI, ELSE time-optimal.

    Inputs are |e| and |y| with complementary shoulders, the output sets are
    "TO" (centre 0) and "PDI" (centre 1), complementary shoulders on [0, 1] whose
    plateau points nearest zero give those centres; product inference and centre-average
    defuzzification (:class:`twostage.fuzzy.RuleBase`) then give the PDI's share
    o_PDI = mu_small(|e|) mu_small(|y|), a smooth blend.
    """
    e = Partition(("small", "large"), (left_shoulder(gains.e_small, gains.e_large),
                                       right_shoulder(gains.e_small, gains.e_large)), name="|e|")
    vel = Partition(("small", "large"), (left_shoulder(gains.v_small, gains.v_large),
                                         right_shoulder(gains.v_small, gains.v_large)),
                    name="|y|")
    out = Partition(("TO", "PDI"), (left_shoulder(0.0, 1.0), right_shoulder(0.0, 1.0)),
                    name="stage")                          # centres: the plateaus' 0 and 1
    return RuleBase([e, vel], out, [["PDI", "TO"], ["TO", "TO"]])


def _gate_feature(r, y, members=None):
    x, vel = _split(y)
    return np.abs(np.asarray(r, dtype=float) - x), np.abs(vel)


def servo_supervisor(gains):
    """Fuzzy supervisor O: gates (o_TO, o_PDI) from (|e|, |y|), shape (2,) or (2, B).

    A :class:`twostage.supervisor.FuzzyBlend` over :func:`supervisor_rules`:
    o_n is the firing strength of the rules that name controller n, so
    o_PDI = mu_small(|e|) mu_small(|y|) and o_TO = 1 - o_PDI.
    """
    return FuzzyBlend(_gate_feature, supervisor_rules(gains))   # normalised (the default)


class TwoStageController:
    """The two-stage controller of the paper's Fig. 6: structure 1b, fuzzy supervisor.

    u = o_TO u_TO + o_PDI u_PDI with u_TO the time-optimal law (with look-ahead),
    u_PDI the PDI and the gates from :func:`servo_supervisor`. A controller at
    gate 0 is not computed (:class:`twostage.supervisor.GatedStructure`).

    Parameters
    ----------
    gains : TwoStageGains
        PDI gains and supervisor thresholds.
    lookahead : float
        Look-ahead d of the time-optimal law, in time units (default 0.05; the tuned
        controller of :func:`two_stage` uses :data:`TWO_STAGE_LOOKAHEAD`). A time, not
        a number of samples: what it compensates (the blend's weakened braking as the
        gate opens) happens in continuous time, so the tuned d holds at any h.
    dt : float
        Sampling period h (default 0.05 s).
    u_max, tau : float
        Control limit and the model's time constant (default 1 and 1 s).

    Attributes
    ----------
    structure : twostage.supervisor.GatedStructure
        Its ``record()`` gives the gates and the evaluation counts.
    """

    def __init__(self, gains, *, lookahead=0.05, dt=H, u_max=U_MAX, tau=TAU):
        if not isinstance(gains, TwoStageGains):
            raise TypeError(f"gains must be a TwoStageGains, got {type(gains).__name__}")
        self.gains = gains
        self.dt = v.positive(dt, "dt", what="sampling period h")
        self.lookahead = v.nonnegative(lookahead, "lookahead", what="prediction time")
        self.law = TimeOptimalLaw(u_max=u_max, tau=tau, lookahead=self.lookahead)
        self.pdi = PDI(gains.Kp, gains.Ki, gains.Kd, dt=self.dt, u_max=u_max)
        self.structure = GatedStructure([self.law, self.pdi], servo_supervisor(gains))

    def reset(self):
        """Reset the structure's record and the PDI's integral."""
        self.structure.reset()

    def __call__(self, r, y):
        if np.ndim(r) == 0:
            return float(self.structure(r, y))                   # a 0-d result for one run
        B = np.shape(r)[0]
        if np.ndim(self.pdi.z) == 0 or self.pdi.z.shape != (B,):
            self.pdi.reset(B)
        return self.structure(r, y, np.arange(B))


def two_stage(gains=None, *, lookahead=None, dt=H, u_max=U_MAX, tau=TAU):
    """The chapter's two-stage controller (default: the tuned :data:`TWO_STAGE` set)."""
    gains = TWO_STAGE if gains is None else gains
    lookahead = TWO_STAGE_LOOKAHEAD if lookahead is None else lookahead
    return TwoStageController(gains, lookahead=lookahead, dt=dt, u_max=u_max, tau=tau)


# Tuned parameter sets: found by the searches of twostage.servo.search (re-derived in tests).
TWO_STAGE = TwoStageGains(Kp=0.7, Ki=0.2, Kd=0.32, e_small=0.02, e_large=0.1,
                          v_small=0.01, v_large=0.3)
TWO_STAGE_LOOKAHEAD = 0.1          # time units (2 h at h = 0.05)
FAIR_PD = (0.7, 0.32)
HIGH_GAIN_PD = (15.0, 4.8)
