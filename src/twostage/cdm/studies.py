"""The chapter's experiments: explorations of (τ, γ), checks of the stability conditions,
the saturation runs and the comparison with the LB600 chapter's PID rules.

Each returns a frozen result or a table; figures are in :mod:`twostage.cdm.figures`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import _validate as v
from ..identification import REFERENCE_MODEL, StepTest, autotune
from ..metrics import settling_time
from ..pid import DiscretePID, PIDParameters
from ..simulate import simulate_loop
from ..tuning import FOPDT, tune
from ._analysis import (
    DiscreteCDMController,
    Response,
    coefficient_variation_ranges,
    delay_loop_comparison,
    pade_check,
    step_response,
)
from ._design import (
    DISTURBANCES,
    MS_MAX,
    CDMDesign,
    controller_degrees,
    design,
    pade_model,
    peak_control,
    tau_for_saturation,
)
from ._standard import stability_conditions, target_polynomial
from .model import paper_plant
from .rivals import (
    LB600_DT,
    LB600_HORIZON,
    LB600_LOAD,
    LB600_PADE_ORDER,
    LB600_TAU,
    cdm_feasible,
    loop_figures,
)

__all__ = ["Exploration", "explore", "gamma_sweep", "StabilityCensus", "stability_census",
           "lipatov_sokolov_boundary", "PAPER_DESIGN", "format_polynomial", "paper_comparison",
           "saturated_runs", "LB600Comparison", "lb600_comparison", "pade_table", "tau_rule",
           "structure_table", "STABILITY_CASES", "stability_cases", "variation_table",
           "SATURATION_LIMITS", "saturation_table", "equal_terms_table", "flips_frame",
           "GAMMA2_VALUES", "PADE_TAUS"]


@dataclass(frozen=True, eq=False)
class Exploration:
    """One point of the tau/gamma exploration.

    Attributes
    ----------
    design : CDMDesign
    step : Response
        Unit reference step response (y and u).
    stable : bool
        Roots of P in the open left half-plane.
    overshoot : float
        max y - 1 (y for a unit step), >= 0.
    peak_u : float
        max |u|.
    """

    design: CDMDesign
    step: Response
    stable: bool
    overshoot: float
    peak_u: float



def explore(tau=1.6, gamma=(2.5, 2.0, 2.0), *, plant=None, disturbance="step",
            t_final=20.0, n=400):
    """Design with (tau, gamma) and compute the unit step response.

    Examples
    --------
    >>> e = explore(1.6, (2.5, 2, 2))
    >>> e.stable, round(e.overshoot, 3)
    (True, 0.0)
    """
    plant = paper_plant() if plant is None else plant
    d = design(plant, tau=tau, gamma=gamma, disturbance=disturbance)
    st = d.stability
    resp = step_response(d, t_final=t_final, n=n) if st.stable else _unstable(t_final, n)
    over = float(max(0.0, np.max(resp.y) - 1.0)) if st.stable else np.inf
    peak = float(np.max(np.abs(resp.u))) if st.stable else np.inf
    return Exploration(design=d, step=resp, stable=st.stable, overshoot=over, peak_u=peak)



#: The values of γ_2 of the chapter's sweep table and of its kernel-free explorer (the same
#: designs): from just above the limit γ_2* = 0.9 of the standard form to 1.5 times its 2.
GAMMA2_VALUES = (0.95, 1.2, 1.5, 2.0, 2.5, 3.0)


def gamma_sweep(values, *, index=2, tau=1.6, gamma=(2.5, 2.0, 2.0), t_final=80.0, n=4000):
    """Step-response figures of merit while one stability index γ_i moves.

    Parameters
    ----------
    values : sequence of float
        Values of γ_index (each > its stability limit, so that every loop is stable).
    index : int
        Which index moves, 1-based as in the paper.
    tau : float
        Equivalent time constant (s).
    gamma : sequence of float
        The other indices (the entry at `index` is replaced).
    t_final, n : float, int
        Horizon (s) and number of samples of the step response.

    Returns
    -------
    pandas.DataFrame
        Indexed by γ_index: γ_index/γ_index*, overshoot (%), 2 % settling time (s,
        :func:`twostage.metrics.settling_time`) and max |u| of the unit reference step.

    Raises
    ------
    ValueError
        If `index` is not one of the indices, or a value gives an unstable loop.

    References
    ----------
    .. [1] S. Manabe (1998) :cite:`manabe1998cdm`; M. Giernacki :cite:`giernacki2cdm`.

    Examples
    --------
    >>> row = gamma_sweep([2.0], t_final=20.0, n=400).loc[2.0]
    >>> round(float(row["overshoot (%)"]), 3), round(float(row["settling 2 % (s)"]), 2)
    (0.016, 3.41)
    """
    gamma = list(gamma)
    index = v.integer(index, "index", minimum=1)
    if index > len(gamma):
        raise ValueError(f"index must be one of 1..{len(gamma)} (the indices of gamma), "
                         f"got {index}")
    rows = []
    for g in values:
        gamma[index - 1] = g
        e = explore(tau, tuple(gamma), t_final=t_final, n=n)
        if not e.stable:
            raise ValueError(f"gamma_{index} = {g!r} gives an unstable loop (below its limit "
                             f"{e.design.gamma_star[index - 1]:.4g})")
        rows.append({f"γ_{index}": g, f"γ_{index}/γ_{index}*": g / e.design.gamma_star[index - 1],
                     "overshoot (%)": 100 * e.overshoot,
                     "settling 2 % (s)": settling_time(e.step.t, e.step.y, 1.0, initial=0.0),
                     "max |u|": e.peak_u})
    return pd.DataFrame(rows).set_index(f"γ_{index}")


def _unstable(t_final, n):
    t = np.linspace(0, t_final, n)
    nan = np.full_like(t, np.nan)
    return Response(t=t, r=np.ones_like(t), z=np.zeros_like(t), y=nan, u=nan)


@dataclass(frozen=True, eq=False)
class StabilityCensus:
    """How the Lipatov–Sokolov conditions classify random target polynomials.

    Attributes
    ----------
    n : int
        Polynomials drawn.
    sufficient_stable, sufficient_unstable, grey_zone : int
        How many the sufficient condition for stability, the sufficient condition
        for instability, or neither, classified (they add up to `n`).
    contradictions : int
        Verdicts contradicted by the roots (a sufficient condition that fails, or
        Routh–Hurwitz disagreeing with the roots): 0 when the conditions are right.
    manabe_112_contradicted : int
        Polynomials of degree >= 5 that meet the "γ_i > 1.12 γ_i*" form and are
        unstable (that form is not sufficient).
    """

    n: int
    sufficient_stable: int
    sufficient_unstable: int
    grey_zone: int
    contradictions: int
    manabe_112_contradicted: int

    def table(self):
        """One-row table with reader headers (the chapter prints it)."""
        return pd.DataFrame([{"sufficient: stable": self.sufficient_stable,
                              "sufficient: unstable": self.sufficient_unstable,
                              "grey zone": self.grey_zone,
                              "contradictions": self.contradictions,
                              "1.12 form contradicted": self.manabe_112_contradicted}],
                            index=[f"{self.n} random polynomials"])


def stability_census(n=4000, *, degrees=(3, 8), gamma_range=(0.4, 4.0), seed=1):
    """Classify random target polynomials by the stability conditions and check the roots.

    Each polynomial has a degree drawn uniformly from `degrees` (inclusive) and
    indices γ_i log-uniform in `gamma_range` (τ = 1), and is classified by
    :func:`twostage.cdm.stability_conditions`.

    Parameters
    ----------
    n : int
        Number of polynomials.
    degrees : (int, int)
        Smallest and largest degree, 3 <= low <= high.
    gamma_range : (float, float)
        Range of the stability indices, 0 < low < high.
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    StabilityCensus

    Raises
    ------
    ValueError
        For n < 1, a degree range outside [3, ...) or an empty index range.

    References
    ----------
    .. [1] A. V. Lipatov and N. I. Sokolov, "Some sufficient conditions for stability
       and instability of continuous linear stationary systems", Automation and
       Remote Control 39, 1979 :cite:`lipatov1979stability`.
    .. [2] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 :cite:`manabe1998cdm`.

    Examples
    --------
    >>> c = stability_census(200, seed=3)
    >>> c.sufficient_stable + c.sufficient_unstable + c.grey_zone, c.contradictions
    (200, 0)
    """
    n = v.integer(n, "n", minimum=1)
    low, high = (v.integer(d, "degrees", minimum=3) for d in degrees)
    if high < low:
        raise ValueError(f"degrees must be (low, high) with low <= high, got {degrees!r}")
    g_low, g_high = (v.positive(g, "gamma_range") for g in gamma_range)
    if not g_low < g_high:
        raise ValueError(f"gamma_range must be (low, high) with low < high, got {gamma_range!r}")
    rng = np.random.default_rng(seed)
    counts = dict.fromkeys(("stable", "unstable", "grey", "contradictions", "manabe"), 0)
    for _ in range(n):
        degree = int(rng.integers(low, high + 1))
        gamma = np.exp(rng.uniform(np.log(g_low), np.log(g_high), degree - 1))
        r = stability_conditions(target_polynomial(1.0, gamma))
        key = ("stable" if r.sufficient_stable else
               "unstable" if r.sufficient_unstable else "grey")
        counts[key] += 1
        counts["contradictions"] += int((r.sufficient_stable and not r.stable)
                                        or (r.sufficient_unstable and r.stable)
                                        or (r.hurwitz != r.stable))
        counts["manabe"] += int(degree >= 5 and r.manabe_112 and not r.stable)
    return StabilityCensus(n=n, sufficient_stable=counts["stable"],
                           sufficient_unstable=counts["unstable"], grey_zone=counts["grey"],
                           contradictions=counts["contradictions"],
                           manabe_112_contradicted=counts["manabe"])


def lipatov_sokolov_boundary(a=1.0, *, low=2.0, high=2.3, rtol=1e-10):
    """Stability boundary λ of γ = (a, c/a, a, c/a), found by bisection on c.

    For n = 5 with γ = (a, c/a, a, c/a) all three Lipatov–Sokolov ratios
    λ_i = 1/(γ_i γ_{i+1}) equal 1/c. The loop is stable for c above a boundary
    c*; this returns 1/c*, to compare with the constant 0.4655 of the sufficient
    condition (sharp when the result equals it).

    Parameters
    ----------
    a : float
        γ_1 = γ_3, > 0.
    low, high : float
        Bracket of c* (unstable at `low`, stable at `high`).
    rtol : float
        Relative width of the final bracket.

    Returns
    -------
    float
        λ* = 1/c* at the boundary.

    Raises
    ------
    ValueError
        If the bracket does not contain the boundary.

    References
    ----------
    .. [1] A. V. Lipatov and N. I. Sokolov (1979) :cite:`lipatov1979stability`.

    Examples
    --------
    >>> round(lipatov_sokolov_boundary(), 7)
    0.4655712
    """
    a = v.positive(a, "a", what="gamma_1 = gamma_3")
    low, high = v.positive(low, "low"), v.positive(high, "high")
    rtol = v.positive(rtol, "rtol")

    def stable(c):
        return stability_conditions(target_polynomial(1.0, [a, c / a, a, c / a])).stable

    if stable(low) or not stable(high):
        raise ValueError(f"the bracket [low, high] = [{low!r}, {high!r}] must be unstable at "
                         f"low and stable at high")
    while high / low - 1 > rtol:
        mid = np.sqrt(low * high)                          # bisection on log c
        low, high = (low, mid) if stable(mid) else (mid, high)
    return float(1.0 / high)


#: The paper's printed design (eqs. 14–21), as printed.
PAPER_DESIGN = {"τ (eq. 4)": "1.6", "γ (eq. 14)": "[2.5, 2, 2]",
                "γ* (eq. 15)": "[0.5, 0.9, 0.5]",
                "P_T (eq. 18)": "0.0524 s^4 + 0.3277 s^3 + 1.024 s^2 + 1.6 s + 1",
                "A (eq. 19)": "0.0524 s^2 + 0.3172 s", "B (eq. 20)": "0.9081 s^2 + 1.2828 s + 1",
                "F (eq. 21)": "1"}


def format_polynomial(p, digits):
    """``"c_n s^n + ... + c_0"`` with c_i printed to ``digits[i]`` decimals; zero terms dropped.

    >>> format_polynomial([0.05242, 0.31718, 0.0], [4, 4, 0])
    '0.0524 s^2 + 0.3172 s'
    """
    p = np.asarray(p, dtype=float)
    if len(digits) != p.size:
        raise ValueError(f"digits must give one precision per coefficient ({p.size}), "
                         f"got {len(digits)}")
    n = p.size - 1
    terms = []
    for i, (c, dg) in enumerate(zip(p, digits, strict=True)):
        k = n - i
        if c == 0:
            continue
        terms.append(f"{c:.{dg}f}" + ("" if k == 0 else " s" if k == 1 else f" s^{k}"))
    return " + ".join(terms)


def paper_comparison(d):
    """Table of the paper's printed design (eqs. 4, 14–21) against `d`, rounded as printed."""
    if not isinstance(d, CDMDesign):
        raise TypeError(f"d must be a CDMDesign, got {type(d).__name__}")
    ours = [f"{d.tau:.1f}", str([float(x) for x in d.gamma]),
            str([round(float(x), 12) for x in d.gamma_star]),
            format_polynomial(d.P_target, [4, 4, 3, 1, 0]), format_polynomial(d.A, [4, 4, 0]),
            format_polynomial(d.B, [4, 4, 0]), f"{d.F[0]:g}"]
    return pd.DataFrame({"quantity": list(PAPER_DESIGN), "paper": list(PAPER_DESIGN.values()),
                         "this book (rounded as printed)": ours}).set_index("quantity")


