"""The servo chapter on equal terms: the new rivals, the MPC, the protocol's tasks and tables.

Oracles: the exact ZOH discretisation of paper eq. (3), the KKT conditions of a
box-constrained QP, the discrete Riccati equation, the minimum-time move
(:func:`~twostage.servo.model.minimum_time_analytic`), the scaling of eq. (3) by an
actuator gain, and the shipped data (tuned parameters, cached study) re-derived.
"""

import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import retune
from printed import assert_printed
from twostage import contest, servo
from twostage.servo import comparison, equal
from twostage.servo.figures import plot_chattering
from twostage.servo.method import SampledTimeOptimalLaw, zoh_model
from twostage.servo.model import switching_function
from twostage.servo.mpc import MPC, augmented_model, kalman_gain
from twostage.servo.rivals import FilteredPID, MinTimeFeedforward, min_time_plan
from twostage.servo.search import BatchTwoStage
from twostage.servo.studies import step_response, step_responses

H = 0.05


# --------------------------------------------------------------------------- MPC
def test_augmented_model_is_the_exact_zoh():
    # eq. (3) with u held: y(h) = y0 e^-h + (u + d)(1 - e^-h), x(h) = x0 + y0 (1 - e^-h)
    # + (u + d)(h - 1 + e^-h); d constant
    A, B = augmented_model(H)
    e = math.exp(-H)
    assert np.allclose(A, [[1, 1 - e, H - 1 + e], [0, e, 1 - e], [0, 0, 1]], atol=1e-14)
    assert np.allclose(B, [H - 1 + e, 1 - e, 0], atol=1e-14)      # rounding only


def test_kalman_filter_is_stable():
    A, _ = augmented_model(H)
    C = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    K = kalman_gain(A, noise_std=0.005, q_y=1e-3, q_d=1e-3)
    # the filter is stable: A (I - K C) has every eigenvalue inside the unit circle
    assert np.max(np.abs(np.linalg.eigvals(A @ (np.eye(3) - K @ C)))) < 1


def _kkt_residual(Hm, g, U):
    """Box-QP optimality: gradient zero inside, pointing outward on an active bound."""
    grad = Hm @ U + g
    inside = np.abs(U) < 1 - 1e-7
    res = np.where(inside, np.abs(grad), 0.0)
    res = np.maximum(res, np.where(U >= 1 - 1e-7, np.maximum(grad, 0.0), 0.0))
    res = np.maximum(res, np.where(U <= -1 + 1e-7, np.maximum(-grad, 0.0), 0.0))
    return float(np.max(res))


def test_mpc_qp_meets_the_kkt_conditions_and_the_limit():
    m = MPC(dt=H)
    theta = np.array([[-5.0, -0.3, 0.02, 1e-3], [0.0, 0.9, -0.5, 0.0], [0.0, 0.1, -0.05, 0.0]])
    U = m.solve(theta)
    assert U.shape == (m.blocks, 4)
    assert np.all(np.abs(U) <= 1 + 1e-12)                 # |u| <= 1: the QP's bound
    scale = np.max(np.abs(m.F @ theta))
    for j in range(4):                                    # qpOASES' tolerance ~1e-8 relative
        assert _kkt_residual(m.H, m.F @ theta[:, j], U[:, j]) < 1e-6 * scale
    assert np.all(U[:, 0] == 1.0)                         # far behind the target: full drive


@pytest.mark.slow
def test_mpc_is_offset_free_under_a_load_and_a_gain_error():
    # the disturbance state learns the load: no offset (a PD would rest load / K_p away)
    r = step_response(MPC(dt=H), 1.0, h=H, load=equal.LOAD, t_final=30.0)
    assert r.steady_state_error < 1e-4                    # the estimate converges in ~10
    r = step_responses(MPC(dt=H), [1.0], h=H, gain=0.8, t_final=30.0)[0]
    assert r.steady_state_error < 1e-4


def test_mpc_one_run_and_a_batch_agree():
    one = step_response(MPC(dt=H), 0.7, h=H, t_final=8.0)
    batch = step_responses(MPC(dt=H), [0.7, 2.0], h=H, t_final=8.0)[0]
    assert np.allclose(one.x, batch.x, atol=1e-9)         # qpOASES per QP: the same iterates


def test_mpc_rejects_bad_arguments():
    with pytest.raises(ValueError, match="rho"):
        MPC(dt=H, rho=0.0)
    with pytest.raises(ValueError, match="dt"):
        MPC(dt=-1.0)


