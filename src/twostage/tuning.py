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
from scipy.optimize import brentq, minimize, minimize_scalar
from scipy.signal import lfilter

from . import _validate as v
from .pid import PIDParameters

__all__ = ["FOPDT", "SOPDT", "sopdt_case", "sopdt_unit_step", "ziegler_nichols", "cohen_coon",
           "chr_rule", "simc", "amigo", "RULES", "tune", "BestPID", "best_pid",
           "BEST_PID_FILTER_N", "LoopAssessment", "assess_pid", "pid_gains"]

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


# --------------------------------------------------------------------------------------
# The best PI / PID at a maximum sensitivity (MIGO: Åström, Panagopoulos and Hägglund)
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class SOPDT:
    """Second-order plus dead time model G(s) = gain e^{-delay s} / ((T1 s + 1)(T2 s + 1)).

    Attributes
    ----------
    gain : float
        Static gain k.
    time_constant, time_constant2 : float
        Time constants T1 >= 0 and T2 >= 0 (s), T1 positive.
    delay : float
        Dead time (s), non-negative.

    Examples
    --------
    >>> m = SOPDT(1.0, 2.0, 1.0, 0.5)
    >>> round(float(m.step_response([0.5, 100.0])[1]), 6)
    1.0
    """

    gain: float
    time_constant: float
    time_constant2: float = 0.0
    delay: float = 0.0

    def __post_init__(self):
        v.real(self.gain, "gain", what="static gain k")
        v.positive(self.time_constant, "time_constant", what="time constant T1, s")
        v.nonnegative(self.time_constant2, "time_constant2", what="time constant T2, s")
        v.nonnegative(self.delay, "delay", what="dead time, s")

    def rational_part(self):
        """Return ``gain / ((T1 s + 1)(T2 s + 1))`` as a control.TransferFunction."""
        den = np.polymul([self.time_constant, 1.0], [self.time_constant2, 1.0])
        return control.tf([self.gain], np.trim_zeros(den, "f"))

    def step_response(self, t, *, t_step=0.0, du=1.0):
        """Analytic response to a step of height `du` at `t_step`, evaluated at `t`."""
        t = np.asarray(t, dtype=float)
        tau = np.clip(t - t_step - self.delay, 0.0, None)
        T1, T2 = self.time_constant, self.time_constant2
        return self.gain * du * sopdt_unit_step(tau, T1, T2, sopdt_case(T1, T2))

    def __repr__(self):
        return (f"SOPDT(gain={self.gain:.6g}, time_constant={self.time_constant:.6g}, "
                f"time_constant2={self.time_constant2:.6g}, delay={self.delay:.6g})")


def sopdt_case(T1, T2):
    """Which form of :func:`sopdt_unit_step` applies: 0 a double pole (T1 = T2 to 1e-9),
    1 distinct poles, 2 first order (T2 = 0 to 1e-12 of T1). Arrays give arrays."""
    return np.where(np.abs(T1 - T2) <= 1e-9 * T1, 0, np.where(T2 > 1e-12 * T1, 1, 2))


def sopdt_unit_step(tau, T1, T2, case):
    """Unit step response of 1 / ((1 + T1 s)(1 + T2 s)) at the times ``tau >= 0`` after
    the delay, in the form `case` (:func:`sopdt_case`; one form for all the values).
    T1, T2 broadcast against tau (a column of parameter rows gives one row each)."""
    if case == 0:                                          # double pole: (1 + t/T) e^{-t/T}
        return 1.0 - (1.0 + tau / T1) * np.exp(-tau / T1)
    e2 = np.exp(-tau / T2) if case == 1 else (tau <= 0).astype(float)   # T2 = 0 included
    return 1.0 - (T1 * np.exp(-tau / T1) - T2 * e2) / (T1 - T2)