def saturated_runs(plant, taus, *, u_max, dt=0.01, t_final=12.0):
    """Unit reference steps of CDM designs on an actuator limited to ±u_max (sampled).

    Parameters
    ----------
    plant : control.TransferFunction
    taus : dict
        label -> τ (s) of the design (standard γ, step disturbances).
    u_max : float
        Actuator limit |u| <= u_max, applied by the loop.
    dt, t_final : float
        Sampling period and horizon (s).

    Returns
    -------
    dict
        label -> :class:`twostage.simulate.LoopResult`.
    """
    u_max = v.positive(u_max, "u_max", what="actuator limit")
    runs = {}
    for label, tau in taus.items():
        d = design(plant, tau=tau)
        runs[label] = simulate_loop(plant, DiscreteCDMController(d, dt=dt), t_final, dt=dt,
                                    reference=1.0, u_limits=(-u_max, u_max))
    return runs


@dataclass(frozen=True, eq=False)
class LB600Comparison:
    """CDM against the LB600 chapter's PID rules on its model with the exact dead time.

    Attributes
    ----------
    model : FOPDT
        The plant k e^{-T_0 s}/(T_Z s + 1).
    design : CDMDesign
        CDM design on the Padé model.
    runs : tuple of DelayLoopRun
        One per controller, CDM first, then the rules, then the autotuner.
    autotune : StepTest
        The LB600 autotuner's step test on the model.
    autotune_pid : PIDParameters
        Ziegler–Nichols PID tuned on the autotuner's model.
    """

    model: FOPDT
    design: CDMDesign
    runs: tuple
    autotune: StepTest
    autotune_pid: PIDParameters

    def run(self, name):
        """The :class:`DelayLoopRun` of controller `name`."""
        by = {r.name: r for r in self.runs}
        if name not in by:
            raise KeyError(f"no controller {name!r}; have {list(by)}")
        return by[name]

    def table(self):
        """Figures of merit and exact-delay margins, one row per controller."""
        return pd.DataFrame([
            {"controller": r.name, "overshoot (%)": r.overshoot,
             "settling 2 % (s)": r.settling_time, "IAE setpoint": r.iae_setpoint,
             "IAE load": r.iae_load, "max |u|": r.peak_u,
             "gain margin": r.margins.gain_margin, "phase margin (°)": r.margins.phase_margin,
             "delay margin (s)": r.margins.delay_margin, "M_s": r.margins.peak_sensitivity,
             "stable": r.margins.stable} for r in self.runs]).set_index("controller")


