"""Tests of twostage.windup that pin what its functions promise (issue 15, mutation audit).

Each test asserts a documented rule, a derivation or a defining property, never a number
read off today's output.

Reference data
==============

==========================================  ======================================  ==========
property                                    expected                                source
==========================================  ======================================  ==========
quasi_periodic                              A sum c_i cos(2 pi rho_i t / T + phi_i)  docstring
  random phases phi_i                       uniform on [0, 2 pi) (random phase)     docstring
  white component                           mean 0, std noise_std, rng([seed, 1])   docstring
disturbance_family, record="run"            member i uses FAMILY[i].seed            FAMILY
  record="training"                         other phases, the same frequencies      docstring
WindupPlant.steady_state(u)                 A x + B u = 0, C x = K_p u              rest
SIMC, tau_c = 0.25 s, G = 2/((2s+1)(0.5s+1))  Kc = 4, tau_I = 1, tau_D = 0.5;        Skogestad
                                            ideal K = 6, Ti = 1.5, Td = 1/3         (2003) T. 1
BIC - AIC                                   p (ln n - 2), n = N - max_order         docstring
criterion under y -> c y                    scores shift by n ln c^2                 floor ~ var
stabilise_ar, roots on the circle           returned unchanged                      docstring
eq. (8) saturation                          strict: u_p > u_max (u_p = u_max: none)  Correction
  episode                                   first one only, up to the exit          Correction
Kalman gain                                 L = P H' / (H P H' + R), P from the     Anderson &
                                            Riccati recursion                       Moore (1979)
observer at rest                            d(k|k) = y / K_p - u exactly            eq. (7)
first estimate                              d(0|0) = y(0) / K_p - u(0)              start at rest
layer                                       d_slow = block means of the estimates;   layer doc
                                            u_p = y_zad / K_p - d_p (eq. 7);
                                            delta_r clipped to K_p [u_min, u_max]
                                            - y_zad (reachable setpoint)
==========================================  ======================================  ==========
"""

import math

import numpy as np
import pytest
import scipy.stats

from twostage.supervisor import LayerWindow, SupervisoryLayer
from twostage.windup import method, model
from twostage.windup.layer import PredictiveLayer
from twostage.windup.method import (
    ARModel,
    DisturbanceObserver,
    estimate_disturbance,
    fit_ar,
    predict_ar,
    select_order,
    setpoint_correction,
    stabilise_ar,
)
from twostage.windup.model import PLANT, WindupPlant, quasi_periodic

K = PLANT.gain
LIMITS = model.U_LIMITS
FREQUENCIES = (1.0, (1.0 + math.sqrt(5.0)) / 2.0, math.sqrt(7.0))   # rho_i, docstring
WEIGHTS = (1.0, 0.35, 0.2)                                           # c_i, docstring


def _layer(coefficients=(1.0,), **kw):
    args = {"plant": PLANT, "dt": model.DT, "every": 2, "horizon": 4, "u_limits": LIMITS,
            "setpoint": model.SETPOINT}
    args.update(kw)
    return PredictiveLayer(np.asarray(coefficients, dtype=float), **args)


def _drive(layer, y, u, every, window=None):
    """Feed the layer the windows a SupervisoryLayer gives it (supervisor.LayerWindow)."""
    window = 2 * every if window is None else window
    out = []
    for k in range(0, y.shape[-1], every):
        ys = y[..., max(0, k - window + 1):k + 1]
        out.append(layer(LayerWindow(k=k, r=np.ones_like(ys), y=ys,
                                     u=u[..., max(0, k - window):k])))
    return out


def _components(t, period):
    """The cos/sin regressors of the three frequencies of the family's shape."""
    w = 2.0 * np.pi * np.asarray(FREQUENCIES) / period
    return np.column_stack([f(wi * t) for wi in w for f in (np.cos, np.sin)])


def _fit_shape(d, t, period):
    """Least-squares amplitudes and phases of d on the three frequencies, and the residual."""
    X = _components(t, period)
    coef, *_ = np.linalg.lstsq(X, d, rcond=None)
    a, b = coef[0::2], coef[1::2]          # c cos(x + phi) = c cos(phi) cos x - c sin(phi) sin x
    return np.hypot(a, b), np.mod(np.arctan2(-b, a), 2.0 * np.pi), d - X @ coef


