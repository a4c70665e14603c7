"""Tests of the chapter-1 worked example (twostage.robot): the paper's robot that
is first brought onto the route, then follows it (Leszczyński and Pułaczewski,
introduction). Properties, not hard-coded trajectories:
* the route follower alone fails from far away (it circles), the two-stage
  controller reaches the goal on the route;
* 1a and 1b give the same trajectory (stateless stages), 1b with fewer evaluations;
* 1b's count equals the samples where each gate is non-zero.
"""


import pathlib

import numpy as np
import pytest

from literals import literal_defaults
from twostage import robot
from twostage.robot import (
    ContaminationField,
    RobotParameters,
    make_supervisor,
    route_distance,
    run_robot,
)
from twostage.widgets import multistage as multistage_widget
from twostage.widgets.multistage import BlendingExercise

FAR = (4.0, 16.0, 0.0)


@pytest.fixture(scope="module")
def runs():
    return {key: run_robot(*key, start=FAR) for key in
            [("1a", "fuzzy"), ("1b", "fuzzy"), ("1b", "crisp"), ("1b", "sigmoid"),
             ("1b", "sigmoid-cutoff"), ("follow", "fuzzy"), ("approach", "fuzzy")]}


@pytest.mark.slow
def test_follower_alone_fails_far_from_the_route(runs):
    r = runs[("follow", "fuzzy")]
    assert not r.reached
    assert np.min(np.abs(r.loop.y[1])) > 2.0      # it never even gets near the route


@pytest.mark.parametrize("key", [("1b", "fuzzy"), ("1b", "crisp"), ("1b", "sigmoid"),
                                 ("approach", "fuzzy")])
def test_two_stage_and_approach_reach_the_goal(runs, key):
    assert runs[key].reached


def test_1a_and_1b_same_path_fewer_evaluations(runs):
    a, b = runs[("1a", "fuzzy")], runs[("1b", "fuzzy")]
    np.testing.assert_allclose(a.loop.y, b.loop.y, atol=1e-12)
    n = a.loop.t.size
    np.testing.assert_array_equal(a.evaluations, [n, n])
    np.testing.assert_array_equal(b.evaluations, np.count_nonzero(b.weights > 0, axis=1))
    assert b.evaluations.sum() < 0.6 * a.evaluations.sum()


def test_crisp_1b_evaluates_exactly_one_controller_per_sample(runs):
    r = runs[("1b", "crisp")]
    assert r.evaluations.sum() == r.loop.t.size


def test_sigmoid_needs_a_cutoff_to_save_work(runs):
    n = runs[("1b", "sigmoid")].loop.t.size
    np.testing.assert_array_equal(runs[("1b", "sigmoid")].evaluations, [n, n])
    assert runs[("1b", "sigmoid-cutoff")].evaluations.sum() < 1.1 * n


def test_supervisor_weights_by_distance():
    sup = make_supervisor("fuzzy", near=2.0, far=6.0)
    assert sup(0.0, (0, 1.0, 0)).tolist() == [0.0, 1.0]
    assert sup(0.0, (0, 4.0, 0)).tolist() == pytest.approx([0.5, 0.5])
    assert sup(0.0, (0, -9.0, 0)).tolist() == [1.0, 0.0]
    assert route_distance(0.0, (3.0, -2.5, 1.0)) == 2.5


def test_field_is_positive_and_peaks_at_centres():
    f = ContaminationField()
    q = f.centers[2]
    assert f(q[0], q[1]) >= f.amplitudes[2]
    assert np.all(f(np.linspace(0, 40, 9), np.zeros(9)) > 0)


def test_bad_arguments():
    with pytest.raises(ValueError, match="controller must be one of"):
        run_robot("1c")
    with pytest.raises(ValueError, match="kind must be one of"):
        make_supervisor("neural")
    with pytest.raises(ValueError, match="near must be less than far"):
        make_supervisor("fuzzy", near=5, far=3)
    with pytest.raises(ValueError, match="start must have 3 elements"):
        run_robot("1b", start=(0, 1))
    with pytest.raises(ValueError, match="speed must be positive"):
        RobotParameters(speed=0)