def lb600_comparison(model=REFERENCE_MODEL, *, tau=LB600_TAU, pade_order=LB600_PADE_ORDER,
                     rules=("Ziegler-Nichols", "Cohen-Coon", "AMIGO"), dt=LB600_DT, N=10.0,
                     t_final=200.0 + LB600_HORIZON, load_time=200.0, load=LB600_LOAD):
    """CDM on a Padé model of an FOPDT against PID rules and the LB600 autotuner.

    The CDM controller is designed on G_0(s) Pade_k(s); every loop then runs on
    the exact delay (:func:`twostage.cdm.delay_loop_comparison`): a unit setpoint
    step at t = 0 and an input load step at `load_time`. The rules are those of
    :mod:`twostage.tuning` on the true model; the autotuner identifies the model
    by a tangent step test (δ = 1 %, T_s = 15 s, :func:`twostage.identification.autotune`)
    and tunes Ziegler–Nichols on what it found.

    Parameters
    ----------
    model : FOPDT
        Default the LB600 reference model, paper eq. (5) of :cite:`obstawski2013lb600`.
    tau : float
        CDM equivalent time constant (s).
    pade_order : int
        Order of the Padé approximant the design uses.
    rules : sequence of str
        Keys of :data:`twostage.tuning.RULES` (PID form).
    dt, N : float
        Sampling period (s) and derivative filter of the PIDs.
    t_final, load_time, load : float
        Horizon (s), load step time (s) and size.

    Returns
    -------
    LB600Comparison

    References
    ----------
    .. [1] M. Giernacki, CDM tutorial :cite:`giernacki2cdm`; S. Manabe (1998)
       :cite:`manabe1998cdm`.
    .. [2] P. Obstawski, LB600 autotuning :cite:`obstawski2013lb600`.
    """
    if not isinstance(model, FOPDT):
        raise TypeError(f"model must be an FOPDT, got {type(model).__name__}")
    G0 = model.rational_part()
    d = design(pade_model(G0, model.delay, order=pade_order).model, tau=tau)
    controllers = {f"CDM (τ = {tau:g} s, Padé {pade_order})":
                   (DiscreteCDMController(d, dt=dt), d.controller)}
    for rule in rules:
        p = tune(model, rule, "PID")
        controllers[f"{rule} PID"] = (DiscretePID(p.K, p.Ti, p.Td, dt=dt, N=N),
                                      p.transfer_function(N=N))
    test = autotune(model, stabilization_time=15.0, deviation=1.0, method="tangent")
    p_auto = tune(test.model, "Ziegler-Nichols", "PID")
    controllers["LB600 autotune (ZN) PID"] = (DiscretePID(p_auto.K, p_auto.Ti, p_auto.Td, dt=dt,
                                                          N=N), p_auto.transfer_function(N=N))
    runs = delay_loop_comparison(G0, model.delay, controllers, t_final=t_final, dt=dt,
                                 load_time=load_time, load=load)
    return LB600Comparison(model=model, design=d, runs=tuple(runs), autotune=test,
                           autotune_pid=p_auto)