@dataclass(frozen=True, eq=False)
class BestPID:
    """The best PI/PID at a maximum sensitivity, with its certificate (:func:`best_pid`).

    Controller ``C(s) = Kp + Ki/s + Kd s / (1 + Tf s)`` (parallel form; Ti = Kp/Ki,
    Td = Kd/Kp; Kd = Tf = 0 for a PI).

    Attributes
    ----------
    structure : {"PI", "PID"}
    Kp, Ki, Kd, Tf : float
        Gains (Ki in 1/s, Kd in s) and derivative filter time constant (s).
    Ti, Td : float
        Integral and derivative times (s) of the same controller.
    ms : float
        Maximum sensitivity max |1/(1 + C G e^{-L jω})| on the certificate grid.
    ms_frequency : float
        Frequency (rad/s) where it is reached.
    ms_max : float
        The bound asked for.
    hf_gain : float
        High-frequency controller gain |C(j∞)| = Kp + Kd/Tf.
    hf_gain_max : float or None
    stable : bool
        Closed loop with the exact delay has no root in Re s >= 0.
    rhp_roots : int
        Number of closed-loop roots in the right half plane (argument principle).
    stability_method : str
    iae : float
        ∫|e| dt for a unit step load at the plant input (the minimised index).
    ie : float
        1/Ki, the integrated error of the same response (MIGO's surrogate).
    objective : {"iae", "ie"}
        What was minimised.
    success : bool
        The certificate holds: stable, Ms <= ms_max, and the loop gain fell below 1 %
        well inside the grid (False: the optimum ran to the grid's top, see `message`).
    message : str
    n_evaluations : int
    """

    structure: str
    Kp: float
    Ki: float
    Kd: float
    Tf: float
    Ti: float
    Td: float
    ms: float
    ms_frequency: float
    ms_max: float
    hf_gain: float
    hf_gain_max: object
    stable: bool
    rhp_roots: int
    stability_method: str
    iae: float
    ie: float
    objective: str
    success: bool
    message: str
    n_evaluations: int

    def parameters(self):
        """The same controller as :class:`twostage.pid.PIDParameters` (K, Ti, Td).

        The derivative filter is ``N = Td/Tf``; pass it to ``transfer_function(N=...)``.
        """
        return PIDParameters(self.Kp, self.Ti, self.Td)

    def transfer_function(self):
        """C(s) = Kp + Ki/s + Kd s / (1 + Tf s) as a control.TransferFunction."""
        num, den = _pid_polys(self.Kp, self.Ki, self.Kd, self.Tf)
        return control.tf(num, den)

    def __repr__(self):
        return (f"BestPID({self.structure}, Kp={self.Kp:.5g}, Ki={self.Ki:.5g}, "
                f"Kd={self.Kd:.5g}, Tf={self.Tf:.5g}, Ms={self.ms:.4g}, IAE={self.iae:.5g})")


_STABILITY_METHOD = ("argument principle on Q(s) = a(s) + b(s) e^{-Ls} (Mikhailov), "
                     "exact delay")
#: Largest |C G| allowed at the top of the frequency grid: the gain crossover must lie
#: on the grid for its Ms to be known (points beyond count as infeasible).
_TOP_LOOP_GAIN = 0.1
#: Default derivative filter N (Tf = Td/N), the usual choice (Åström and Hägglund 2006).
BEST_PID_FILTER_N = 10.0


def _plant_parts(plant, delay):
    """(num, den, delay) of the rational part and the delay of `plant`."""
    if isinstance(plant, (FOPDT, SOPDT)):
        if delay is not None:
            raise ValueError(f"delay must be None when plant is an {type(plant).__name__} "
                             f"(it carries its own delay), got {delay!r}")
        G, L = plant.rational_part(), float(plant.delay)
    elif isinstance(plant, control.TransferFunction):
        if plant.ninputs != 1 or plant.noutputs != 1 or plant.dt not in (0, None):
            raise ValueError("plant must be a continuous SISO control.TransferFunction")
        G = plant
        L = 0.0 if delay is None else v.nonnegative(delay, "delay", what="dead time, s")
    else:
        raise TypeError(f"plant must be an FOPDT, SOPDT or control.TransferFunction, "
                        f"got {type(plant).__name__}")
    num = np.trim_zeros(np.asarray(G.num[0][0], dtype=float), "f")
    den = np.trim_zeros(np.asarray(G.den[0][0], dtype=float), "f")
    if num.size >= den.size:
        raise ValueError("plant must be strictly proper (the delay loop is then retarded)")
    lo_n = num[np.flatnonzero(num)[-1]] if num.size else 0.0
    i_d = np.flatnonzero(den)[-1]
    if not lo_n * den[i_d] > 0:
        raise ValueError("plant must have a positive static gain (or positive integrating "
                         "gain): best_pid searches Kp, Ki > 0")
    return num, den, L


