"""Figures of the LB600 chapter (drawing only: they draw results computed elsewhere).

:func:`detection_figure` is the static explorer's pure ``(δ, T_s) -> Figure`` function.
"""

from __future__ import annotations

import numpy as np

from ..plotting import COLORS, ensure_legible, finish, subplots
from ._autotune import StepTest, autotune
from ._fit import _LEVEL2, TangentFit, TwoPointFit
from .model import REFERENCE_MODEL
from .studies import ClosedLoop
from .tank import LabTank

__all__ = ["plot_step_test", "plot_sweep", "plot_static_characteristic", "plot_closed_loops",
           "detection_figure", "detection_alt", "plot_table1_agreement"]


def plot_step_test(result, *, ax=None, reference=None, construction=True, legend=True):
    """Draw an autotune step test: record, detection instant, identified model (Figs. 1-2).

    Parameters
    ----------
    result : StepTest
        From :func:`autotune`.
    ax : matplotlib Axes, optional
    reference : FOPDT, optional
        Also draw this model's response (default eq. 5; pass False for none).
    construction : bool
        Draw the tangent (Fig. 1) or the 50 % / 63.2 % times (Fig. 2).

    Returns
    -------
    (Figure, Axes)
    """
    if not isinstance(result, StepTest):
        raise TypeError(f"result must be a StepTest, got {type(result).__name__}")
    fig, ax = subplots(ax=ax)
    t, y, used = result.t, result.y, result.used
    det, fit = result.detection, result.fit
    y0 = det.baseline
    ax.plot(t[~used], y[~used], color="0.7", lw=1.0, label="record after the stop")
    ax.plot(t[used], y[used], color=COLORS[0], lw=1.2, label="record used")
    ax.axvline(result.t_step, color="0.4", lw=0.8, ls=":")
    ax.axvspan(det.anchor_time, det.time, color=COLORS[4], alpha=0.18,
               label=f"last $T_s$ window ({det.time - det.anchor_time:.3g} s)")
    ax.axvline(det.time, color=COLORS[4], lw=1.2,
               label=f"steady state declared, t = {det.time:.4g} s")
    ident = y0 + result.model.step_response(t, t_step=result.t_step, du=result.du)
    m = result.model
    ax.plot(t, ident, color=COLORS[1], ls="--",
            label=f"identified: k = {m.gain:.3g}, $T_Z$ = {m.time_constant:.3g} s, "
                  f"$T_0$ = {m.delay:.3g} s")
    if reference is not False:
        ref = REFERENCE_MODEL if reference is None else reference
        ax.plot(t, y0 + ref.step_response(t, t_step=result.t_step, du=result.du),
                color=COLORS[2], ls=":", lw=1.4, label="reference, paper eq. 5")
    if construction and isinstance(fit, TangentFit):
        tt = np.array([fit.t_a, fit.t_b])
        ax.plot(tt, [fit.baseline, fit.final], color=COLORS[3], lw=1.2,
                label="tangent (paper Fig. 1)")
        ax.plot([fit.t_inflection], [fit.y_inflection], "o", color=COLORS[3], ms=4)
    elif construction and isinstance(fit, TwoPointFit):
        for level, tk, name in ((0.5, fit.t1, "$t_1$ (50 %)"), (_LEVEL2, fit.t2, "$t_2$ (63.2 %)")):
            yk = fit.baseline + level * (fit.final - fit.baseline)
            ax.plot([tk, tk], [fit.baseline, yk], color=COLORS[3], lw=1.0)
            ax.plot([tk], [yk], "o", color=COLORS[3], ms=4)
            ax.annotate(name, (tk, yk), textcoords="offset points", xytext=(4, -12),
                        fontsize="small")
        ax.axvline(fit.t_aux, color=COLORS[3], lw=0.8, ls="--",
                   label="auxiliary time t, paper eq. 1")
    finish(ax, xlabel="time t (s)", ylabel="level y (% of range)", legend=legend)
    return fig, ax


