"""The models of the LB600 chapter: the FOPDT of paper eq. (4) and the reference model eq. (5).

:class:`FOPDT` itself lives in the core (:mod:`twostage.tuning`, whose rules take it);
this module fixes the paper's reference model. The laboratory tank is in
:mod:`twostage.identification.tank`.
"""

from __future__ import annotations

from ..tuning import FOPDT

__all__ = ["FOPDT", "REFERENCE_MODEL"]

#: The paper's manually identified reference model, eq. (5): 1.7 e^{-6 s} / (64.5 s + 1).
REFERENCE_MODEL = FOPDT(1.7, 64.5, 6.0)
