"""Helpers shared by the experiments and the analysis: one-channel view and plant set-up."""

from __future__ import annotations

import math

import control
import numpy as np

from .. import _validate as v
from ..simulate import LinearPlant, signal

__all__ = ["siso", "frequency_response_of", "experiment_plant", "float_plant", "float_signals"]


def siso(G):
    """The control-to-output channel of `G` (its first input and output)."""
    if not isinstance(G, control.LTI):
        raise TypeError(f"G must be a python-control LTI system, got {type(G).__name__}")
    return G[0, 0] if (G.ninputs > 1 or G.noutputs > 1) else G


def frequency_response_of(G, w):
    """G(jω) of a SISO model at the frequencies `w` (rad/s), as a flat complex array."""
    return np.asarray(G(1j * np.asarray(w, dtype=float)), dtype=complex).ravel()


def experiment_plant(plant, u, disturbance):
    """State space, disturbance channel and steady input vector for an experiment."""
    if not isinstance(plant, control.LTI):
        raise TypeError(f"plant must be a python-control LTI system, got {type(plant).__name__}")
    sys = control.ss(plant)
    if sys.ninputs == 2:
        return sys, "plant", np.array([u, v.real(disturbance, "disturbance")])
    if sys.ninputs == 1:
        return sys, "input", np.array([u + v.real(disturbance, "disturbance")])
    raise ValueError(f"plant must have one input or two (control, disturbance), "
                     f"got {sys.ninputs}")


def float_plant(sys, dt):
    """``LinearPlant(sys)`` sampled at `dt` on Python floats: (x0, step, output).

    ``step(x, u)`` (lists of floats) and ``output(x)`` make the operations of
    :class:`twostage.simulate.LinearPlant`'s batch-exact products in the same order, so a
    loop written with them repeats :func:`twostage.simulate.simulate_loop` to the bit; on
    floats a sample costs a tenth of the array version (the chapter's runs have 10^4).
    """
    lin = LinearPlant(sys)
    zoh = control.c2d(lin.sys, dt, method="zoh")                 # as LinearPlant.stepper
    A = np.asarray(zoh.A, dtype=float).tolist()
    B = np.asarray(zoh.B, dtype=float).tolist()
    C = lin._C[0].tolist()

    def dot(row, x):                       # x_0 row_0 + x_1 row_1 + ..., left to right
        acc = x[0] * row[0]
        for j in range(1, len(row)):
            acc = acc + x[j] * row[j]
        return acc

    def step(x, u):
        return [dot(a, x) + dot(b, u) for a, b in zip(A, B, strict=True)]

    def output(x):
        return dot(C, x)

    return lin.x0.tolist(), step, output


def float_signals(t_final, dt, reference, disturbance, noise_std, seed):
    """The time grid, r, d and the measurement noise of a one-output run, as
    :func:`twostage.simulate.simulate_loop` makes them (the same draws): (t, r, d, noise),
    with r, d, noise as lists of floats (noise None without noise)."""
    t = np.arange(int(math.floor(t_final / dt + 1e-9)) + 1) * dt   # as simulate_loop
    r, d = signal(reference, t), signal(disturbance, t)
    noise = None
    if noise_std > 0:
        noise = np.random.default_rng(seed).normal(0.0, noise_std, (t.size, 1))[:, 0].tolist()
    return t, r, d, noise