def plot_sweep(sweep, *, column="max_err_Tk", threshold=None, ax=None):
    """Identification error against T_s/T_Z (one line per method), with the paper's 25 % / 45 %.

    Returns
    -------
    (Figure, Axes)
    """
    fig, ax = subplots(ax=ax)
    names = {"tangent": "Ziegler–Nichols tangent", "two-point": "Cohen–Coon two-point"}
    for i, (method, g) in enumerate(sweep.groupby("method", sort=False)):
        g = g.sort_values("ratio")
        ax.plot(100 * g["ratio"], g[column], drawstyle="steps-post", color=COLORS[i],
                label=names.get(method, method))
    for i, (r, name) in enumerate(((0.25, "paper: ZN 25 %"), (0.45, "paper: CC 45 %"))):
        ax.axvline(100 * r, color=COLORS[i], ls=":", lw=1.0, label=name)
    if threshold is not None:
        ax.axhline(threshold, color="0.3", ls="--", lw=0.8, label=f"threshold {threshold:g} %")
    ax.set_ylim(bottom=0)
    finish(ax, xlabel="stabilization time $T_s$ / $T_Z$ (%)",
           ylabel="relative error (%)")
    return fig, ax


def plot_static_characteristic(tank, *, level=50.0, ax=None):
    """Draw the static characteristic y(u) and its local gain (paper Fig. 4).

    Returns
    -------
    (Figure, array of two Axes)
    """
    if not isinstance(tank, LabTank):
        raise TypeError(f"tank must be a LabTank, got {type(tank).__name__}")
    if ax is None:
        fig, axes = subplots(1, 2, figsize=(7.0, 3.2))
    else:
        fig, axes = ax[0].figure, ax
    u = np.linspace(0.0, 100.0, 401)
    u_star = tank.operating_point(level)
    m = tank.linearise(level)
    a, b = axes
    a.plot(u, tank.static_characteristic(u), color=COLORS[0], label="tank, steady state")
    uu = np.array([u_star - 15.0, u_star + 15.0])
    a.plot(uu, level + m.gain * (uu - u_star), color=COLORS[1], ls="--",
           label=f"slope k = {m.gain:.3g} at {level:g} %")
    a.plot([u_star], [level], "o", color=COLORS[1], ms=4)
    a.axvspan(0.0, 35.0, color="0.85", alpha=0.5, label="strongly nonlinear (paper: < 35 %)")
    finish(a, xlabel="pump drive u (%)", ylabel="level y (%)", legend=False)
    a.legend(loc="upper left")
    b.plot(u, tank.static_gain(u), color=COLORS[0], label="local gain dy/du")
    b.axhline(m.gain, color=COLORS[1], ls="--", lw=0.8, label="eq. (5): k = 1.7")
    b.axvspan(0.0, 35.0, color="0.85", alpha=0.5)
    finish(b, xlabel="pump drive u (%)", ylabel="dy/du (%/%)", legend=False)
    b.legend(loc="center", bbox_to_anchor=(0.55, 0.4))
    return fig, axes


_LINESTYLES = ("-", "--", "-.", (0, (1, 1)))


def plot_closed_loops(results, *, ax=None):
    """Draw level and pump drive of several :class:`ClosedLoop` runs (label -> result).

    Each run gets its own colour and line style, so that two runs with the same
    settings (lying on top of each other) can both be seen.

    Returns
    -------
    (Figure, array of two Axes)
    """
    if ax is None:
        fig, axes = subplots(2, 1, figsize=(7.0, 4.6), sharex=True)
    else:
        fig, axes = ax[0].figure, ax
    first = True
    for i, (label, res) in enumerate(results.items()):
        if not isinstance(res, ClosedLoop):
            raise TypeError(f"results[{label!r}] must be a ClosedLoop, got {type(res).__name__}")
        lp, c = res.loop, COLORS[i % len(COLORS)]
        ls = _LINESTYLES[i % len(_LINESTYLES)]        # identical loops stay visible
        if first:
            axes[0].plot(lp.t, lp.r, color="0.3", lw=0.9, ls=":", label="setpoint")
            first = False
        axes[0].plot(lp.t, lp.y, color=c, ls=ls,
                     label=f"{label}: IAE {res.iae:.0f} % s, overshoot {res.overshoot:.0f} %")
        axes[1].plot(lp.t, lp.u, color=c, ls=ls, lw=1.0)
    finish(axes[0], ylabel="level y (%)")
    finish(axes[1], xlabel="time t (s)", ylabel="pump drive u (%)")
    return fig, axes


