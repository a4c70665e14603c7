"""Plant equations written once, evaluated by numpy or traced by CasADi.

A model function is written once as ``f(x, u, ops=NUMPY)`` using only the
names of an *ops namespace*. :data:`NUMPY` evaluates it on arrays, batched over
leading axes (the simulator passes x of shape (B, nx)); :data:`CASADI` traces
the same code with CasADi SX or MX column vectors, so that an optimiser works
on the very model the simulator integrates (:meth:`twostage.simulate.
NonlinearPlant.casadi_rhs`, :meth:`twostage.simulate.DiscretePlant.casadi_step`).

Both namespaces provide the same names:

===========================================  =====================================
name                                         meaning
===========================================  =====================================
sin cos tan atan atan2 exp log sqrt tanh     elementwise functions
fabs sign fmin fmax                          absolute value, sign, min, max
clip(x, lo, hi)                              min(max(x, lo), hi)
unpack(x)                                    tuple of the state (or input)
                                             components: numpy ``x[..., i]`` over
                                             the last axis, CasADi ``x[i]`` of an
                                             (n, 1) column
pack(*components)                            numpy: stacked on a new last axis
                                             (components broadcast together),
                                             CasADi ``vertcat``
===========================================  =====================================

Examples
--------
>>> import numpy as np
>>> import casadi
>>> def rhs(x, u, ops=NUMPY):
...     p, q = ops.unpack(x)
...     (w,) = ops.unpack(u)
...     return ops.pack(q, -ops.sin(p) + ops.clip(w, -1.0, 1.0))
>>> rhs(np.array([[0.0, 1.0], [1.0, 0.0]]), np.array([[2.0], [0.0]]))  # a batch of 2
array([[ 1.        ,  1.        ],
       [ 0.        , -0.84147098]])
>>> x, u = casadi.SX.sym("x", 2), casadi.SX.sym("u", 1)
>>> f = casadi.Function("f", [x, u], [rhs(x, u, ops=CASADI)])
>>> np.asarray(f([1.0, 0.0], [0.0])).ravel()
array([ 0.        , -0.84147098])

References
----------
.. [1] J. A. E. Andersson, J. Gillis, G. Horn, J. B. Rawlings and M. Diehl,
   "CasADi: a software framework for nonlinear optimization and optimal
   control", Mathematical Programming Computation 11, 1-36 (2019).
"""

from __future__ import annotations

from types import SimpleNamespace

import casadi
import numpy as np

__all__ = ["NUMPY", "CASADI"]


def _np_unpack(x):
    if type(x) is not np.ndarray:                     # the simulator passes arrays: skip asarray
        x = np.asarray(x)
    return tuple(x[..., i] for i in range(x.shape[-1]))


def _np_pack(*components):
    # The simulator calls this 4 times per RK4 step with float arrays of one shape: that
    # case skips broadcast_shapes and result_type (half the cost; the same values).
    first = components[0]
    same = type(first) is np.ndarray and first.dtype == np.float64
    for c in components[1:]:
        if not same:
            break
        same = type(c) is np.ndarray and c.shape == first.shape and c.dtype == np.float64
    if same:
        out = np.empty((*first.shape, len(components)))
    else:
        shape = np.broadcast_shapes(*(np.shape(c) for c in components))
        out = np.empty((*shape, len(components)), dtype=np.result_type(*components))
    for i, c in enumerate(components):                # faster than np.stack on small arrays
        out[..., i] = c
    return out


def _np_clip(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)          # np.clip is slow on scalars


def _ca_unpack(x):
    if x.shape[1] != 1:
        raise ValueError(f"x must be an (n, 1) CasADi column, got shape {x.shape}")
    return tuple(x[i] for i in range(x.shape[0]))


def _ca_pack(*components):
    return casadi.vertcat(*components)


def _ca_clip(x, lo, hi):
    return casadi.fmin(casadi.fmax(x, lo), hi)


NUMPY = SimpleNamespace(
    name="numpy", sin=np.sin, cos=np.cos, tan=np.tan, atan=np.arctan, atan2=np.arctan2,
    exp=np.exp, log=np.log, sqrt=np.sqrt, tanh=np.tanh, fabs=np.abs, sign=np.sign,
    fmin=np.minimum, fmax=np.maximum, clip=_np_clip, unpack=_np_unpack, pack=_np_pack)
"""numpy namespace: arrays in, arrays out, batched over the leading axes."""

CASADI = SimpleNamespace(
    name="casadi", sin=casadi.sin, cos=casadi.cos, tan=casadi.tan, atan=casadi.atan,
    atan2=casadi.atan2, exp=casadi.exp, log=casadi.log, sqrt=casadi.sqrt, tanh=casadi.tanh,
    fabs=casadi.fabs, sign=casadi.sign, fmin=casadi.fmin, fmax=casadi.fmax, clip=_ca_clip,
    unpack=_ca_unpack, pack=_ca_pack)
"""CasADi namespace: SX or MX (n, 1) columns in, expressions out."""
