"""The book's figure style: one look for every figure, no numerics here.

Use :func:`subplots` instead of :func:`matplotlib.pyplot.subplots` in the
package's plotting functions; it applies the style and returns (fig, axes).

Legibility is measured, not guessed. The style sets matplotlib's ``figure.hooks``
to :func:`record_text_size`, so every figure made through pyplot while the style
is on writes two text chunks into each PNG it saves: the smallest font size of
its visible text (``twostage:min-font-pt``, points) and the resolution it was
saved at (``twostage:dpi``). The browser test (``tests/test_browser_a11y.py``)
reads them back from the PNG the page shows and computes the displayed size,
``pt * dpi / 72 * displayed width / natural width``, which must be at least
:data:`MIN_TEXT_PX` at a 1280 px window (CONTRIBUTING.md, "Figures").
"""

from __future__ import annotations

import functools
import zlib

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.text import Text

__all__ = ["STYLE", "COLORS", "MIN_TEXT_PX", "subplots", "use_style", "finish",
           "record_text_size", "smallest_text", "png_text_size", "png_metadata", "figure_alt",
           "ensure_legible", "set_dynamic", "dynamic_artists", "background_key"]

#: Width of the page's content column at a 1280 px window, less a margin for the
#: tight bounding box (px); a wider PNG is scaled down to it.
COLUMN_PX = 640.0

#: Smallest text allowed in a figure as displayed in the page at a 1280 px window (px).
MIN_TEXT_PX = 9.0

#: PNG text-chunk keys written by :func:`record_text_size`.
FONT_KEY, DPI_KEY, TEXT_KEY = "twostage:min-font-pt", "twostage:dpi", "twostage:min-font-text"

#: Colour cycle (Okabe–Ito, safe for colour-blind readers).
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
          "#000000")

STYLE = {
    "figure.figsize": (7.0, 3.6),
    "figure.dpi": 100,
    "savefig.dpi": 110,
    "figure.constrained_layout.use": True,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": mpl.cycler(color=COLORS),
    "axes.titlesize": "medium",
    "axes.labelsize": "medium",
    "legend.fontsize": "small",
    "legend.frameon": False,
    "lines.linewidth": 1.6,
    "font.size": 10,
    # every pyplot figure records its smallest font size in the PNGs it saves
    "figure.hooks": ["twostage.plotting:record_text_size"],
}


def use_style():
    """Apply the book style globally (the chapters call this once)."""
    mpl.rcParams.update(STYLE)


def subplots(nrows=1, ncols=1, *, ax=None, **kwargs):
    """Return (fig, ax) in the book style; reuse `ax` when one is given."""
    if ax is not None:
        return ax.figure, ax
    # Apply and restore only the style keys. mpl.rc_context restores *all*
    # rcParams, including `interactive`: when the first figure of a Jupyter
    # kernel is created inside it, the inline backend starts up inside the
    # context and is switched off again on exit, so later figures never show.
    saved = {key: mpl.rcParams[key] for key in STYLE}
    mpl.rcParams.update(STYLE)
    try:
        fig, axes = plt.subplots(nrows, ncols, **kwargs)
    finally:
        mpl.rcParams.update(saved)
    return fig, axes


def finish(ax, *, xlabel=None, ylabel=None, title=None, legend=True):
    """Label an axis, and add a legend when it has labelled artists."""
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best")
    return ax


def smallest_text(fig):
    """Return (size in pt, text) of the smallest visible, non-empty text of `fig`.

    Every :class:`matplotlib.text.Text` counts (titles, labels, tick labels,
    legend entries, annotations, table cells) if it and its axes are visible.
    Returns ``(inf, "")`` for a figure without text.

    Examples
    --------
    >>> fig, ax = subplots()
    >>> _ = ax.set_xlabel("time t (s)", fontsize=7)
    >>> smallest_text(fig)
    (7.0, 'time t (s)')
    >>> plt.close(fig)
    """
    best = (float("inf"), "")
    for t in fig.findobj(Text):
        text = t.get_text().strip()
        if not text or not t.get_visible() or (t.axes is not None and not t.axes.get_visible()):
            continue
        size = float(t.get_fontsize())
        if size < best[0]:
            best = (size, text[:40])
    return best


