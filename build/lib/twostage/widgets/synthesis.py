"""Kernel-free explorer of the synthesis chapter: a slider over the cost weight.

Each frame is :func:`twostage.synthesis.figures.verdict_figure` at one weight of
:data:`twostage.synthesis.WEIGHTS`, precomputed at build time and switched in the browser
(:func:`twostage.widgets.static.static_explorer`); it holds no numerics.
"""

from __future__ import annotations

from ..synthesis import WEIGHTS
from ..synthesis.figures import verdict_alt, verdict_figure
from .static import static_explorer

__all__ = ["weight_explorer"]


def weight_explorer(syn, weights=WEIGHTS):
    """The ranking of `syn`'s rows at every weight, behind one slider (a StaticExplorer)."""
    return static_explorer(lambda w: verdict_figure(syn, w), weights,
                           description="cost weight w (% per evaluation)",
                           alt=lambda w, label: verdict_alt(syn, w))