#: The τ (s) of the chapter's Padé table: from 10 s, faster than any design that passes,
#: to 40 s, where the order-2 design has lost its robustness.
PADE_TAUS = (10.0, 15.0, 20.0, 30.0, 40.0)


def pade_table(model=REFERENCE_MODEL, *, orders=(1, 2, 3), taus=(10.0, 15.0, 20.0, 30.0),
               dt=0.1, ms_max=MS_MAX):
    """Step 9 of the algorithm on an FOPDT plant: each (Padé order, tau) design checked.

    One row per design (:func:`twostage.cdm.pade_check`, exact delay): the Padé model's
    5-degree band, the loop's crossover, stability, M_s, the largest deviation of the
    sampled exact-delay response from the model's, and whether the check (with its guard,
    M_s <= `ms_max` and no right-half-plane controller zero or pole) passes.

    Returns
    -------
    pandas.DataFrame
        Indexed by ("Padé order", "τ (s)").
    """
    if not isinstance(model, FOPDT):
        raise TypeError(f"model must be an FOPDT, got {type(model).__name__}")
    rows = []
    for order in orders:
        m = pade_model(model.rational_part(), model.delay, order=order)
        for tau in taus:
            chk = pade_check(m, design(m.model, tau=tau), dt=dt, ms_max=ms_max)
            rows.append({"Padé order": order, "τ (s)": float(tau),
                         "Padé valid to (rad/s)": chk.valid_up_to,
                         "crossover (rad/s)": chk.crossover, "stable": chk.exact_stable,
                         "M_s": chk.peak_sensitivity,
                         "max |y_exact − y_model|": chk.max_deviation, "passed": chk.ok})
    return pd.DataFrame(rows).set_index(["Padé order", "τ (s)"])


