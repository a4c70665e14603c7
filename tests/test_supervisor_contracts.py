"""The supervisor package's one-run / batch contract (issue 15).

One run: Python floats in and out (the docstring examples print floats); a batch: (B,)
arrays. Evaluation counts are integers ("evaluations : ndarray of int").
"""

import numpy as np

from twostage.supervisor import (
    CrispSwitch,
    GatedStructure,
    ParallelStructure,
    SupervisoryLayer,
    fuzzy_and,
    ramp_down,
)


def test_fuzzy_and_of_one_point_is_a_float():
    both = fuzzy_and(ramp_down(0, 1), ramp_down(0, 2))
    value = both((0.5, 1.0))
    assert type(value) is float and value == 0.25          # 0.5 * 0.5
    batch = both(np.array([[0.5, 0.0], [1.0, 0.0]]))
    assert isinstance(batch, np.ndarray) and batch.tolist() == [0.25, 1.0]


def test_supervisory_layer_hands_a_single_run_floats():
    seen = []

    def controller(r, y):
        seen.append((type(r), type(y)))
        return r - y

    layer = SupervisoryLayer(controller, lambda w: 0.5, every=2, window=3)
    out = [layer(np.float64(1.0), np.array(0.25)) for _ in range(3)]   # 0-d inputs too
    assert out == [1.25, 1.25, 1.25] and all(type(u) is float for u in out)
    assert seen == [(float, float)] * 3
    # a batch passes (B,) arrays through, with the correction added to each member
    seen.clear()
    batch = SupervisoryLayer(controller, lambda w: np.array([0.5, -0.5]), every=2, window=3)
    u = batch(np.array([1.0, 2.0]), np.array([0.0, 0.0]))
    assert seen == [(np.ndarray, np.ndarray)] and u.tolist() == [1.5, 1.5]


def test_evaluation_counts_are_integers():
    for structure in (ParallelStructure, GatedStructure):
        s = structure([lambda r, y: 1.0, lambda r, y: -1.0], CrispSwitch(lambda r, y: r, [0.5]))
        for z in (0.0, 1.0, 0.2):
            s(z, 0.0)
        assert s.evaluations.dtype.kind == "i"
        s.reset()
        assert s.evaluations.dtype.kind == "i" and s.evaluations.tolist() == [0, 0]
