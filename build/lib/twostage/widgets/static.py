"""Kernel-free interactive figures for the static HTML book.

Widgets in a built book have no Python kernel behind them, so a slider that
calls Python does nothing. :func:`static_explorer` avoids that: it renders a
figure for every value of a parameter grid *at build time*, puts the PNGs in a
:class:`ipywidgets.Stack`, and links a slider's index to the stack's
``selected_index`` with :func:`ipywidgets.jslink`. The link runs in the
browser from the saved widget state alone, so the slider keeps switching
figures with no kernel and no network (given the vendored widget JavaScript).

:func:`explorer` puts that precomputed version and the full, continuous live
widget side by side in two tabs: the first works everywhere, the second in a
running notebook.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import ipywidgets as W
import matplotlib.pyplot as plt

from ..plotting import figure_alt
from .output import image_html

__all__ = ["StaticExplorer", "static_explorer", "explorer"]


@dataclass(frozen=True, eq=False)
class StaticExplorer:
    """A slider switching precomputed figures in the browser.

    Attributes
    ----------
    slider : ipywidgets.SelectionSlider
        Options are (label, index) pairs; its ``index`` drives the stack.
    stack : ipywidgets.Stack
        One :class:`ipywidgets.HTML` per grid value, holding the frame as an
        ``<img>`` with its alt text (an ipywidgets Image cannot carry one).
    widget : ipywidgets.VBox
        Slider above stack: what the notebook displays.
    values : tuple
        The parameter grid.
    nbytes : int
        Total PNG bytes (the page carries them base64-encoded, about 4/3 of this).
    link : ipywidgets.Link
        The browser-side link slider.index -> stack.selected_index.
    pngs : tuple of bytes
        The frames, one PNG per grid value.
    alts : tuple of str
        Their alt texts.
    """

    slider: W.SelectionSlider
    stack: W.Stack
    widget: W.VBox
    values: tuple
    nbytes: int
    link: W.Link
    pngs: tuple = ()
    alts: tuple = ()


def static_explorer(render, values, *, description="", labels=None, dpi=100, alt=None):
    """Render `render(value)` for every value and link a slider to the figures.

    Parameters
    ----------
    render : callable
        ``render(value) -> matplotlib.figure.Figure``; a pure package
        function. The figure is closed after it is rendered.
    values : sequence
        The parameter grid (2 to 40 values).
    description : str
        Slider label.
    labels : sequence of str, optional
        Slider labels of the values (default ``f"{value:g}"`` or ``str``).
    dpi : int
        PNG resolution. The frame is shown at its natural size (at most the
        column width), so its text is ``font size (pt) * dpi / 72`` px: at the
        book's smallest font, 7 pt, 100 dpi gives 9.7 px (the 9 px rule of
        CONTRIBUTING.md); lower dpi shrinks every text with the image.
    alt : str or callable, optional
        The frames' alt text: a sentence, or ``alt(value, label) -> str`` for a
        sentence per frame (what the figure shows at that value). Default: the
        axes' labels (:func:`twostage.plotting.figure_alt`) and the slider value.

    Returns
    -------
    StaticExplorer
    """
    values = tuple(values)
    if not 2 <= len(values) <= 40:
        raise ValueError(f"values must hold 2 to 40 grid points, got {len(values)}")
    if not callable(render):
        raise TypeError(f"render must be callable value -> Figure, got {type(render).__name__}")
    if labels is None:
        labels = [f"{x:g}" if isinstance(x, (int, float)) else str(x) for x in values]
    labels = [str(x) for x in labels]
    if len(labels) != len(values):
        raise ValueError(f"labels must match values ({len(values)}), got {len(labels)}")
    if alt is not None and not (callable(alt) or isinstance(alt, str)):
        raise TypeError(f"alt must be a str or a callable (value, label) -> str, got "
                        f"{type(alt).__name__}")
    images, pngs, alts, nbytes = [], [], [], 0
    for value, label in zip(values, labels, strict=True):
        fig = render(value)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        if alt is None:
            text = f"{figure_alt(fig)[:-1]}, at {description or 'value'} = {label}."
        else:
            text = alt(value, label) if callable(alt) else alt
        plt.close(fig)
        png = buf.getvalue()
        nbytes += len(png)
        pngs.append(png)
        alts.append(text)
        images.append(W.HTML(value=image_html(png, text), layout=W.Layout(max_width="100%")))
    stack = W.Stack(images, selected_index=0)
    slider = W.SelectionSlider(options=list(zip(labels, range(len(values)), strict=True)),
                               value=0, description=description,
                               style={"description_width": "initial"},
                               layout=W.Layout(width="60%"))
    link = W.jslink((slider, "index"), (stack, "selected_index"))
    box = W.VBox([slider, stack])
    box.add_class("twostage-static-explorer")        # found by the browser test
    return StaticExplorer(slider=slider, stack=stack, widget=box, values=values,
                          nbytes=nbytes, link=link, pngs=tuple(pngs), alts=tuple(alts))


def explorer(static, live=None):
    """Tabs: the precomputed explorer (works offline) and, optionally, the live widget."""
    children = [static.widget]
    titles = ["Works offline"]
    if live is not None:
        children.append(live)
        titles.append("Live (kernel)")
    tabs = W.Tab(children=children, layout=W.Layout(width="100%"))
    for i, title in enumerate(titles):
        tabs.set_title(i, title)
    return tabs
