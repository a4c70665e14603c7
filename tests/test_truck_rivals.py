"""Tests of chapter 2 on equal terms (twostage.truck.rivals) and of the numbers its tables print.

Oracles:
* the task split partitions the 41 x 73 grid (paper Fig. 3's domain), seeded;
* a design's share parked over the parts adds up to its success map (same runs);
* cost: structure 1a computes both stages and the network at every truck-step (3 per
  step), 1b fewer stages plus the network;
* the tuner, started from the hand-picked gains, cannot end worse than them;
* the shipped gains are what the tuner finds (slow), and the page's tables are pinned
  here, outside the book build (issue 29 item 4: a changed constant must fail a test).
"""

import json

import numpy as np
import pytest

import retune
from printed import assert_printed
from twostage import contest as ct
from twostage.truck import analysis, figures, method, rivals, studies
from twostage.truck.model import APPROACH_DISTANCES, DOCK_Y
from twostage.truck.rivals import TruckDesign, TruckTask


def test_parts_partition_the_grid():
    gx, gp, part = rivals.grid_starts()
    assert gx.size == 41 * 73
    sizes = np.bincount(part)
    assert sizes.size == rivals.PARTS and sizes.sum() == gx.size
    assert sizes.max() - sizes.min() <= 1                 # as even as the count allows
    again = rivals.grid_starts.__wrapped__()              # seeded: the same split again
    np.testing.assert_array_equal(again[2], part)


@pytest.mark.parametrize("design, controller", [
    (TruckDesign("rules"), studies.single_stage_controller),
    (TruckDesign("geometric"), method.geometric_controller),
])
def test_parts_add_up_to_the_success_map(design, controller):
    tasks = tuple(TruckTask(DOCK_Y, p) for p in range(rivals.PARTS))
    parks = rivals.evaluate(design, tasks, (0,))["parks"][:, 0]
    sizes = np.bincount(rivals.grid_starts()[2])
    parked = np.round(parks / 100 * sizes).sum()
    m = studies.success_map(controller())
    assert parked == m.success.sum()


def test_cost_counts_the_network():
    task = (TruckTask(30.0, 0),)
    cost = {k: rivals.evaluate(TruckDesign(k), task, (0,))["evaluations per step"][0, 0]
            for k in ("rules", "geometric", "1a", "1b")}
    assert cost["rules"] == cost["geometric"] == 1.0
    assert cost["1a"] == 3.0                      # two stages and the network, every step
    assert 2.0 <= cost["1b"] < 3.0                # at least one stage, plus the network


def test_threshold_is_monotone():
    task = (TruckTask(20.0, 4),)
    shares = [rivals.evaluate(TruckDesign("rules"), task, (0,), threshold=t)["parks"][0, 0]
              for t in (0.2, 0.3, 0.4, 0.5)]
    assert shares == sorted(shares)
    with pytest.raises(ValueError, match="threshold"):
        rivals.problem(threshold=0.0)


def test_premise_is_the_task_range():
    assert APPROACH_DISTANCES == (15.0, 20.0, 25.0, 30.0)
    assert {t.distance for t in rivals.TASKS.all} == set(APPROACH_DISTANCES)
    assert not set(rivals.TASKS.tuning) & set(rivals.TASKS.held_out)


def test_gate_cutoff_is_one_constant():
    c = studies.two_stage_controller()
    assert c.supervisor.cutoff == method.GATE_CUTOFF == 0.01


def test_evaluation_table():
    # the page's 1a / 1b table: exact counts over the map's starts at distance 30. The
    # first-stage count depends on the gate cutoff (issue 29: 1541 at 0.01, 1374 at 0.1).
    gx, gp = studies.success_map(studies.single_stage_controller()).starts()
    ev_a, ev_b = studies.count_evaluations(gx, gp)
    assert ev_a.first == ev_a.second == ev_a.truck_steps
    # every number of the table, exact (integer counts, the same on every machine): the
    # second stage runs wherever the network's gate is open, nearly every truck-step
    assert (ev_b.first, ev_b.second, ev_b.truck_steps) == (1541, 110540, 111450)
    assert ev_b.fraction == ev_a.fraction == 1.0
    # the page's 1a row is derived from the 1b run (analysis._structure_1a): the same as
    # running 1a, count for count
    derived = analysis._structure_1a(ev_b)
    assert (derived.first, derived.second, derived.truck_steps, derived.fraction) == (
        ev_a.first, ev_a.second, ev_a.truck_steps, ev_a.fraction)


def test_shipped_file_is_complete():
    data = json.loads(rivals.TUNED_FILE.read_text())
    assert data[f"base | {rivals.GEOMETRIC}"]["budget"] == rivals.BUDGET
    changed = {k.split(" | ")[0] for k in data} - {"base"}
    assert changed == {"narrower distances", "wider distances", "success threshold 0.3",
                       "success threshold 0.5"}


def test_tuned_gains_beat_the_hand_picked_pair():
    # the tuner starts from (0.5, 6): whatever it returns is at least as good there
    p = rivals.problem()
    tuned = rivals._shipped()["base"][rivals.GEOMETRIC]
    cand = rivals.candidates()[1]
    scores = [p.judge(p.run(cand.make(q), rivals.TASKS.tuning, p.seeds))[0]
              for q in (tuned, cand.default)]
    assert scores[0] <= scores[1]
    law = rivals.tuned_geometric()
    assert (law.k1, law.k2) == (tuned["k1"], tuned["k2"])


