"""The paper's plant: Giernacki's oscillatory, minimum-phase example (paper eq. 11)."""

from __future__ import annotations

import control

__all__ = ["PAPER_PLANT", "paper_plant"]

#: Numerator and denominator of the paper's plant (11), G = 1/(s^2 + 0.2 s + 1).
PAPER_PLANT = ([1.0], [1.0, 0.2, 1.0])


def paper_plant():
    """The paper's oscillatory minimum-phase plant (11) as a transfer function."""
    return control.tf(*PAPER_PLANT)