# --- argument checks: each names the argument (house style) ----------------------------------

@pytest.mark.parametrize(("call", "error", "match"), [
    (lambda: WindupPlant(gain=-1.0), ValueError, "^gain must be positive"),
    (lambda: WindupPlant(T1=0.0), ValueError, "^T1 must be positive"),
    (lambda: WindupPlant(T2=-0.5), ValueError, "^T2 must be positive"),
    (lambda: PLANT.discrete(0.0), ValueError, "^dt must be positive"),
    (lambda: model.disturbance_family(t_final=0.0), ValueError, "^t_final must be positive"),
    (lambda: model.disturbance_family(dt=-0.2), ValueError, "^dt must be positive"),
    (lambda: quasi_periodic([0.0], amplitude=-1.0, period=1.0, seed=0), ValueError,
     "^amplitude must be positive"),
    (lambda: quasi_periodic([0.0], amplitude=1.0, period=0.0, seed=0), ValueError,
     "^period must be positive"),
    (lambda: quasi_periodic([0.0], amplitude=1.0, period=1.0, seed=0, noise_std=-0.1),
     ValueError, "^noise_std must be non-negative"),
    (lambda: model.static_control(1.0, 0.0, gain=0.0), ValueError, "^gain must be positive"),
    (lambda: model.validate_limits((1.0, 2.0, 3.0)), ValueError,
     r"^u_limits must be a \(lower, upper\) pair"),
    (lambda: model.validate_limits(("a", "b")), ValueError,
     r"^u_limits must be a \(lower, upper\) pair"),
    (lambda: model.validate_limits((-np.inf, 1.0)), ValueError, "lower < upper"),
    (lambda: model.validate_limits((0.0, np.inf)), ValueError, "lower < upper"),
    (lambda: model.validate_disturbance(["a", "b"]), TypeError,
     "^d must be a 1-D array of real numbers"),
    (lambda: model.validate_disturbance([1.0]), ValueError, "at least 2 samples"),
    (lambda: method.simc_pid(PLANT, tau_c=0.0), ValueError, "^tau_c must be positive"),
    (lambda: predict_ar([1.0], [1.0], 0), ValueError, "^steps must be >= 1"),
    (lambda: select_order(np.arange(20.0), max_order=0), ValueError, "^max_order must be >= 1"),
    (lambda: stabilise_ar([0.5], radius=0.0), ValueError, "^radius must be positive"),
    (lambda: setpoint_correction([0.0, 2.0], u_limits=LIMITS, period=0.0, gain=1.0),
     ValueError, "^period must be positive"),
    (lambda: setpoint_correction([0.0, 2.0], u_limits=LIMITS, period=1.0, gain=0.0),
     ValueError, "^gain must be positive"),
    (lambda: setpoint_correction([0.0, 2.0], u_limits=LIMITS, period=1.0, gain=1.0,
                                 reading="horizon", lead=-1.0),
     ValueError, "^lead must be non-negative"),
    (lambda: DisturbanceObserver(PLANT, dt=0.2, q=0.0), ValueError, "^q must be positive"),
    (lambda: DisturbanceObserver(PLANT, dt=0.2, r=0.0), ValueError, "^r must be positive"),
    (lambda: _layer(dt=0.0), ValueError, "^dt must be positive"),
    (lambda: _layer(every=0), ValueError, "^every must be >= 1"),
    (lambda: _layer(horizon=0), ValueError, "^horizon must be >= 1"),
    (lambda: _layer(setpoint="1"), TypeError, "^setpoint must be a real number"),
    (lambda: _layer(reading="t_z"), ValueError, "^reading must be one of"),
    (lambda: _layer(estimate="kalman"), ValueError, "^estimate must be one of"),
    (lambda: _layer([0.5, 0.2, 0.1], warmup=2), ValueError, "^warmup must be >= 3"),
    (lambda: _layer(estimate="measured"), ValueError,
     "^disturbance must be given for estimate='measured'"),
])
def test_bad_argument_is_named(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize("call", [
    lambda: model.validate_disturbance([0.0, 1.0]),                  # "at least 2 samples"
    lambda: fit_ar(np.cos(0.3 * np.arange(5)), 2),                   # 2 * order + 1 samples
    lambda: fit_ar(np.cos(0.3 * np.arange(7)), 3),
    lambda: predict_ar([0.5, 0.2], [1.0, 2.0], 1),                   # n = p, one step
    lambda: select_order(np.cos(0.3 * np.arange(10)), max_order=1),
    lambda: stabilise_ar([0.5], radius=0.5),
    lambda: _layer(every=1, horizon=1),                              # minimum 1
    lambda: _layer([0.5, 0.2, 0.1], warmup=3),                       # warmup = p
])
def test_smallest_allowed_argument_is_accepted(call):
    call()


def test_validate_disturbance_returns_floats():
    # docstring: "Return d as a 1-D float array"
    d = model.validate_disturbance([0, 1, 2])
    assert d.dtype == np.float64 and d.tolist() == [0.0, 1.0, 2.0]


# --- plant ---------------------------------------------------------------------------------

def test_plant_with_gain_keeps_the_lags():
    p = WindupPlant(gain=1.5, T1=3.0, T2=0.25).with_gain(2.4)
    assert (p.gain, p.T1, p.T2) == (2.4, 3.0, 0.25)


@pytest.mark.parametrize("u", [0.5, -0.3])
def test_steady_state_is_at_rest_with_output_gain_times_input(u):
    p = WindupPlant(gain=1.5, T1=3.0, T2=0.25)
    sys, x = p.state_space, p.steady_state(u)
    # rest: dx/dt = A x + B u = 0, and then y = C x = K_p u (the static gain)
    np.testing.assert_allclose(np.asarray(sys.A) @ x + np.asarray(sys.B)[:, 0] * u, 0.0,
                               atol=1e-12)
    assert float(np.asarray(sys.C)[0] @ x) == pytest.approx(1.5 * u, rel=1e-12)


# --- the disturbance family ----------------------------------------------------------------

def test_quasi_periodic_is_the_documented_sum_of_three_cosines():
    t = np.arange(0.0, 400.0, 0.2)
    for amplitude, period, seed in [(0.6, 40.0, 3), (1.3, 17.0, 11)]:
        d = quasi_periodic(t, amplitude=amplitude, period=period, seed=seed)
        amp, _, residual = _fit_shape(d, t, period)
        # d lies in the span of the three frequencies (least-squares round-off only) with
        # amplitudes A c_i; noise_std defaults to 0 (no white component)
        assert np.max(np.abs(residual)) < 1e-10
        np.testing.assert_allclose(amp, amplitude * np.asarray(WEIGHTS), rtol=1e-10)


def test_quasi_periodic_accepts_integer_times():
    t = np.arange(50)
    np.testing.assert_array_equal(quasi_periodic(t, amplitude=1.0, period=7.0, seed=2),
                                  quasi_periodic(t.astype(float), amplitude=1.0, period=7.0,
                                                 seed=2))


def test_quasi_periodic_phases_are_uniform_and_seeded():
    t = np.arange(0.0, 200.0, 0.5)
    phases = np.concatenate([_fit_shape(quasi_periodic(t, amplitude=1.0, period=20.0, seed=s),
                                        t, 20.0)[1] for s in range(200)])
    # random phases are uniform on [0, 2 pi): a KS test on 600 phases; p > 1e-3 rejects a
    # shifted or shrunk range (a 1-rad gap or a 3 pi range give p < 1e-10)
    assert scipy.stats.kstest(phases / (2.0 * np.pi), "uniform").pvalue > 1e-3
    # the seed fixes them
    np.testing.assert_array_equal(quasi_periodic(t, amplitude=1.0, period=20.0, seed=5),
                                  quasi_periodic(t, amplitude=1.0, period=20.0, seed=5))


def test_quasi_periodic_white_component():
    t = np.arange(0.0, 1000.0, 0.2)                      # 5000 samples
    kw = {"amplitude": 0.8, "period": 40.0, "seed": 9}
    clean = quasi_periodic(t, **kw)
    noisy = quasi_periodic(t, noise_std=0.05, **kw)
    e = noisy - clean
    # white, zero mean, std noise_std: the sample std is within 5 % (its relative standard
    # error is 1/sqrt(2n) = 1 %), the mean within 4 standard errors sigma / sqrt(n)
    assert np.std(e) == pytest.approx(0.05, rel=0.05)
    assert abs(np.mean(e)) < 4 * 0.05 / math.sqrt(t.size)
    assert abs(np.corrcoef(e[1:], e[:-1])[0, 1]) < 4 / math.sqrt(t.size)   # white
    # seeded: noise_seed defaults to the stream [seed, 1] (never a phase seed), and another
    # noise_seed gives another record
    np.testing.assert_array_equal(noisy, quasi_periodic(t, noise_std=0.05, noise_seed=[9, 1],
                                                        **kw))
    assert not np.array_equal(noisy, quasi_periodic(t, noise_std=0.05, noise_seed=10, **kw))
    np.testing.assert_array_equal(noisy, quasi_periodic(t, noise_std=0.05, **kw))
    assert not np.array_equal(noisy, quasi_periodic(t, noise_std=0.05, noise_seed=3, **kw))


def test_disturbance_family_records():
    run = model.disturbance_family(t_final=100.0)
    training = model.disturbance_family(t_final=100.0, record="training")
    t = np.arange(501) * model.DT
    for spec, d, dt_ in zip(model.FAMILY, run, training, strict=True):
        # "run": the member's own seed (DisturbanceSpec.seed: "Seed of the random phases")
        np.testing.assert_array_equal(d, quasi_periodic(t, amplitude=spec.amplitude,
                                                        period=spec.period, seed=spec.seed))
        # "training": the same process (same frequencies and amplitudes), other phases
        amp, phases, residual = _fit_shape(dt_, t, spec.period)
        assert np.max(np.abs(residual)) < 1e-9
        np.testing.assert_allclose(amp, spec.amplitude * np.asarray(WEIGHTS), rtol=1e-9)
        assert np.min(np.abs(phases - _fit_shape(d, t, spec.period)[1])) > 1e-3


def test_disturbance_family_noise():
    clean = model.disturbance_family(t_final=400.0)
    noisy = model.disturbance_family(t_final=400.0, noise_std=0.05)
    for a, b in zip(clean, noisy, strict=True):
        # 2001 samples: the std is within 8 % (relative standard error 1.6 %)
        assert np.std(b - a) == pytest.approx(0.05, rel=0.08)


# --- the method ----------------------------------------------------------------------------

def test_simc_pid_with_another_tau_c():
    # Skogestad (2003) Table 1, tau_1 = 2, tau_2 = 0.5, k = 2, tau_c = 0.25:
    # Kc = tau_1 / (k tau_c) = 4, tau_I = min(tau_1, 4 tau_c) = 1, tau_D = tau_2 = 0.5;
    # ideal form K = Kc (1 + tau_D / tau_I) = 6, Ti = 1.5, Td = 0.5 / 1.5
    p = method.simc_pid(PLANT, tau_c=0.25)
    assert (p.K, p.Ti, p.Td) == pytest.approx((6.0, 1.5, 1.0 / 3.0), rel=1e-12)


def test_signal_shorter_than_2p_plus_1_is_refused():
    with pytest.raises(ValueError, match="at least 2\\*order \\+ 1 = 5 samples"):
        fit_ar(np.cos(0.3 * np.arange(4)), 2)


def _shape_slow(t_final=800.0):
    return method.block_means(model.disturbance_family(t_final=t_final)[0], 10)


def test_select_order_default_tries_twenty_orders():
    assert select_order(_shape_slow()).scores.shape == (20,)      # signature: max_order=20


def test_bic_and_aic_differ_by_their_penalties_only():
    x = _shape_slow() + 0.01 * np.random.default_rng(4).normal(size=_shape_slow().size)
    bic = select_order(x, max_order=12, criterion="bic")
    aic = select_order(x, max_order=12, criterion="aic")
    n = x.size - 12                              # every order is fitted on rows 12 .. N-1
    p = np.arange(1, 13)
    # BIC = n ln s2 + p ln n, AIC = n ln s2 + 2 p, the same fits: the difference is exact
    # up to round-off of the logarithms
    np.testing.assert_allclose(bic.scores - aic.scores, p * (math.log(n) - 2.0), atol=1e-9)
    assert (bic.criterion, aic.criterion) == ("bic", "aic")
    for m, pen in ((bic, bic.order * math.log(n)), (aic, 2.0 * aic.order)):
        # the model's sigma2 is the residual variance of the chosen order
        assert m.scores[m.order - 1] == pytest.approx(n * math.log(m.sigma2) + pen, abs=1e-9)


def test_criterion_is_scale_covariant():
    # the residual-variance floor is relative to the signal's variance, so scaling the
    # signal by c shifts every order's score by n ln c^2 and keeps the order (here the
    # exact AR(6) shape, whose orders >= 6 sit on the floor)
    x = _shape_slow()
    one, big = select_order(x, max_order=10), select_order(1e3 * x, max_order=10)
    n = x.size - 10
    np.testing.assert_allclose(big.scores - one.scores, n * math.log(1e6), atol=1e-6)
    assert big.order == one.order == 6


def test_demean_removes_and_restores_the_mean():
    k = np.arange(300)
    # exactly AR(4), and whole periods in the first 200 samples: their mean is the mean 5
    s = np.cos(2 * np.pi * k / 20) + 0.5 * np.cos(2 * np.pi * 3 * k / 20 + 1.0)
    m = select_order(5.0 + s[:200], max_order=10, demean=True)
    assert m.mean == pytest.approx(5.0, rel=1e-14)
    assert m.order == 4                          # the constant costs no order
    # d(k) - mean = sum a_i (d(k-i) - mean): the continuation of 5 + s is exact
    np.testing.assert_allclose(m.predict(5.0 + s[:200], 30), 5.0 + s[200:230], atol=1e-6)


def test_stabilise_keeps_roots_on_the_circle_exactly():
    # docstring: "a pure sum of sinusoids (roots on the circle) comes back as it went in"
    for w in (0.3, 1.1, 2.0):
        a = np.array([2.0 * np.cos(w), -1.0])
        np.testing.assert_array_equal(stabilise_ar(a), a)


def _roots(a):
    return np.abs(np.roots(np.concatenate([[1.0], -np.asarray(a)])))


def test_armodel_stabilised():
    m = ARModel(coefficients=np.array([2.5, -1.0]), order=2, criterion="aic",
                scores=np.array([3.0, 1.0]), sigma2=0.25, mean=0.7)     # roots 2 and 0.5
    s = m.stabilised()
    assert _roots(s.coefficients).max() == pytest.approx(1.0, rel=1e-12)   # default radius 1
    # "the same model": every other field kept
    assert (s.order, s.criterion, s.sigma2, s.mean) == (2, "aic", 0.25, 0.7)
    np.testing.assert_array_equal(s.scores, m.scores)
    assert _roots(m.stabilised(radius=0.5).coefficients).max() <= 0.5 + 1e-12


# --- eq. (8) ---------------------------------------------------------------------------------

@pytest.mark.parametrize(("u_p", "t_s", "delta_u"), [
    # saturation is strict (excess u_p - u_max > 0): a sample exactly at a limit ends it
    ([0.5, 1.2, 1.0, 1.3, 0.5], 4.0, 0.2),
    ([0.0, -1.2, -1.0, -1.3, 0.0], 4.0, -0.2),
    # only the first episode counts, even if a later one is larger
    ([0.5, 1.2, 0.5, 1.5, 0.5], 4.0, 0.2),
    ([0.0, -1.2, 0.0, -1.5, 0.0], 4.0, -0.2),
])
def test_eq8_episode_ends_at_the_first_unsaturated_sample(u_p, t_s, delta_u):
    c = setpoint_correction(np.array(u_p), u_limits=LIMITS, period=2.0, gain=1.0)
    assert float(c.t_r) == 2.0 and float(c.t_s) == t_s
    assert float(c.delta_u) == pytest.approx(delta_u, abs=1e-12)


def test_eq8_horizon_reading_default_lead_reaches_the_last_sample():
    # default lead = the horizon H * period: an entry at the last sample j = H is in it
    u_p = np.array([0.5, 0.6, 0.7, 1.2])
    c = setpoint_correction(u_p, u_limits=LIMITS, period=2.0, gain=1.0, reading="horizon")
    assert float(c.t_r) == 6.0 and bool(c.active)


def test_eq8_batch_rows_are_independent():
    rows = [[0.2, 0.4, 0.6, 0.8, 0.9, 0.5],        # none
            [0.5, 1.3, 1.1, 0.5, 0.4, 0.3],        # upper, early
            [0.0, 0.0, -1.3, -1.1, 0.0, 0.0],      # lower -0.3
            [0.0, 0.0, 0.0, -1.5, -1.2, -1.1],     # lower -0.5, censored
            [0.5, 0.5, 0.5, 0.5, 1.2, 0.5]]        # upper, late
    batch = setpoint_correction(np.array(rows), u_limits=LIMITS, period=2.0, gain=2.0)
    for i, row in enumerate(rows):
        one = setpoint_correction(np.array(row), u_limits=LIMITS, period=2.0, gain=2.0)
        for f in ("t_r", "t_s", "delta_u", "active", "delta_r"):
            assert getattr(batch, f)[i] == getattr(one, f), (i, f)
    assert np.isinf(batch.t_r[0]) and batch.delta_u[3] == pytest.approx(-0.5, abs=1e-12)


# --- the disturbance observer --------------------------------------------------------------

def test_observer_default_variances():
    # signature: q = 1e-3, r = 1e-6
    np.testing.assert_array_equal(DisturbanceObserver(PLANT, dt=0.2).L,
                                  DisturbanceObserver(PLANT, dt=0.2, q=1e-3, r=1e-6).L)


@pytest.mark.slow
def test_observer_gain_is_the_kalman_gain():
    q, r = 1e-3, 1e-2
    obs = DisturbanceObserver(PLANT, dt=0.2, q=q, r=r)
    F, H = obs.F, obs.H
    Q = np.zeros((3, 3))
    Q[-1, -1] = q
    # Riccati recursion of the a priori covariance (Anderson and Moore 1979, ch. 4),
    # iterated to its fixed point; measurement-update gain L = P H' / (H P H' + R)
    P = np.eye(3)
    for _ in range(20000):
        P = F @ (P - np.outer(P @ H, H @ P) / (H @ P @ H + r)) @ F.T + Q
    np.testing.assert_allclose(obs.L, P @ H / (H @ P @ H + r), rtol=1e-8)


def test_observer_reset_starts_at_rest():
    obs = DisturbanceObserver(PLANT, dt=0.2)
    obs.reset(3)
    np.testing.assert_array_equal(obs.z, 0.0)            # defaults u0 = d0 = 0: rest at 0
    obs.reset(2, u0=0.3, d0=0.2)
    np.testing.assert_allclose(obs.z[:, :-1], np.tile(PLANT.steady_state(0.5), (2, 1)),
                               rtol=1e-14)
    np.testing.assert_array_equal(obs.z[:, -1], 0.2)
    # at rest y = K_p (u + d): no innovation, the estimate stays d0
    d = obs.update(np.full(2, K * 0.5), np.full(2, 0.3))
    np.testing.assert_allclose(d, 0.2, atol=1e-12)


def _open_loop(u, d, x0_input):
    A, B, C = PLANT.discrete(model.DT)
    x = PLANT.steady_state(x0_input)
    y = np.empty_like(u)
    for k in range(u.size):
        y[k] = C @ x
        x = A @ x + B * (u[k] + d[k])
    return y


def test_estimate_at_rest_is_exact():
    # at rest y = K_p (u + d): eq. (7) gives d = y / K_p - u at every sample
    n = 60
    u, d = np.full(n, 0.3), np.full(n, 0.2)
    y = _open_loop(u, d, 0.5)
    np.testing.assert_allclose(estimate_disturbance(y, u, PLANT, dt=model.DT), 0.2, atol=1e-12)


def test_first_estimate_assumes_rest():
    rng = np.random.default_rng(7)
    y, u = rng.normal(size=(3, 20)), rng.normal(size=(3, 20))
    dh = estimate_disturbance(y, u, PLANT, dt=model.DT)
    # the filter starts at rest under y(0) / K_p: no innovation, d(0|0) = y(0)/K_p - u(0)
    np.testing.assert_allclose(dh[:, 0], y[:, 0] / K - u[:, 0], atol=1e-12)
    np.testing.assert_allclose(estimate_disturbance(y[1], u[1], PLANT, dt=model.DT), dh[1],
                               atol=1e-14)


def test_estimate_of_an_integer_log():
    y, u = np.array([1, 2, 2, 3, 1, 0, 1]), np.array([0, 1, 1, 0, 0, 1, 0])
    np.testing.assert_allclose(estimate_disturbance(y, u, PLANT, dt=model.DT),
                               estimate_disturbance(y.astype(float), u.astype(float), PLANT,
                                                    dt=model.DT), atol=1e-14)


def test_estimate_speed_follows_q_and_r():
    n = 40
    u = np.full(n, 0.5)
    d = np.where(np.arange(n) >= 10, 0.2, 0.0)          # step of the disturbance at k = 10
    y = _open_loop(u, d, 0.5)

    def err(**kw):
        return abs(estimate_disturbance(y, u, PLANT, dt=model.DT, **kw)[18] - 0.2)
    # a Kalman filter trusts the model of d less (follows faster) as q grows, and the
    # measurement less (follows slower) as r grows
    assert err(q=1e-1) < err(q=1e-5)
    assert err(r=1e-8) < err(r=1e-2)


# --- the layer -----------------------------------------------------------------------------

def test_layer_observer_slow_samples_are_block_means_of_the_estimate():
    rng = np.random.default_rng(3)
    every, n = 4, 41
    y, u = rng.normal(1.0, 0.1, size=(2, n)), rng.normal(0.4, 0.1, size=(2, n))
    layer = _layer(every=every, warmup=200)
    _drive(layer, y, u, every)
    tr = layer.trace()
    # docstring: the observer runs over the new samples and the estimate is averaged over
    # the layer's period: evaluation m (k = m every) holds the mean of d(j|j), j < k
    want = method.block_means(estimate_disturbance(y, u, PLANT, dt=model.DT), every)
    assert np.all(np.isnan(tr.d_slow[:, 0]))          # nothing to average at k = 0
    np.testing.assert_allclose(tr.d_slow[:, 1:], want[:, :tr.k.size - 1], atol=1e-12)
    np.testing.assert_array_equal(tr.k, np.arange(0, n, every))
    assert tr.d_slow.shape == (2, 11) and tr.period == every * model.DT


def test_layer_before_warmup_predicts_nothing():
    y, u = np.full((2, 21), 1.0), np.full((2, 21), 0.3)
    layer = _layer(every=2, warmup=50)
    out = _drive(layer, y, u, 2)
    tr = layer.trace()
    assert np.all(np.isnan(tr.u_predicted))                 # "NaN before the AR has a history"
    assert np.all(np.isinf(tr.t_r) & (tr.t_r > 0)) and np.all(np.isinf(tr.t_s) & (tr.t_s > 0))
    assert tr.active.dtype == bool and not tr.active.any()
    assert np.all(tr.delta_r == 0.0) and all(np.all(o == 0.0) for o in out)
    # at rest y = K_p (u + d) with d = 0.2: the observer's estimate is exact
    np.testing.assert_allclose(tr.d_slow[:, 1:], 0.2, atol=1e-12)


def _measured_run(every=2, n_eval=60, mean=0.3, **kw):
    """Measured d whose slow samples are mean + a sinusoid: exactly AR(2) around the mean."""
    w = 0.05                                             # rad per fast sample
    k = np.arange(every * n_eval + 1)
    d = mean + np.vstack([0.9 * np.cos(w * k), 0.6 * np.cos(w * k + 1.0)])
    a = [2.0 * np.cos(w * every), -1.0]                  # slow samples: cos(w every m + psi)
    layer = _layer(a, mean=np.full(2, mean), every=every, estimate="measured", disturbance=d,
                   **kw)
    y = np.ones((2, k.size))
    _drive(layer, y, np.zeros((2, k.size)), every)
    return layer.trace()


def test_layer_prediction_is_eq7_of_the_exact_ar_prediction():
    tr = _measured_run(horizon=5, warmup=10)
    m = tr.k.size
    for j in range(6):
        # u_p(m + j | m) = y_zad / K_p - d_slow(m + j): the AR(2) model is exact
        np.testing.assert_allclose(tr.u_predicted[:, 10:m - j, j],
                                   model.SETPOINT / K - tr.d_slow[:, 10 + j:m], atol=1e-9)
    assert np.all(np.isnan(tr.u_predicted[:, :10]))      # first prediction after `warmup`
    assert not np.any(np.isnan(tr.u_predicted[:, 10:]))


def test_layer_defaults():
    # signature defaults: mean 0, reading "duration", estimate "observer", warmup 40
    rng = np.random.default_rng(5)
    y, u = rng.normal(1.0, 0.2, size=(2, 95)), rng.normal(0.4, 0.3, size=(2, 95))
    a = [0.9, -0.2]
    dflt, expl = _layer(a), _layer(a, mean=0.0, reading="duration", estimate="observer",
                                   warmup=40)
    _drive(dflt, y, u, 2)
    _drive(expl, y, u, 2)
    t1, t2 = dflt.trace(), expl.trace()
    np.testing.assert_array_equal(t1.u_predicted, t2.u_predicted)
    assert np.isnan(t1.u_predicted[:, 39]).all() and not np.isnan(t1.u_predicted[:, 40]).any()


def test_layer_correction_is_eq8_of_its_prediction_under_the_reading():
    lead = 2.0 * 0.4                                  # two layer periods
    tr = _measured_run(horizon=8, warmup=10, reading="horizon", lead=lead)
    u_p = tr.u_predicted[:, 10:].reshape(-1, 9)
    c = setpoint_correction(u_p, u_limits=LIMITS, period=tr.period, gain=K, reading="horizon",
                            lead=lead)
    np.testing.assert_array_equal(tr.active[:, 10:].ravel(), c.active)
    np.testing.assert_array_equal(tr.delta_u[:, 10:].ravel(), c.delta_u)
    np.testing.assert_array_equal(tr.t_r[:, 10:].ravel(), c.t_r)
    reach = (K * LIMITS[0] - model.SETPOINT, K * LIMITS[1] - model.SETPOINT)
    np.testing.assert_array_equal(tr.delta_r[:, 10:].ravel(), np.clip(c.delta_r, *reach))
    # the reading and the lead matter here, so the check is not empty
    for kw in ({"reading": "duration"}, {"reading": "horizon"}):
        other = setpoint_correction(u_p, u_limits=LIMITS, period=tr.period, gain=K, **kw)
        assert np.any(other.active != c.active)


@pytest.mark.parametrize(("u_limits", "want"), [
    # constant measured d = -3 and +4: u_p = 0.5 + 3 = 3.5 and 0.5 - 4 = -3.5, so eq. (8)
    # asks for K_p * delta_u; at rest y = K_p u, so only y_zad + dr in
    # [K_p u_min, K_p u_max] is reachable
    ((-1.0, 1.0), [1.0, -3.0]),          # asks +-5, reachable [-2, 2] - 1
    ((-0.5, 1.5), [2.0, -2.0]),          # asks +4 and -6, reachable [-1, 3] - 1
])
def test_layer_correction_is_clipped_to_a_reachable_setpoint(u_limits, want):
    d = np.vstack([np.full(41, -3.0), np.full(41, 4.0)])
    layer = _layer(every=2, estimate="measured", disturbance=d, warmup=5, u_limits=u_limits)
    out = _drive(layer, np.ones((2, 41)), np.zeros((2, 41)), 2)
    np.testing.assert_allclose(out[-1], want, rtol=0, atol=1e-12)
    assert isinstance(out[-1], np.ndarray) and out[-1].shape == (2,)
    tr = layer.trace()
    np.testing.assert_allclose(tr.delta_u[:, -1], [3.5 - u_limits[1], -3.5 - u_limits[0]],
                               atol=1e-12)
    # one member (1-D window): the layer returns a float
    single = _layer(every=2, estimate="measured", disturbance=d[0], warmup=5,
                    u_limits=u_limits)
    one = _drive(single, np.ones(41), np.zeros(41), 2)
    assert type(one[-1]) is float and one[-1] == pytest.approx(want[0], abs=1e-12)


def test_layer_window_too_short_is_refused():
    # the layer needs the every samples since its last evaluation plus the current one
    layer = _layer(every=3)
    sup = SupervisoryLayer(lambda r, y: 0.0, layer, every=3, window=3)
    with pytest.raises(ValueError, match="window must hold at least every \\+ 1 = 4 samples"):
        for _ in range(4):
            sup(1.0, 1.0)
            sup.track(0.0)