def set_dynamic(fig, artists):
    """Name the artists of `fig` that change between redraws (the rest is background).

    The drawing code that updates a figure in place calls this; a
    :class:`twostage.widgets.output.BlitRenderer` then repaints only these artists over a cached
    background. The background must be a function of what :func:`background_key`
    reads (axes limits and positions, labels, legend texts): change anything else
    and call :func:`set_dynamic` again, which drops the cached background.
    """
    artists = tuple(artists)
    for a in artists:
        if not isinstance(a, Artist) or a.get_figure(root=True) is not fig:
            raise ValueError(f"artists must belong to fig, got {a!r} from another figure")
    fig._twostage_dynamic = artists
    fig._twostage_dynamic_generation = getattr(fig, "_twostage_dynamic_generation", 0) + 1


def background_key(fig):
    """What the background of `fig` depends on; equal keys give the same background.

    The figure's size and dpi, and for every axes its position, limits, scales,
    axis labels and legend texts. Tick positions and tick labels follow from the
    limits (the locators and formatters are fixed when the figure is built).
    """
    axes = []
    for ax in fig.axes:
        legend = ax.get_legend()
        axes.append((id(ax), tuple(np.round(ax.get_position().bounds, 12)),
                     ax.get_xlim(), ax.get_ylim(), ax.get_xscale(), ax.get_yscale(),
                     ax.get_xlabel(), ax.get_ylabel(), ax.get_visible(),
                     None if legend is None else tuple(t.get_text() for t in legend.get_texts())))
    return (tuple(fig.get_size_inches()), fig.dpi,
            getattr(fig, "_twostage_dynamic_generation", 0), tuple(axes))


def dynamic_artists(fig):
    """The artists :func:`set_dynamic` named for `fig` (empty if none)."""
    return getattr(fig, "_twostage_dynamic", ())


def png_metadata(fig):
    """The PNG text chunks :func:`record_text_size` writes for `fig` as it is now.

    For PNG writers that bypass ``savefig`` (the widgets' blitted redraws).

    Examples
    --------
    >>> fig = plt.figure(figsize=(2, 1), dpi=90)
    >>> _ = fig.text(0.1, 0.5, "hello", fontsize=8)
    >>> png_metadata(fig)["twostage:min-font-pt"]
    '8.000'
    >>> plt.close(fig)
    """
    size, text = smallest_text(fig)
    return {FONT_KEY: f"{size:.3f}", DPI_KEY: f"{fig.dpi:.3f}", TEXT_KEY: text}


def _on_draw(event):
    """draw_event callback: fill the metadata of a PNG being saved (see record_text_size)."""
    fig = event.canvas.figure
    meta = getattr(fig, "_twostage_png_metadata", None)
    if meta is not None:
        meta.update(png_metadata(fig))


def record_text_size(fig):
    """Figure hook: write the smallest font size and the dpi into every PNG `fig` saves.

    Installed for every pyplot figure through the style's ``figure.hooks``. The
    measurement is made in a ``draw_event`` callback, after the figure has been
    laid out and drawn for the PNG, so tick labels and late changes count; the
    values go into the PNG's text chunks (``twostage:min-font-pt``,
    ``twostage:dpi``, ``twostage:min-font-text``). Saving costs no extra draw.

    Examples
    --------
    >>> import io
    >>> fig = plt.figure(figsize=(2, 1))
    >>> record_text_size(fig)
    >>> _ = fig.text(0.1, 0.5, "hello", fontsize=8)
    >>> buf = io.BytesIO()
    >>> fig.savefig(buf, format="png", dpi=90)
    >>> png_text_size(buf.getvalue())
    (8.0, 90.0)
    >>> plt.close(fig)
    """
    canvas = fig.canvas
    if getattr(canvas, "_twostage_wrapped", False):
        return
    original = canvas.print_png

    # print_figure passes each print method only the keywords its signature names:
    # functools.wraps gives the wrapper the signature of the original
    @functools.wraps(original)
    def print_png(filename_or_obj, *args, metadata=None, **kwargs):
        meta = dict(metadata or {})
        fig._twostage_png_metadata = meta          # filled by _on_draw, read after the draw
        try:
            return original(filename_or_obj, *args, metadata=meta, **kwargs)
        finally:
            fig._twostage_png_metadata = None

    canvas.print_png = print_png                   # print_figure looks the method up here
    canvas._twostage_wrapped = True
    canvas.mpl_connect("draw_event", _on_draw)


