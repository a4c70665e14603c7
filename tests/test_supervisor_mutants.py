"""Edge tests of the supervisors, structures and slow layer (twostage.supervisor) found by
mutation testing.

Each test checks a rule the docstrings state: StructureRecord shapes ((n, k), (n, B, k), an
axis before time for several outputs), 1b's NaN only where a controller was not computed,
"select" takes argmax o_n, a batch with every member on gets its arguments as they are, the
`index` of fuzzy_and, weights below a cutoff (not equal to it) become 0, the scalar sigmoid
path uses math.tanh, and LayerWindow / LayerRecord shapes. Expected values are exact (sums of
products of small binary fractions), so they are compared with assert_array_equal.
"""

import math

import control
import numpy as np
import pytest

from twostage import fuzzy
from twostage.simulate import simulate_batch
from twostage.supervisor import (
    FuzzyBlend,
    GatedStructure,
    ModelSupervisor,
    ParallelStructure,
    SigmoidBlend,
    SupervisoryLayer,
    fuzzy_and,
    ramp_down,
)


class Weights:
    """A supervisor returning fixed weights (n,) or (n, B)."""

    def __init__(self, o):
        self.o = np.asarray(o, dtype=float)

    def __call__(self, *args):
        return self.o


def two_outputs(gain):
    """A controller with two outputs (gain z, -gain z); (B, 2) for a batch."""
    return lambda z: gain * np.stack([z, -z], axis=-1)


# --------------------------------------------------------------------------- structures

def test_single_mode_record_has_one_row_per_controller_and_call():
    # StructureRecord: weights and outputs (n, k); 1b's outputs are NaN only where o_n = 0
    s = GatedStructure([lambda z: 2.0 * z, lambda z: -z], Weights([0.25, 0.75]))
    for z in (1.0, 2.0, 4.0):
        s(z)
    rec = s.record()
    np.testing.assert_array_equal(rec.weights, [[0.25] * 3, [0.75] * 3])
    np.testing.assert_array_equal(rec.outputs, [[2.0, 4.0, 8.0], [-1.0, -2.0, -4.0]])
    empty = GatedStructure([lambda z: z, lambda z: z], Weights([1.0, 0.0])).record()
    assert empty.weights.shape == empty.outputs.shape == (2, 0)      # no call yet


def test_single_mode_record_of_multi_output_controllers():
    # "a controller with several outputs adds an axis before time": (n, m, k)
    s = ParallelStructure([two_outputs(1.0), two_outputs(3.0)], Weights([0.5, 0.5]))
    u = [s(z) for z in (1.0, 2.0, 4.0)]
    np.testing.assert_array_equal(u[1], [4.0, -4.0])                  # 0.5 (2 + 6)
    rec = s.record()
    assert rec.outputs.shape == (2, 2, 3) and rec.weights.shape == (2, 3)
    np.testing.assert_array_equal(rec.outputs[1, :, 2], [12.0, -12.0])
    np.testing.assert_array_equal(rec.outputs[0, 0], [1.0, 2.0, 4.0])


def test_batch_record_is_controller_member_call():
    # batch: weights and outputs (n, B, k), here n = 2, B = 3, k = 4 (all different)
    o = np.array([[1.0, 0.5, 0.0], [0.0, 0.5, 1.0]])
    s = GatedStructure([lambda z: z, lambda z: -z], Weights(o))
    for k in range(4):
        s(np.array([1.0, 2.0, 3.0]) + k)
    rec = s.record()
    assert rec.weights.shape == rec.outputs.shape == (2, 3, 4)
    np.testing.assert_array_equal(rec.weights[:, :, 2], o)
    np.testing.assert_array_equal(rec.outputs[0, :2, 3], [4.0, 5.0])
    assert math.isnan(rec.outputs[0, 2, 0]) and math.isnan(rec.outputs[1, 0, 0])


@pytest.mark.parametrize("structure", [ParallelStructure, GatedStructure])
def test_weighted_batch_of_multi_output_controllers(structure):
    # u = sum_n o_n u_n member by member, each member's weight multiplying its (m,) output;
    # B = 3 members, m = 2 outputs (so a weight row cannot broadcast against the outputs)
    o = np.array([[1.0, 0.5, 0.25], [0.0, 0.5, 0.75]])
    s = structure([two_outputs(1.0), two_outputs(3.0)], Weights(o))
    z = np.array([1.0, 2.0, 4.0])
    u = s(z)
    gain = o[0] * 1.0 + o[1] * 3.0                                    # (1, 2, 2.5)
    np.testing.assert_array_equal(u, np.stack([gain * z, -gain * z], axis=-1))


def test_select_takes_the_controller_of_largest_weight():
    s = ParallelStructure([lambda z: z, lambda z: -3.0 * z], Weights([0.2, 0.8]),
                          combine="select")
    assert s(1.5) == -4.5


def test_one_controller_with_a_scalar_weight():
    # a supervisor of one controller may return its single weight as a scalar
    for structure in (ParallelStructure, GatedStructure):
        s = structure([lambda z: 2.0 * z], lambda z: 1.0)
        assert float(s(1.5)) == 3.0