def tau_rule(model=REFERENCE_MODEL, *, taus=(20.0, 25.0, 30.0, 40.0, 60.0), pade_order=2,
             dt=0.1, ms_max=MS_MAX):
    """The saturation rule "while u > u_max, increase tau" checked on an FOPDT plant.

    One row per tau: the control peak of a unit reference step (what the rule lowers), M_s
    with the exact delay, the controller's right-half-plane zeros and poles, the sampled
    loop's largest deviation from the model response (it diverges when huge), and whether
    the guard (:func:`twostage.cdm.tau_check`) passes.

    Examples
    --------
    >>> t = tau_rule(taus=(20.0, 40.0))
    >>> t["M_s"].round(2).tolist(), t["guard passes"].tolist()
    ([1.96, 3.03], [True, False])
    """
    if not isinstance(model, FOPDT):
        raise TypeError(f"model must be an FOPDT, got {type(model).__name__}")
    m = pade_model(model.rational_part(), model.delay, order=pade_order)
    rows = []
    for tau in taus:
        d = design(m.model, tau=tau)
        chk = pade_check(m, d, dt=dt, ms_max=ms_max)
        c = chk.check
        rows.append({"τ (s)": float(tau), "max |u|": peak_control(d), "M_s": c.peak_sensitivity,
                     "RHP zeros": ", ".join(f"{z.real:.3g}" for z in c.rhp_zeros) or "–",
                     "RHP poles": ", ".join(f"{z:.2g}" for z in c.rhp_poles) or "–",
                     "sampled loop": ("diverges" if not chk.max_deviation < 1.0
                                      else f"follows ({chk.max_deviation:.1e})"),
                     "guard passes": c.ok})
    return pd.DataFrame(rows).set_index("τ (s)")


