"""Tests of the multi-stage structures of Leszczyński and Pułaczewski, Fig. 1.

Defining properties checked:
* 1a computes every controller at every sample (Fig. 1a, "stale uruchomione");
* 1b does no computation for a controller at o_n = 0, and multiplies the
  output by o_n otherwise (Fig. 1b); a counting controller proves the skip;
* for stateless controllers 1a (weighted) and 1b give the same control.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from twostage import fuzzy
from twostage.pid import DiscretePID
from twostage.supervisor import (
    CrispSwitch,
    FuzzyBlend,
    GatedStructure,
    ModelSupervisor,
    ParallelStructure,
    SetpointSupervision,
    SigmoidBlend,
    SupervisoryLayer,
    fuzzy_and,
    ramp_down,
    ramp_up,
    trapezoid,
)


class Counting:
    """A controller that counts its own calls (independent of the structures' counters)."""

    def __init__(self, gain):
        self.gain, self.calls = gain, 0

    def __call__(self, z):
        self.calls += 1
        return self.gain * z


def blend():
    return FuzzyBlend(lambda z: abs(z), [ramp_down(1.0, 2.0), ramp_up(1.0, 2.0)])


def test_gated_structure_skips_controllers_at_zero():
    a, b = Counting(1.0), Counting(-3.0)
    s = GatedStructure([a, b], blend())
    zs = [0.5, 0.9, 1.5, 3.0, 4.0]            # weights (1,0) (1,0) (.5,.5) (0,1) (0,1)
    for z in zs:
        s(z)
    assert (a.calls, b.calls) == (3, 3)       # each computed only where its gate > 0
    np.testing.assert_array_equal(s.evaluations, [3, 3])
    rec = s.record()
    assert rec.total_evaluations == 6 and rec.supervisor_evaluations == 5
    assert math.isnan(rec.outputs[1, 0]) and math.isnan(rec.outputs[0, 3])


def test_parallel_structure_runs_every_controller():
    a, b = Counting(1.0), Counting(-3.0)
    s = ParallelStructure([a, b], blend())
    for z in [0.5, 0.9, 1.5, 3.0, 4.0]:
        s(z)
    assert (a.calls, b.calls) == (5, 5)
    assert not np.any(np.isnan(s.record().outputs))


def test_gated_output_is_weighted_sum():
    s = GatedStructure([Counting(1.0), Counting(-3.0)], blend())
    assert s(1.5) == pytest.approx(0.5 * 1.5 + 0.5 * (-4.5))


def test_select_mode_takes_the_heaviest():
    s = ParallelStructure([Counting(1.0), Counting(-3.0)], blend(), combine="select")
    assert s(1.2) == pytest.approx(1.2)       # weights (0.8, 0.2)
    assert s(1.5) == pytest.approx(1.5)       # tie goes to the lower index


def reference_weights(kind, z):
    """The supervisors' weights written out independently, on the feature |z|.

    crisp: band rule with threshold 1.5 (|z| = 1.5 belongs to the upper band);
    fuzzy: ramp_down(1, 2) and ramp_up(1, 2), which already sum to one;
    sigmoid: the logistic s = 1/(1 + exp(-(|z| - 1.5)/0.2)), o = (1 - s, s).
    """
    a = np.abs(np.asarray(z, dtype=float))
    if kind == "crisp":
        high = (a >= 1.5).astype(float)
    elif kind == "fuzzy":
        high = np.clip(a - 1.0, 0.0, 1.0)
    else:
        high = 1.0 / (1.0 + np.exp(-(a - 1.5) / 0.2))
    return np.stack([1.0 - high, high])


SUPERVISORS = {"crisp": lambda: CrispSwitch(lambda z: abs(z), [1.5]),
               "fuzzy": lambda: blend(),
               "sigmoid": lambda: SigmoidBlend(lambda z: abs(z), 1.5, 0.2)}


@settings(max_examples=60, deadline=None)
@given(st.lists(st.one_of(st.floats(-5, 5), st.sampled_from([1.0, 1.5, 2.0, -1.5])),
                min_size=1, max_size=30),
       st.sampled_from(["crisp", "fuzzy", "sigmoid"]))
@pytest.mark.slow
def test_1a_and_1b_follow_the_supervisor_weights(zs, kind):
    # The weights come from an independent formula, so a supervisor bug fails here: 1a and 1b
    # must both give u = o_1 z - 3 o_2 z, and 1b must compute S_n exactly where o_n > 0.
    # Tolerance 1e-12: the sigmoid is written with exp here and with tanh in the package.
    o = reference_weights(kind, zs)
    u_ref = o[0] * np.asarray(zs) - 3.0 * o[1] * np.asarray(zs)
    parts_a, parts_b = [Counting(1.0), Counting(-3.0)], [Counting(1.0), Counting(-3.0)]
    pa = ParallelStructure(parts_a, SUPERVISORS[kind]())
    gb = GatedStructure(parts_b, SUPERVISORS[kind]())
    for z, u in zip(zs, u_ref, strict=True):
        assert pa(z) == pytest.approx(u, abs=1e-12)
        assert gb(z) == pytest.approx(u, abs=1e-12)
    expected = (o > 0).sum(axis=1)
    np.testing.assert_array_equal(gb.evaluations, expected)
    assert [c.calls for c in parts_b] == expected.tolist()
    np.testing.assert_array_equal(pa.evaluations, [len(zs)] * 2)
    # the same samples as one batch: same controls, same member-evaluation counts
    parts_b = [Counting(1.0), Counting(-3.0)]
    gbb = GatedStructure(parts_b, SUPERVISORS[kind]())
    pab = ParallelStructure([Counting(1.0), Counting(-3.0)], SUPERVISORS[kind]())
    z = np.asarray(zs, dtype=float)
    np.testing.assert_allclose(gbb(z), u_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pab(z), u_ref, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(gbb.evaluations, expected)
    assert [c.calls for c in parts_b] == (expected > 0).astype(int).tolist()   # one call each
    np.testing.assert_array_equal(pab.evaluations, [z.size] * 2)


def test_crisp_switch_bands_order_and_hysteresis():
    sw = CrispSwitch(lambda z: z, [0.0, 1.0], order=(2, 0, 1))
    assert sw(-1).tolist() == [0, 0, 1] and sw(0.5).tolist() == [1, 0, 0]
    assert sw(2).tolist() == [0, 1, 0]
    h = CrispSwitch(lambda z: z, [1.0], hysteresis=0.4)
    assert h(0.0).tolist() == [1, 0]
    assert h(1.1).tolist() == [1, 0]          # inside the dead band: stays
    assert h(1.3).tolist() == [0, 1]          # past 1 + 0.2: switches
    assert h(0.9).tolist() == [0, 1]          # back inside: stays
    assert h(0.7).tolist() == [1, 0]
    h.reset()
    assert h(1.1).tolist() == [0, 1]          # no history: plain threshold


def test_sigmoid_never_zero_without_cutoff():
    s = SigmoidBlend(lambda z: z, 0.0, 1.0)
    assert s(-30.0)[1] > 0 and s(30.0)[0] > 0
    c = SigmoidBlend(lambda z: z, 0.0, 1.0, cutoff=0.01)
    assert c(-30.0).tolist() == [1.0, 0.0] and c(0.1)[1] == pytest.approx(0.5 + 0.025, abs=1e-3)


def test_memberships():
    mu = trapezoid(0, 1, 2, 4)
    assert [mu(z) for z in (-1, 0.5, 1.5, 3, 5)] == [0.0, 0.5, 1.0, 0.5, 0.0]
    both = fuzzy_and(ramp_down(0, 1), ramp_down(0, 2))
    assert both((0.5, 1.0)) == pytest.approx(0.25)


def test_model_supervisor_uses_predict_proba():
    class Model:
        def predict_proba(self, x):
            return np.array([[0.995, 0.005]]) if x[0, 0] < 0 else np.array([[0.2, 0.8]])

    sup = ModelSupervisor(Model(), lambda z: [z], cutoff=0.01)
    assert sup(-1.0).tolist() == [1.0, 0.0]
    assert sup(1.0).tolist() == pytest.approx([0.2, 0.8])
    with pytest.raises(TypeError, match="predict_proba"):
        ModelSupervisor(object(), lambda z: z)


def test_setpoint_supervision_runs_the_layer_at_the_slow_rate():
    calls = []
    sup = SetpointSupervision(lambda r, y: r - y, lambda k, r, y: calls.append(k) or 0.1 * k,
                              every=10)
    out = [sup(1.0, 0.0) for _ in range(25)]
    assert calls == [0, 10, 20] and sup.layer_evaluations == 3
    assert out[9] == pytest.approx(1.0) and out[10] == pytest.approx(2.0)


def test_bad_supervisor_outputs_and_arguments():
    s = GatedStructure([Counting(1.0)], lambda z: [1.0, 0.0])
    with pytest.raises(ValueError, match="2 weights for 1 controllers"):
        s(1.0)
    s = GatedStructure([Counting(1.0)], lambda z: [1.5])
    with pytest.raises(ValueError, match=r"weights must lie in \[0, 1\]"):
        s(1.0)
    with pytest.raises(ValueError, match="at least one controller"):
        GatedStructure([], blend())
    with pytest.raises(TypeError, match=r"controllers\[0\] must be callable"):
        GatedStructure([3], blend())
    with pytest.raises(ValueError, match="combine must be one of"):
        ParallelStructure([Counting(1)], blend(), combine="sum")
    with pytest.raises(ValueError, match="strictly increasing"):
        CrispSwitch(lambda z: z, [1.0, 0.5])
    with pytest.raises(ValueError, match="one controller per band"):
        CrispSwitch(lambda z: z, [1.0], order=(0,))
    with pytest.raises(ValueError, match="no membership is active"):
        FuzzyBlend(lambda z: z, [ramp_down(0, 1)])(5.0)
    with pytest.raises(ValueError, match="width must be positive"):
        SigmoidBlend(lambda z: z, 0.0, 0.0)
    with pytest.raises(ValueError, match="c must be >= b"):
        trapezoid(0, 2, 1, 3)
    with pytest.raises(ValueError, match="every must be >= 1"):
        SetpointSupervision(lambda r, y: 0, lambda k, r, y: 0, every=0)


# --------------------------------------------------------------------------- slow layer
# Reference: the definition of the two-rate layer (paper eqs. 7-8 context, supervisory period
# `every` fast samples): evaluations at k = 0, every, 2 every, ...; the correction is held;
# the window holds r, y of samples k-window+1 .. k and u of samples k-window .. k-1.

def _ramp_loop(sup, n, *, track=True):
    """Drive `sup` with r_k = k, y_k = 10 k, and (if track) applied u_k = 100 k."""
    out = []
    for k in range(n):
        out.append(sup(float(k), 10.0 * k))
        if track:
            sup.track(100.0 * k)
    return out


def test_layer_evaluation_instants_and_held_correction():
    seen = []
    sup = SupervisoryLayer(lambda r, y: r, lambda w: seen.append(w.k) or w.k / 10, every=4,
                           window=2)
    out = _ramp_loop(sup, 10)
    assert seen == [0, 4, 8] and sup.layer_evaluations == 3
    rec = sup.record()
    np.testing.assert_array_equal(rec.k, [0, 4, 8])
    np.testing.assert_allclose(rec.correction, [0.0, 0.4, 0.8], atol=0)
    held = [0.0] * 4 + [0.4] * 4 + [0.8] * 2
    np.testing.assert_allclose(rec.correction_fast, held, atol=0)
    np.testing.assert_allclose(out, np.arange(10) + np.array(held), atol=1e-15)  # r + dr
    with pytest.raises(dataclasses.FrozenInstanceError):
        rec.k = None


def test_layer_window_contents_and_lengths_at_the_start():
    windows = []
    sup = SupervisoryLayer(lambda r, y: 0.0, lambda w: windows.append(w) or 0.0, every=1,
                           window=3)
    _ramp_loop(sup, 6)
    expected_r = [[0], [0, 1], [0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 5]]
    expected_u = [[], [0], [0, 100], [0, 100, 200], [100, 200, 300], [200, 300, 400]]
    for k, w in enumerate(windows):
        assert w.k == k
        np.testing.assert_array_equal(w.r, expected_r[k])
        np.testing.assert_array_equal(w.y, 10 * np.array(expected_r[k]))
        np.testing.assert_array_equal(w.u, expected_u[k])
    with pytest.raises(dataclasses.FrozenInstanceError):
        windows[0].y = None
    sup.reset()                                      # history cleared
    _ramp_loop(sup, 1)
    assert windows[-1].k == 0 and windows[-1].u.size == 0 and sup.record().k.tolist() == [0]


def test_layer_window_without_track_holds_the_requests():
    windows = []
    sup = SupervisoryLayer(lambda r, y: 2.0 * r, lambda w: windows.append(w) or 0.0, every=2,
                           window=2)
    _ramp_loop(sup, 5, track=False)
    np.testing.assert_array_equal(windows[-1].u, [4.0, 6.0])       # requests at k = 2, 3


def test_layer_forwards_track_to_the_controller():
    # A PI under the layer with a loop limit must follow the same integral as a PI driven
    # directly with r + dr and tracked with the same applied control.
    inner = DiscretePID(2.0, 5.0, dt=0.1)
    direct = DiscretePID(2.0, 5.0, dt=0.1)
    sup = SupervisoryLayer(inner, lambda w: 0.25, every=3, window=5)
    for k in range(12):
        y = 0.05 * k
        u_sup = sup(1.0, y)
        u_dir = direct(1.25, y)
        assert u_sup == u_dir
        sup.track(min(u_sup, 1.0))
        direct.track(min(u_dir, 1.0))
        assert inner.integral == direct.integral
    assert inner.saturated is True                  # the limit reached the inner PID


def test_layer_in_batch_mode():
    B = 3
    windows = []

    def layer(w):
        windows.append(w)
        return 0.1 * w.y[:, -1]                     # one correction per member

    sup = SupervisoryLayer(lambda r, y: r - y, layer, every=2, window=2)
    for k in range(5):
        u = sup(np.ones(B), np.arange(B) + k)
        assert u.shape == (B,)
        sup.track(np.clip(u, -1, 1))
    assert [w.y.shape for w in windows] == [(B, 1), (B, 2), (B, 2)]
    assert [w.u.shape for w in windows] == [(B, 0), (B, 2), (B, 2)]
    rec = sup.record()
    assert rec.correction.shape == (B, 3) and rec.correction_fast.shape == (B, 5)
    np.testing.assert_allclose(rec.correction[:, 2], 0.1 * (np.arange(B) + 4), atol=1e-15)


def test_layer_validation():
    with pytest.raises(ValueError, match="every must be >= 1"):
        SupervisoryLayer(lambda r, y: 0, lambda w: 0, every=0, window=1)
    with pytest.raises(ValueError, match="every must be >= 1"):
        SupervisoryLayer(lambda r, y: 0, lambda w: 0, every=-2, window=1)
    with pytest.raises(ValueError, match="window must be >= 1"):
        SupervisoryLayer(lambda r, y: 0, lambda w: 0, every=1, window=0)
    with pytest.raises(TypeError, match="every must be an integer"):
        SupervisoryLayer(lambda r, y: 0, lambda w: 0, every=1.5, window=1)
    with pytest.raises(TypeError, match="controller must be callable"):
        SupervisoryLayer(None, lambda w: 0, every=1, window=1)
    with pytest.raises(TypeError, match="layer must be callable"):
        SupervisoryLayer(lambda r, y: 0, 3, every=1, window=1)
    sup = SupervisoryLayer(lambda r, y: 0.0, lambda w: math.nan, every=1, window=1)
    with pytest.raises(RuntimeError, match="call the layer first"):
        sup.track(0.0)
    with pytest.raises(ValueError, match="non-finite correction"):
        sup(0.0, 0.0)


# --------------------------------------------------------------------------- batch mode

def test_crisp_switch_band_rule_at_the_threshold():
    # Docstring rule: band m while thresholds[m-1] <= z < thresholds[m] (side="right").
    sw = CrispSwitch(lambda z: z, [0.0, 1.0])
    below = np.nextafter(1.0, -np.inf)
    assert [sw.band(z) for z in (-1e-300, 0.0, below, 1.0)] == [0, 1, 1, 2]
    assert sw(0.0).tolist() == [0, 1, 0] and sw(1.0).tolist() == [0, 0, 1]
    np.testing.assert_array_equal(sw.band(np.array([-1e-300, 0.0, below, 1.0])), [0, 1, 1, 2])
    np.testing.assert_array_equal(sw(np.array([0.0, below, 1.0])),
                                  [[0, 0, 0], [1, 1, 0], [0, 0, 1]])


def test_crisp_hysteresis_is_kept_per_member():
    # Each member of a batch must switch exactly as its own scalar switch would.
    rng = np.random.default_rng(5)
    paths = np.cumsum(rng.normal(0.0, 0.3, (4, 60)), axis=1) + 1.0     # hover around 1
    batch = CrispSwitch(lambda z: z, [1.0], hysteresis=0.4)
    singles = [CrispSwitch(lambda z: z, [1.0], hysteresis=0.4) for _ in range(4)]
    for k in range(paths.shape[1]):
        o = batch(paths[:, k])
        assert o.shape == (2, 4)
        for i, sw in enumerate(singles):
            np.testing.assert_array_equal(o[:, i], sw(paths[i, k]))
    with pytest.raises(ValueError, match="call reset"):
        batch(np.zeros(3))
    batch.reset()
    assert batch(np.zeros(3)).shape == (2, 3)


@pytest.mark.parametrize("make", [
    lambda: blend(),
    lambda: SigmoidBlend(lambda z: abs(z), 1.5, 0.2),
    lambda: SigmoidBlend(lambda z: abs(z), 1.5, 0.2, cutoff=0.05),
    lambda: CrispSwitch(lambda z: abs(z), [1.5], order=(1, 0)),
    lambda: FuzzyBlend(lambda z: z, [trapezoid(-1, 0, 1, 2), ramp_up(1, 2)], normalize=False),
])
def test_batched_weights_equal_scalar_weights(make):
    z = np.array([-4.0, -1.5, -0.3, 0.0, 0.9, 1.2, 1.5, 1.8, 2.0, 3.7])
    o = make()(z)
    assert o.shape == (2, z.size)
    scalar = np.column_stack([make()(float(zi)) for zi in z])
    # same arithmetic, bit for bit, except numpy's tanh against math.tanh (1 ulp) in the sigmoid
    np.testing.assert_allclose(o, scalar, rtol=1e-15, atol=0)


@pytest.mark.parametrize("memberships, normalize", [
    ([ramp_down(1.0, 2.0), ramp_up(1.0, 2.0)], True),
    ([fuzzy.triangle(k - 1.5, k, k + 1.5) for k in range(6)] + [ramp_up(4.0, 5.0)], True),
    ([trapezoid(-1, 0, 1, 2), ramp_up(1, 2)], False),
])
def test_one_float_weighs_as_the_array_path_to_the_bit(memberships, normalize):
    # a float feature takes a faster path (the supervisor runs at every sample): its defining
    # property is the weights of the array path (a 0-d feature), every bit and the dtype
    fast = FuzzyBlend(lambda z: z, memberships, normalize=normalize)
    ref = FuzzyBlend(lambda z: np.asarray(z), memberships, normalize=normalize)
    for z in np.random.default_rng(3).uniform(-0.5, 6.5, 300).tolist() + [0.0, 1.0, 2.0]:
        o = fast(z)
        assert o.dtype == float and o.tobytes() == ref(z).tobytes(), z
    sw = CrispSwitch(abs, [1.0, 2.5], order=(2, 0, 1))
    for z in (-3.0, -1.0, 0.0, 0.5, 1.0, 2.5, 7.0):      # against a batch of one member
        assert sw(z).tobytes() == np.ascontiguousarray(sw(np.array([z]))[:, 0]).tobytes()


def test_fuzzy_blend_batch_reports_the_uncovered_member():
    with pytest.raises(ValueError, match=r"no membership is active .*\(member 2\)"):
        FuzzyBlend(lambda z: z, [ramp_down(0, 1)])(np.array([0.0, 0.5, 5.0]))


def test_memberships_are_vectorised():
    z = np.array([-1, 0.5, 1.5, 3, 5])
    np.testing.assert_array_equal(trapezoid(0, 1, 2, 4)(z), [0.0, 0.5, 1.0, 0.5, 0.0])
    np.testing.assert_array_equal(ramp_down(0, 2)(z), [1.0, 0.75, 0.25, 0.0, 0.0])
    np.testing.assert_array_equal(ramp_up(0, 2)(z), [0.0, 0.25, 0.75, 1.0, 1.0])
    both = fuzzy_and(ramp_down(0, 1), ramp_down(0, 2))
    np.testing.assert_allclose(both(np.array([[0.5, 0.0], [1.0, 4.0]])), [0.25, 0.0], atol=0)


class CountingModel:
    """predict_proba of a logistic model p(class 1) = 1/(1 + exp(-x_0)); counts calls."""

    def __init__(self):
        self.calls, self.rows = 0, 0

    def predict_proba(self, X):
        self.calls += 1
        self.rows += X.shape[0]
        p = 1.0 / (1.0 + np.exp(-X[:, 0]))
        return np.column_stack([1.0 - p, p])


def test_model_supervisor_one_call_per_batch_step():
    model = CountingModel()
    sup = ModelSupervisor(model, lambda z: np.column_stack([z, np.zeros_like(z)]), cutoff=0.1)
    z = np.array([-5.0, -1.0, 0.0, 1.0, 5.0])
    o = sup(z)
    assert (model.calls, model.rows, sup.calls) == (1, 5, 1)
    assert o.shape == (2, 5)
    p = 1.0 / (1.0 + np.exp(-z))
    ref = np.stack([1 - p, p])
    ref = np.where(ref < 0.1, 0.0, ref)
    np.testing.assert_allclose(o, ref / ref.sum(axis=0), rtol=1e-15)
    s = GatedStructure([Counting(1.0), Counting(-3.0)], sup)
    for _ in range(3):
        s(z)
    assert model.calls == 4                       # one predict_proba per step for the batch
    np.testing.assert_array_equal(s.evaluations, 3 * (ref > 0).sum(axis=1))
    with pytest.raises(ValueError, match=r"one row or a \(B, n_features\) batch"):
        ModelSupervisor(model, lambda z: np.zeros((2, 2, 2)))(0.0)


def test_gated_batch_slices_the_arguments_of_each_controller():
    seen = []

    def make(gain):
        def controller(t, r, y):
            seen.append((gain, np.shape(t), np.asarray(r).copy(), np.asarray(y).copy()))
            return gain * (r - y)
        return controller

    sup = CrispSwitch(lambda t, r, y: np.abs(r - y), [1.0])
    s = GatedStructure([make(1.0), make(10.0)], sup, needs_time=True)
    r = np.array([0.5, 3.0, 0.2, -4.0])
    y = np.zeros((4, ))
    u = s(0.3, r, y)
    np.testing.assert_array_equal(u, [0.5, 30.0, 0.2, -40.0])
    assert [g for g, *_ in seen] == [1.0, 10.0]
    assert seen[0][1] == () and seen[0][2].tolist() == [0.5, 0.2]   # t unsliced, r sliced
    assert seen[1][2].tolist() == [3.0, -4.0]
    np.testing.assert_array_equal(s.evaluations, [2, 2])
    s(0.4, np.zeros(4), y)                                # every member on S_1: S_2 not called
    assert len(seen) == 3 and seen[2][2].shape == (4,)
    np.testing.assert_array_equal(s.evaluations, [6, 2])
    rec = s.record()
    assert rec.weights.shape == (2, 4, 2) and rec.outputs.shape == (2, 4, 2)
    np.testing.assert_array_equal(rec.outputs[1, :, 0], [np.nan, 30.0, np.nan, -40.0])
    assert np.isnan(rec.outputs[1, :, 1]).all() and rec.supervisor_evaluations == 2


def test_parallel_batch_select_and_multi_output():
    sup = FuzzyBlend(lambda z: z, [ramp_down(0, 1), ramp_up(0, 1)])
    s = ParallelStructure([lambda z: np.column_stack([z, -z]), lambda z: 5.0], sup,
                          combine="select")
    u = s(np.array([0.2, 0.5, 0.9]))                     # ties go to the lower index
    np.testing.assert_array_equal(u, [[0.2, -0.2], [0.5, -0.5], [5.0, 5.0]])
    w = ParallelStructure([lambda z: np.column_stack([z, -z]), lambda z: 5.0], sup)
    np.testing.assert_allclose(w(np.array([0.25])), [[0.25 * 0.75 + 1.25, -0.25 * 0.75 + 1.25]],
                               atol=1e-15)
    np.testing.assert_array_equal(s.evaluations, [3, 3])
    assert s.record().outputs.shape == (2, 3, 2, 1)      # controller, member, output, call


def test_batch_weights_of_the_wrong_shape():
    s = GatedStructure([Counting(1.0), Counting(2.0)], lambda z: np.ones((3, 4)) / 3)
    with pytest.raises(ValueError, match=r"expected \(2,\) or \(2, B\)"):
        s(np.zeros(4))


def test_memberships_are_the_fuzzy_modules_own():
    assert trapezoid is fuzzy.trapezoid
    assert ramp_down is fuzzy.left_shoulder and ramp_up is fuzzy.right_shoulder


def test_fuzzy_blend_from_a_rule_base():
    # One input |e| with sets small / large (shoulders meeting at 1 and 3), output sets naming
    # the controllers: "small -> S_2 (fine)", "large -> S_1 (coarse)". o_n is the firing of
    # the rules voting for S_n over the total. By hand at |e| = 2: mu_small = mu_large = 1/2.
    e = fuzzy.Partition(("small", "large"), (fuzzy.left_shoulder(1, 3), fuzzy.right_shoulder(1, 3)))
    out = fuzzy.Partition(("coarse", "fine"), (fuzzy.triangle(-1, 0, 1), fuzzy.triangle(0, 1, 2)))
    rb = fuzzy.RuleBase([e], out, ["fine", "coarse"])
    sup = FuzzyBlend(lambda z: abs(z), rb)
    assert sup.n == 2
    np.testing.assert_allclose(sup(2.0), [0.5, 0.5], atol=1e-15)
    z = np.array([-5.0, 0.0, 1.5, 2.0, 2.5])
    o = sup(z)
    np.testing.assert_allclose(o[0], [1.0, 0.0, 0.25, 0.5, 0.75], atol=1e-15)
    np.testing.assert_allclose(o.sum(axis=0), 1.0, atol=1e-15)
    # blending controllers that return the output sets' centres gives the rule base's output
    s = GatedStructure([lambda z: out.centres[0], lambda z: out.centres[1]], sup)
    np.testing.assert_allclose(s(z), rb(np.abs(z)), atol=1e-15)
    np.testing.assert_array_equal(s.evaluations, [4, 4])     # at |e| <= 1 "coarse" is off
    # two inputs: z is a tuple; an empty cell does not vote. At (2, 2) every cell weighs 1/4,
    # three hold rules: coarse 2/4, fine 1/4 -> o = (2/3, 1/3); at (0, 0) only (small, small).
    two = fuzzy.RuleBase([e, e], out, [["fine", ""], ["coarse", "coarse"]])
    o2 = FuzzyBlend(lambda z: z, two)((np.array([0.0, 2.0]), np.array([0.0, 2.0])))
    np.testing.assert_allclose(o2, [[0.0, 2 / 3], [1.0, 1 / 3]], atol=1e-15)


@pytest.mark.parametrize("build, match", [
    (lambda: GatedStructure([Counting(1.0)], "O"), "supervisor must be callable"),
    (lambda: CrispSwitch(1.0, [0.0]), "feature must be callable"),
    (lambda: FuzzyBlend(None, [ramp_up(0, 1)]), "feature must be callable"),
    (lambda: FuzzyBlend(lambda z: z, []), "memberships must be a non-empty sequence"),
    (lambda: FuzzyBlend(lambda z: z, [0.5]), "memberships must be a non-empty sequence"),
    (lambda: SigmoidBlend("z", 0.0, 1.0), "feature must be callable"),
    (lambda: ModelSupervisor(CountingModel(), None), "feature must be callable"),
    (lambda: SetpointSupervision(lambda r, y: 0, None, every=1), r"layer must be callable \(k"),
])
def test_type_errors_name_the_argument(build, match):
    with pytest.raises(TypeError, match=match):
        build()


# --------------------------------------------------------------------------- rules at their edges
# Reference values from the docstrings (mutation audit, issue 15):
#   CrispSwitch hysteresis h: the band changes only once z passes a threshold by more than
#   h/2; h = 0.4 around threshold 1: up at z >= 1.2, down at z < 0.8 (1.15, 0.85 hold).
#   SigmoidBlend / ModelSupervisor cutoff: weights BELOW the cutoff become 0 (0 <= cutoff < 0.5).

def test_crisp_hysteresis_is_half_the_width_each_side():
    sw = CrispSwitch(lambda z: z, [1.0], hysteresis=0.4)
    assert sw(0.0).tolist() == [1.0, 0.0]
    for z, band in [(0.9, 0), (1.15, 0), (1.2, 1), (1.0, 1), (0.85, 1), (0.75, 0), (0.9, 0)]:
        assert sw(z).tolist() == [1.0 - band, float(band)], z
    # exactly at threshold + h/2 going up and threshold - h/2 going down (binary-exact values)
    sw = CrispSwitch(lambda z: z, [1.0], hysteresis=0.5)
    sw(0.0)
    assert sw.band(1.25) == 1 and sw.band(1.2) == 0
    sw(2.0)
    assert sw.band(0.75) == 1 and sw.band(0.7) == 0      # z + h/2 = 1.0 belongs to the band above
    assert type(sw.band(0.75)) is int and type(CrispSwitch(lambda z: z, [1.0]).band(2.0)) is int


def test_crisp_switch_argument_checks():
    f = lambda z: z                                          # noqa: E731
    with pytest.raises(ValueError, match="thresholds must be strictly increasing"):
        CrispSwitch(f, [1.0, 1.0])
    with pytest.raises(ValueError, match=r"order\[i\] must be >= 0"):
        CrispSwitch(f, [1.0], order=(-1, 0))
    with pytest.raises(ValueError, match="hysteresis must be non-negative"):
        CrispSwitch(f, [1.0], hysteresis=-0.1)
    with pytest.raises(TypeError, match="thresholds must be array-like"):
        CrispSwitch(f, ["a"])


@pytest.mark.parametrize("cutoff", [0.5, 0.6, -0.1])
def test_cutoff_lies_in_zero_to_one_half(cutoff):
    with pytest.raises(ValueError, match="cutoff must lie in"):
        SigmoidBlend(lambda z: z, 0.0, 1.0, cutoff=cutoff)
    with pytest.raises(ValueError, match="cutoff must lie in"):
        ModelSupervisor(_Fixed([0.2, 0.8]), lambda z: [z], cutoff=cutoff)
    with pytest.raises(TypeError, match="center must be a real number"):
        SigmoidBlend(lambda z: z, "0", 1.0)


class _Fixed:
    """A 'classifier' whose probabilities are fixed rows (to test the cutoff rule exactly)."""

    def __init__(self, row):
        self.row = np.asarray(row, dtype=float)

    def predict_proba(self, x):
        return np.tile(self.row, (np.shape(x)[0], 1))


def test_model_supervisor_cutoff_keeps_a_weight_equal_to_it_and_counts_calls():
    sup = ModelSupervisor(_Fixed([0.25, 0.75]), lambda z: [z], cutoff=0.25)
    np.testing.assert_array_equal(sup(1.0), [0.25, 0.75])        # not below: kept
    sup = ModelSupervisor(_Fixed([0.125, 0.875]), lambda z: [z], cutoff=0.25)
    np.testing.assert_array_equal(sup(1.0), [0.0, 1.0])          # below: 0, renormalised
    sup(2.0)
    sup(3.0)
    assert sup.calls == 3


def test_sigmoid_cutoff_makes_the_blend_crisp_below_it():
    # o = (1 - s, s), s = 1/(1 + e^-(z - c)/w); the cutoff makes the blend crisp where
    # min(o) < cutoff. At z = c + w ln 3: s = 3/4, min(o) = 1/4 (to 1e-16): crisp for a
    # cutoff 0.3, untouched for 0.2.
    z = math.log(3.0)
    np.testing.assert_array_equal(SigmoidBlend(lambda z: z, 0.0, 1.0, cutoff=0.3)(z), [0.0, 1.0])
    np.testing.assert_allclose(SigmoidBlend(lambda z: z, 0.0, 1.0, cutoff=0.2)(z), [0.25, 0.75],
                               atol=1e-12)


class _Resettable:
    """A controller / layer that counts its resets and remembers what it was called with."""

    def __init__(self, value=0.0):
        self.value, self.resets, self.seen = value, 0, []

    def reset(self):
        self.resets += 1

    def __call__(self, *args):
        self.seen.append(args)
        return self.value


def test_reset_reaches_every_part_and_needs_time_is_kept():
    # reset() resets every part that can be reset (structures: controllers and supervisor;
    # layers: controller and layer; SetpointSupervision: its point layer too)
    parts = [_Resettable(), _Resettable()]
    sup = _Resettable(np.array([1.0, 0.0]))
    for make in (ParallelStructure, GatedStructure):
        s = make(parts, sup, needs_time=True)
        assert s.needs_time is True
        before = [p.resets for p in parts] + [sup.resets]
        s.reset()
        assert [p.resets for p in parts] + [sup.resets] == [b + 1 for b in before]
        assert make(parts, sup).needs_time is False
    ctrl, point = _Resettable(), _Resettable(0.25)
    sp = SetpointSupervision(ctrl, point, every=2)
    r0 = (ctrl.resets, point.resets)
    sp.reset()
    assert (ctrl.resets, point.resets) == (r0[0] + 1, r0[1] + 1)
    assert sp.correction == 0.0
    sp(1.0, 0.5)                       # the point layer sees (k, r_k, y_k) of the last sample
    assert point.seen[-1][1:] == (1.0, 0.5)
    layer = _Resettable(0.0)
    sl = SupervisoryLayer(ctrl, layer, every=3, window=2)
    r1 = (ctrl.resets, layer.resets)
    sl.reset()
    assert (ctrl.resets, layer.resets) == (r1[0] + 1, r1[1] + 1) and sl.correction == 0.0
