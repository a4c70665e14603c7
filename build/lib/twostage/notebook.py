"""What a downloaded chapter notebook needs in place of the book build's ``myst_nb.glue``.

The chapter pages glue numbers into their prose with ``myst_nb.glue`` in hidden
cells. The ``.ipynb`` downloads of the built book run in the light student
install, which has no book-build tools (no myst-nb, no Sphinx), so the build
rewrites their one import line to ``from twostage.notebook import glue``
(``_ext/twostage_editions.py``). In a notebook, :func:`glue` behaves as
myst-nb's does: it shows the value unless ``display=False``.
"""

from __future__ import annotations

from IPython.display import display as _display

__all__ = ["glue"]


def glue(name, variable, display=True):
    """Show ``variable`` as ``myst_nb.glue(name, variable, display)`` shows it in a notebook.

    Parameters
    ----------
    name : str
        The glue key (used by the book build only; checked here for the same type).
    variable : object
        The value; displayed when ``display`` is true.
    display : bool
        Show the value in the cell's output (myst-nb's default) or not.

    Examples
    --------
    >>> glue("answer", 42, display=False)
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a str (the glue key), got {type(name).__name__}")
    if display:
        _display(variable)
