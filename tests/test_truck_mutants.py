"""Tests of twostage.truck that pin what its functions promise (issue 15, mutation audit).

Each test asserts a documented rule, a derivation or a defining property, never a number
read off today's output.

Reference data
==============

===========================================  =====================================  ==========
property                                     expected                               source
===========================================  =====================================  ==========
features(x, phi)                             (x / 20, (phi - 90) / 180), phi wrapped  docstring
geometric law at x = 20 / x = 0              phi* = 90 -+ 45 = 135 / 45 deg          docstring
  far from phi*                              |theta| = 40 deg                       docstring
first stage, deleted rule ("")               no rule; steers straight (0)           docstring
plant(length)                                needs b > 2 sin 40 deg (arcsin defined)  eq. (1)
  heading change, theta = 30 deg, b = 6      -asin(2 sin 30 / 6) = -9.594 deg       eq. (1)
episode                                      x, phi linear between the two samples  model doc
                                             that straddle the dock line
default step limit                           5 per unit of approach, dock - y0      docstring
pruning                                      a run stops when dock - y > steps left  docstring
success                                      eps_c < 0.4 (strict)                   paper (2)
supervisor                                   MLPClassifier(logistic, lbfgs), class   docstring
                                             1 = success; seed = random_state
===========================================  =====================================  ==========
"""

import math

import casadi
import numpy as np
import pytest

from twostage import truck
from twostage.supervisor import GatedStructure, ParallelStructure
from twostage.truck import method, model


def straight(x, phi):
    return np.zeros_like(x)


def full_lock(x, phi):
    return np.full_like(x, 40.0)


# --- argument checks: each names the argument and the rule (house style) ----------------------

@pytest.mark.parametrize(("call", "error", "match"), [
    (lambda: model.plant(length=-1.0), ValueError, "^length must be positive"),
    (lambda: model.plant(length=2.0 * math.sin(model.THETA_MAX * (math.pi / 180.0))),
     ValueError, "^length must exceed 2 sin"),              # b = 2 sin 40 exactly: refused
    (lambda: truck.simulate(straight, 5.0, 90.0, y0="0"), TypeError, "^y0 must be a real"),
    (lambda: truck.simulate(straight, 5.0, 90.0, dock="30"), TypeError, "^dock must be a real"),
    (lambda: truck.simulate(straight, [1.0, 21.0], 90.0), ValueError,
     r"^x0 must lie in the domain \[0, 20\], got \S*21\.0\)? at index 1 "),
    (lambda: truck.simulate(straight, 1.0, [0.0, 280.0]), ValueError,
     r"^phi0 must lie in the domain \[-90, 270\] deg, got \S*280\.0\)? at index 1 "),
    (lambda: truck.wang_mendel_controller([1.0, 25.0], [0.0, 0.0], [0.0, 0.0]), ValueError,
     r"^x must lie in \[0, 20\], got \S*25\.0\)? at index 1$"),
    (lambda: truck.wang_mendel_controller([1.0], [0.0], [0.0], default="a"), TypeError,
     "^default must be a real number"),
    (lambda: truck.geometric_controller(k2=0.0), ValueError, "^k2 must be positive"),
    (lambda: method.two_stage(straight, straight, None, structure="2"), ValueError,
     "^structure must be one of"),
])
def test_bad_argument_is_named(call, error, match):
    with pytest.raises(error, match=match):
        call()


# --- model --------------------------------------------------------------------------------

@pytest.mark.parametrize("length", [1.5, 3.0, 6.0])
def test_plant_length_is_used(length):
    # any b > 2 sin 40 deg = 1.2856 is allowed; eq. (1): phi' = phi - asin(2 sin theta / b)
    p = model.plant(length=length)
    nxt = p.step(np.array([[10.0, 0.0, 90.0]]), np.array([[30.0]]))
    assert nxt[0, 2] == pytest.approx(90.0 - math.degrees(math.asin(1.0 / length)), rel=1e-12)


def test_plant_step_traces_with_casadi():
    # DiscretePlant: a step written as step(x, u, ops=...) can be traced by CasADi
    p = model.plant(length=6.0)
    x, u = casadi.SX.sym("x", 3), casadi.SX.sym("u", 1)
    f = casadi.Function("f", [x, u], [p.casadi_step(x, u)])
    got = np.asarray(f([3.0, 2.0, 60.0], [25.0])).ravel()
    want = model.step(np.array([3.0, 2.0, 60.0]), np.array([25.0]), length=6.0)
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_plant_output_of_one_state():
    # output (x, phi wrapped into [-90, 270), y) for one state, shape (3,)
    np.testing.assert_array_equal(model.plant().output(np.array([3.0, 2.0, 450.0])),
                                  [3.0, 90.0, 2.0])