def _pid_polys(Kp, Ki, Kd, Tf):
    """Numerator and denominator of Kp + Ki/s + Kd s/(1 + Tf s)."""
    if Kd == 0:
        return np.array([Kp, Ki]), np.array([1.0, 0.0])
    # (Kp s (1 + Tf s) + Ki (1 + Tf s) + Kd s^2) / (s (1 + Tf s))
    return (np.array([Kp * Tf + Kd, Kp + Ki * Tf, Ki]), np.array([Tf, 1.0, 0.0]))


def _rhp_roots(a, b, L):
    """Roots of a(s) + b(s) e^{-Ls} in Re s > 0 (deg b < deg a), by the argument principle.

    Mikhailov: for this retarded quasi-polynomial, Δ arg Q(jω) over [0, ∞) equals
    (n - 2 Z) π/2 with n = deg a and Z the number of roots in the open right half-plane.
    Returns -1 if Q has a root on the imaginary axis (to the grid's resolution).
    """
    n = a.size - 1
    ra = np.roots(a)
    scale = float(np.max(np.abs(np.r_[ra, np.roots(b) if b.size > 1 else [], 1e-12])))
    w_top = 2.0 * max(scale, 1e-6)
    # beyond w_top |b/a| < 1/2 (and falls): arg(1 + b e^{-jωL}/a) stays in (-π/6, π/6)
    while np.abs(np.polyval(b, 1j * w_top)) > 0.5 * np.abs(np.polyval(a, 1j * w_top)):
        w_top *= 1.5
    parts = [np.geomspace(1e-9 * w_top, w_top, 3000)]
    if L > 0:                                    # 24 samples per turn of e^{-jωL}
        parts.append(np.linspace(0.0, w_top, int(min(2e6, 12.0 * w_top * L / np.pi)) + 2))
    w = np.unique(np.r_[0.0, np.concatenate(parts)])
    qa, qb = np.polyval(a, 1j * w), np.polyval(b, 1j * w) * np.exp(-1j * w * L)
    q = qa + qb
    if np.any(np.abs(q) <= 1e-10 * (np.abs(qa) + np.abs(qb))):
        return -1
    change = float(np.unwrap(np.angle(q))[-1] - np.angle(q[0]))
    eps = np.polyval(b, 1j * w_top) * np.exp(-1j * w_top * L) / np.polyval(a, 1j * w_top)
    change += float(np.sum(np.pi / 2 - np.angle(1j * w_top - ra)))   # a(jω): ω_top -> ∞
    change -= float(np.angle(1.0 + eps))                            # delay term -> 0
    return int(round((n - 2.0 * change / np.pi) / 2.0))


