"""Helpers shared by the experiments and the analysis: one-channel view and plant set-up."""

from __future__ import annotations

import control
import numpy as np

from .. import _validate as v

__all__ = ["siso", "frequency_response_of", "experiment_plant"]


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