def png_text_size(png):
    """Read (smallest font size in pt, dpi) from PNG bytes written under the style.

    Returns ``None`` when the PNG carries no such record (a figure made
    without the book style, or not by matplotlib).
    """
    png = bytes(png)
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"png must be PNG bytes, got a file starting {png[:8]!r}")
    chunks, pos = {}, 8
    while pos + 8 <= len(png):
        length = int.from_bytes(png[pos:pos + 4], "big")
        kind, data = png[pos + 4:pos + 8], png[pos + 8:pos + 8 + length]
        if kind == b"tEXt":
            key, _, value = data.partition(b"\0")
            chunks[key.decode("latin-1")] = value.decode("latin-1")
        elif kind == b"zTXt":
            key, _, value = data.partition(b"\0")
            chunks[key.decode("latin-1")] = zlib.decompress(value[1:]).decode("latin-1")
        pos += 12 + length
    if FONT_KEY not in chunks or DPI_KEY not in chunks:
        return None
    return float(chunks[FONT_KEY]), float(chunks[DPI_KEY])


def figure_alt(fig):
    """A plain-words alt text built from a figure's axes: what is plotted against what.

    The fallback when a caller gives none (widgets, explorer frames); a chapter
    should pass its own sentence. Each axes contributes "<title>: <y label>
    against <x label>"; mathtext dollars are dropped.

    Examples
    --------
    >>> fig, ax = subplots()
    >>> _ = finish(ax, xlabel="time $t$ (s)", ylabel="output $y$", title="step")
    >>> figure_alt(fig)
    'Figure. step: output y against time t (s).'
    >>> plt.close(fig)
    """
    parts = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        x, y, title = (s.replace("$", "").replace("\\", "").strip()
                       for s in (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()))
        what = f"{y} against {x}" if x and y else (y or x)
        if what or title:
            parts.append(f"{title}: {what}" if title and what else (title or what))
    return "Figure. " + ("; ".join(dict.fromkeys(parts)) or "a plot without axis labels") + "."


def ensure_legible(fig, *, dpi=None, min_px=MIN_TEXT_PX, column_px=COLUMN_PX):
    """Raise every text of `fig` that would be shown below `min_px` to the size needed.

    A figure wider than the page's column is scaled down to it, and its text with
    it: at ``dpi`` (default ``fig.dpi``) a figure W inches wide is shown at
    ``min(W * dpi, column_px)`` px, so a text needs at least
    ``min_px * 72 / dpi * max(1, W * dpi / column_px)`` pt. Call it last in a
    figure function that draws wider than about 6.5 in. Returns the size (pt).

    Examples
    --------
    >>> fig, ax = subplots(figsize=(10.0, 3.0))
    >>> _ = ax.set_xlabel("time (s)", fontsize=7)
    >>> round(ensure_legible(fig, dpi=100), 2), round(ax.xaxis.label.get_fontsize(), 2)
    (10.12, 10.12)
    >>> plt.close(fig)
    """
    dpi = float(fig.dpi if dpi is None else dpi)
    width_px = fig.get_figwidth() * dpi
    need = float(min_px * 72.0 / dpi * max(1.0, width_px / column_px))
    for t in fig.findobj(Text):
        if t.get_text().strip() and t.get_fontsize() < need:
            t.set_fontsize(need)
    for ax in fig.axes:                      # tick labels made later copy these settings
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_ticklabels() and axis.get_ticklabels()[0].get_fontsize() < need:
                axis.set_tick_params(which="both", labelsize=need)
    return need
