"""Edge tests of the sampled-data loop simulator (twostage.simulate) found by mutation testing.

Each test states the rule it checks, from the module's docstrings: the controller is called
with floats and reset before the run, a timed controller sees (t_k, r_k, y_k), ``track`` gets
the applied control, a stop predicate gets the true outputs ((B,) or (B, ny)), samples run
k = 0 .. floor(t_final/dt) and the plant is not advanced past the last one, a delay must be a
whole multiple of dt (float rounding of the ratio aside), and signals are float samples.
Reference values are exact (ZOH steps of 1/(s+1), integer maps), so they are compared with
assert_array_equal or to 1e-12.
"""

import control
import numpy as np
import pytest

from twostage.simulate import (
    DiscretePlant,
    LinearPlant,
    NonlinearPlant,
    signal,
    simulate_batch,
    simulate_loop,
)

G1 = control.tf([1], [1, 1])
# one state, two inputs: dx/dt = -x + u1 + 2 u2, y = x
G2_IN = control.ss([[-1.0]], [[1.0, 2.0]], [[1.0]], [[0.0, 0.0]])
# one state, two outputs: y = (x, 2x)
G2_OUT = control.ss([[-1.0]], [[1.0]], [[1.0], [2.0]], [[0.0], [0.0]])


class Counter:
    """A stateful controller: returns how often it was called since its last reset()."""

    def __init__(self):
        self.calls = 0

    def reset(self):
        self.calls = 0

    def __call__(self, r, y):
        self.calls += 1
        return float(self.calls - 1) + 0.0 * np.asarray(r)


def test_a_callable_without_a_signature_is_not_symbolic():
    # inspect.signature(max) raises ValueError: such a rhs cannot be asked for `ops`
    assert NonlinearPlant(max, lambda x: x[0], np.zeros(1)).symbolic is False


def test_the_controller_is_reset_before_every_run():
    # docstring: "if it has reset(), that is called before the run"
    ctrl = Counter()
    ctrl.calls = 5                                       # left over from an earlier run
    res = simulate_loop(G1, ctrl, 0.3, dt=0.1)
    np.testing.assert_array_equal(res.v, [0.0, 1.0, 2.0, 3.0])
    ctrl.calls = 5
    batch = simulate_batch(G1, ctrl, 0.3, dt=0.1, x0=np.zeros((2, 1)))
    np.testing.assert_array_equal(batch.v, [[0.0, 1.0, 2.0, 3.0]] * 2)


def test_a_timed_controller_sees_the_measured_output_in_a_single_run():
    # controller(t_k, r_k, y_k) when needs_time = True: u = 1 - y must close the loop as the
    # untimed controller does
    class Timed:
        needs_time = True

        def __call__(self, t, r, y):
            return 1.0 - y

    timed = simulate_loop(G1, Timed(), 2.0, dt=0.1)
    plain = simulate_loop(G1, lambda r, y: 1.0 - y, 2.0, dt=0.1)
    np.testing.assert_array_equal(timed.y, plain.y)
    assert timed.y[-1] > 0.3                             # the loop did respond (y -> 1/2)


def test_two_input_single_run_tracks_the_applied_control_vector():
    # track(u) gets the applied (saturated) control: an (nu,) float array for several inputs
    seen = []

    class TwoInputs:
        def __call__(self, r, y):
            return [3, -3]                               # ints: the loop's controls are floats

        def track(self, u):
            seen.append(u)

    res = simulate_loop(G2_IN, TwoInputs(), 0.2, dt=0.1, u_limits=(-1.0, 2.0))
    assert res.v.shape == res.u.shape == (2, 3)
    np.testing.assert_array_equal(res.u, [[2.0] * 3, [-1.0] * 3])
    assert len(seen) == 3
    for u in seen:
        assert isinstance(u, np.ndarray) and u.dtype == float
        np.testing.assert_array_equal(u, [2.0, -1.0])
    # y_1 = (u1 + 2 u2)(1 - e^-h) = 0 for the applied (2, -1): exact ZOH, zero input
    np.testing.assert_array_equal(res.y, 0.0)
    seen.clear()                                         # no limit: u_k = v_k, still floats
    simulate_loop(G2_IN, TwoInputs(), 0.1, dt=0.1)
    assert [(u.dtype, u.tolist()) for u in seen] == [(np.dtype(float), [3.0, -3.0])] * 2


