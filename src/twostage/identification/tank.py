"""The laboratory tank of Obstawski (2013): free outflow, pump inflow, coil transport delay.

Paper Sec. 3 (Fig. 3): a tank of constant cross-section with free (Torricelli)
outflow, filled by a pump of continuously adjustable delivery Q_1 through a
coil that adds a transport delay. Both signals are scaled to % of range
(0 % input: pump stopped; 100 %: full delivery; 0 % output: empty tank; 100 %:
full tank). The paper gives no physical dimensions, so this module chooses
parameters for the two things the paper does report:

* the static characteristic is strongly nonlinear below about 35 % input and
  near-linear above (paper Sec. 4, Fig. 4), and
* the linearisation at 50 % level is ``1.7 e^{-6 s} / (64.5 s + 1)`` (eq. 5).

Model (level y in %, pump drive u in %, coil delay L)::

    dy/dt = beta * ( sqrt(y_s(u(t - L))) - sqrt(y) )          (mass balance, Torricelli)
    y_s(u) = s * w * ln(1 + exp((u - u_c) / w))                (static level, softplus)

The pump must first build up the static head of the coil: it delivers
nothing below the threshold drive ``u_c``; above it the delivered flow grows
like the square root of the excess head (turbulent losses in the coil), so that
its steady level ``y_s(u) = (Q_1 / beta)^2`` grows linearly with slope ``s``.
``w`` smooths the threshold. At 100 % level the tank spills over its rim: the
level cannot rise above 100 %.

Notation

=========  ================================================  ==========
name       meaning                                           unit
=========  ================================================  ==========
beta       outflow coefficient (Torricelli), a sqrt(2g)/A    %^0.5 / s
slope      s, steady level per % drive above the threshold   % / %
threshold  u_c, pump drive at which delivery starts          %
width      w, smoothing of the threshold                     %
delay      L = T_0, coil transport delay                     s
=========  ================================================  ==========
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from .. import _validate as v
from ..simulate import NonlinearPlant
from ..tuning import FOPDT

__all__ = ["LabTank", "lab_tank", "LABORATORY_NOISE_STD"]

#: Measurement noise of the level reading in the laboratory (std, % of range).
#: The paper does not report it. Of the levels 0, 0.05, 0.1 and 0.2 % tried in
#: the chapter, 0.05 % agrees best with the spread of Table 1: it is a fit, not a
#: measurement.
LABORATORY_NOISE_STD = 0.05


@dataclass(frozen=True, eq=False)
class LabTank:
    """Tank with free outflow, pump inflow and coil delay, signals in % of range.

    Use :func:`lab_tank` to get the instance calibrated to paper eq. (5).

    Attributes
    ----------
    beta : float
        Outflow coefficient in dy/dt = beta (sqrt(y_s(u)) - sqrt(y)), %^0.5/s.
    slope : float
        s, the steady-level slope above the pump threshold (%/%).
    threshold : float
        u_c, pump drive at which delivery starts (%).
    width : float
        w, smoothing width of the pump threshold (%).
    delay : float
        Coil transport delay L (s).

    References
    ----------
    .. [1] P. Obstawski, "Badanie procedury samostrojenia cyfrowego regulatora PID",
       Pomiary Automatyka Kontrola, 2013 (``obstawski2013lb600``).

    Examples
    --------
    >>> tank = lab_tank()
    >>> m = tank.linearise(50.0)
    >>> round(m.gain, 6), round(m.time_constant, 6), m.delay
    (1.7, 64.5, 6.0)
    """

    beta: float
    slope: float
    threshold: float
    width: float
    delay: float

    def __post_init__(self):
        v.positive(self.beta, "beta", what="outflow coefficient, %^0.5/s")
        v.positive(self.slope, "slope", what="static level per % drive")
        v.in_range(self.threshold, "threshold", 0.0, 100.0, what="pump threshold drive, %")
        v.positive(self.width, "width", what="threshold smoothing width, %")
        v.nonnegative(self.delay, "delay", what="coil transport delay, s")

    # -- static behaviour -------------------------------------------------------------
    def static_characteristic(self, u):
        """Steady level y(u) in % for pump drive u in % (paper Fig. 4), capped at 100 %."""
        u = np.asarray(u, dtype=float)
        return np.minimum(self._y_s(u), 100.0)

    def static_gain(self, u):
        """Local slope dy/du of the static characteristic (%/%), 0 where the tank spills."""
        u = np.asarray(u, dtype=float)
        z = (u - self.threshold) / self.width
        g = self.slope / (1.0 + np.exp(-z))                 # d/du softplus = logistic
        return np.where(self._y_s(u) < 100.0, g, 0.0)

    def operating_point(self, level):
        """Pump drive u* (%) that holds the tank at `level` (%) in steady state."""
        level = v.in_range(level, "level", 0.0, 100.0, closed=(False, False),
                           what="tank level, %")
        # invert the softplus: y_s = s w ln(1 + e^z)  ->  z = ln(e^{y/(s w)} - 1)
        a = level / (self.slope * self.width)
        z = a + math.log(-math.expm1(-a))
        return self.threshold + self.width * z

    def linearise(self, level):
        """Linearised model at `level` (%), as an FOPDT.

        Notes
        -----
        With y* = y_s(u*), linearising dy/dt = beta (sqrt(y_s(u)) - sqrt(y)):

        .. math::

            \\frac{d\\,\\delta y}{dt} = -\\frac{\\beta}{2\\sqrt{y^*}}\\,\\delta y
              + \\frac{\\beta\\, y_s'(u^*)}{2\\sqrt{y^*}}\\,\\delta u(t - L)
            \\;\\Rightarrow\\; T = \\frac{2\\sqrt{y^*}}{\\beta},\\quad k = y_s'(u^*)
        """
        u_star = self.operating_point(level)
        T = 2.0 * math.sqrt(level) / self.beta
        k = float(self.static_gain(u_star))
        return FOPDT(k, T, self.delay)

    # -- dynamics ---------------------------------------------------------------------
    def rhs(self, x, u):
        """dx/dt for state x = [level %] and delayed drive u = [%]."""
        y = x[0]
        inflow = math.sqrt(self._y_s(float(u[0])))
        dy = self.beta * (inflow - math.sqrt(max(y, 0.0)))
        if y >= 100.0:                                      # spills over the rim
            dy = min(dy, 0.0)
        return np.array([dy])

    def plant(self, level=50.0, *, substeps=2):
        """Return a :class:`twostage.simulate.NonlinearPlant` starting at `level` (%).

        The coil delay is *not* inside: pass ``delay=tank.delay`` to
        :func:`twostage.simulate.simulate_loop` (exact buffer).
        """
        level = v.in_range(level, "level", 0.0, 100.0, what="initial tank level, %")
        return _TankPlant(self.rhs, _level, np.array([level]), substeps, tank=self)

    def _y_s(self, u):
        z = (np.asarray(u, dtype=float) - self.threshold) / self.width
        return self.slope * self.width * np.logaddexp(0.0, z)  # softplus, overflow-safe


@dataclass(frozen=True, eq=False)
class _TankPlant(NonlinearPlant):
    """The tank as a NonlinearPlant whose RK4 step runs on Python floats.

    Speed only (the chapter's loops spend most of their time here): the same RK4 as
    :meth:`NonlinearPlant.stepper` (same operations in the same order, so the same
    floats), without a (1,)-array per stage, and with the pump inflow, which depends
    only on the drive held over the interval, computed once per interval instead of
    at each of the 4 x `substeps` stages. Equality with the generic step is tested.
    """

    tank: LabTank | None = None

    def stepper(self, dt):
        generic = super().stepper(dt)
        n, h, beta = self.substeps, dt / self.substeps, self.tank.beta
        y_s = self.tank._y_s

        def step(x, u):
            if np.ndim(x) != 1:                             # a batch: the generic RK4
                return generic(x, u)
            inflow = math.sqrt(y_s(float(u[0])))

            def f(y):                                       # LabTank.rhs on a float
                dy = beta * (inflow - math.sqrt(max(y, 0.0)))
                return min(dy, 0.0) if y >= 100.0 else dy

            y = float(x[0])
            for _ in range(n):
                k1 = f(y)
                k2 = f(y + 0.5 * h * k1)
                k3 = f(y + 0.5 * h * k2)
                k4 = f(y + h * k3)
                y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            return np.array([y])

        return step


def _level(x):
    # RK4 may step a hair past the rim within one hold interval; the level reads 100 %
    return min(x[0], 100.0)


def lab_tank(*, gain=1.7, time_constant=64.5, delay=6.0, level=50.0, threshold=28.0,
             width=2.5):
    """The tank calibrated so that its linearisation at `level` is eq. (5).

    Parameters
    ----------
    gain, time_constant, delay : float
        Target linearisation k, T_Z, T_0 at `level` (paper eq. 5: 1.7, 64.5 s, 6 s).
    level : float
        Operating point (%), 50 % in the paper (Sec. 4).
    threshold, width : float
        Pump threshold drive u_c and smoothing w (%); chosen so that the static
        characteristic bends below about 35 % input (Fig. 4).

    Returns
    -------
    LabTank

    Notes
    -----
    T = 2 sqrt(y*)/beta gives beta; the slope s solves y_s(u*) = level together
    with y_s'(u*) = gain (two equations in s and u*, solved by Brent's method).

    References
    ----------
    .. [1] P. Obstawski, "Badanie procedury samostrojenia cyfrowego regulatora PID",
       Pomiary Automatyka Kontrola, 2013 (``obstawski2013lb600``).
    """
    gain = v.positive(gain, "gain", what="linearised gain k, %/%")
    time_constant = v.positive(time_constant, "time_constant", what="T_Z, s")
    delay = v.nonnegative(delay, "delay", what="T_0, s")
    level = v.in_range(level, "level", 0.0, 100.0, closed=(False, False), what="%")
    width = v.positive(width, "width", what="%")
    beta = 2.0 * math.sqrt(level) / time_constant
    ratio = level / (gain * width)                  # softplus(z) / logistic(z) = ratio

    def f(z):
        return np.logaddexp(0.0, z) * (1.0 + math.exp(-z)) - ratio

    if not f(-30.0) < 0.0 < f(ratio + 30.0):
        raise ValueError(f"no pump characteristic gives gain {gain!r} at level {level!r} "
                         f"with width {width!r}")
    z = optimize.brentq(f, -30.0, ratio + 30.0, xtol=1e-14)
    slope = gain * (1.0 + math.exp(-z))
    # LabTank validates threshold (and everything else it stores)
    return LabTank(beta=beta, slope=slope, threshold=threshold, width=width, delay=delay)