def test_parking_error_of_scalars_is_a_float():
    assert type(model.parking_error(10.0, 90.0)) is float   # "ndarray (or float for scalars)"


def test_success_threshold_is_strict():
    # paper, below eq. (2): a success is eps_c < 0.4. Straight runs at headings just off
    # 90 deg end near x = 10 + tan 0.4; among 6300 of them some end with eps_c == 0.4
    # exactly (in floating point), and those are failures
    xs, ps = [], []
    for dphi in np.linspace(1e-4, 1e-3, 300):
        phi = 90.0 + dphi
        x = 10.0 + math.tan(0.4) - 30.0 / math.tan(math.radians(phi)) - 0.0267 * dphi
        xs.append(x + np.arange(-10, 11) * np.spacing(x))
        ps.append(np.full(21, phi))
    run = truck.simulate(straight, np.concatenate(xs), np.concatenate(ps))
    at = run.error == 0.4
    assert at.any() and not run.success[at].any()
    np.testing.assert_array_equal(run.success, run.error < 0.4)


def test_episode_interpolates_between_the_straddling_samples():
    run = truck.simulate(truck.geometric_controller(), [4.0, 12.0], [100.0, 60.0])
    assert run.docked.all()
    for i in range(2):
        k = run.steps[i]
        # model docs: x and phi on y = dock, linear between the samples k - 1 and k
        s = (run.dock - run.y[i, k - 1]) / (run.y[i, k] - run.y[i, k - 1])
        assert 0.0 < s <= 1.0
        assert run.x_final[i] == pytest.approx(run.x[i, k - 1] + s * (run.x[i, k]
                                                                     - run.x[i, k - 1]))
        phi = run.phi[i, k - 1] + s * (run.phi[i, k] - run.phi[i, k - 1])
        assert run.phi_final[i] == pytest.approx(model.wrap_heading(phi))
    np.testing.assert_array_equal(run.x0, [4.0, 12.0])
    np.testing.assert_array_equal(run.phi0, [100.0, 60.0])
    assert run.dock == model.DOCK_Y


def test_exact_step_budget_docks():
    # 30 steps straight to the dock and a limit of 30: the run must dock at the last step
    # (pruning stops a run only when dock - y > the steps left)
    run = truck.simulate(straight, 10.0, 90.0, max_steps=30)
    assert run.docked[0] and run.steps[0] == 30 and run.success[0]


def test_runs_out_of_reach_at_the_start():
    # dock - y0 = 30 > 5 steps: every run is out of reach at k = 0, fails with eps = pi/2
    run = truck.simulate(straight, [5.0, 10.0], [90.0, 90.0], max_steps=5)
    assert not run.docked.any() and np.all(run.steps == 5)
    np.testing.assert_array_equal(run.error, math.pi / 2)
    assert np.all(np.isnan(run.x_final))


def test_default_step_limit_follows_the_approach_distance():
    # docstring: 5 steps per unit of approach distance dock - y0
    run = truck.simulate(full_lock, 10.0, 0.0, y0=10.0, prune=False)
    assert not run.docked[0] and run.steps[0] == 5 * 20


def test_default_prunes_at_the_first_sample_out_of_reach():
    full = truck.simulate(full_lock, 10.0, 0.0, max_steps=60, prune=False)
    pruned = truck.simulate(full_lock, 10.0, 0.0, max_steps=60)       # prune=True default
    # the first sample k with dock - y_k > max_steps - k ends the pruned trajectory
    k = np.arange(full.y.shape[1])
    first = int(np.flatnonzero(model.DOCK_Y - full.y[0] > 60 - k)[0])
    assert pruned.x.shape[1] == first + 1
    np.testing.assert_array_equal(pruned.y[0], full.y[0, :first + 1])
    assert pruned.steps[0] == full.steps[0] == 60


def test_recorded_steering_is_the_applied_one():
    # theta: "applied steering angle", |theta| <= 40 deg
    run = truck.simulate(lambda x, phi: np.full_like(x, 90.0), 10.0, 90.0, max_steps=20,
                         prune=False)
    np.testing.assert_array_equal(run.theta[0], 40.0)


class _Counting:
    def __init__(self):
        self.resets, self.calls = 0, 0

    def reset(self):
        self.resets += 1

    def __call__(self, x, phi):
        self.calls += x.size
        return np.zeros_like(x)