class _Loop:
    """Frequency response, Ms and load response of C G e^{-Ls} for one plant."""

    def __init__(self, num, den, L, w):
        self.num, self.den, self.L, self.w = num, den, L, w
        s = 1j * w
        self.G = np.polyval(num, s) / np.polyval(den, s) * np.exp(-s * L)

    def ms(self, Kp, Ki, Kd, Tf):
        s = 1j * self.w
        C = Kp + Ki / s + (Kd * s / (1.0 + Tf * s) if Kd > 0 else 0.0)
        CG = C * self.G
        if abs(CG[-1]) > _TOP_LOOP_GAIN:     # the crossover is beyond the grid: unknown Ms
            return math.inf, self.w.size - 1
        S = np.abs(1.0 / (1.0 + CG))
        k = int(np.argmax(S))
        return float(S[k]), k

    def ms_refined(self, Kp, Ki, Kd, Tf):
        """Ms on the grid, then refined by a bounded 1-D search around the grid peak."""
        s = 1j * self.w
        S = np.abs(1.0 / (1.0 + (Kp + Ki / s + (Kd * s / (1.0 + Tf * s) if Kd > 0 else 0.0))
                         * self.G))
        peaks = np.flatnonzero((S[1:-1] >= S[:-2]) & (S[1:-1] >= S[2:])) + 1
        peaks = np.r_[peaks, int(np.argmax(S))]
        best = (float(np.max(S)), float(self.w[int(np.argmax(S))]))
        for k in peaks[np.argsort(S[peaks])[::-1][:4]]:          # the four highest peaks
            m, w = self._refine(Kp, Ki, Kd, Tf, k)
            if m > best[0]:
                best = (m, w)
        return best

    def _refine(self, Kp, Ki, Kd, Tf, k):
        lo, hi = self.w[max(k - 1, 0)], self.w[min(k + 1, self.w.size - 1)]

        def neg(lw):
            s = 1j * math.exp(lw)
            G = np.polyval(self.num, s) / np.polyval(self.den, s) * np.exp(-s * self.L)
            C = Kp + Ki / s + (Kd * s / (1.0 + Tf * s) if Kd > 0 else 0.0)
            return -abs(1.0 / (1.0 + C * G))

        r = minimize_scalar(neg, bounds=(math.log(lo), math.log(hi)), method="bounded",
                            options={"xatol": 1e-10})
        return float(-r.fun), float(math.exp(r.x))

    def load_response(self, Kp, Ki, Kd, Tf, dt, t_final):
        """y(t) for a unit step load at the plant input (e = -y), Tustin + exact delay.

        The delay is a whole number of samples (dt divides L); Tustin (trapezoidal) maps
        of plant and controller approximate the continuous loop to O(dt^2).
        """
        nd = int(round(self.L / dt))
        bp, ap = _tustin(self.num, self.den, dt)
        bc, ac = _tustin(*_pid_polys(Kp, Ki, Kd, Tf), dt)
        # Y/D = Bp Ac z^-nd / (Ap Ac + Bp Bc z^-nd), polynomials in z^-1
        numz = np.r_[np.zeros(nd), np.polymul(bp, ac)]
        dz1, dz2 = np.polymul(ap, ac), np.r_[np.zeros(nd), np.polymul(bp, bc)]
        m = max(dz1.size, dz2.size)
        denz = np.pad(dz1, (0, m - dz1.size)) + np.pad(dz2, (0, m - dz2.size))
        n = int(math.ceil(t_final / dt)) + 1
        d = np.ones(n)
        d[0] = 0.5                        # the step at t = 0, as the trapezoid sees it
        return lfilter(numz, denz, d)


def _tustin(num, den, dt):
    """Tustin map s = (2/dt)(1 - z^-1)/(1 + z^-1) of num/den: (b, a) in powers of z^-1."""
    n = den.size - 1
    c = 2.0 / dt

    def poly(p):
        out = np.zeros(n + 1)
        for k, coef in enumerate(p[::-1]):             # coef of s^k
            term = np.polymul(np.polynomial.polynomial.polypow([1.0, -1.0], k),
                              np.polynomial.polynomial.polypow([1.0, 1.0], n - k))
            out[:term.size] += coef * c ** k * term
        return out

    a = poly(den)
    return poly(num) / a[0], a / a[0]


def _frequency_grid(num, den, L, n=3000):
    roots = np.abs(np.r_[np.roots(num) if num.size > 1 else [], np.roots(den)])
    roots = roots[roots > 0]
    lo = min(np.min(roots) if roots.size else 1.0, 1.0 / L if L > 0 else np.inf, 1.0)
    hi = max(np.max(roots) if roots.size else 1.0, 1.0 / L if L > 0 else 0.0, 1.0)
    return np.geomspace(1e-3 * lo, 1e3 * hi, n)


