"""Relay experiment for the critical frequency and gain, and Ziegler–Nichols PID.

Bucz et al. :cite:`bucz2010sine` choose the sine-wave frequency from the
plant's critical frequency ω_c (their eq. 26), found by a relay experiment
after Rotač (switch SB in position "3" of their Fig. 1). We use the relay
feedback test of Åström and Hägglund :cite:`astrom1984relay`: a relay of
amplitude d (around a bias u0, with optional hysteresis ε) closes the loop,
the loop settles into a limit cycle of period T_c and output amplitude a, and
the describing function of the relay gives

.. math::

    \\omega_c \\approx \\frac{2\\pi}{T_c}, \\qquad K_c \\approx \\frac{4 d}{\\pi a}.

Notation

===========  ===================================  =======
name         symbol                               unit
===========  ===================================  =======
amplitude    relay amplitude d                    u
hysteresis   hysteresis half-width ε              y
omega_c      critical (phase-crossover) freq. ω_c  rad/s
critical_gain  critical gain K_c = 1/|G(jω_c)|     u/y
period       oscillation period T_c = 2π/ω_c       s
===========  ===================================  =======
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import _validate as v
from ..pid import PIDParameters
from ..simulate import LoopResult, simulate_loop
from ._lti import experiment_plant, frequency_response_of, siso
from .identification import fit_sine

__all__ = ["PhaseCrossover", "phase_crossover", "RelayExperiment", "relay_experiment",
           "ziegler_nichols_pid"]


@dataclass(frozen=True, eq=False)
class PhaseCrossover:
    """Exact critical point of a model: arg G(jω_c) = -180°.

    Attributes
    ----------
    omega_c : float
        Critical frequency (rad/s).
    critical_gain : float
        K_c = 1/|G(jω_c)|.
    period : float
        T_c = 2π/ω_c (s).
    """

    omega_c: float
    critical_gain: float
    period: float



def phase_crossover(G, *, omega_min=1e-3, omega_max=1e4):
    """First frequency where the unwrapped phase of `G` reaches -180°.

    Parameters
    ----------
    G : control.LTI
        Continuous single-input single-output model (the first input is used).
    omega_min, omega_max : float
        Search band (rad/s).

    Returns
    -------
    PhaseCrossover

    Raises
    ------
    ValueError
        If the phase never reaches -180° in the band.

    Examples
    --------
    >>> import control
    >>> pc = phase_crossover(control.tf([1], [1, 3, 3, 1]))   # 1/(s+1)^3
    >>> round(pc.omega_c ** 2, 9), round(pc.critical_gain, 9)
    (3.0, 8.0)
    """
    G = siso(G)
    omega_min = v.positive(omega_min, "omega_min", what="rad/s")
    omega_max = v.positive(omega_max, "omega_max", what="rad/s")
    w = np.logspace(np.log10(omega_min), np.log10(omega_max), 4000)
    phase = np.unwrap(np.angle(frequency_response_of(G, w)))
    idx = np.nonzero(phase <= -np.pi)[0]
    if idx.size == 0 or idx[0] == 0:
        raise ValueError(f"G has no phase crossover (-180 deg) in [{omega_min}, {omega_max}] "
                         f"rad/s: a relay test would not oscillate")
    k = idx[0]
    g_k = frequency_response_of(G, w[k:k + 1])[0]

    def f(om):                                  # unwrapped phase + π, continued from w[k]
        return phase[k] + np.angle(frequency_response_of(G, np.array([om]))[0] / g_k) + np.pi

    omega_c = brentq(f, w[k - 1], w[k], xtol=1e-14, rtol=1e-13)
    gain = 1.0 / abs(frequency_response_of(G, np.array([omega_c]))[0])
    return PhaseCrossover(omega_c=float(omega_c), critical_gain=float(gain),
                          period=2 * math.pi / omega_c)



@dataclass(frozen=True, eq=False)
class RelayExperiment:
    """Result of a relay feedback experiment.

    Attributes
    ----------
    omega_c : float
        Estimated critical frequency 2π/T_c (rad/s).
    critical_gain : float
        Estimated critical gain 4d/(πa), with a the first-harmonic amplitude.
    period : float
        Mean oscillation period T_c over the analysed cycles (s).
    oscillation_amplitude : float
        a: amplitude of the fundamental (least-squares sine fit at 2π/T_c over
        the analysed whole cycles) of the *measured* output, the quantity the
        describing function relates to the relay's fundamental 4d/π.
    peak_amplitude : float
        Half the peak-to-peak measured output over the analysed cycles (the
        classical reading of a; biased upwards by measurement noise).
    hysteresis : float
        The relay hysteresis ε used.
    cycles : int
        Number of whole limit cycles analysed.
    loop : LoopResult
        The simulated run.
    """

    omega_c: float
    critical_gain: float
    period: float
    oscillation_amplitude: float
    peak_amplitude: float
    hysteresis: float
    cycles: int
    loop: LoopResult

    @property
    def phase(self):
        """Predicted arg G at the oscillation (rad): -π + arcsin(ε/a) + ω h.

        With hysteresis ε the relay's describing function is
        (4d/(πa)) e^{-j arcsin(ε/a)}, so the limit cycle sits where
        G(jω) = -(πa/(4d)) e^{j arcsin(ε/a)} :cite:`astrom1984relay`: the test
        measures a point *before* the phase crossover. The sampled relay adds a
        delay of about one sample h (the hold, h/2, and switching at the first
        sample after the crossing, h/2 on average), which moves the point by
        a further +ω h. The remaining error is that of the describing function
        (harmonics), about 1° on the motor model.
        """
        lag = math.asin(min(1.0, self.hysteresis / self.oscillation_amplitude))
        return -math.pi + lag + self.omega_c * float(self.loop.dt)

    @property
    def point(self):
        """The measured point of G(jω_c estimate): e^{j phase} / K_c."""
        return complex(math.cos(self.phase), math.sin(self.phase)) / self.critical_gain



class _Relay:
    """Relay with hysteresis around a bias: u = u0 ± d."""

    def __init__(self, amplitude, hysteresis, bias):
        self.d, self.eps, self.u0 = amplitude, hysteresis, bias
        self.reset()

    def reset(self):
        self.state = 1.0

    def __call__(self, r, y):
        e = r - y
        if e > self.eps:
            self.state = 1.0
        elif e < -self.eps:
            self.state = -1.0
        return self.u0 + self.d * self.state



def relay_experiment(plant, *, setpoint, amplitude, bias=0.0, hysteresis=0.0, t_final=60.0,
                     dt=0.01, disturbance=0.0, x0=None, noise_std=0.0, seed=None,
                     discard_cycles=3):
    """Simulate a relay feedback test on `plant` and estimate ω_c and K_c.

    Parameters
    ----------
    plant : control.LTI
        The plant; if it has two inputs, the second receives `disturbance`.
    setpoint : float
        Output level around which the relay oscillates.
    amplitude : float
        Relay amplitude d (> 0).
    bias : float
        Input u0 around which the relay switches (the operating input).
    hysteresis : float
        Relay hysteresis ε (>= 0); choose it above the noise level.
    t_final, dt : float
        Run length and sampling period (s).
    disturbance : float
        Constant second input (e.g. load torque) for a two-input plant.
    x0 : array_like, optional
        Initial state (default: the steady state for `bias`).
    noise_std, seed :
        Measurement noise standard deviation and its seed.
    discard_cycles : int
        Limit cycles to skip as the start-up transient.

    Returns
    -------
    RelayExperiment

    Raises
    ------
    ValueError
        If fewer than two whole cycles remain after `discard_cycles`.

    Notes
    -----
    The describing function of the relay is N(a) = 4d/(πa) (with hysteresis
    ε, N(a) = (4d/(πa)) e^{-j arcsin(ε/a)}, so the point found has
    arg G = -π + arcsin(ε/a), see :attr:`RelayExperiment.phase`); the limit
    cycle sits where G(jω) = -1/N(a) :cite:`astrom1984relay`. The amplitude a
    is that of the fundamental of the measured output: for a periodic cycle
    the ratio of fundamentals, a/(4d/π), is exactly |G(jω)| at the cycle's
    frequency, so K_c is biased only through the frequency. The frequency is
    approximate, because the relay switches on the full output (harmonics
    included) and, when sampled, up to one sample late; its error is measured
    in the tests and the chapter.

    References
    ----------
    .. [1] K. J. Åström and T. Hägglund, "Automatic tuning of simple regulators with
       specifications on phase and amplitude margins", Automatica, 1984
       (``astrom1984relay``).
    """
    amplitude = v.positive(amplitude, "amplitude", what="relay amplitude d")
    hysteresis = v.nonnegative(hysteresis, "hysteresis", what="relay hysteresis")
    setpoint = v.real(setpoint, "setpoint")
    bias = v.real(bias, "bias", what="relay bias u0")
    discard_cycles = v.integer(discard_cycles, "discard_cycles", minimum=0)
    sys, channel, u_ss = experiment_plant(plant, bias, disturbance)
    if x0 is None:
        x0 = np.linalg.solve(np.asarray(sys.A), -np.asarray(sys.B) @ u_ss)
    relay = _Relay(amplitude, hysteresis, bias)
    loop = simulate_loop(sys, relay, t_final, dt=dt, reference=setpoint,
                         disturbance=disturbance, disturbance_channel=channel, x0=x0,
                         noise_std=noise_std, seed=seed)
    u = np.asarray(loop.u)                                      # the relay's one output
    ups = np.nonzero((u[1:] > bias) & (u[:-1] < bias))[0] + 1   # relay switches up
    ups = ups[discard_cycles:]
    if ups.size < 3:
        raise ValueError(f"relay test too short: {max(ups.size - 1, 0)} whole cycles after "
                         f"discarding {discard_cycles}; need >= 2 (increase t_final={t_final!r})")

    t = loop.t
    cycles = int(ups.size - 1)
    period = float((t[ups[-1]] - t[ups[0]]) / cycles)
    # only the measured (noisy) output is available to the experimenter
    ts, ym = t[ups[0]:ups[-1]], np.asarray(loop.y_measured)[ups[0]:ups[-1]]
    peak = 0.5 * float(np.max(ym) - np.min(ym))
    # the describing function relates fundamentals: relay 4d/π, output a (Åström-Hägglund)
    a = fit_sine(ts, ym, 2 * math.pi / period).amplitude        # `cycles` >= 2 periods
    return RelayExperiment(omega_c=2 * math.pi / period,
                           critical_gain=4 * amplitude / (math.pi * a),   # K_c = 4d/(πa)
                           period=period, oscillation_amplitude=a, peak_amplitude=peak,
                           hysteresis=hysteresis, cycles=cycles, loop=loop)



def ziegler_nichols_pid(critical_gain, period):
    """Ziegler–Nichols frequency-response PID: K = 0.6 K_c, T_i = T_c/2, T_d = T_c/8.

    From :cite:`ziegler1942optimum`; it moves the critical point to
    L(jω_c) = -0.6(1 + j 0.47) (the paper's C_PID ≈ [-0.6, -j0.28]).

    References
    ----------
    .. [1] J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
       Transactions of the ASME, 1942 (``ziegler1942optimum``).

    Examples
    --------
    >>> ziegler_nichols_pid(10.0, 2.0)
    PIDParameters(K=6, Ti=1, Td=0.25)
    """
    critical_gain = v.positive(critical_gain, "critical_gain", what="K_c")
    period = v.positive(period, "period", what="T_c, s")
    return PIDParameters(0.6 * critical_gain, period / 2.0, period / 8.0)