def structure_table(m=2):
    """Paper Table 1 (after Hamamci) as the chapter prints it: the degrees for each disturbance.

    Parameters
    ----------
    m : int
        Degree of the plant denominator D(s) of the last column's example, m >= 1.

    Returns
    -------
    pandas.DataFrame
        Indexed by the expected disturbance (:data:`twostage.cdm.DISTURBANCES`): deg A,
        deg B and deg P in terms of m ("m+1", "2m"), the condition on A's lowest
        coefficients, and (p, q, n) for the given m (:func:`twostage.cdm.controller_degrees`).

    Examples
    --------
    >>> structure_table().loc["ramp", ["deg A", "deg P", "condition"]].tolist()
    ['m+1', '2m+1', 'l0 = l1 = 0']
    """
    m = v.integer(m, "m", minimum=1, what="degree of the plant denominator D(s)")
    rows = []
    for dist in DISTURBANCES:
        d = controller_degrees(m, dist)
        rows.append({"expected disturbance": dist,
                     "deg A": "m" + f"{d.degree_A - m:+d}".replace("+0", ""),
                     "deg B": "m" + f"{d.degree_B - m:+d}".replace("+0", ""),
                     "deg P": f"2m{d.degree_P - 2 * m:+d}".replace("+0", ""),
                     "condition": d.condition,
                     f"for m = {m}: (p, q, n)": (d.degree_A, d.degree_B, d.degree_P)})
    return pd.DataFrame(rows).set_index("expected disturbance")