def best_pid(plant, *, ms_max, structure="PI", hf_gain_max=None, delay=None,
             filter_N=BEST_PID_FILTER_N, objective="iae", grid=None):
    """The PI or PID with the smallest load IAE subject to a maximum sensitivity Ms.

    The MIGO design of Åström, Panagopoulos and Hägglund (1998) for PI and of
    Panagopoulos, Åström and Hägglund (2002) for PID: minimise the effect of a unit
    step load disturbance at the plant input subject to
    ``Ms = max_ω |1/(1 + C(jω) G(jω) e^{-jωL})| <= ms_max``, the delay exact.

    Parameters
    ----------
    plant : FOPDT, SOPDT or control.TransferFunction
        The plant; a transfer function (strictly proper, continuous) takes its delay
        from `delay`. The static (or integrating) gain must be positive.
    ms_max : float
        Largest maximum sensitivity allowed, > 1 (1.4 and 2.0 are MIGO's two levels).
    structure : {"PI", "PID"}
    hf_gain_max : float, optional
        PID only: bound on the controller's high-frequency gain
        |C(j∞)| = Kp + Kd/Tf (the measurement-noise gain). It acts through the filter:
        ``Tf = max(Td/filter_N, Kd/(hf_gain_max - Kp))`` and Kp < hf_gain_max.
    delay : float, optional
        Dead time (s) of a transfer-function plant (must be None for FOPDT/SOPDT).
    filter_N : float
        Derivative filter Tf = Td/N when `hf_gain_max` does not bind (default 10).
    objective : {"iae", "ie"}
        "iae" (default) minimises the true ∫|e| dt of the simulated load response;
        "ie" maximises Ki, i.e. minimises ∫e dt = 1/Ki, MIGO's surrogate (equal to the
        IAE when the load response does not cross zero).
    grid : array_like, optional
        Frequencies (rad/s) for Ms; default 3000 log-spaced points spanning 10^-3 of the
        slowest to 10^3 of the fastest plant root and 1/L.

    Returns
    -------
    BestPID
        Gains and the certificate: Ms (grid peak refined by a bounded 1-D search) and
        its frequency, stability by the argument principle on the exact-delay
        characteristic quasi-polynomial, IAE and IE of the load response.

    Raises
    ------
    ValueError
        Bad arguments, or no stabilising PI/PID with Ms <= ms_max was found.

    Notes
    -----
    Optimiser (scipy.optimize): the MIGO surrogate first — for each Kp on a log grid
    the largest Ki with Ms <= ms_max (``brentq`` on the Ms-boundary), the best Kp refined
    with ``minimize_scalar`` — which gives a feasible start on the constraint boundary;
    then ``COBYLA`` on (log Kp, log Ki[, log Td]) with the constraint
    ``ms_max - Ms >= 0``. COBYLA because Ms is a maximum over frequency (its gradient
    jumps where the peak frequency moves) and the IAE a simulated integral: a
    derivative-free method with inequality constraints suits both. The best feasible
    point met is returned. The load response is simulated with Tustin maps of plant
    and controller and the delay a whole number of samples (error O(dt^2)), until it
    has decayed to 1e-5 of its peak.

    References
    ----------
    .. [1] K. J. Åström, H. Panagopoulos and T. Hägglund, "Design of PI controllers based
       on non-convex optimization", Automatica 34(5), 1998.
    .. [2] H. Panagopoulos, K. J. Åström and T. Hägglund, "Design of PID controllers based
       on constrained optimisation", IEE Proc. Control Theory Appl. 149(1), 2002.
    .. [3] K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA, 2006, Ch. 7
       (``astrom2006advanced``).

    Examples
    --------
    >>> r = best_pid(FOPDT(1.0, 1.0, 1.0), ms_max=1.4)
    >>> r.success, r.stable, round(r.ms, 3)
    (True, True, 1.4)
    """
    num, den, L = _plant_parts(plant, delay)
    ms_max = v.real(ms_max, "ms_max", what="maximum sensitivity bound")
    if not ms_max > 1.0:
        raise ValueError(f"ms_max must be > 1 (Ms >= 1 for any loop), got {ms_max!r}")
    structure = v.choice(structure, "structure", ("PI", "PID"))
    objective = v.choice(objective, "objective", ("iae", "ie"))
    N = v.positive(filter_N, "filter_N", what="derivative filter constant")
    if hf_gain_max is not None:
        if structure != "PID":
            raise ValueError(f"hf_gain_max applies to structure='PID' only, got "
                             f"structure={structure!r}")
        hf_gain_max = v.positive(hf_gain_max, "hf_gain_max", what="|C(j∞)| bound")
    w = _frequency_grid(num, den, L) if grid is None else v.vector(grid, "grid")
    if np.any(w <= 0):
        raise ValueError("grid must hold positive frequencies (rad/s)")
    loop = _Loop(num, den, L, np.sort(w))
    counter = [0]

    def gains(x):
        Kp, Ki = math.exp(x[0]), math.exp(x[1])
        if structure == "PI":
            return Kp, Ki, 0.0, 0.0
        Td = math.exp(x[2])
        Kd = Kp * Td
        Tf = Td / N
        if hf_gain_max is not None:
            if Kp >= hf_gain_max:
                return None
            Tf = max(Tf, Kd / (hf_gain_max - Kp))
        return Kp, Ki, Kd, Tf

    def ms_of(x):
        g = gains(x)
        return math.inf if g is None else loop.ms(*g)[0]

    def iae_of(g, *, exact=False):
        counter[0] += 1
        return _load_iae(loop, g, exact=exact)

    def stable_at(x, integral=True):
        g = gains(x)
        if g is None:
            return False
        cn, cd = _pid_polys(*g)
        if not integral:                     # the loop without the integral term
            cn, cd = (np.array([g[0]]), np.array([1.0])) if g[2] == 0 else \
                (np.array([g[0] * g[3] + g[2], g[0]]), np.array([g[3], 1.0]))
        return _rhp_roots(np.polymul(cd, den), np.polymul(cn, num), L) == 0

    # 1. MIGO surrogate: for each Kp the largest Ki on the Ms boundary (along Ki from 0
    #    the loop stays stable while Ms stays bounded)
    def ki_max(Kp, Td=None):
        def excess(lki):
            x = [math.log(Kp), lki] + ([] if Td is None else [math.log(Td)])
            return ms_of(x) - ms_max
        lks = np.linspace(math.log(Kp) - 12.0, math.log(Kp) + 8.0, 41)
        vals = [excess(k) for k in lks]
        if not vals[0] < 0:
            return None
        for i in range(1, len(lks)):
            if not vals[i] < 0:
                return brentq(excess, lks[i - 1], lks[i], xtol=1e-10)
        return None

    def best_on_kp_grid(Td=None):
        kps = np.geomspace(1e-4, 1e4, 49) / abs(_dc_scale(num, den))
        best = None
        for Kp in kps:
            x0 = [math.log(Kp), -30.0] + ([] if Td is None else [math.log(Td)])
            if ms_of(x0) > ms_max or not stable_at(x0, integral=False):
                continue                     # start the Ki path from a stable PD/P loop
            lki = ki_max(Kp, Td)
            if lki is not None and (best is None or lki > best[1]):
                best = (math.log(Kp), lki)
        if best is None:
            return None
        r = minimize_scalar(lambda lk: -(ki_max(math.exp(lk), Td) or -1e3),
                            bounds=(best[0] - 0.2, best[0] + 0.2), method="bounded",
                            options={"xatol": 1e-6})
        lki = ki_max(math.exp(r.x), Td)
        if lki is not None and lki > best[1]:
            best = (float(r.x), lki)
        return best

    starts = []
    if structure == "PI":
        b = best_on_kp_grid()
        if b is not None:
            starts.append(list(b))
    else:
        wc = float(loop.w[np.argmin(np.abs(np.abs(loop.G) - np.abs(loop.G).max() / 2))])
        for td in (0.05, 0.2, 0.8):
            b = best_on_kp_grid(td / wc if L == 0 else td * max(L, 1.0 / wc))
            if b is not None:
                starts.append([b[0], b[1], math.log(td / wc if L == 0
                                                    else td * max(L, 1.0 / wc))])
    if not starts:
        raise ValueError(f"no stabilising {structure} with Ms <= {ms_max} was found "
                         f"(Kp from 1e-4 to 1e4 over the plant's gain)")

    best = {"f": math.inf, "x": None}

    def fun(x):
        g = gains(x)
        if g is None:
            return 1e12
        if objective == "ie":
            f = 1.0 / g[1]
        else:
            f = iae_of(g)[0]
        if ms_of(x) <= ms_max + 1e-9 and f < best["f"]:
            if not stable_at(x):             # Ms can be small on an unstable loop
                return 1e12
            best["f"], best["x"] = f, np.array(x, dtype=float)
        return f if math.isfinite(f) else 1e12

    for x0 in starts:
        fun(x0)
        minimize(fun, x0, method="COBYLA",
                 constraints=[{"type": "ineq", "fun": lambda x: ms_max - ms_of(x)}],
                 options={"rhobeg": 0.1, "maxiter": 400, "tol": 1e-7})
    if best["x"] is None:
        raise ValueError(f"no stabilising {structure} with Ms <= {ms_max} was found")
    Kp, Ki, Kd, Tf = gains(best["x"])
    ms, w_ms = loop.ms_refined(Kp, Ki, Kd, Tf)
    shrink = 1e-7
    while ms > ms_max and shrink < 0.1:   # the grid missed a peak's top: scale C down
        c = 1.0 - shrink
        m_c, w_c = loop.ms_refined(c * Kp, c * Ki, c * Kd, Tf)
        if m_c <= ms_max:
            Kp, Ki, Kd, ms, w_ms = c * Kp, c * Ki, c * Kd, m_c, w_c
        shrink *= 2.0
    cn, cd = _pid_polys(Kp, Ki, Kd, Tf)
    Z = _rhp_roots(np.polymul(cd, den), np.polymul(cn, num), L)
    iae, ie = iae_of((Kp, Ki, Kd, Tf), exact=True)
    stable = Z == 0 and math.isfinite(iae)
    ok = stable and ms <= ms_max * (1 + 1e-6)
    msg = (f"optimum found: Ms {ms:.4g} <= {ms_max:.4g}, closed loop stable" if ok
           else f"certificate failed: Ms {ms:.4g} (bound {ms_max:.4g}), RHP roots {Z}")
    s_top = 1j * loop.w[-10:]
    top = np.abs((Kp + Ki / s_top + (Kd * s_top / (1 + Tf * s_top) if Kd > 0 else 0.0))
                 * loop.G[-10:])
    if np.max(top) > 0.1 * _TOP_LOOP_GAIN:
        ok = False
        msg = (f"no finite optimum on the grid: the loop gain reached the grid's top "
               f"({loop.w[-1]:.3g} rad/s); without a delay the Ms bound alone does not "
               f"limit the bandwidth: give hf_gain_max (or a grid)")
    if not stable:
        raise ValueError(f"no stabilising {structure} with Ms <= {ms_max} was found "
                         f"({msg})")
    return BestPID(structure, Kp, Ki, Kd, Tf, Kp / Ki, Kd / Kp, ms, w_ms, ms_max,
                   Kp + (Kd / Tf if Kd > 0 else 0.0), hf_gain_max, stable, Z,
                   _STABILITY_METHOD, iae, ie, objective, ok, msg, counter[0])


