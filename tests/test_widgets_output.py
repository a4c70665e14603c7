"""The one way widgets show a figure: twostage.widgets.output."""

import io

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from twostage.plotting import png_text_size, record_text_size, set_dynamic
from twostage.widgets.output import BlitRenderer, FigureOutput, figure_png, show_figure

PNG = b"\x89PNG\r\n\x1a\n"


def _figure(x=1.0):
    fig, ax = plt.subplots(figsize=(3.0, 2.0))
    ax.plot([0.0, 1.0], [0.0, x])
    ax.set_title(f"x = {x:g}")
    return fig


def test_show_figure_renders_once_and_leaves_nothing_in_pyplot():
    plt.close("all")
    out = W.Output()
    fig = _figure()
    png = show_figure(out, fig)
    assert png[:8] == PNG
    assert plt.get_fignums() == []              # the inline backend will not show it again
    assert out.outputs == ()                    # outside a kernel nothing is displayed
    assert fig.axes[0].get_title() == "x = 1"   # the closed figure stays usable


def test_show_figure_none_clears_and_checks_the_output():
    out = W.Output()
    assert show_figure(out, None) is None and out.outputs == ()
    with pytest.raises(TypeError, match="output must be an ipywidgets.Output"):
        show_figure(object(), _figure())


def test_tight_crop_changes_the_image_size():
    fig = _figure()
    assert figure_png(fig, tight=True) != figure_png(fig, tight=False)


def test_figure_output_follows_a_slider():
    view = FigureOutput(tight=False)
    slider = W.FloatSlider(value=1.0, min=0.0, max=5.0)
    slider.observe(lambda change: view.show(_figure(change["new"])), names="value")
    slider.value = 2.5
    assert view.figure.axes[0].get_title() == "x = 2.5"
    assert view.png[:8] == PNG
    view.show(None)
    assert view.figure is None and view.png is None


# --- the blitted redraw (issue 20, item 5: the CDM γ₁ explorer under 100 ms) -----------

def _pixels(png):
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA")).astype(int)


def _dynamic_figure():
    fig, ax = plt.subplots(figsize=(3.0, 2.0), dpi=72)
    (line,) = ax.plot([0.1, 0.9], [0.2, 0.5])
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.0)
    ax.set_title("x = 0.5")
    set_dynamic(fig, [line, ax.title])
    return fig, ax, line


def test_blitted_frame_is_the_full_redraw():
    # the renderer paints the background once and then only the dynamic artists; a
    # frame must be the image a full redraw gives (the line stays inside the axes, so
    # not even the spine-crossing difference of the class docstring applies)
    fig, ax, line = _dynamic_figure()
    r = BlitRenderer()
    r.png(fig)
    for y in (0.8, 0.3, 0.6):
        line.set_ydata([0.2, y])
        ax.title.set_text(f"x = {y}")
        blit = r.png(fig)
        assert (_pixels(blit) == _pixels(figure_png(fig, tight=False))).all()
    assert r.full_redraws == 1                       # the background was painted once


def test_blit_repaints_the_background_when_the_limits_change():
    fig, ax, line = _dynamic_figure()
    r = BlitRenderer()
    first = r.png(fig)
    ax.set_ylim(0.0, 2.0)                            # new tick labels: a new background
    again = r.png(fig)
    assert r.full_redraws == 2 and again != first
    assert (_pixels(again) == _pixels(figure_png(fig, tight=False))).all()


def test_blitted_png_carries_the_legibility_record():
    # the a11y check reads the smallest font from the PNG (plotting.record_text_size);
    # the blitted path writes the PNG itself and must keep that record, also after
    # pyplot.close (which the widgets call) left the figure a bare canvas
    fig, ax, line = _dynamic_figure()
    ax.set_xlabel("time t (s)", fontsize=7.5)     # the smallest text of the figure
    record_text_size(fig)
    plt.close(fig)
    r = BlitRenderer()
    frames = [r.png(fig), r.png(fig)]             # the full draw, then a blitted frame
    assert r.full_redraws == 1
    for png in frames:
        assert png_text_size(png) == (7.5, 72.0)
    assert png_text_size(figure_png(fig, tight=False)) == (7.5, 72.0)


def test_figure_without_dynamic_artists_is_rendered_whole():
    fig = _figure()
    r = BlitRenderer()
    assert r.png(fig) == figure_png(fig, tight=False) and r.full_redraws == 0


def test_set_dynamic_rejects_artists_of_another_figure():
    fig, _, _ = _dynamic_figure()
    other = _figure()
    with pytest.raises(ValueError, match="artists must belong to fig"):
        set_dynamic(fig, other.axes[0].get_lines())
    with pytest.raises(ValueError, match="artists must belong to fig"):
        set_dynamic(fig, ["not an artist"])