def test_gated_batch_with_every_gate_closed_computes_nothing():
    # 1b: u = sum over {n : o_n > 0} of o_n u_n, an empty sum (0) when every gate is closed
    calls = []
    s = GatedStructure([lambda z: calls.append(1) or z], Weights(np.zeros((1, 3))))
    np.testing.assert_array_equal(s(np.array([1.0, 2.0, 3.0])), [0.0, 0.0, 0.0])
    assert calls == [] and s.evaluations.tolist() == [0]


def test_gated_batch_passes_the_arguments_as_they_are_when_all_members_are_on():
    # Notes: "when all B members are on, the arguments are passed as they are"
    seen = []

    def ctrl(r, y):
        seen.append((r, y))
        return np.zeros(2)

    r, y = [1.0, 2.0], np.array([0.5, 0.5])
    GatedStructure([ctrl], Weights(np.ones((1, 2))))(r, y)
    assert seen[0][0] is r and seen[0][1] is y


# --------------------------------------------------------------------------- supervisors

def test_fuzzy_and_index_chooses_the_components():
    # fuzzy_and(mu_a, mu_b, index=(1, 0)): mu(z) = mu_a(z[1]) * mu_b(z[0])
    mu = fuzzy_and(ramp_down(0.0, 1.0), ramp_down(0.0, 2.0), index=(1, 0))
    assert mu((0.5, 0.25)) == 0.75 * 0.75
    with pytest.raises(ValueError):                 # one index per membership
        fuzzy_and(ramp_down(0.0, 1.0), ramp_down(0.0, 2.0), index=(0,))((0.5, 0.25))


def test_model_supervisor_passes_one_row_of_several_features():
    seen = []

    class Model:
        def predict_proba(self, x):
            seen.append(np.shape(x))
            return np.array([[0.25, 0.75]])

    sup = ModelSupervisor(Model(), lambda r, y: [r, y])
    np.testing.assert_array_equal(sup(1.0, 2.0), [0.25, 0.75])
    assert seen == [(1, 2)]


def test_sigmoid_scalar_path_is_math_tanh():
    # o = (1 - s, s), s = (1 + tanh((z - c) / 2w)) / 2; one sample uses math.tanh (the
    # parameter note); numpy's tanh differs by an ulp at z = -0.6, which s keeps
    sb = SigmoidBlend(lambda z: z, 0.0, 0.5)
    for z in (-0.6, 0.3, -1.7):
        s = 0.5 * (1.0 + math.tanh(z))
        assert sb(z).tolist() == [1.0 - s, s]


def test_sigmoid_cutoff_keeps_a_weight_equal_to_it():
    # "weights below cutoff become 0": a weight equal to the cutoff is kept
    plain = SigmoidBlend(lambda z: z, 0.0, 1.0)(1.0)
    c = float(plain.min())
    np.testing.assert_array_equal(SigmoidBlend(lambda z: z, 0.0, 1.0, cutoff=c)(1.0), plain)


def test_fuzzy_blend_with_a_rule_base_and_its_coverage_error():
    z = fuzzy.Partition.from_centres(("lo", "hi"), (0.0, 1.0), name="z")
    u = fuzzy.Partition.from_centres(("a", "b"), (0.0, 1.0), name="u")
    rb = fuzzy.RuleBase([z], u, ["a", "b"])
    fb = FuzzyBlend(lambda z: z, rb)
    assert fb.memberships is None and fb.rule_base is rb and fb.n == 2
    gap = FuzzyBlend(lambda z: z, [ramp_down(0.0, 1.0)])
    with pytest.raises(ValueError,
                       match=r"no membership is active at z=5\.0: the fuzzy sets must cover"):
        gap(5.0)


# --------------------------------------------------------------------------- slow layer

def test_layer_record_before_any_call_is_empty():
    rec = SupervisoryLayer(lambda r, y: r - y, lambda w: 0.0, every=2, window=3).record()
    assert rec.k.dtype == int and rec.k.shape == (0,)
    assert rec.correction.shape == rec.correction_fast.shape == (0,)


def test_layer_window_shapes_for_one_element_and_vector_controls():
    # LayerWindow.u: (m_u,) for one input; a length-1 request is an input value, not an axis
    windows = []

    def layer(w):
        windows.append(w)
        return 0.0

    sup = SupervisoryLayer(lambda r, y: np.array([r - y]), layer, every=2, window=3)
    for _ in range(3):
        sup(1.0, 0.25)
    assert windows[-1].u.shape == (2,)
    np.testing.assert_array_equal(windows[-1].u, [0.75, 0.75])
    # two inputs: each past sample is an (2,) control, time last
    windows.clear()
    sup = SupervisoryLayer(lambda r, y: np.array([r, -y]), layer, every=2, window=3)
    for _ in range(3):
        sup(1.0, 0.25)
    np.testing.assert_array_equal(windows[-1].u, [[1.0, 1.0], [-0.25, -0.25]])


def test_layer_tracks_a_batch_around_a_scalar_controller():
    # simulate_batch tracks (B,) applied controls although the controller returned a scalar;
    # the window then holds the applied (B, m_u) controls
    windows = []

    def layer(w):
        windows.append(w)
        return 0.0

    sup = SupervisoryLayer(lambda r, y: 2.0, layer, every=2, window=2)
    simulate_batch(control.tf([1], [1, 1]), sup, 0.2, dt=0.1, x0=np.zeros((3, 1)),
                   u_limits=(-1.0, 1.0))
    np.testing.assert_array_equal(windows[-1].u, np.ones((3, 2)))       # saturated at 1

