"""Multi-stage controllers: a supervisor O over controllers S1 ... Sn.

Leszczyński and Pułaczewski :cite:`leszczynski2two` (Fig. 1) give two ways to
put several controllers under one supervisor:

* **Structure 1a** (:class:`ParallelStructure`): the controllers run
  independently, *all of them at every sample*, and the supervisor selects one
  output u_n or forms a weighted sum of them. It fits controllers that already
  exist and cannot be modified; its cost is that every controller always
  occupies the processor.
* **Structure 1b** (:class:`GatedStructure`): each controller S_n receives a
  gating signal o_n in [0, 1]. At o_n = 0 the controller is switched off and
  *no computation is done*; otherwise its output is multiplied by o_n.

A third arrangement, used by the paper's windup example, is a slow
supervisory layer that shifts the setpoint of a fast controller
(:class:`SupervisoryLayer`, the two-rate "regulacja nadrzędna"): every m fast
samples it sees a window of past r, y and applied u and returns a correction
Δr, and it keeps a frozen record (:class:`LayerRecord`) of what it did.
:class:`SetpointSupervision` is its one-sample special case used in chapter 1.

The supervisor is any callable returning the weights o = (o_1 ... o_n). This
module provides crisp switching (:class:`CrispSwitch`), fuzzy blending
(:class:`FuzzyBlend`), sigmoid blending (:class:`SigmoidBlend`) and a learned
supervisor wrapping a scikit-learn classifier (:class:`ModelSupervisor`).

Calling convention
------------------
A structure is itself a controller: calling it with the loop signals
(``structure(r, y)`` under :func:`twostage.simulate.simulate_loop`, or any
other fixed argument list) passes *the same arguments* to the supervisor and
to every controller it evaluates, and returns the combined control.

Notation (paper :cite:`leszczynski2two`, Fig. 1)

=============  ===========================================
name           symbol
=============  ===========================================
controllers    S_1 ... S_n
supervisor     O
weights        o_1 ... o_n, each in [0, 1]
evaluations    how many times each S_n was computed
=============  ===========================================
"""

from .blends import (
    CrispSwitch,
    FuzzyBlend,
    ModelSupervisor,
    SigmoidBlend,
    fuzzy_and,
    ramp_down,
    ramp_up,
    trapezoid,
)
from .layer import LayerRecord, LayerWindow, SetpointSupervision, SupervisoryLayer
from .structures import GatedStructure, ParallelStructure, StructureRecord

__all__ = [
    "ParallelStructure", "GatedStructure", "SetpointSupervision",
    "SupervisoryLayer", "LayerWindow", "LayerRecord",
    "CrispSwitch", "FuzzyBlend", "SigmoidBlend", "ModelSupervisor",
    "trapezoid", "ramp_down", "ramp_up", "fuzzy_and",
    "StructureRecord",
]