@dataclass(frozen=True, eq=False)
class LoopAssessment:
    """Robustness and load rejection of one PI/PID on one plant (:func:`assess_pid`).

    Attributes
    ----------
    ms, ms_frequency : float
        Maximum sensitivity (refined grid peak) and its frequency (rad/s).
    stable : bool
        No closed-loop root in Re s >= 0 (argument principle, exact delay).
    rhp_roots : int
    iae, ie : float
        ∫|e| dt and ∫e dt for a unit step load at the plant input (inf if unstable).
    """

    ms: float
    ms_frequency: float
    stable: bool
    rhp_roots: int
    iae: float
    ie: float


def pid_gains(parameters, *, N=BEST_PID_FILTER_N):
    """(Kp, Ki, Kd, Tf) of :class:`twostage.pid.PIDParameters` with derivative filter N.

    Ideal form K (1 + 1/(Ti s) + Td s/(1 + Td s/N)): Kp = K, Ki = K/Ti, Kd = K Td,
    Tf = Td/N (as :func:`twostage.pid.pid_transfer_function` with the same N).

    Examples
    --------
    >>> pid_gains(PIDParameters(2.0, 4.0, 1.0))
    (2.0, 0.5, 2.0, 0.1)
    """
    if not isinstance(parameters, PIDParameters):
        raise TypeError(f"parameters must be PIDParameters, got {type(parameters).__name__}")
    N = v.positive(N, "N", what="derivative filter constant")
    Ki = 0.0 if math.isinf(parameters.Ti) else parameters.K / parameters.Ti
    return (parameters.K, Ki, parameters.K * parameters.Td, parameters.Td / N)


