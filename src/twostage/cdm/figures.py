"""Figures of the CDM chapter: the coefficient diagram and response plots (drawing only).

Every ``plot_*`` function takes already computed results (a :class:`CDMDesign`, a
:class:`Response`, ...) and an optional axis, and returns the axis or figure.
:func:`exploration_figure` ((τ, γ) -> Figure) and :func:`structure_figure`
(disturbance type -> Figure) are the pure ``parameters -> Figure`` functions behind
the chapter's explorers (the tau/gamma widget and its kernel-free static version, and
the disturbance-type chooser).
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import matplotlib.ticker as mticker
import numpy as np
from matplotlib.transforms import ScaledTranslation

from ..plotting import COLORS, STYLE, finish, set_dynamic, subplots
from ._analysis import disturbance_response
from ._design import CDMDesign, design
from .model import paper_plant
from .studies import explore

__all__ = ["coefficient_diagram", "plot_response", "plot_variations", "plot_tracking",
           "exploration_figure", "plot_exploration", "ExplorationLimits", "exploration_limits",
           "structure_figure", "plot_delay_runs", "plot_saturated_runs", "exploration_alt",
           "ComparisonTables", "comparison_tables", "stability_cases_view", "pade_view",
           "tau_rule_view", "equal_terms_view", "flips_view"]

#: Legend text of the wide (9 in) widget and explorer figures, in pt: 9 pt stays above
#: 9 px when the figure is scaled into the 670 px column (CONTRIBUTING.md, "Figures").
_WIDE_LEGEND_PT = 9.5
#: Resolution of the wide widget figures (see plot_exploration).
_WIDE_DPI = 72


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076"
                             "\u2077\u2078\u2079")


def _decade_label(y, _pos=None):
    """Tick label 10^k in plain Unicode (10⁻¹, 10⁰, 10²); no mathtext parse per redraw."""
    k = int(round(np.log10(y))) if y > 0 else 0
    return "10" + str(k).translate(_SUPERSCRIPT) if np.isclose(y, 10.0**k) else ""


#: Curve and axis labels: mathtext (book figures) or plain Unicode (the widget, where a
#: mathtext string costs milliseconds to lay out on every redraw).
_LABELS = {
    True: {"a": r"1: $a_i$ of $P(s)$", "k": r"2: $k_i$ of $B(s)$", "kneg": r"$k_i<0$",
           "g": r"3: $\gamma_i$", "gs": r"4: $\gamma_i^*$", "x": r"power $i$ of $s$",
           "y": r"coefficients $a_i$, $k_i$",
           "y2": r"stability index $\gamma_i$, limit $\gamma_i^*$"},
    False: {"a": "1: aᵢ of P(s)", "k": "2: kᵢ of B(s)", "kneg": "kᵢ < 0", "g": "3: γᵢ",
            "gs": "4: γᵢ*", "x": "power i of s", "y": "coefficients aᵢ, kᵢ",
            "y2": "stability index γᵢ, limit γᵢ*"},
}


def coefficient_diagram(design, ax=None, *, show_controller=True, annotate=True,
                        mathtext=True):
    """Draw Manabe's coefficient diagram of a CDM design (the paper's Fig. 5).

    The abscissa is the power i of s, highest on the left as Manabe draws it.
    The left logarithmic axis carries curve 1, the coefficients a_i of P(s),
    curve 2, the coefficients k_i of B(s) (negative ones marked with a
    triangle at |k_i|), and the tau line a_0 tau^i. The right logarithmic
    axis carries curve 3, the stability indices gamma_i, and curve 4, the
    stability limits gamma_i*.

    Parameters
    ----------
    design : CDMDesign
    ax : matplotlib Axes, optional
        Axis for the coefficients; a twin axis is added for gamma.
    show_controller : bool
        Draw curve 2 (k_i).
    annotate : bool
        Write the curve numbers 1-4 of the paper next to the curves.
    mathtext : bool
        Typeset labels with mathtext (default); False uses plain Unicode labels
        and decade tick labels, which draw several times faster (the widget).

    Returns
    -------
    (ax, ax_gamma)
        The coefficient axis and the stability-index axis.

    References
    ----------
    .. [1] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).
    .. [2] W. Giernacki, "Projektowanie układu regulacji odpornej wspomagane algorytmem
       CDM", Pomiary Automatyka Robotyka (``giernacki2cdm``).
    """
    if not isinstance(design, CDMDesign):
        raise TypeError(f"design must be a CDMDesign, got {type(design).__name__}")
    fig, ax = subplots(ax=ax)
    lab = _LABELS[bool(mathtext)]
    a = design.P[::-1]                                 # a_0 .. a_n
    n = a.size - 1
    i = np.arange(n + 1)
    ax.semilogy(i, np.abs(a), "o-", color=COLORS[0], label=lab["a"])
    tau_line = design.a0 * design.tau ** i.astype(float)
    ax.semilogy(i, tau_line, ":", color=COLORS[7], lw=1.2,
                label=tau_line_label(design.tau, mathtext))
    if show_controller:
        k = design.k
        ik = np.arange(k.size)
        nz = np.abs(k) > 0
        ax.semilogy(ik[nz], np.abs(k[nz]), "s--", color=COLORS[1], ms=5,
                    label=lab["k"])
        neg = nz & (k < 0)
        if np.any(neg):
            ax.semilogy(ik[neg], np.abs(k[neg]), "v", color="red", ms=8, label=lab["kneg"])
    ax.set_xlim(n + 0.4, -0.4)                         # highest power on the left (Manabe)
    ax.set_ylim(*_coefficient_ylim(design))
    ax.set_xticks(i)
    ax2 = ax.twinx()
    ig = np.arange(1, n)
    if ig.size == 0:                                   # n = 1: no stability index
        finish(ax, xlabel=lab["x"], ylabel=lab["y"])
        return ax, ax2
    ax2.semilogy(ig, design.stability.gamma, "^-", color=COLORS[2], label=lab["g"])
    ax2.semilogy(ig, design.stability.gamma_star, "v--", color=COLORS[3],
                 label=lab["gs"])
    ax2.set_ylim(*_gamma_ylim(design))
    for a_ in (ax, ax2):                               # decade labels only (and faster redraw)
        a_.yaxis.set_minor_formatter(mticker.NullFormatter())
        if not mathtext:
            a_.yaxis.set_major_formatter(mticker.FuncFormatter(_decade_label))
            # no minor ticks in the widget: each is two lines and two (empty) labels
            # drawn on every redraw, a third of the redraw time of the explorer
            a_.yaxis.set_minor_locator(mticker.NullLocator())
    ax2.set_ylabel(lab["y2"])
    ax2.grid(False)
    ax2.spines["right"].set_visible(True)
    if annotate:
        ax.annotate("1", (i[-1], abs(a[-1])), xytext=(-4, 7), textcoords="offset points",
                    color=COLORS[0])
        ax2.annotate("3", (ig[0], design.stability.gamma[0]), xytext=(-12, 4),
                     textcoords="offset points", color=COLORS[2])
        ax2.annotate("4", (ig[0], design.stability.gamma_star[0]), xytext=(-12, -10),
                     textcoords="offset points", color=COLORS[3])
        if show_controller and np.any(np.abs(design.k) > 0):
            ax.annotate("2", (0, abs(design.k[0])), xytext=(-12, -10),
                        textcoords="offset points", color=COLORS[1])
    finish(ax, xlabel=lab["x"], ylabel=lab["y"], legend=False)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper right",
              fontsize=_WIDE_LEGEND_PT if not mathtext else "small")
    return ax, ax2


def _coefficient_ylim(design):
    """Coefficient axis: every |a_i|, |k_i| > 0 and the tau line, head room for the legend."""
    i = np.arange(design.P.size).astype(float)
    ys = np.r_[np.abs(design.P), design.a0 * design.tau ** i,
               np.abs(design.k[np.abs(design.k) > 0])]
    return float(np.min(ys)) / 2, float(np.max(ys)) * 40


def _gamma_ylim(design):
    """Stability-index axis: the indices and their limits, at least 0.2 to 5."""
    st = design.stability
    lo = min(np.min(st.gamma_star[st.gamma_star > 0]), 0.2)
    return float(lo) / 2, float(max(np.max(st.gamma), 5.0)) * 4


def tau_line_label(tau, mathtext=True):
    """Legend text of the tau line; the changing number is kept out of mathtext (speed)."""
    head = r"$\tau$ line $a_0\tau^i$, " if mathtext else "τ line a₀τⁱ, "
    return head + f"τ = {tau:.3g} s"


def plot_response(response, axes=None, *, label=None, color=None, reference=True):
    """Plot y(t) (and r(t)) on axes[0] and u(t) on axes[1]; returns the axes."""
    if axes is None:
        _, axes = subplots(2, 1, sharex=True, figsize=(7.0, 4.2))
    ay, au = axes
    if reference:
        ay.plot(response.t, response.r, color=COLORS[7], lw=1.0, ls="--", label="reference r")
    ay.plot(response.t, response.y, color=color, label=label or "output y")
    au.plot(response.t, response.u, color=color, label=label or "control u")
    finish(ay, ylabel="output y")
    finish(au, xlabel="time t (s)", ylabel="control u")
    return axes


def plot_tracking(response, axes=None):
    """The paper's Fig. 4: square-wave tracking, output and control."""
    axes = plot_response(response, axes)
    axes[0].set_title("square-wave tracking (paper Fig. 4)")
    return axes