def test_controller_is_reset_and_sees_only_trucks_on_their_way():
    c = _Counting()
    run = truck.simulate(c, [10.0, 5.0], [90.0, 60.0])
    assert c.resets == 1                                     # "Optional reset() is called first"
    # called once per step with the trucks below the dock line: sum of the steps taken
    # (the 90-deg truck reaches y = 30 exactly at its 30th step)
    assert run.y[0, 30] == 30.0
    assert c.calls == run.steps.sum()


# --- method -------------------------------------------------------------------------------

def test_features_definition():
    F = method.features([0.0, 20.0, 10.0], [90.0, 0.0, 450.0])
    np.testing.assert_allclose(F, [[0.0, 0.0], [1.0, -0.5], [0.5, 0.0]], atol=1e-15)


def test_geometric_law_saturations():
    g = truck.geometric_controller(k1=0.5, k2=6.0)
    # x = 20: k2 (10 - x) = -60 -> clipped to -45, phi* = 135; x = 0: phi* = 45
    assert g(20.0, 135.0) == 0.0 and g(0.0, 45.0) == 0.0
    assert g(10.0, -90.0) == -40.0 and g(10.0, 260.0) == 40.0      # theta clipped to +-40
    assert truck.geometric_controller(k2=3.0).k2 == 3.0


def test_first_stage_deleted_and_missing_rules():
    rules = dict(method.FIRST_STAGE_RULES)
    rules["CE"] = ""                                         # "" deletes a rule
    del rules["B3"]                                          # a missing label: no rule either
    c = method.first_stage(rules)
    assert c.rule_table.loc["CE"].iloc[0] == "" and c.rule_table.loc["B3"].iloc[0] == ""
    assert c.rule_table.loc["B2"].iloc[0] == "B3"
    # at phi = 90 only CE fires (S1 ends and B1 starts at 90): no rule, steer straight
    assert float(c(5.0, 90.0)) == 0.0
    assert method.first_stage().name == "first stage"
    assert method.first_stage(name="fs").name == "fs"


def test_controller_names():
    c = truck.wang_mendel_controller([10.0], [90.0], [0.0])
    assert c.name == "Wang–Mendel"
    assert truck.wang_mendel_controller([10.0], [90.0], [0.0], name="WM").name == "WM"
    assert c.with_rule(("CE", "CE"), "B1").name == "Wang–Mendel"


def _map(m=150, seed=0):
    rng = np.random.default_rng(seed)
    x, phi = rng.uniform(0.0, 20.0, m), rng.uniform(-90.0, 270.0, m)
    return x, phi, np.abs(phi - 90.0) < 60.0                  # a separable success map


def test_train_supervisor_fits_the_documented_network():
    x, phi, s = _map()
    net = method.train_supervisor(x, phi, s)
    p = net.get_params()
    # docstring: MLPClassifier(activation="logistic"), L-BFGS, defaults of the signature
    assert (p["hidden_layer_sizes"], p["activation"], p["solver"]) == ((20, 20), "logistic",
                                                                       "lbfgs")
    assert (p["alpha"], p["max_iter"], p["random_state"]) == (1e-4, 3000, 0)
    # class 1 = "the second stage succeeds", fitted on features(x, phi)
    prob = net.predict_proba(method.features(x, phi))[:, 1]
    assert np.mean((prob > 0.5) == s) > 0.95
    # deterministic, and seed is random_state
    again = method.train_supervisor(x, phi, s)
    np.testing.assert_array_equal(again.predict_proba(method.features(x, phi))[:, 1], prob)
    other = method.train_supervisor(x, phi, s, hidden=(5,), seed=3, alpha=1e-2, max_iter=40)
    q = other.get_params()
    assert (q["hidden_layer_sizes"], q["random_state"], q["alpha"], q["max_iter"]) == \
        ((5,), 3, 1e-2, 40)


def test_train_supervisor_iteration_cap_is_silent():
    # "an iteration cap is fine here": a capped fit raises no ConvergenceWarning (pytest
    # turns warnings into errors)
    x, phi, s = _map()
    net = method.train_supervisor(x, phi, s, max_iter=2)
    assert net.n_iter_ <= 2


def test_two_stage_structures_and_cutoff():
    x, phi, s = _map(60)
    net = method.train_supervisor(x, phi, s, hidden=(4,), max_iter=50)
    default = method.two_stage(straight, full_lock, net)
    assert isinstance(default, GatedStructure)               # default structure "1b"
    assert default.supervisor.cutoff == 0.01                  # default cutoff
    parallel = method.two_stage(straight, full_lock, net, structure="1a", cutoff=0.2)
    assert isinstance(parallel, ParallelStructure) and parallel.supervisor.cutoff == 0.2