# --------------------------------------------------------------------------- sampled law
def test_zoh_model_is_the_exact_zoh():
    # eq. (3) with tau: y(h) = y0 q + u (1 - q), x(h) = x0 + tau (1 - q) y0 + (h - tau (1 - q)) u,
    # q = e^(-h/tau); the MPC's augmented model (expm) is the same for tau = 1
    for tau in (1.0, 1.3):
        A, B = zoh_model(H, tau=tau)
        q = math.exp(-H / tau)
        assert np.allclose(A, [[1, tau * (1 - q)], [0, q]], atol=1e-15)
        assert np.allclose(B, [H - tau * (1 - q), 1 - q], atol=1e-15)
    A3, B3 = augmented_model(H)
    A, B = zoh_model(H)
    assert np.allclose(A, A3[:2, :2], atol=1e-14) and np.allclose(B, B3[:2], atol=1e-14)


def _zoh_run(law, X, n):
    """The law on the exact ZOH model (no integration error): states and requests."""
    A, B = zoh_model(H)
    z, zs, us = np.array([-X, 0.0]), [], []
    for _ in range(n):
        u = law(0.0, z)
        zs.append(z)
        us.append(u)
        z = A @ z + B * u
    return np.array(zs), np.array(us)


@pytest.mark.parametrize("X", [0.1, 0.37, 1.0, 5.0])
def test_sampled_law_follows_the_curve_and_stops_on_the_target(X):
    law = SampledTimeOptimalLaw(dt=H)
    T = servo.minimum_time_analytic(-X)
    zs, us = _zoh_run(law, X, int(T / H) + 20)
    assert np.all(np.abs(us) <= 1.0)                                 # |u| <= u_max
    rest = np.flatnonzero(np.all(np.abs(zs) < 1e-12, axis=1))        # rounding only
    assert rest.size and np.all(np.diff(rest) == 1)                  # arrives, stays
    k = rest[0]
    assert k * H >= T - 1e-12       # no control beats the minimum time (Pontryagin)
    assert np.all(np.abs(us[k:]) < 1e-12)                            # at rest: u = 0
    # one held u inside (-1, 1) joins the curve; the braking arc at u = -1 follows it
    # exactly up to the dead-beat landing (the last two requests)
    frac = np.flatnonzero(np.abs(us[:k]) < 1 - 1e-9)
    join = frac[0]
    assert np.all(us[:join] == 1.0)
    s = switching_function(zs[join + 1:k - 1, 0], zs[join + 1:k - 1, 1])
    assert np.max(np.abs(s)) < 1e-12                                 # on the curve
    assert np.allclose(us[join + 1:k - 2], -1.0, rtol=0, atol=1e-12)   # -1 up to rounding
    assert set(frac) <= {join, k - 2, k - 1}


def test_sampled_law_batch_and_arguments():
    law = SampledTimeOptimalLaw(dt=H)
    y = np.array([[0.0, 0.0], [0.95, 0.5], [0.99, 0.1], [1.0, 0.0]])
    batch = law(np.ones(4), y)
    assert batch.shape == (4,)
    assert np.array_equal(batch, [law(1.0, row) for row in y])      # member-wise: the same
    assert law(1.0, [1.0, 0.0]) == 0.0                               # at rest on target
    with pytest.raises(ValueError, match="dt"):
        SampledTimeOptimalLaw(dt=0.0)
    with pytest.raises(ValueError, match="lookahead"):
        BatchTwoStage(Kp=1.0, Ki=0.0, Kd=0.5, e_small=0.01, e_large=0.1, v_small=0.01,
                      v_large=0.3, lookahead=0.1, sampled=True)


# --------------------------------------------------------------------------- rivals
def test_integration_zone_integrates_only_near_the_target():
    c = FilteredPID(4.0, 2.4, 0.0, 1.0, zone=0.01, dt=H)
    c(1.0, [0.0, 0.0])
    assert c.I == 0.0                                     # |e| = 1 > zone
    c(1.0, [0.995, 0.0])
    assert c.I == pytest.approx(H * 0.005)               # h K_i e inside the zone


def test_back_calculation_bleeds_the_excess():
    c = FilteredPID(4.0, 0.0, 0.0, 0.0, Tt=0.5, dt=H)
    c(1.0, [0.0, 0.0])                                    # v = 4, sat 1: excess -3
    assert c.I == pytest.approx(H * (1.0 - 4.0) / 0.5)