@pytest.mark.slow
def test_evaluations_are_counted_to_the_goal():
    # Issue 14: the comparison counts the work of the task (to the arrival), not of 80 s.
    b = robot.run_robot("1b", "fuzzy")
    a = robot.run_robot("1a", "fuzzy")
    k_end = int(np.nonzero(b.loop.y[0] >= robot.RobotParameters().goal)[0][0])
    np.testing.assert_array_equal(a.evaluations_to_goal, [k_end + 1, k_end + 1])
    np.testing.assert_array_equal(b.evaluations_to_goal,
                                  np.count_nonzero(b.weights[:, :k_end + 1] > 0, axis=1))
    table = robot.compare_structures(kinds=("fuzzy",))
    assert table["total"].tolist() == [2 * (k_end + 1), int(b.evaluations_to_goal.sum())]
    # issue 25: one basis everywhere; K is the samples up to and including the arrival
    assert a.samples_to_goal == b.samples_to_goal == k_end + 1
    never = robot.run_robot("follow", t_final=5.0)                 # circles: never arrives
    assert never.samples_to_goal == never.loop.t.size


@pytest.mark.slow
def test_explorer_and_widget_count_to_the_goal():
    # issue 25: the explorer frame and the widget use the basis of Sec. 1.5 (eq. W = N K)
    run = robot.run_robot("1b", "fuzzy")
    fig = robot.blending_zone_figure(6.0)
    title = fig.axes[1].get_title()          # paths, gates (the colour bar comes last)
    assert f"total {run.evaluations_to_goal.sum()} " in title
    assert f"(1a: {2 * run.samples_to_goal})" in title
    w = BlendingExercise()
    assert f"total {run.evaluations_to_goal.sum()} over {run.samples_to_goal} samples" \
        in w.summary.value


@pytest.mark.slow
def test_time_structures_reports_a_ratio():
    t = robot.time_structures("crisp", repeat=1)
    assert t["ratio"] == pytest.approx(t["1b"] / t["1a"]) and t["t_final"] == 43.0
    with pytest.raises(ValueError, match="repeat"):
        robot.time_structures(repeat=0)


@pytest.mark.slow
def test_the_papers_argument_shortest_path_is_faster_but_dirtier():
    # Issue 14 / paper Sec. 1: the classic single controller takes the shortest path and
    # ignores the route; the two-stage one pays with a longer run. Measured on this page's
    # start: direct 39.5 s, exposure 17.3; two-stage 43.0 s, 8.92 (factor ~2 in exposure).
    direct, two = robot.run_robot("direct"), robot.run_robot("1b", "fuzzy")
    assert direct.reached and two.reached
    assert direct.arrival_time < two.arrival_time - 2.0
    assert direct.exposure > 1.5 * two.exposure


@pytest.mark.slow
def test_follower_region_batch_equals_single_runs():
    region = robot.follower_region(np.array([2.0, 12.0, 16.0]), np.array([0.0, 2.0]))
    for i, py in enumerate(region.offsets):
        for j, psi in enumerate(region.headings):
            run = robot.run_robot("follow", start=(0.0, py, psi), t_final=60.0)
            end = run.loop.y[:, -1]
            single = abs(end[1]) < 0.5 and abs((end[2] + np.pi) % (2 * np.pi) - np.pi) < 0.2
            assert region.works[i, j] == single
    assert region.works[0].all() and not region.works[2].any()


@pytest.mark.slow
def test_follower_region_edge_is_10_5_m():
    # full default grid (0 ... 16 m, 24 headings): every heading works up to 10.5 m; the
    # page chooses far = 6 m inside it. Exact: a deterministic simulation on a grid.
    assert robot.follower_region().reliable_offset == 10.5


def test_new_controllers_validate():
    with pytest.raises(ValueError, match="gain must be positive"):
        robot.DirectController(gain=0.0)
    with pytest.raises(ValueError, match="tolerance must be positive"):
        robot.follower_region(tolerance=0.0)
    follower = robot.RouteFollower()
    batch = follower(None, np.array([[0.0, 1.0, 0.0], [0.0, -30.0, 0.0]]))
    assert batch.shape == (2,) and batch[0] == follower(None, (0.0, 1.0, 0.0))
    assert batch[1] == robot.RobotParameters().max_turn_rate


#: The chapter's set-up constants and the argument names that carry them (issue 29 item 4:
#: a constant the chapter's numbers depend on is defined once, never retyped in a signature)
SETUP_ARGUMENTS = {"near", "far", "start", "x0", "t_final"}


