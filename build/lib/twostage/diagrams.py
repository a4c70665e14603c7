"""Block diagrams drawn by code (matplotlib patches; no numerics here).

:func:`structure_diagram` draws the paper's Fig. 1: structure 1a, where the
supervisor O selects or weights the outputs of free-running controllers, and
structure 1b, where O gates each controller with o_n.
"""

from __future__ import annotations

from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from . import _validate as v
from .plotting import COLORS, subplots

__all__ = ["structure_diagram", "block", "arrow"]


def block(ax, x, y, w, h, text, color):
    """Draw a rounded block centred at (x, y) of size w x h with a label."""
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                                fc=color, ec="black", lw=1.2, alpha=0.9))
    ax.text(x, y, text, ha="center", va="center", fontsize=11)


def arrow(ax, p, q, text=None, offset=(0.0, 0.12), dashed=False):
    """Draw a signal arrow from p to q, labelled at its midpoint."""
    ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=12, lw=1.2,
                                 color="black", linestyle="--" if dashed else "-",
                                 shrinkA=0, shrinkB=0))
    if text:
        ax.text((p[0] + q[0]) / 2 + offset[0], (p[1] + q[1]) / 2 + offset[1], text,
                ha="center", va="bottom", fontsize=10)


def structure_diagram(structure="1a", *, n=3, ax=None):
    """Draw structure 1a or 1b of a multi-stage controller with n controllers.

    Parameters
    ----------
    structure : {"1a", "1b"}
        Fig. 1a (controllers run freely, O selects/weights their outputs) or
        Fig. 1b (O gates each controller with o_n; at o_n = 0 it is off).
    n : int
        Number of controllers drawn (S_1, S_2, ..., S_n with an ellipsis for n > 3).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    structure = v.choice(structure, "structure", ("1a", "1b"))
    n = v.integer(n, "n", minimum=1)
    fig, ax = subplots(figsize=(6.2, 3.4), ax=ax)
    labels = [f"$S_{i + 1}$" for i in range(min(n, 3))]
    if n > 3:
        labels[-1] = f"$S_{{{n}}}$"
    ys = [2.6 - 1.1 * i for i in range(len(labels))]
    sx = 3.0
    ax.text(0.1, 1.5, "plant\nstate\n$x$", ha="center", va="center", fontsize=10)
    # distribution bus from the plant state to every controller
    ax.plot([0.6, 0.9], [1.5, 1.5], color="black", lw=1.2)
    ax.plot([0.9, 0.9], [ys[-1], ys[0]], color="black", lw=1.2)
    for y, lab in zip(ys, labels, strict=True):
        arrow(ax, (0.9, y), (sx - 0.55, y))
        block(ax, sx, y, 1.1, 0.7, lab, "#d9e8f5")
    if n > 3:
        ax.text(sx, (ys[1] + ys[2]) / 2, r"$\vdots$", ha="center", va="center", fontsize=14)
    if structure == "1a":
        ox, oy = 5.6, 1.5
        block(ax, ox, oy, 1.2, 2.9, "$O$\nselect\nor\nweight", "#fbe3d3")
        for i, y in enumerate(ys):
            k = n if (n > 3 and i == len(ys) - 1) else i + 1
            arrow(ax, (sx + 0.55, y), (ox - 0.6, y), f"$u_{{{k}}}$")
        arrow(ax, (0.9, 0.05), (ox, 0.05), dashed=True)
        arrow(ax, (ox, 0.05), (ox, oy - 1.45), dashed=True)
        arrow(ax, (ox + 0.6, oy), (7.4, oy), "$u$")
        title = "Structure 1a: all controllers run, O selects or weights"
    else:
        ox, oy = 3.0, 3.75
        block(ax, ox, oy, 1.1, 0.55, "$O$", "#fbe3d3")
        arrow(ax, (0.9, ys[0]), (0.9, oy), dashed=False)
        arrow(ax, (0.9, oy), (ox - 0.55, oy))
        gx = 4.75
        for i, y in enumerate(ys):
            k = n if (n > 3 and i == len(ys) - 1) else i + 1
            xl = ox + 0.62 + 0.22 * i                      # this gate's vertical line
            ax.plot([xl, xl], [oy - 0.28, y + 0.5], color=COLORS[1], lw=1.0, ls="--")
            arrow(ax, (xl, y + 0.5), (sx + 0.25, y + 0.36), dashed=True)   # enable S_n
            arrow(ax, (xl, y + 0.5), (gx, y + 0.2), dashed=True)          # weight u_n
            ax.text(gx + 0.05, y + 0.3, f"$o_{{{k}}}$", fontsize=9, color=COLORS[1],
                    va="bottom")                  # at the multiplier, clear of the gate lines
            ax.add_patch(FancyBboxPatch((gx - 0.2, y - 0.2), 0.4, 0.4,
                                        boxstyle="circle,pad=0", fc="white", ec="black"))
            ax.text(gx, y, r"$\times$", ha="center", va="center")
            # u_n below its line: the dashed o_n arrows run above it
            arrow(ax, (sx + 0.55, y), (gx - 0.2, y), f"$u_{{{k}}}$", offset=(0.3, -0.34))
            arrow(ax, (gx + 0.2, y), (5.85 - 0.25, 1.5 + (y - 1.5) * 0.2))
        ax.add_patch(FancyBboxPatch((5.6, 1.25), 0.5, 0.5, boxstyle="circle,pad=0",
                                    fc="white", ec="black"))
        ax.text(5.85, 1.5, r"$\Sigma$", ha="center", va="center")
        arrow(ax, (6.1, 1.5), (7.4, 1.5), "$u$")
        ax.text(sx, -0.35, "$o_n = 0$: $S_n$ is not computed", ha="center", fontsize=9,
                style="italic")
        title = "Structure 1b: O gates each controller with $o_n \\in [0, 1]$"
    ax.set_xlim(-0.3, 7.6)
    ax.set_ylim(-0.6, 4.3)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title)
    return ax