# --------------------------------------------------------------------------- the page's numbers

@pytest.fixture(scope="module")
def terms():
    return rivals.equal_terms()


@pytest.mark.slow
def test_verdict(terms):
    out = terms.outcome
    assert out.rival == rivals.GEOMETRIC and out.two_stage == rivals.TWO_1B
    assert out.verdict.index == "parks" and not out.verdict.relative
    assert out.verdict.margin == rivals.MARGIN
    # the tuned law parks from more held-out starts at 15 and 20, as many at 25 and 30
    assert out.verdict.word == "loses"
    assert out.verdict.wins == 0


@pytest.mark.slow
def test_study_and_costs(terms):
    assert isinstance(terms, ct.Study) and terms.paper_rival == rivals.RULES
    c = terms.costs
    assert c[rivals.RULES].evaluations == c[rivals.GEOMETRIC].evaluations == 1.0
    assert c[rivals.TWO_1A].evaluations == 3.0        # both stages and the network
    assert 2.0 <= c[rivals.TWO_1B].evaluations < 3.0
    assert all(x.seconds is None for x in c.values())          # deterministic: no timing
    table = rivals.table(terms).set_index("design")
    assert table.loc[rivals.TWO_1B, "evaluations per step"] == c[rivals.TWO_1B].evaluations


@pytest.mark.slow
def test_by_distance(terms):
    table = rivals.by_distance(terms.outcome)
    assert list(table.columns) == [f"{d:g}" for d in APPROACH_DISTANCES]
    # 1a and 1b steer alike (a gate of 0 adds 0): the same share parked
    np.testing.assert_array_equal(table.loc[rivals.TWO_1A], table.loc[rivals.TWO_1B])
    # at the long end the two-stage design parks from every held-out start
    assert table.loc[rivals.TWO_1B, "30"] == 100.0


@pytest.mark.slow
def test_flips(terms):
    rows = {r.change: r for r in terms.flips.rows}
    # the page says the same two-stage design is judged in every row
    assert {r.verdict.two_stage for r in terms.flips.rows} == {rivals.TWO_1B}
    assert len(rows) == len(rivals.changes())
    # with the hand-picked pair instead of the tuned gains the strongest single stage is the
    # rules alone, and the second stage pays against them: the page's old reading
    assert rows["rival: hand-picked gains"].verdict.rival == rivals.RULES
    assert rows["rival: hand-picked gains"].verdict.word == "pays"
    assert rows["rival: the rules alone"].verdict.word == "pays"
    # at the far dock alone both park from every held-out start
    assert rows["narrower distances"].verdict.word == "ties"
    # on cost it loses: the network and the stages cost more than one law per step. The row
    # is judged in its own unit, evaluations per truck-step, with its own margin (not the
    # share's 1 pp read as one evaluation, which the gain of about -1.007 cleared by 0.007)
    cost = rows["index: evaluations per step"].verdict
    assert cost.word == "loses" and cost.margin == rivals.COST_MARGIN
    # the network alone adds one evaluation per step (structure 1b: at least one stage and
    # the network against one law): the gain is at most -1, clearing the margin by >= 0.9
    assert cost.median <= -1.0


@pytest.mark.slow
def test_retuning_finds_the_shipped_gains():
    # DE with a fixed seed over exact counts is deterministic: the same gains (1e-9 for
    # the json round trip) and the same objective
    r = rivals.tune_geometric()
    shipped = rivals._shipped()["base"][rivals.GEOMETRIC]
    assert r.params == pytest.approx(shipped, rel=1e-9)
    data = json.loads(rivals.TUNED_FILE.read_text())
    assert r.objective == pytest.approx(data[f"base | {rivals.GEOMETRIC}"]["objective"],
                                        abs=1e-9)
    assert isinstance(r, ct.TuneResult)


@pytest.mark.slow
def test_retuning_finds_the_shipped_gains_of_every_change():
    # issue 30: the flips table's changes of tasks or problem re-tune the geometric law;
    # each shipped entry is found again (deterministic DE: 1e-9 for the json round trip)
    data = json.loads(rivals.TUNED_FILE.read_text())
    retuned = [name for name, _, _ in rivals.changes()
               if f"{name} | {rivals.GEOMETRIC}" in data]
    assert len(retuned) == 4
    found = retune.tune_changes("twostage.truck.rivals", retuned)      # two at a time
    assert set(found) == {k for k in data if not k.startswith("base | ")}
    for key, r in found.items():
        assert r.feasible == data[key]["feasible"], key
        assert r.objective == pytest.approx(data[key]["objective"], abs=1e-9), key
        assert r.params == pytest.approx(data[key]["params"], rel=1e-9), key


@pytest.mark.slow
def test_the_pages_tables_print_the_pinned_numbers(terms):
    # issue 29 item 4: every number of the equal-terms, per-distance and flips tables, at
    # the digits the page prints (tests/printed.py), so a changed constant fails here too
    assert_printed(figures.equal_terms_view(rivals.table(terms)), "truck_equal_terms")
    assert_printed(figures.by_distance_view(rivals.by_distance(terms.outcome)),
                   "truck_by_distance")
    assert_printed(figures.flips_view(terms.flips), "truck_flips")