def test_two_input_batch_tracks_a_B_by_nu_array():
    seen = []

    class TwoInputs:
        def __call__(self, r, y):
            return np.tile([1.0, 0.5], (np.size(r), 1))

        def track(self, u):
            seen.append(np.array(u))

    simulate_batch(G2_IN, TwoInputs(), 0.2, dt=0.1, x0=np.zeros((3, 1)))
    assert [u.shape for u in seen] == [(3, 2)] * 3
    np.testing.assert_array_equal(seen[0], np.tile([1.0, 0.5], (3, 1)))


def test_stop_predicates_get_every_output_of_a_multi_output_plant():
    # stop: predicate(x, y) with the true outputs, (B, ny) for ny > 1
    shapes = []

    def second_output_high(x, y):
        shapes.append(np.shape(y))
        return y[:, 1] >= 1.0                            # y_2 = 2 x reaches 1 when x = 1/2

    res = simulate_batch(G2_OUT, lambda r, y: 1.0, 3.0, dt=0.5, x0=np.zeros((2, 1)),
                         stop={"half": second_output_high})
    assert set(shapes) == {(2, 2)}
    # x_k = 1 - e^{-k/2}: 0, 0.393, 0.632 -> stops at k = 2 (x >= 1/2)
    np.testing.assert_array_equal(res.stop_step, [2, 2])


def test_the_controller_gets_float_outputs_from_an_integer_sensor():
    # "controller(r_k, y_k) -> v_k called once per sample with floats (y_k an (ny,) array)"
    seen = []

    def ctrl(r, y):
        seen.append(np.asarray(y).dtype)
        return 0.0

    quantised = DiscretePlant(lambda x, u: x + u, lambda x: np.array([1, 2]), [0.0])
    simulate_loop(quantised, ctrl, 2.0, dt=1.0)
    assert seen == [np.dtype(float)] * 3


def test_the_plant_map_always_gets_float_states():
    # a quantising map returning integers: the loop keeps x_k as floats (LoopResult.x) and
    # hands the recorded state back to the map
    seen = []

    def step(x, u):
        seen.append(np.array(x))
        return np.floor(x + u + 0.5).astype(int)

    plant = DiscretePlant(step, lambda x: x[..., 0], [0.0])
    res = simulate_loop(plant, lambda r, y: 1.0, 3.0, dt=1.0)
    np.testing.assert_array_equal(res.x[0], [0.0, 1.0, 2.0, 3.0])
    assert all(x.dtype == float for x in seen)
    np.testing.assert_array_equal([x[0] for x in seen], res.x[0, :-1])


def test_the_plant_is_not_advanced_past_the_last_sample():
    # samples run k = 0 .. floor(t_final/dt); the state after the last one is never needed,
    # so a map that fails there (x = 2 -> inf) must not be called on it
    def step(x, u):
        return np.where(x >= 2.0, np.inf, x + 1.0)

    res = simulate_loop(DiscretePlant(step, lambda x: x[..., 0], [0.0]), lambda r, y: 0.0,
                        2.0, dt=1.0)
    np.testing.assert_array_equal(res.y, [0.0, 1.0, 2.0])


def test_non_finite_messages_name_members_only_for_a_batch():
    with pytest.raises(FloatingPointError, match=r"non-finite value nan at t=0\.0$"):
        simulate_loop(G1, lambda r, y: np.nan, 1.0, dt=0.1)
    # a batch names the failing members, at most the first ten
    with pytest.raises(FloatingPointError,
                       match=r"for members \[0, 1, 2, 3, 4, 5, 6, 7, 8, 9\] at t="):
        simulate_batch(G1, lambda r, y: np.full(np.size(r), np.nan), 1.0, dt=0.1,
                       x0=np.zeros((12, 1)))
    blowup = DiscretePlant(lambda x, u: x * 1e308 * 10, lambda x: x[..., 0], [1.0])
    with np.errstate(over="ignore"), pytest.raises(
            FloatingPointError,
            match=r"state became non-finite for members \[0, 1, 2, 3, 4, 5, 6, 7, 8, 9\] at"):
        simulate_batch(blowup, lambda r, y: 0.0, 1.0, dt=0.1, x0=np.ones((12, 1)))