#: The chapter's three index vectors γ (γ_1 first) checked against the stability conditions:
#: the paper's standard form (paper eq. 14), a quintic that meets the "1.12 γ*" form and is
#: unstable, and the best point of a Nelder–Mead search (30 random starts for each degree
#: 5 to 7, run once outside the book) for the largest min γ_i/γ_i* of an unstable polynomial.
STABILITY_CASES = {"paper (n = 4)": (2.5, 2.0, 2.0),
                   "1.12 counterexample": (4.5, 0.92, 1.67, 2.5),
                   "worst found": (18.862217, 0.203964, 7.782809, 0.494322)}


def stability_cases(cases=None):
    """The stability conditions of :func:`twostage.cdm.stability_conditions` on named γ vectors.

    Parameters
    ----------
    cases : dict of str -> sequence of float, optional
        Name -> stability indices γ_1 .. γ_{n-1} of a target polynomial with τ = 1
        (:func:`twostage.cdm.target_polynomial`); :data:`STABILITY_CASES` by default.

    Returns
    -------
    pandas.DataFrame
        Indexed by case: γ (3 significant digits), min γ_i/γ_i* over i = 2 .. n-2, min
        γ_iγ_{i+1}, the verdict of the 1.12 form and of the sufficient condition ("stable"
        or "–"), and the largest real part of the roots.

    Examples
    --------
    >>> t = stability_cases()
    >>> t.loc["1.12 counterexample", ["1.12 form", "sufficient"]].tolist()
    ['stable', '–']
    >>> bool(t.loc["1.12 counterexample", "max Re(root)"] > 0)
    True
    """
    cases = STABILITY_CASES if cases is None else cases
    if not isinstance(cases, dict) or not cases:
        raise TypeError(f"cases must be a non-empty dict of name -> gamma, got {cases!r}")
    rows = []
    for name, g in cases.items():
        g = v.vector(g, "cases", what=f"the stability indices of {name!r}")
        r = stability_conditions(target_polynomial(1.0, g))
        inner = slice(1, len(g) - 1)
        rows.append({"case": name, "γ": ", ".join(f"{x:.3g}" for x in g),
                     "min γᵢ/γᵢ*": float(np.min((r.gamma / r.gamma_star)[inner])),
                     "min γᵢγᵢ₊₁": float(np.min(r.gamma[:-1] * r.gamma[1:])),
                     "1.12 form": "stable" if r.manabe_112 else "–",
                     "sufficient": "stable" if r.sufficient_stable else "–",
                     "max Re(root)": r.max_real_part})
    return pd.DataFrame(rows).set_index("case")


def variation_table(p, **kwargs):
    """How far each coefficient a_i of `p` may be scaled alone with P staying stable.

    Parameters
    ----------
    p : array_like
        Characteristic polynomial, highest power first.
    **kwargs
        Passed to :func:`twostage.cdm.coefficient_variation_range` (search range, rtol).

    Returns
    -------
    pandas.DataFrame
        Indexed by the power i: the lowest and highest factor (0: any positive factor,
        inf: no upper limit) and whether Manabe and Kim's 0.5–3 range lies inside.

    Examples
    --------
    >>> t = variation_table(target_polynomial(1.6, (2.5, 2.0, 2.0)))
    >>> bool(t["0.5–3 inside?"].all()), round(float(t.loc[2, "lowest factor"]), 3)
    (True, 0.45)
    """
    ranges = coefficient_variation_ranges(p, **kwargs)
    return pd.DataFrame({"power i": np.arange(ranges.shape[0]), "lowest factor": ranges[:, 0],
                         "highest factor": ranges[:, 1],
                         "0.5–3 inside?": (ranges[:, 0] < 0.5) & (ranges[:, 1] > 3.0)}
                        ).set_index("power i")