def test_min_time_plan_is_the_minimum_time_move():
    for X in (0.1, 1.0, 5.0):
        _, T = min_time_plan(X, 1.0)
        assert float(T) == pytest.approx(servo.minimum_time_analytic(-X), rel=1e-12)
        # a limit a scales position and velocity: T_a(X) = T_1(X / a)
        assert float(min_time_plan(X, 0.9)[1]) == pytest.approx(
            servo.minimum_time_analytic(-X / 0.9), rel=1e-12)


def test_feedforward_plan_arrives_at_rest_on_target():
    c = MinTimeFeedforward(4.0, 2.4, 0.2, dt=H, limit=0.95)
    c(2.0, [0.0, 0.0])
    T = float(c.plan[3])
    x, y, u = c.reference(T + 1.0)
    assert float(x) == pytest.approx(2.0, abs=1e-12) and float(y) == 0.0 and float(u) == 0.0
    # the plan alone, on the model: it runs the rest-to-rest move (no feedback needed)
    r = step_response(MinTimeFeedforward(1e-9, 0.0, 0.0, dt=H, limit=0.95), 2.0, h=H,
                      t_final=12.0)
    assert abs(r.x[0, -1] - 2.0) < 1e-6 and abs(r.x[1, -1]) < 1e-6   # ZOH-exact averages


def test_filtered_two_stage_twin_without_filter_is_the_twin():
    g = servo.TWO_STAGE
    kw = dict(Kp=g.Kp, Ki=g.Ki, Kd=g.Kd, e_small=g.e_small, e_large=g.e_large,
              v_small=g.v_small, v_large=g.v_large, lookahead=0.1, dt=H)
    a = step_response(BatchTwoStage(**kw), 1.0, h=H, noise_std=0.005, seed=3, t_final=8.0)
    b = step_response(BatchTwoStage(**kw, Tf=0.0), 1.0, h=H, noise_std=0.005, seed=3,
                      t_final=8.0)
    assert np.array_equal(a.u, b.u)
    c = step_response(BatchTwoStage(**kw, Tf=0.2), 1.0, h=H, noise_std=0.005, seed=3,
                      t_final=8.0)
    assert c.activity < a.activity                        # the filter calms the rest


# --------------------------------------------------------------------------- tasks
def test_actuator_gain_scales_the_minimum_time():
    # dy/dt = g u - y is eq. (3) in x / g: T*(X; g) = T*(X / g)
    t = equal.Move(1.0, gain=0.8)
    assert t.T_star == pytest.approx(servo.minimum_time_analytic(-1.25))
    # the simulated plant: the same open-loop u = +1 moves a gain-0.8 servo 0.8 as far
    full = step_responses(lambda r, y: np.ones(np.shape(r)), [1.0], h=H, t_final=6.0)[0]
    weak = step_responses(lambda r, y: np.ones(np.shape(r)), [1.0], h=H, t_final=6.0,
                          gain=0.8)[0]
    assert np.allclose(weak.x, 0.8 * full.x, rtol=1e-12, atol=1e-14)   # linear: exact
    assert weak.T_star == pytest.approx(servo.minimum_time_analytic(-1.25))


def test_sampled_bound_is_on_the_grid_and_above_the_bound():
    for t in (equal.Move(0.5), equal.Move(1.0, h=0.02), equal.Move(5.0, tau=1.2)):
        b = servo.settling_time_bound(t.X / t.gain, tau=t.tau)
        assert b <= t.bound < b + t.h + 1e-12
        assert abs(t.bound / t.h - round(t.bound / t.h)) < 1e-9


def test_task_set_covers_the_range():
    xs = [t.X for t in equal.TASKS.tuning]
    assert min(xs) == 0.1 and max(xs) == 6.0
    assert np.allclose(np.diff(np.log(xs)), np.log(60) / 6, rtol=1e-3)   # log-spaced, rounded
    held = equal.TASKS.held_out
    assert {t.h for t in held} == {0.05, 0.02, 0.01}
    assert {t.tau for t in held} == {0.8, 1.0, 1.2} and {t.gain for t in held} == {0.8, 1.0, 1.2}
    assert not set(equal.TASKS.tuning) & set(held)        # held out: no tuning task