def test_delay_ratio_tolerance_is_float_rounding_only():
    # L must be a whole multiple of h: 3.002 s at h = 1 ms is 3002 samples although
    # 3.002 / 0.001 = 3001.9999999999995 in floats (rounding error 4.5e-13 > 1e-9 / 3002)
    res = simulate_loop(G1, lambda r, y: 1.0, 3.004, dt=0.001, delay=3.002)
    np.testing.assert_array_equal(res.y[:3003], 0.0)
    np.testing.assert_allclose(res.y[3003:], 1 - np.exp(-res.t[1:3]), rtol=0, atol=1e-12)
    # a ratio off by 1.5e-9 is not rounding: refused, not rounded silently
    with pytest.raises(ValueError, match="delay must be a whole multiple of dt"):
        simulate_loop(G1, lambda r, y: 0.0, 1.0, dt=0.1, delay=0.1 * (1 + 1.5e-9))


def test_u_limits_errors_name_the_argument():
    with pytest.raises(ValueError, match="u_limits must satisfy low < high"):
        simulate_batch(G1, lambda r, y: 0.0, 1.0, dt=0.1, x0=[[0.0]], u_limits=(1.0, 0.0))
    with pytest.raises(TypeError, match="u_limits must be a"):
        simulate_loop(G1, lambda r, y: 0.0, 1.0, dt=0.1, u_limits=1.0)


def test_signals_are_float_samples_at_float_times():
    times = []

    def f(s):
        times.append(s)
        return 1                                          # an int-valued signal

    out = signal(f, [0, 1, 2])
    assert out.dtype == float and all(isinstance(s, float) for s in times)
    assert signal(np.array([1, 2, 3]), np.arange(3.0)).dtype == float
    res = simulate_loop(G1, lambda r, y: 0.0, 0.2, dt=0.1, reference=np.array([1, 2, 3]))
    assert res.r.dtype == float
    np.testing.assert_array_equal(res.r, [1.0, 2.0, 3.0])


def test_batch_defaults_and_x0_rows():
    res = simulate_batch(G1, lambda r, y: 0.0, 0.2, dt=0.1, x0=[[0.0]])
    np.testing.assert_array_equal(res.r, 0.0)             # reference defaults to 0
    with pytest.raises(ValueError, match=r"x0 must have shape \(B, 1\)"):
        simulate_batch(G1, lambda r, y: 0.0, 0.2, dt=0.1, x0=np.zeros((0, 1)))
    bad = NonlinearPlant(lambda x, u: -x, lambda x: np.zeros(3), np.zeros(1))
    with pytest.raises(ValueError, match="plant output must return a scalar"):
        simulate_batch(bad, lambda r, y: 0.0, 0.2, dt=0.1, x0=np.zeros((2, 1)), noise_std=0.1)
    assert simulate_loop(G1, lambda r, y: 0.0, 0.2, dt=0.1).dt == 0.1


def test_batch_seeds_must_be_ints_or_a_sequence():
    with pytest.raises(ValueError, match="seed must be None, an int or a sequence of B = 2"):
        simulate_batch(G1, lambda r, y: 0.0, 0.2, dt=0.1, x0=np.zeros((2, 1)), noise_std=0.1,
                       seed="ab")


def test_a_system_without_a_timebase_is_not_continuous():
    # dt=None (python-control's "unspecified") is not dt=0
    with pytest.raises(ValueError, match=r"continuous-time system \(dt=0\)"):
        LinearPlant(control.tf([1], [1, 1], None))