def assess_pid(plant, Kp, Ki, Kd=0.0, Tf=0.0, *, delay=None, grid=None):
    """Ms, stability and load IAE of C = Kp + Ki/s + Kd s/(1 + Tf s) on `plant` (exact delay).

    The same certificate as :func:`best_pid` computes, for any given controller
    (e.g. a tuning rule's, through :func:`pid_gains`).

    Examples
    --------
    >>> a = assess_pid(FOPDT(1.0, 1.0, 1.0), *pid_gains(amigo(FOPDT(1.0, 1.0, 1.0), "PI")))
    >>> round(a.ms, 3), a.stable, round(a.ie, 6)                 # ie = 1/Ki
    (1.249, True, 4.0)
    """
    num, den, L = _plant_parts(plant, delay)
    Kp = v.positive(Kp, "Kp", what="proportional gain")
    Ki = v.positive(Ki, "Ki", what="integral gain, 1/s (the load IAE needs integral action)")
    Kd = v.nonnegative(Kd, "Kd", what="derivative gain, s")
    Tf = v.nonnegative(Tf, "Tf", what="derivative filter time constant, s")
    if Kd > 0 and not Tf > 0:
        raise ValueError(f"Tf must be positive when Kd > 0 (a proper controller), got {Tf!r}")
    w = _frequency_grid(num, den, L) if grid is None else np.sort(v.vector(grid, "grid"))
    loop = _Loop(num, den, L, w)
    ms, w_ms = loop.ms_refined(Kp, Ki, Kd, Tf)
    cn, cd = _pid_polys(Kp, Ki, Kd, Tf)
    Z = _rhp_roots(np.polymul(cd, den), np.polymul(cn, num), L)
    iae, ie = (_load_iae(loop, (Kp, Ki, Kd, Tf), exact=True) if Z == 0
               else (math.inf, math.inf))
    return LoopAssessment(ms, w_ms, Z == 0 and math.isfinite(iae), Z, iae, ie)