@pytest.mark.slow
def test_evaluate_is_independent_of_order_and_batch():
    d = equal.Design("filtered PD", {"Kp": 4.0, "Kd": 2.4, "Tf": 0.2})
    tasks = (equal.Move(0.3), equal.Move(1.0), equal.Move(0.2, h=0.02))
    a = equal._evaluate(d, tasks, (0, 1))
    b = equal._evaluate(d, tasks[::-1], (0, 1))
    c = equal._evaluate(d, tasks[1:2], (1,))
    for k in equal.INDICES:
        assert np.array_equal(a[k], b[k][::-1], equal_nan=True)
        assert np.array_equal(a[k][1, 1], c[k][0, 0], equal_nan=True)   # own streams
    assert a["activity"].shape == (3, 2)
    assert np.all(a["settling"][:, 0] == a["settling"][:, 1])   # noise-free: repeated
    with pytest.raises(TypeError, match="tasks"):
        equal.evaluate(d, (1.0,), (0,))
    with pytest.raises(TypeError, match="design"):
        equal.evaluate("PD", tasks, (0,))


@pytest.mark.slow
def test_every_candidate_builds_and_moves():
    cands = equal.candidates()
    assert sum("two-stage" in n for n in cands) == 4
    assert {c.family for c in cands.values()} == {equal.ct.TWO, equal.ct.SINGLE}
    for name, c in cands.items():
        r = step_response(c.make(c.default).make(H), 1.0, h=H, t_final=8.0)
        assert np.all(np.isfinite(r.x)) and np.all(np.abs(r.u) <= 1.0), name
    shipped = json.loads((Path(equal.__file__).parent / equal.TUNED_PATH).read_text())
    for name, c in cands.items():
        if shipped[name]["feasible"]:   # feasible as tuned: overshoot <= 2 % on each tuning move
            t = equal.TASKS.tuning[3]
            r = step_response(c.make(shipped[name]["params"]).make(H), t.X, h=H,
                              t_final=t.t_final())
            assert r.overshoot <= equal.OVERSHOOT_MAX, name
        names = {p.name for p in c.space.parameters}
        assert set(c.default) == names, name              # default spans the space


def test_rival_controllers_return_every_candidate():
    cs = comparison.rival_controllers(0.02)
    assert list(cs) == list(equal.candidates())
    assert cs["MPC (CasADi QP, Kalman filter)"].dt == 0.02


def test_tuned_parameters_lie_in_their_spaces():
    tuned = equal.tuned()
    for name, c in equal.candidates().items():
        for p in c.space.parameters:
            assert p.low <= tuned[name][p.name] <= p.high, (name, p.name)


# --------------------------------------------------------------------------- shipped data
@pytest.mark.slow
def test_retuning_finds_the_shipped_parameters():
    # the tuner is deterministic (differential evolution, fixed seed and budget): re-tuning
    # returns the shipped point; tolerance: the JSON's float round trip only. Two cheap
    # candidates (2-3 parameters, ~0.15 s an evaluation), the simplest rival and the
    # paper's own (chapter 5 judges the paper's claim against it), two at a time: all
    # eleven at BUDGET take ~40 min
    names = ["filtered PD", equal.PAPER_RIVAL]
    for name, (budget, params) in zip(names, retune.two_at_a_time(retune.servo_candidate,
                                                                  names), strict=True):
        assert budget == equal.BUDGET
        assert params == pytest.approx(equal.tuned()[name], rel=1e-9), name


@pytest.fixture(scope="module")
def fresh_study():
    """The whole equal-terms study, run once for the tests below (minutes)."""
    return equal.study()


def _frames_equal(a, b):
    assert list(a.columns) == list(b.columns) and list(a.index) == list(b.index)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind in "fc" or y.dtype.kind in "fc":
            # the JSON keeps 15+ digits: rounding only
            assert np.allclose(x.astype(float), y.astype(float), rtol=1e-9, equal_nan=True)
        else:
            assert list(x) == list(y)


@pytest.mark.slow
def test_shipped_study_is_re_derived(fresh_study):
    shipped = equal.load_study()
    assert fresh_study.two_stage == shipped.two_stage and fresh_study.rival == shipped.rival
    assert fresh_study.verdict["word"] == shipped.verdict["word"]
    assert fresh_study.verdict["median"] == pytest.approx(shipped.verdict["median"], rel=1e-9)
    for k in equal.Study._FRAMES:
        _frames_equal(getattr(fresh_study, k), getattr(shipped, k))


