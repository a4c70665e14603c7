"""Shared argument validators.

Every public entry point of :mod:`twostage` checks its inputs up front with
these helpers, so that a bad argument is reported with its name, what was
expected and what was received, e.g.::

    ValueError: dt must be positive (sampling period, s), got -0.1
"""

from __future__ import annotations

import numbers

import numpy as np

__all__: list[str] = []


def real(value, name, *, what=""):
    """Return `value` as a float, or raise TypeError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number{_what(what)}, "
                        f"got {type(value).__name__} {value!r}")
    value = float(value)
    if np.isnan(value):
        raise ValueError(f"{name} must not be NaN{_what(what)}")
    return value


def positive(value, name, *, what="", allow_inf=False):
    """Return `value` as a float > 0 (finite unless `allow_inf`)."""
    value = real(value, name, what=what)
    if not value > 0 or (np.isinf(value) and not allow_inf):
        raise ValueError(f"{name} must be positive{'' if allow_inf else ' and finite'}"
                         f"{_what(what)}, got {value!r}")
    return value


def nonnegative(value, name, *, what="", allow_inf=False):
    """Return `value` as a float >= 0 (finite unless `allow_inf`)."""
    value = real(value, name, what=what)
    if not value >= 0 or (np.isinf(value) and not allow_inf):
        raise ValueError(f"{name} must be non-negative{_what(what)}, got {value!r}")
    return value


def in_range(value, name, low, high, *, what="", closed=(True, True)):
    """Return `value` as a float inside [low, high] (or open ends per `closed`)."""
    value = real(value, name, what=what)
    lo_ok = value >= low if closed[0] else value > low
    hi_ok = value <= high if closed[1] else value < high
    if not (lo_ok and hi_ok):
        lb = "[" if closed[0] else "("
        rb = "]" if closed[1] else ")"
        raise ValueError(f"{name} must lie in {lb}{low}, {high}{rb}{_what(what)}, got {value!r}")
    return value


def integer(value, name, *, minimum=None, what=""):
    """Return `value` as an int (>= `minimum` when given)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer{_what(what)}, "
                        f"got {type(value).__name__} {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}{_what(what)}, got {value!r}")
    return value


def choice(value, name, options):
    """Return `value` if it is one of the tuple `options`, else raise ValueError."""
    options = tuple(options)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def vector(value, name, *, length=None, finite=True, what=""):
    """Return `value` as a 1-D float array (of `length` when given)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be array-like of real numbers{_what(what)}, "
                        f"got {type(value).__name__}") from err
    arr = np.atleast_1d(arr)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional{_what(what)}, got shape {arr.shape}")
    if length is not None and arr.size != length:
        raise ValueError(f"{name} must have {length} elements{_what(what)}, got {arr.size}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite{_what(what)}, got {arr!r}")
    return arr


def limits(value, name):
    """Return a (low, high) pair of floats with low < high, or None."""
    if value is None:
        return None
    try:
        low, high = value
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be a (low, high) pair or None, got {value!r}") from err
    low = real(low, f"{name}[0]")
    high = real(high, f"{name}[1]")
    if not low < high:
        raise ValueError(f"{name} must satisfy low < high, got ({low!r}, {high!r})")
    return low, high


def _what(what):
    return f" ({what})" if what else ""