def _load_iae(loop, g, *, exact=False):
    """(∫|y|, ∫y) of the unit-load response; the time scale from the Ms peak frequency."""
    w_peak = float(loop.w[loop.ms(*g)[1]])
    dt = min(0.05 / w_peak, (2.0 * g[3] if g[3] > 0 else math.inf))
    if loop.L > 0:
        dt = loop.L / math.ceil(loop.L / dt)
    if exact:
        dt /= 2
    t_final = 60.0 / w_peak
    for _ in range(12):
        y = loop.load_response(*g, dt, t_final)
        if not np.all(np.isfinite(y)) or np.max(np.abs(y)) > 1e6:
            return math.inf, math.inf
        peak = np.max(np.abs(y))
        tail = np.max(np.abs(y[-max(10, y.size // 10):]))
        if tail <= 1e-5 * peak:
            a = np.abs(y)
            return (float(dt * (a.sum() - 0.5 * (a[0] + a[-1]))),
                    float(dt * (y.sum() - 0.5 * (y[0] + y[-1]))))
        t_final *= 2.0
        if t_final / dt > 4e6:
            break
    return math.inf, math.inf


def _dc_scale(num, den):
    """|G| at the lowest non-zero coefficients (static gain, or integrating gain)."""
    return num[np.flatnonzero(num)[-1]] / den[np.flatnonzero(den)[-1]]