@pytest.mark.slow
def test_study_round_trips_through_json(fresh_study):
    back = equal.Study.from_json(fresh_study.to_json())
    for k in equal.Study._FRAMES:
        _frames_equal(getattr(back, k), getattr(fresh_study, k))
    assert json.loads(fresh_study.to_json())["verdict"]["word"] in {"pays", "ties", "loses"}


# --------------------------------------------------------------------------- page figures
def test_chattering_markers_stay_visible():
    # issue 31 item 4: the amplitude does not depend on X, so the moves' markers coincide;
    # hollow and of strictly decreasing size, each one shows around the next
    table = pd.DataFrame({"X": [0.5, 1.0, 2.0], "h": [0.05] * 3, "k": [1] * 3,
                          "position amplitude": [1.25e-3] * 3})
    fig = plot_chattering(table)
    marks = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() not in ("None", None, "")]
    assert len(marks) == 3
    sizes = [ln.get_markersize() for ln in marks]
    assert all(a > b for a, b in zip(sizes, sizes[1:], strict=False))
    assert all(ln.get_markerfacecolor() == "none" for ln in marks)
    plt.close(fig)


# --------------------------------------------------------------------------- goals
@pytest.mark.slow
def test_no_candidate_settles_before_the_sampled_bound():
    # eq. (servo-bound) holds for every |u| <= 1 controller and a sampled settling time is
    # a sample instant, so no gap is negative (1e-9: the float rounding of t_s / h)
    # the shipped table of every candidate, and afresh the two that come closest to it
    for over in (equal.load_study().goals_all,
                 equal.goals_overview([equal.SAMPLED, equal.FEEDFORWARD])):
        gaps = over[[c for c in over.columns if c.endswith("gap")]].to_numpy(dtype=float)
        assert np.all(gaps >= -1e-9)


@pytest.mark.slow
def test_sampled_variant_meets_the_goals():
    # issue 31 item 3, the goals themselves: within two samples of the sampled bound at
    # every goal move X >= 0.5 (two samples: the goal's own tolerance), within 1.5 T* and
    # 2 % overshoot at X = 0.1 and 0.2; shipped parameters, noise-free runs at h = 0.05
    g = equal.goals_table(equal.SAMPLED)
    big, small = g[g.index >= 0.5], g[g.index < 0.5]
    assert list(big.index) == [0.5, 1.0, 2.0, 5.0] and list(small.index) == [0.1, 0.2]
    assert np.all(big["gap (samples)"] <= 2 + 1e-9)
    assert np.all(small["t_s/T*"] <= equal.FAIL_RATIO)
    assert np.all(small["overshoot (%)"] <= 100 * equal.OVERSHOOT_MAX)
    assert g["met"].all()


def test_the_pages_equal_terms_tables_print_the_pinned_numbers():
    # issue 29 item 4: the equal-terms tables of book/servo.md as the page formats them
    # (its calls and formats, copied), from the shipped study the page loads; that the
    # shipped study is the one re-derived is test_shipped_study_is_re_derived (slow)
    st = equal.load_study()
    assert_printed(st.params.style, "servo_eq_params")
    clean = ["t_s/T* median", "t_s/T* IQR", "t_s/T* worst", "past 1.5 T*",
             "feasible (tuning)", "constraints held out"]
    assert_printed(st.results[clean].rename(columns={"feasible (tuning)": "feasible as tuned",
                                                     "constraints held out": "holds held out"}
                                            ).style.format(equal.cell), "servo_eq_results")
    noisy = ["noise: median", "noise: IQR", "noise: past 1.5 T*", "activity median",
             "max overshoot (%)"]
    assert_printed(st.results[noisy].style.format(equal.cell), "servo_eq_noise")
    assert_printed(st.pairs.style.format("{:.3f}"), "servo_eq_pairs")
    assert_printed(st.goals.style.format(equal.cell).format_index("{:g}"), "servo_eq_goals")
    assert_printed(st.goals_all.style.format(equal.cell), "servo_eq_goals_all")
    assert_printed(st.range.style.format("{:.3f}"), "servo_eq_range")
    assert_printed(st.load.style.format("{:.3g}"), "servo_eq_load")
    assert_printed(contest.flips_view(st.flips), "servo_eq_flips")