def test_set_up_constants_are_defined_once():
    # the blending zone [NEAR, FAR], the chapter's START and its horizon T_FINAL are module
    # constants; every signature, dataclass field and widget default names them, so a
    # change of one constant moves every number of the chapter together
    folder = pathlib.Path(robot.__file__).parent
    files = sorted(folder.glob("*.py")) + [pathlib.Path(multistage_widget.__file__)]
    bad = [f"{f.name}:{line}: {name}" for f in files
           for line, name in literal_defaults(f, SETUP_ARGUMENTS)]
    assert not bad, "literal set-up defaults: " + ", ".join(bad)
    assert (robot.NEAR, robot.FAR, robot.START, robot.T_FINAL) == (2.0, 6.0, (4.0, 16.0, 0.0),
                                                                   80.0)
    # the default supervisor's zone is [NEAR, FAR]: only the follower at NEAR, only the
    # approach controller at FAR (the ramps' ends are exact)
    sup = make_supervisor()
    assert sup(0.0, (0, robot.NEAR, 0)).tolist() == [0.0, 1.0]
    assert sup(0.0, (0, robot.FAR, 0)).tolist() == [1.0, 0.0]


# --------------------------------------------------------------------------- fast paths
# The chapter's loops take faster paths than the general code (speed, issue of CI time);
# the defining property of each is that it gives the general code's floats to the bit.


def test_unicycle_step_is_the_simulators_rk4_to_the_bit():
    p = RobotParameters()
    general = robot.robot_plant(p).stepper(p.dt)          # simulate._rk4 on (3,) arrays
    fast = robot.unicycle_step(p)
    rng = np.random.default_rng(0)
    for x, u in zip(rng.uniform(-50, 50, (300, 3)), rng.uniform(-0.5, 0.5, 300), strict=True):
        # exact equality: the same IEEE operations in the same order (no tolerance)
        assert fast(*x.tolist(), float(u)) == tuple(general(x, np.array([u])).tolist())


@pytest.mark.parametrize("plumes", [1, 4, 7, 9])
def test_field_on_a_grid_is_the_field_to_the_bit(plumes):
    rng = np.random.default_rng(plumes)
    f = ContaminationField(centers=rng.uniform(-20, 30, (plumes, 2)),
                           amplitudes=rng.uniform(0.1, 2, plumes),
                           spreads=rng.uniform(1, 5, plumes))
    px, py = rng.uniform(-10, 50, (60, 40)), rng.uniform(-20, 20, (1, 40))
    # 9 plumes: numpy's pairwise sum, on_grid falls back to the field itself; exact either way
    assert np.array_equal(f.on_grid(px, py), f(px, py))
    assert np.array_equal(f.on_grid(3.0, py), f(3.0, py))


def _entry_point_by_definition(a, px, py):
    # the planner as first written: every candidate leg, np.outer and np.trapezoid
    xe = np.minimum(px + np.linspace(2.0, a.horizon, a.candidates), a.params.goal)
    lx = px + np.outer(xe - px, a._s)
    ly = py * (1.0 - a._s)[None, :]
    length = np.hypot(xe - px, py)
    exposure = np.trapezoid(a.field(lx, ly), a._s, axis=1) * length
    cost = length + a.params.goal - xe + a.exposure_weight * exposure
    return float(xe[int(np.argmin(cost))])


@pytest.mark.parametrize("horizon", [30.0, 1.5])     # 1.5 m: offsets decrease, no skipping
def test_planner_entry_point_is_its_definition(horizon):
    a = robot.ApproachController(ContaminationField(), RobotParameters(), horizon=horizon)
    rng = np.random.default_rng(1)
    for px, py in zip(rng.uniform(-5, 45, 40), rng.uniform(-20, 20, 40), strict=True):
        # exact: the skipped legs past the first clipped one repeat it (argmin's first)
        assert a.entry_point(px, py) == _entry_point_by_definition(a, px, py)


def test_follower_on_a_tuple_is_the_array_path():
    f = robot.RouteFollower(RobotParameters())
    rng = np.random.default_rng(2)
    for y in rng.uniform(-20, 20, (200, 3)):
        assert f(0.0, tuple(y.tolist())) == f(0.0, y)            # exact: same operations
