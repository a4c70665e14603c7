"""Drawing only: the gain-cost map of every row, and the explorer's ranking at a weight.

:func:`verdict_figure` is the static explorer's ``weight -> Figure`` function.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Patch

from ..plotting import COLORS, finish, subplots
from .table import CATEGORIES

__all__ = ["styled", "CHAPTER_COLORS", "CATEGORY_MARKERS", "gain_cost_figure", "gain_cost_alt",
           "verdict_figure", "verdict_alt"]

CHAPTER_COLORS = {"robot": COLORS[0], "truck": COLORS[1], "servo": COLORS[2],
                  "windup": COLORS[3]}
CATEGORY_MARKERS = {"pays": "o", "ties": "s", "loses": "v"}


def styled(df, *, precision=None):
    """A table for the page: the index as ordinary columns, no index-name row, text left.

    Returns a pandas Styler, which shows every cell in full (a DataFrame's HTML cuts long
    text at 50 characters).
    """
    out = df.reset_index().style.hide(axis="index").set_properties(
        **{"text-align": "left", "vertical-align": "top"})
    out = out.set_table_styles([
        {"selector": "th", "props": [("text-align", "left"), ("padding", "0.2em 0.5em")]},
        {"selector": "td", "props": [("padding", "0.2em 0.5em"), ("min-width", "4.5em")]},
        # long text (a verdict, a condition) keeps a readable width; the table scrolls
        {"selector": "td:last-child", "props": [("min-width", "14em")]}])
    # escape: text such as "X <= 2" must show, not open an HTML tag
    return out.format(precision=precision, escape="html")


def _groups(syn):
    """Rows at the same point share one marker and one label."""
    groups = {}
    for r in syn.rows:
        key = (r.chapter, round(r.evaluations, 6), round(r.gain, 6))
        groups.setdefault(key, []).append(r)
    return groups


def _label(rows):
    """'1b, crisp' for one row; '1a: every supervisor; 1b: sigmoid' for a group."""
    if len(rows) == 1:
        return rows[0].design
    by = {}
    for r in rows:
        head, _, tail = r.design.partition(", ")
        by.setdefault(head, []).append(tail)
    n_kinds = len({r.design.partition(", ")[2] for r in rows})
    return "; ".join(f"{h}: every supervisor" if len(t) == n_kinds and len(t) > 1
                     else f"{h}: {', '.join(t)}" for h, t in by.items())


def gain_cost_figure(syn):
    """Gain over the strongest rival against evaluations per sample, one marker per row.

    Rows at the same point share a marker (their designs are listed in its label).
    Error bars: twice the spread over the seeds, where the chapter has seeds.
    """
    fig, ax = subplots(figsize=(6.5, 4.6))
    seen, placed = set(), []
    groups = sorted(_groups(syn).items(), key=lambda kv: -kv[0][2])
    for (chapter, _x, _y), rows in groups:
        r = rows[0]
        label = f"ch. {_chapter_number(chapter)} {chapter}" if chapter not in seen else None
        seen.add(chapter)
        ax.errorbar(r.evaluations, r.gain, yerr=2 * r.spread if r.spread > 0 else None,
                    fmt=CATEGORY_MARKERS[r.category()], ms=8, color=CHAPTER_COLORS[chapter],
                    capsize=3, label=label)
        left = r.evaluations > 1.6
        dy = 8 if left else 0
        while any(abs(px - r.evaluations) < 0.3 and abs(py - (r.gain + dy * 0.5)) < 5
                  and pl == left for px, py, pl in placed):
            dy -= 14 if left else 12
        placed.append((r.evaluations, r.gain + dy * 0.5, left))
        ax.annotate(_label(rows), (r.evaluations, r.gain), xytext=(-8 if left else 8, dy - 3),
                    textcoords="offset points", fontsize=9, color=CHAPTER_COLORS[chapter],
                    ha="right" if left else "left")
    ax.axhline(0.0, color="0.3", lw=1.0, ls="--")
    ax.set_xlim(0.9, 2.15)
    finish(ax, xlabel="controller evaluations per sample (rivals: 1; windup: 1.1)",
           ylabel="gain over the strongest rival\n(%; truck: percentage points)", legend=False)
    pairs = sorted(zip(*ax.get_legend_handles_labels(), strict=True), key=lambda p: p[1])
    handles, labels = [p[0] for p in pairs], [p[1] for p in pairs]
    for cat, m in CATEGORY_MARKERS.items():
        handles.append(ax.plot([], [], m, color="0.4", ls="none")[0])
        labels.append(cat)
    ax.legend(handles, labels, loc="upper right", fontsize=9, ncols=2)
    return fig


def gain_cost_alt(syn):
    """One sentence of what :func:`gain_cost_figure` shows."""
    pays = [r.design for r in syn.rows if r.category() == "pays"]
    return (f"Scatter of gain over the strongest rival against controller evaluations per "
            f"sample for the {len(syn.rows)} two-stage designs: only {', '.join(pays)} of "
            f"the robot lie clearly above zero; the truck and servo designs sit on the zero "
            f"line and the windup layer below it.")


def verdict_figure(syn, weight):
    """The rows ranked by score = gain - weight x extra evaluations, coloured by verdict.

    Scores below the axis' left end (-100) are drawn to it and printed beside the bar.
    """
    rows = syn.ranking(weight)
    fig, ax = subplots(figsize=(6.5, 4.6))
    y = np.arange(len(rows))[::-1]
    colors = {"pays": COLORS[2], "ties": "0.6", "loses": COLORS[1]}
    lo = -100.0
    for yi, r in zip(y, rows, strict=True):
        s = r.score(weight)
        ax.barh(yi, max(s, lo), color=colors[r.category(weight)], height=0.7)
        if s < lo:
            ax.annotate(f"{s:.0f}", (lo, yi), xytext=(3, 0), textcoords="offset points",
                        va="center", fontsize=9, color="white")
    ax.set_yticks(y, [f"{_chapter_number(r.chapter)} {r.chapter}: {r.design}" for r in rows],
                  fontsize=9)
    ax.axvline(0.0, color="0.3", lw=1.0)
    ax.set_xlim(lo, 70.0)
    finish(ax, xlabel="score = gain − w × extra evaluations per sample",
           title=f"w = {weight:g} % per extra evaluation per sample", legend=False)
    fig.legend([Patch(color=colors[c]) for c in CATEGORIES], CATEGORIES,
               loc="outside lower center", ncols=3, fontsize=9)
    return fig


def verdict_alt(syn, weight):
    """One sentence per explorer frame: the ranking and the verdicts at `weight`."""
    rows = syn.ranking(weight)
    pays = [f"{r.chapter} {r.design}" for r in rows if r.category(weight) == "pays"]
    loses = [f"{r.chapter} {r.design}" for r in rows if r.category(weight) == "loses"]
    return (f"Horizontal bars of each design's score at cost weight {weight:g}, best first "
            f"({rows[0].chapter} {rows[0].design}); pays: {', '.join(pays) or 'none'}; "
            f"loses: {', '.join(loses) or 'none'}; the rest tie.")


def _chapter_number(chapter):
    return {"robot": 1, "truck": 2, "servo": 3, "windup": 4}[chapter]