#: The actuator limits of the chapter's saturation table (|u| <= u_max).
SATURATION_LIMITS = (1.05, 1.5, 2.0, 5.0, 10.0)


def saturation_table(plant=None, *, u_maxes=SATURATION_LIMITS, rtol=1e-4):
    """Step 8 of the algorithm (:func:`twostage.cdm.tau_for_saturation`) for several limits.

    Parameters
    ----------
    plant : control.TransferFunction, optional
        The rational plant; the paper's (:func:`twostage.cdm.paper_plant`) by default.
    u_maxes : sequence of float
        Actuator limits.
    rtol : float
        Relative tolerance of the bisection on τ.

    Returns
    -------
    pandas.DataFrame
        Indexed by u_max: the smallest τ, the settling time 2.5 τ it implies, the
        unsaturated control peak, M_s of the guarded answer and how many designs the
        search evaluated.

    Examples
    --------
    >>> t = saturation_table(u_maxes=(2.0,))
    >>> round(float(t.loc[2.0, "max |u|"]), 3)
    2.0
    """
    plant = paper_plant() if plant is None else plant
    rows = []
    for u_max in u_maxes:
        s = tau_for_saturation(plant, u_max=u_max, rtol=rtol)
        rows.append({"u_max": u_max, "smallest τ (s)": s.tau, "t_s ≈ 2.5 τ (s)": 2.5 * s.tau,
                     "max |u|": s.peak_u, "Mₛ": s.check.peak_sensitivity,
                     "designs evaluated": s.history.shape[1]})
    return pd.DataFrame(rows).set_index("u_max")


def equal_terms_table(comparison, outcome, model=REFERENCE_MODEL):
    """The equal-terms table: each candidate on the model and its held-out distribution.

    Parameters
    ----------
    comparison : twostage.contest.Comparison
        From :func:`twostage.cdm.rivals.rival_comparison`.
    outcome : twostage.contest.Outcome
        ``comparison.run()``.
    model : FOPDT
        The plant of the "(model)" columns (:func:`twostage.cdm.rivals.loop_figures`).

    Returns
    -------
    pandas.DataFrame
        Indexed by candidate: M_s, |C(j∞)| and load IAE on the model, then the median,
        IQR, worst and failures of the load IAE over the held-out plants.
    """
    rows = []
    for c in comparison.candidates:
        f = loop_figures(c.make(outcome.params[c.name]), model)
        sm = outcome.scores[c.name].summary("load IAE")
        rows.append({"candidate": c.name, "Mₛ": f.peak_sensitivity, "|C(j∞)|": f.hf_gain,
                     "load IAE (model)": f.load_iae, "median": sm.median, "IQR": sm.iqr,
                     "worst": sm.worst, "failures": sm.failures})
    return pd.DataFrame(rows).set_index("candidate")


def flips_frame(flips, comparison, changes):
    """The flips table as the chapter shows it, with the column "CDM feasible".

    Parameters
    ----------
    flips : twostage.contest.FlipTable
        ``contest.flip_table(comparison, changes, base=...)``.
    comparison : twostage.contest.Comparison
    changes : sequence of twostage.contest.Change
        The changes of `flips` (:func:`twostage.cdm.rivals.rival_changes`).

    Returns
    -------
    pandas.DataFrame
        :meth:`FlipTable.to_frame` without the "two stage" column (always CDM), plus
        whether the tuned CDM design meets each row's constraints
        (:func:`twostage.cdm.rivals.cdm_feasible`; the base row: it is tuned there).
    """
    frame = flips.to_frame().drop(columns=["two stage"])
    frame["CDM feasible"] = [True] + list(cdm_feasible(comparison, changes).values())
    return frame
