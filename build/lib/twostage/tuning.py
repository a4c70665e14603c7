"""PID and PI settings from a first-order-plus-dead-time model (the autotuner's second stage).

Every rule takes an identified :class:`FOPDT` (the model type is defined here, in the
core, so that any chapter can tune from it; :mod:`twostage.identification` identifies
it from a step test) ``G(s) = K e^{-L s} / (T s + 1)`` and returns
:class:`twostage.pid.PIDParameters` in the ideal (non-interacting) form
``C(s) = Kc (1 + 1/(Ti s) + Td s)``.

Notation

=========  =====================================  ======  ========================
name       symbol                                 unit    source
=========  =====================================  ======  ========================
K          plant gain k (paper eq. 4)             %/%     Obstawski (2013) eq. (4)
T          time constant T_Z                       s       eq. (4)
L          dead time T_0                           s       eq. (4)
a          normalised gain a = K L / T             --      Åström–Hägglund (2006)
tau        relative dead time L / (L + T)          --      Åström–Hägglund (2006)
Kc, Ti, Td controller gain, integral, derivative  --, s   :mod:`twostage.pid`
=========  =====================================  ======  ========================

Sources: Ziegler and Nichols (1942) step-response (reaction-curve) rule; Cohen and Coon (1953)
as tabulated by Seborg et al. and O'Dwyer (2006); Chien, Hrones and Reswick
(1952); Skogestad (2003) SIMC; Åström and Hägglund (2006) AMIGO, Sec. 7.6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from . import _validate as v
from .pid import PIDParameters

__all__ = ["FOPDT", "ziegler_nichols", "cohen_coon", "chr_rule", "simc", "amigo", "RULES",
           "tune"]

_CONTROLLERS = ("P", "PI", "PID")


@dataclass(frozen=True, eq=False)
class FOPDT:
    """First-order plus dead time model G(s) = gain e^{-delay s} / (time_constant s + 1).

    Paper eq. (4): ``G(s) = k e^{-s T_0} / (T_Z s + 1)``.

    Attributes
    ----------
    gain : float
        Static gain k (output units per input unit; %/% for the tank).
    time_constant : float
        Time constant T_Z (s), positive.
    delay : float
        Dead time T_0 (s), non-negative.

    Examples
    --------
    >>> m = FOPDT(1.7, 64.5, 6.0)
    >>> m
    FOPDT(gain=1.7, time_constant=64.5, delay=6)
    >>> round(float(m.step_response([6.0, 70.5])[1]), 4)   # 1.7 (1 - e^-1)
    1.0746
    """

    gain: float
    time_constant: float
    delay: float = 0.0

    def __post_init__(self):
        v.real(self.gain, "gain", what="static gain k")
        v.positive(self.time_constant, "time_constant", what="time constant T_Z, s")
        v.nonnegative(self.delay, "delay", what="dead time T_0, s")

    def rational_part(self):
        """Return ``gain / (time_constant s + 1)`` as a control.TransferFunction (no delay)."""
        return control.tf([self.gain], [self.time_constant, 1.0])

    def transfer_function(self, pade_order=None):
        """Return G(s); the delay as a Padé approximant of `pade_order`, or omitted if None.

        For simulation prefer :meth:`rational_part` with the exact delay buffer of
        :func:`twostage.simulate.simulate_loop` (``delay=model.delay``).
        """
        G = self.rational_part()
        if pade_order is None or self.delay == 0:
            return G
        order = v.integer(pade_order, "pade_order", minimum=1)
        num, den = control.pade(self.delay, order)
        return G * control.tf(num, den)

    def step_response(self, t, *, t_step=0.0, du=1.0):
        """Analytic response to a step of height `du` at `t_step`, evaluated at `t`."""
        t = np.asarray(t, dtype=float)
        tau = np.clip(t - t_step - self.delay, 0.0, None)
        return self.gain * du * (1.0 - np.exp(-tau / self.time_constant))

    def relative_errors(self, reference):
        """Relative errors |x - x_ref| / |x_ref| in % for (delay, time_constant, gain).

        This is the "błąd względny" of paper Table 1.
        """
        if not isinstance(reference, FOPDT):
            raise TypeError(f"reference must be an FOPDT, got {type(reference).__name__}")
        out = []
        for ours, ref in ((self.delay, reference.delay),
                          (self.time_constant, reference.time_constant),
                          (self.gain, reference.gain)):
            out.append(math.inf if ref == 0 else 100.0 * abs(ours - ref) / abs(ref))
        return tuple(out)

    def __repr__(self):
        return (f"FOPDT(gain={self.gain:.6g}, time_constant={self.time_constant:.6g}, "
                f"delay={self.delay:.6g})")


def ziegler_nichols(model, controller="PID"):
    """Ziegler–Nichols open-loop (reaction-curve) settings.

    Parameters
    ----------
    model : FOPDT
        Identified plant (gain K, time constant T, dead time L > 0).
    controller : {"P", "PI", "PID"}

    Returns
    -------
    PIDParameters

    Notes
    -----
    With :math:`a = K L / T` (Ziegler and Nichols 1942, reaction-curve rules):
    P :math:`K_c = 1/a`; PI :math:`K_c = 0.9/a,\\ T_i = L/0.3 = 3.33L` (their
    "reset rate" 0.3/L); PID :math:`K_c = 1.2/a,\\ T_i = 2L,\\ T_d = L/2`.
    Åström and Hägglund (2006, Table 6.1) round the PI integral time to
    :math:`3L`; we keep the 1942 value.

    References
    ----------
    .. [1] J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
       Transactions of the ASME, 1942 (``ziegler1942optimum``).
    .. [2] K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA, 2006
       (``astrom2006advanced``).

    Examples
    --------
    >>> ziegler_nichols(FOPDT(1.7, 64.5, 6.0))
    PIDParameters(K=7.58824, Ti=12, Td=3)
    """
    K, T, L, ctrl = _unpack(model, controller, "ziegler_nichols")
    a = K * L / T                                      # A&H 2006 eq. (6.1)
    if ctrl == "P":
        return PIDParameters(1.0 / a, math.inf, 0.0)   # ZN 1942, P row
    if ctrl == "PI":
        return PIDParameters(0.9 / a, L / 0.3, 0.0)    # ZN 1942, PI row (reset rate 0.3/L)
    return PIDParameters(1.2 / a, 2.0 * L, 0.5 * L)    # ZN 1942, PID row


def cohen_coon(model, controller="PID"):
    """Cohen–Coon settings (the classical form with r = L/T).

    Notes
    -----
    With :math:`r = L/T` (Cohen and Coon 1953; Seborg, Edgar and Mellichamp,
    *Process Dynamics and Control*, Table 12.3; O'Dwyer 2006):

    * P: :math:`K_c = \\frac{1}{K r}(1 + r/3)`
    * PI: :math:`K_c = \\frac{1}{K r}(0.9 + r/12)`,
      :math:`T_i = L \\frac{30 + 3r}{9 + 20 r}`
    * PID: :math:`K_c = \\frac{1}{K r}(4/3 + r/4)`,
      :math:`T_i = L \\frac{32 + 6r}{13 + 8r}`, :math:`T_d = L \\frac{4}{11 + 2r}`

    References
    ----------
    .. [1] G. H. Cohen and G. A. Coon, "Theoretical consideration of retarded control",
       Transactions of the ASME, 1953 (``cohen1953theoretical``).

    Examples
    --------
    >>> p = cohen_coon(FOPDT(1.0, 10.0, 2.0))
    >>> round(p.K, 4), round(p.Ti, 4), round(p.Td, 4)
    (6.9167, 4.5479, 0.7018)
    """
    K, T, L, ctrl = _unpack(model, controller, "cohen_coon")
    r = L / T
    if ctrl == "P":
        return PIDParameters((1.0 + r / 3.0) / (K * r), math.inf, 0.0)           # CC P
    if ctrl == "PI":
        return PIDParameters((0.9 + r / 12.0) / (K * r),                         # CC PI gain
                             L * (30.0 + 3.0 * r) / (9.0 + 20.0 * r), 0.0)       # CC PI Ti
    return PIDParameters((4.0 / 3.0 + r / 4.0) / (K * r),                        # CC PID gain
                         L * (32.0 + 6.0 * r) / (13.0 + 8.0 * r),                # CC PID Ti
                         L * 4.0 / (11.0 + 2.0 * r))                             # CC PID Td


# Chien, Hrones, Reswick (1952), as tabulated in Åström and Hägglund (1995), Table 4.x
# and O'Dwyer (2006): (criterion, overshoot) -> {controller: (Kc*a, Ti factor, Td factor)}
# where Ti = factor * T for the setpoint rules and factor * L for the load rules.
_CHR = {
    ("setpoint", 0): {"P": (0.3, None, 0.0), "PI": (0.35, ("T", 1.2), 0.0),
                      "PID": (0.6, ("T", 1.0), 0.5)},
    ("setpoint", 20): {"P": (0.7, None, 0.0), "PI": (0.6, ("T", 1.0), 0.0),
                       "PID": (0.95, ("T", 1.4), 0.47)},
    ("load", 0): {"P": (0.3, None, 0.0), "PI": (0.6, ("L", 4.0), 0.0),
                  "PID": (0.95, ("L", 2.4), 0.42)},
    ("load", 20): {"P": (0.7, None, 0.0), "PI": (0.7, ("L", 2.3), 0.0),
                   "PID": (1.2, ("L", 2.0), 0.42)},
}


def chr_rule(model, controller="PID", *, criterion="setpoint", overshoot=0):
    """Chien–Hrones–Reswick settings.

    Parameters
    ----------
    model : FOPDT
    controller : {"P", "PI", "PID"}
    criterion : {"setpoint", "load"}
        Tuned for setpoint response or for load-disturbance rejection.
    overshoot : {0, 20}
        Allowed overshoot in percent (the "quickest response without / with
        20 % overshoot" of CHR 1952).

    Notes
    -----
    With :math:`a = KL/T`; setpoint, 0 % overshoot: PI :math:`K_c = 0.35/a,\\
    T_i = 1.2T`; PID :math:`K_c = 0.6/a,\\ T_i = T,\\ T_d = 0.5L`. The other
    three tables are in the module source (``_CHR``), each line from
    Chien, Hrones and Reswick (1952) via Åström and Hägglund (1995).

    References
    ----------
    .. [1] K. L. Chien, J. A. Hrones and J. B. Reswick, "On the automatic control of
       generalized passive systems", Transactions of the ASME, 1952 (``chien1952automatic``).

    Examples
    --------
    >>> chr_rule(FOPDT(2.0, 10.0, 2.0), "PI")
    PIDParameters(K=0.875, Ti=12, Td=0)
    """
    K, T, L, ctrl = _unpack(model, controller, "chr_rule")
    criterion = v.choice(criterion, "criterion", ("setpoint", "load"))
    if overshoot not in (0, 20) or isinstance(overshoot, bool):
        raise ValueError(f"overshoot must be 0 or 20 (percent, CHR tables), got {overshoot!r}")
    a = K * L / T
    gain, ti, td = _CHR[(criterion, int(overshoot))][ctrl]
    Ti = math.inf if ti is None else ti[1] * (T if ti[0] == "T" else L)
    return PIDParameters(gain / a, Ti, td * L)


def simc(model, controller="PI", *, tau_c=None):
    """Skogestad's SIMC PI settings for an FOPDT model.

    Parameters
    ----------
    model : FOPDT
    controller : {"PI"}
        SIMC gives a PI controller for a first-order model (Skogestad 2003,
        Table 1); a PID needs a second-order model, so "PID" raises.
    tau_c : float, optional
        Desired closed-loop time constant (s); default the dead time L, the
        "tight control" choice of Skogestad (2003).

    Notes
    -----
    Skogestad (2003), the SIMC PI rule for a first-order plus delay model
    (``tau_c = L`` is his recommended "tight control" choice):

    .. math:: K_c = \\frac{1}{K} \\frac{T}{\\tau_c + L},\\qquad
              T_i = \\min\\{T,\\ 4(\\tau_c + L)\\}

    References
    ----------
    .. [1] S. Skogestad, "Simple analytic rules for model reduction and PID controller
       tuning", Journal of Process Control, 2003 (``skogestad2003simple``).

    Examples
    --------
    >>> simc(FOPDT(1.7, 64.5, 6.0))
    PIDParameters(K=3.16176, Ti=48, Td=0)
    """
    K, T, L, ctrl = _unpack(model, controller, "simc")
    if ctrl != "PI":
        raise ValueError(f"controller must be 'PI' for simc (SIMC gives PI for an FOPDT "
                         f"model, Skogestad 2003), got {ctrl!r}")
    tau_c = L if tau_c is None else v.positive(tau_c, "tau_c", what="closed-loop time constant, s")
    Kc = T / (K * (tau_c + L))                        # Skogestad (2003), SIMC gain
    Ti = min(T, 4.0 * (tau_c + L))                    # Skogestad (2003), SIMC integral time
    return PIDParameters(Kc, Ti, 0.0)


def amigo(model, controller="PID"):
    """AMIGO settings of Åström and Hägglund (2006), Sec. 7.6.

    Notes
    -----
    PI (A&H 2006, eq. 7.5):

    .. math:: K_c = \\frac{0.15}{K} + \\Big(0.35 - \\frac{L T}{(L+T)^2}\\Big)\\frac{T}{K L},\\qquad
              T_i = 0.35 L + \\frac{13 L T^2}{T^2 + 12 L T + 7 L^2}

    PID (A&H 2006, eq. 7.6):

    .. math:: K_c = \\frac{1}{K}\\Big(0.2 + 0.45\\frac{T}{L}\\Big),\\quad
              T_i = \\frac{0.4 L + 0.8 T}{L + 0.1 T} L,\\quad
              T_d = \\frac{0.5 L T}{0.3 L + T}

    References
    ----------
    .. [1] K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA, 2006
       (``astrom2006advanced``).

    Examples
    --------
    >>> amigo(FOPDT(1.0, 10.0, 2.0))
    PIDParameters(K=2.45, Ti=5.86667, Td=0.943396)
    """
    K, T, L, ctrl = _unpack(model, controller, "amigo")
    if ctrl == "P":
        raise ValueError(f"controller must be 'PI' or 'PID' for amigo, got {ctrl!r}")
    if ctrl == "PI":
        Kc = 0.15 / K + (0.35 - L * T / (L + T) ** 2) * T / (K * L)   # A&H 2006 eq. (7.5)
        Ti = 0.35 * L + 13.0 * L * T ** 2 / (T ** 2 + 12.0 * L * T + 7.0 * L ** 2)
        return PIDParameters(Kc, Ti, 0.0)
    Kc = (0.2 + 0.45 * T / L) / K                     # A&H 2006 eq. (7.6)
    Ti = (0.4 * L + 0.8 * T) / (L + 0.1 * T) * L
    Td = 0.5 * L * T / (0.3 * L + T)
    return PIDParameters(Kc, Ti, Td)


#: Rule name -> function, for choosers and loops over rules.
RULES = {"Ziegler-Nichols": ziegler_nichols, "Cohen-Coon": cohen_coon, "CHR": chr_rule,
         "SIMC": simc, "AMIGO": amigo}


def tune(model, rule, controller="PID"):
    """Apply the rule named `rule` (a key of :data:`RULES`) to `model`.

    Examples
    --------
    >>> round(tune(FOPDT(1.7, 64.5, 6.0), "Ziegler-Nichols", "PI").Ti, 6)   # L / 0.3
    20.0
    """
    rule = v.choice(rule, "rule", tuple(RULES))
    return RULES[rule](model, controller)


def _unpack(model, controller, who):
    if not isinstance(model, FOPDT):
        raise TypeError(f"model must be an FOPDT (twostage.tuning.FOPDT) for {who}, "
                        f"got {type(model).__name__}")
    ctrl = v.choice(controller, "controller", _CONTROLLERS)
    if not model.delay > 0:
        raise ValueError(f"model.delay must be positive for {who} (the rules divide by the "
                         f"dead time L), got {model.delay!r}")
    return model.gain, model.time_constant, model.delay, ctrl