def plot_variations(nominal, variations, ax=None):
    """The paper's Fig. 6: step responses with each d_i moved by +-delta."""
    _, ax = subplots(ax=ax)
    styles = {-1: "--", 1: ":"}
    ax.plot(nominal.t, nominal.y, color="k", lw=2.0, label="nominal")
    for pv in variations:
        ax.plot(pv.response.t, pv.response.y, ls=styles[int(np.sign(pv.delta))],
                color=COLORS[pv.i % len(COLORS)], label=pv.label)
    finish(ax, xlabel="time t (s)", ylabel="output y")
    ax.legend(loc="lower right", ncol=2, fontsize="small")
    return ax


# distance (points) of the axis labels from the axes edge in the widget's fixed layout
_XLABEL_PT, _YLABEL_PT = 20.0, 34.0


def exploration_figure(tau=1.6, gamma=(2.5, 2.0, 2.0), *, plant=None, fig=None,
                       t_final=20.0):
    """Coefficient diagram, step response and control signal for (tau, gamma).

    This is the pure params -> Figure function of the chapter's key exploration
    (for the kernel-free static widget: call it on a grid of tau or gamma_1).

    Parameters
    ----------
    tau : float
        Equivalent time constant (s).
    gamma : sequence of 3 floats
        gamma_1..gamma_3 for the paper's plant (n = 4).
    plant : control.TransferFunction, optional
        Default: the paper's plant (11).
    fig : matplotlib Figure, optional
        Figure to clear and redraw (the widget reuses one).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return plot_exploration(explore(tau, gamma, plant=plant, t_final=t_final), fig=fig)



@dataclass(frozen=True)
class ExplorationLimits:
    """Fixed axis limits of :func:`plot_exploration` (each a (low, high) pair or None).

    A slider that keeps the axes still shows the curves move, not the axes; and a
    figure whose axes do not change is repainted only where its curves are (the
    widget's blitted redraw, :class:`twostage.widgets.output.BlitRenderer`).
    """

    coefficients: tuple
    gamma: tuple
    y: tuple | None
    u: tuple | None


def _span(values, margin=0.05):
    lo, hi = float(np.min(values)), float(np.max(values))
    pad = margin * (hi - lo if hi > lo else 1.0)
    return (lo - pad, hi + pad)


def exploration_limits(explorations):
    """Axis limits that hold every :class:`Exploration` in `explorations`.

    The coefficient and stability-index axes use the head room of
    :func:`coefficient_diagram`; the response axes span the stable loops with a
    5 % margin (matplotlib's default), None when no loop is stable.

    Examples
    --------
    >>> from twostage.cdm import explore
    >>> lim = exploration_limits([explore(1.6, (g, 2.0, 2.0)) for g in (1.5, 2.5, 4.0)])
    >>> [round(x, 3) for x in lim.y]        # overshoot 22 % at γ₁ = 1.5, 5 % of 1.22 margin
    [-0.061, 1.281]
    """
    explorations = list(explorations)
    if not explorations:
        raise ValueError("explorations must hold at least one Exploration, got none")
    cd = np.array([_coefficient_ylim(e.design) for e in explorations])
    gam = np.array([_gamma_ylim(e.design) for e in explorations])
    ys = [e.step.y for e in explorations if e.stable]
    us = [e.step.u for e in explorations if e.stable]
    return ExplorationLimits(
        coefficients=(float(cd[:, 0].min()), float(cd[:, 1].max())),
        gamma=(float(gam[:, 0].min()), float(gam[:, 1].max())),
        y=_span(np.concatenate(ys)) if ys else None,
        u=_span(np.concatenate(us)) if us else None)


def plot_exploration(exploration, fig=None, *, limits=None):
    """Draw an :class:`Exploration`: coefficient diagram | step response over control.

    When `fig` was drawn by this function for a polynomial of the same degree,
    the lines are updated in place (the widget's fast path); otherwise the
    figure is cleared and drawn anew. `limits` (:class:`ExplorationLimits`,
    e.g. from :func:`exploration_limits` over a slider's range) fixes the axes;
    by default they follow the design.

    The lines, the two titles and nothing else change in an in-place update
    with fixed `limits`: the figure names them as its dynamic artists
    (:func:`twostage.plotting.set_dynamic`, read by
    :class:`twostage.widgets.output.BlitRenderer`).
    """
    if limits is not None and not isinstance(limits, ExplorationLimits):
        raise TypeError(f"limits must be an ExplorationLimits or None, got "
                        f"{type(limits).__name__}")
    e = exploration
    if fig is not None and _refresh(fig, e, limits):
        return fig
    with plt.rc_context(STYLE):
        if fig is None:
            # a fixed layout: constrained layout would triple the redraw time of the widget
            # 72 dpi: 648 px wide, shown at its natural size in the 670 px column, so its
            # text is as large as a 100 dpi PNG scaled into the column (about 1 px per pt)
            # at half the pixels to paint on every redraw
            fig = plt.figure(figsize=(9.0, 3.8), layout="none", dpi=_WIDE_DPI)
        fig.clear()
        gs = fig.add_gridspec(2, 2, width_ratios=(1.1, 1.0), left=0.075, right=0.98,
                              bottom=0.13, top=0.91, wspace=0.42, hspace=0.32)
        ax_cd = fig.add_subplot(gs[:, 0])
        ay = fig.add_subplot(gs[0, 1])
        au = fig.add_subplot(gs[1, 1], sharex=ay)
        ax_cd, ax_g = coefficient_diagram(e.design, ax_cd, annotate=False, mathtext=False)
        plot_response(e.step, (ay, au))
        ay.legend().remove()
        au.legend().remove()
        _fix_text_positions([ax_cd, ax_g, ay, au])
    fig._cdm_handles = {"n": e.design.P.size, "cd": ax_cd, "gamma": ax_g, "y": ay, "u": au}
    _titles(fig, e)
    _apply_limits(fig, limits)
    _name_dynamic(fig)
    return fig


def _apply_limits(fig, limits):
    if limits is None:
        return
    h = fig._cdm_handles
    h["cd"].set_ylim(*limits.coefficients)
    h["gamma"].set_ylim(*limits.gamma)
    for ax, lim in ((h["y"], limits.y), (h["u"], limits.u)):
        if lim is not None:
            ax.set_ylim(*lim)


def _name_dynamic(fig):
    """Name the artists an in-place update changes (see plot_exploration)."""
    h = fig._cdm_handles
    # the legend too: drawn last (its z-order), it stays above the curves as in a full draw
    set_dynamic(fig, [*h["cd"].get_lines(), *h["gamma"].get_lines(), h["y"].get_lines()[-1],
                      h["u"].get_lines()[-1], h["cd"].title, h["y"].title,
                      h["cd"].get_legend()])



def _fix_text_positions(axes):
    """Pin axis-label and title positions (axes coordinates) for the widget's fixed layout.

    Left automatic, matplotlib places every label and title on each draw from the
    bounding boxes of all tick labels of the axis and its shared siblings, which is
    about half of a redraw; the fixed layout of :func:`plot_exploration` makes that
    unnecessary.
    """
    for ax in axes:
        fig = ax.figure

        def shifted(dx, dy, ax=ax, fig=fig):                # axes fraction + points
            return ax.transAxes + ScaledTranslation(dx / 72.0, dy / 72.0, fig.dpi_scale_trans)

        ax.xaxis.set_label_coords(0.5, 0.0, transform=shifted(0.0, -_XLABEL_PT))
        if ax.yaxis.get_label_position() == "right":
            ax.yaxis.set_label_coords(1.0, 0.5, transform=shifted(_YLABEL_PT, 0.0))
        else:
            ax.yaxis.set_label_coords(0.0, 0.5, transform=shifted(-_YLABEL_PT, 0.0))
        ax.set_title(ax.get_title(), y=1.0)             # an explicit y: no auto placement



def _titles(fig, e):
    h = fig._cdm_handles
    g = ", ".join(f"{x:.2f}" for x in e.design.gamma)
    # plain unicode, not mathtext: a new mathtext string costs ~25 ms to parse per redraw
    # Text.set_text keeps the font set up under the style (set_title would restyle it)
    h["cd"].title.set_text(f"τ = {e.design.tau:.2f} s, γ = [{g}]")
    if e.stable:
        h["y"].title.set_text(f"overshoot {100 * e.overshoot:.1f} %, max|u| = {e.peak_u:.2f}")
    else:
        h["y"].title.set_text("closed loop unstable")



def _tau_label(tau):
    return tau_line_label(tau, mathtext=False)



def _refresh(fig, e, limits=None):
    """Update the lines of a figure drawn by plot_exploration; False if it cannot."""
    h = getattr(fig, "_cdm_handles", None)
    d = e.design
    if h is None or h["n"] != d.P.size or fig.axes[:1] != [h["cd"]]:
        return False
    cd, ag = h["cd"].get_lines(), h["gamma"].get_lines()
    if len(ag) != 2 or len(cd) not in (3, 4) or (np.any(d.k < 0) and len(cd) == 3):
        return False                                   # negative k_i: redraw with markers
    i = np.arange(d.P.size)
    cd[0].set_ydata(np.abs(d.P[::-1]))
    cd[1].set_ydata(d.a0 * d.tau ** i.astype(float))
    k = d.k
    ik = np.arange(k.size)
    nz = np.abs(k) > 0
    cd[2].set_data(ik[nz], np.abs(k[nz]))
    if len(cd) == 4:                                   # the k_i < 0 markers: in the legend
        neg = nz & (k < 0)                             # only while there are any
        cd[3].set_data(ik[neg], np.abs(k[neg]))
        _coefficient_legend(h, show_negative=bool(np.any(neg)))
    st = d.stability
    ag[0].set_ydata(st.gamma)
    ag[1].set_ydata(st.gamma_star)
    for text in h["cd"].get_legend().get_texts():
        if text.get_text().startswith(("τ line", r"$\tau$ line")):
            text.set_text(_tau_label(d.tau))
    for ax, sig in ((h["y"], e.step.y), (h["u"], e.step.u)):
        ax.get_lines()[-1].set_data(e.step.t, sig)
    if limits is None:
        h["cd"].set_ylim(*_coefficient_ylim(d))
        h["gamma"].set_ylim(*_gamma_ylim(d))
        for ax in (h["y"], h["u"]):
            ax.relim()
            ax.autoscale_view()
    else:
        _apply_limits(fig, limits)
    _titles(fig, e)
    return True


def _coefficient_legend(h, show_negative):
    """Legend of the coefficient diagram, with the k_i < 0 entry only when it applies."""
    legend = h["cd"].get_legend()
    if len(legend.get_texts()) == (6 if show_negative else 5):
        return
    lines = h["cd"].get_lines() + h["gamma"].get_lines()
    handles = [ln for ln in lines if show_negative or ln is not h["cd"].get_lines()[3]]
    h["cd"].legend(handles, [ln.get_label() for ln in handles], loc="upper right",
                   fontsize=_WIDE_LEGEND_PT)
    _name_dynamic(h["cd"].figure)                      # the new legend is a new artist



def _z_limits(ax, z):
    """Disturbance axis that always shows the zero level (a constant step is a jump from 0)."""
    lo, hi = min(0.0, float(np.min(z))), max(0.0, float(np.max(z)))
    pad = 0.08 * (hi - lo if hi > lo else 1.0)
    ax.set_ylim(lo - pad, hi + pad)



def structure_figure(disturbance="step", *, plant=None, tau=1.6, fig=None):
    """Response to the chosen disturbance type, for the matching structure and another one.

    Left: the disturbance z(t) at the plant input; right: y(t) (r = 0) for the
    design with the chosen Tab. 1 structure and for a comparison structure:
    "none" (no integrator), or "step" when "none" is chosen. A figure drawn by
    this function before is updated in place.
    """
    plant = paper_plant() if plant is None else plant
    kind = {"none": "step"}.get(disturbance, disturbance)
    other = "step" if disturbance == "none" else "none"
    d = design(plant, tau=tau, disturbance=disturbance)
    ref = design(plant, tau=tau, disturbance=other)
    t_final = 12.0 * tau
    r1 = disturbance_response(d, kind, t_final=t_final, n=400)
    r0 = disturbance_response(ref, kind, t_final=t_final, n=400)
    z = r1.z if kind != "impulse" else np.r_[1.0, np.zeros(r1.t.size - 1)]
    labels = [f"structure for '{disturbance}' (deg A = {d.degrees.degree_A}, "
              f"{d.degrees.condition})",
              f"structure for '{other}' (deg A = {ref.degrees.degree_A}, "
              f"{ref.degrees.condition})"]
    title = f"{kind} disturbance at the plant input"
    h = getattr(fig, "_cdm_structure", None) if fig is not None else None
    if h is not None and fig.axes == [h["z"], h["y"]]:
        h["z"].get_lines()[0].set_data(r1.t, z)
        h["z"].title.set_text(title)                 # keeps the style's font and position
        for line, resp in zip(h["y"].get_lines(), (r1, r0), strict=False):
            line.set_data(resp.t, resp.y)
        for text, lab in zip(h["y"].get_legend().get_texts(), labels, strict=False):
            text.set_text(lab)
        for ax in (h["z"], h["y"]):
            ax.relim()
            ax.autoscale_view()
        _z_limits(h["z"], z)
        return fig
    with plt.rc_context(STYLE):
        if fig is None:
            fig = plt.figure(figsize=(9.0, 3.2), layout="none", dpi=_WIDE_DPI)
        fig.clear()
        az, ay = fig.subplots(1, 2, gridspec_kw=dict(left=0.08, right=0.98, bottom=0.15,
                                                      top=0.9, wspace=0.25))
        az.plot(r1.t, z, color="k")
        finish(az, xlabel="time t (s)", ylabel="disturbance z", title=title)
        ay.plot(r1.t, r1.y, label=labels[0])
        ay.plot(r0.t, r0.y, ls="--", label=labels[1])
        finish(ay, xlabel="time t (s)", ylabel="output y", title="output (r = 0)")
        ay.legend(loc="center right", fontsize=_WIDE_LEGEND_PT)
        _z_limits(az, z)
        _fix_text_positions([az, ay])
    fig._cdm_structure = {"z": az, "y": ay}
    return fig


def plot_delay_runs(runs, *, u_range=None, axes=None):
    """Output (top) and control (bottom) of :class:`DelayLoopRun` s, one colour each.

    Parameters
    ----------
    runs : sequence of DelayLoopRun
    u_range : (float, float), optional
        Limits of the control axis (the peaks of aggressive PIDs would flatten the rest).
    axes : pair of Axes, optional

    Returns
    -------
    ndarray of Axes, shape (2,)
    """
    if axes is None:
        fig, axes = subplots(2, 1, sharex=True, figsize=(7.5, 4.6))
    for i, r in enumerate(runs):
        axes[0].plot(r.run.t, r.run.y, color=COLORS[i % len(COLORS)], label=r.name)
        axes[1].plot(r.run.t, r.run.u, color=COLORS[i % len(COLORS)], label=r.name)
    if u_range is not None:
        axes[1].set_ylim(*u_range)
    finish(axes[0], ylabel="output y")
    finish(axes[1], xlabel="time t (s)", ylabel="control u", legend=False)
    return axes


def plot_saturated_runs(runs, *, u_max, axes=None):
    """Output and applied control of runs on a limited actuator (label -> LoopResult).

    The limit +u_max is drawn as a dotted line on the control axis.

    Returns
    -------
    ndarray of Axes, shape (2,)
    """
    if axes is None:
        fig, axes = subplots(2, 1, sharex=True, figsize=(7.0, 4.2))
    for i, (label, run) in enumerate(runs.items()):
        axes[0].plot(run.t, run.y, color=COLORS[i % len(COLORS)], label=label)
        axes[1].plot(run.t, run.u, color=COLORS[i % len(COLORS)], label=label)
    axes[1].axhline(u_max, color="k", lw=0.8, ls=":")
    finish(axes[0], ylabel="output y")
    finish(axes[1], xlabel="time t (s)", ylabel="applied u")
    return axes


def exploration_alt(gamma2, label=None, *, tau=1.6):
    """Alt text of one frame of the chapter's gamma_2 explorer (screen readers)."""
    return (f"Left: coefficient diagram for tau = {tau:g} s and gamma_2 = {gamma2:g}, with the "
            f"stability indices against their limits; right: the step response and the "
            f"control signal, with the overshoot and the control peak in the title.")


@dataclass(frozen=True, eq=False)
class ComparisonTables:
    """The LB600 comparison split in two tables that fit the page's column.

    Attributes
    ----------
    performance : pandas.io.formats.style.Styler
        Overshoot, settling time, IAE of the setpoint and of the load response, control peak.
    robustness : pandas.io.formats.style.Styler
        M_s, gain, phase and delay margins (exact delay), and stability.
    """

    performance: object
    robustness: object


_PERFORMANCE = {"overshoot (%)": "overshoot (%)", "settling 2 % (s)": "settling (s)",
                "IAE setpoint": "IAE setpoint", "IAE load": "IAE load", "max |u|": "max |u|"}
_ROBUSTNESS = {"M_s": "Mₛ", "gain margin": "gain margin", "phase margin (°)": "phase m. (°)",
               "delay margin (s)": "delay m. (s)", "stable": "stable"}


def comparison_tables(table):
    """Split :meth:`LB600Comparison.table` into a performance and a robustness table.

    The one table with eleven columns is wider than the page's column (814 px in
    676 px); two tables of five columns, with short headers and rounded numbers,
    fit it, so M_s and "stable" are always in view.
    """
    names = table.rename(index=lambda n: n.replace("LB600 autotune (ZN) PID", "LB600 autotune")
                         .replace("Ziegler-Nichols", "Ziegler–Nichols")
                         .replace("Cohen-Coon", "Cohen–Coon")).rename_axis(None)

    def styled(columns, digits):
        part = names[list(columns)].rename(columns=columns)
        if "stable" in part:
            part["stable"] = part["stable"].map({True: "yes", False: "no"})
        fmt = {c: f"{{:.{digits}g}}" for c in part.columns if part[c].dtype.kind == "f"}
        return (part.style.format(fmt, na_rep="–")
                .set_table_styles([{"selector": "th, td", "props": "padding: 0.2em 0.7em"}]))

    return ComparisonTables(performance=styled(_PERFORMANCE, 3), robustness=styled(_ROBUSTNESS, 3))


#: The page's cell padding for its wide tables (the equal-terms and flips tables).
_PADDING = [{"selector": "th, td", "props": "padding: 0.2em 0.6em"}]


def stability_cases_view(table):
    """The stability-cases table for the page, every number to 4 decimals.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`twostage.cdm.stability_cases`.
    """
    return table.style.format(precision=4)


_PADE_HEADERS = {"Padé valid to (rad/s)": "5° band (rad/s)", "crossover (rad/s)": "crossover",
                 "M_s": "Mₛ", "max |y_exact − y_model|": "max dev."}


def pade_view(table):
    """The Padé table for the page: short headers, frequencies to 3 decimals, M_s to 3 digits.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`twostage.cdm.pade_table` (indexed by Padé order and τ).
    """
    return (table.rename(columns=_PADE_HEADERS).style
            .format({"5° band (rad/s)": "{:.3f}", "crossover": "{:.3f}", "Mₛ": "{:.3g}",
                     "max dev.": "{:.2g}"})
            .format_index("{:g}", axis=0, level=1))


def tau_rule_view(table):
    """The τ-rule table for the page: the control peak to 3 decimals, M_s to 3 digits.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`twostage.cdm.tau_rule` (indexed by τ).
    """
    return table.style.format({"max |u|": "{:.3f}", "M_s": "{:.3g}"}).format_index("{:g}")


def equal_terms_view(table):
    """The equal-terms table for the page: every number to 3 decimals, padded cells.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`twostage.cdm.equal_terms_table`.
    """
    return table.style.format(precision=3).set_table_styles(_PADDING)


def flips_view(frame):
    """The flips table for the page: the median gain in %, no index, padded cells.

    Parameters
    ----------
    frame : pandas.DataFrame
        From :func:`twostage.cdm.flips_frame`.
    """
    return frame.style.format({"median gain": "{:+.1%}"}).hide(axis="index").set_table_styles(
        _PADDING)