def detection_alt(stabilization_time, label=None, *, deviation=1.0):
    """Alt text of one frame of the chapter's T_s explorer (screen readers)."""
    return (f"Step response of the reference model with the stabilization time "
            f"{stabilization_time:g} s and deviation {deviation:g} %: a vertical line marks "
            f"where the test declares steady state, and the identified model (dashed) "
            f"falls short of the true response the earlier the test stops.")


def detection_figure(deviation=1.0, stabilization_time=15.0, *, method="tangent",
                     noise_std=0.0, seed=0, plant=None):
    """Pure function (δ, T_s) -> matplotlib Figure: one autotune step test, drawn.

    This is the key exploration of the chapter, for a precomputed grid of
    static images: the step record, where steady state is declared, and the
    identified model against eq. (5).

    Parameters
    ----------
    deviation : float
        δ, stabilization deviation (% of range).
    stabilization_time : float
        T_s (s).
    method : {"tangent", "two-point"}
    noise_std : float
        Measurement noise (%).
    seed : int
        Noise seed.
    plant : FOPDT or LabTank, optional
        Default the reference model eq. (5).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = detection_figure(3.0, 10.0)
    >>> len(fig.axes)
    1
    """
    plant = REFERENCE_MODEL if plant is None else plant
    res = autotune(plant, stabilization_time=stabilization_time, deviation=deviation,
                   method=method, noise_std=noise_std, seed=seed,
                   smoothing=2.0 if noise_std > 0 else 0.0)
    fig, ax = subplots(figsize=(7.0, 5.4))
    plot_step_test(res, ax=ax, legend=False)
    # legend below the axes, in two columns: it covers neither the record nor the T_s window
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize="medium",
              frameon=False)
    e = res.model.relative_errors(REFERENCE_MODEL)
    ax.set_title(f"δ = {deviation:g} %, $T_s$ = {stabilization_time:g} s: errors "
                 f"$T_0$ {e[0]:.0f} %, $T_Z$ {e[1]:.0f} %, k {e[2]:.0f} %")
    ax.set_xlim(0.0, max(150.0, res.detection.time + 40.0))
    return fig


def plot_table1_agreement(comparison, *, bands=(10.0, 20.0)):
    """Ours against the paper's Table 1, one point per cell, a panel per quantity.

    The diagonal is perfect agreement; the shaded wedges are the ±`bands` %
    relative errors. Tangent and two-point cells have their own markers.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    fig, axes = subplots(1, 3, figsize=(9.0, 3.3))
    names = {"T0": "dead time $T_0$ (s)", "T": "time constant $T_Z$ (s)", "k": "gain $k$"}
    markers = {"tangent": ("o", "ZN tangent"), "two-point": ("s", "CC two-point")}
    for ax, q in zip(axes, ("T0", "T", "k"), strict=True):
        c = comparison[comparison["quantity"] == q]
        lo = 0.8 * float(min(c["paper"].min(), c["ours"].min()))
        hi = 1.2 * float(max(c["paper"].max(), c["ours"].max()))
        line = np.array([lo, hi])
        for band, alpha in zip(sorted(bands, reverse=True), (0.12, 0.22), strict=False):
            ax.fill_between(line, line * (1 - band / 100), line * (1 + band / 100),
                            color="0.5", alpha=alpha, lw=0, label=f"±{band:g} %")
        ax.plot(line, line, color="0.2", lw=0.8)
        for i, (method, (marker, label)) in enumerate(markers.items()):
            m = c[c["method"] == method]
            ax.scatter(m["paper"], m["ours"], s=22, marker=marker, color=COLORS[i],
                       label=label, zorder=3)
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        finish(ax, xlabel=f"paper: {names[q]}", ylabel="ours" if q == "T0" else None,
               legend=False)
    axes[0].legend(loc="upper left", fontsize="small")
    ensure_legible(fig)                     # 9 in wide: scaled into the page's column
    return fig, axes
