"""The comparison protocol (twostage.contest) on toy problems with known answers.

Each toy is built so that the right answer is known in closed form: the tuner must find
the optimum of a problem built to have it (with an active constraint, an integer and a
log-scale parameter), the verdict rule must give the word its definition gives (strict
comparisons with the margin, no other allowance), and a comparison built to flip under a
change of task range must flip.
"""

import json
import math

import numpy as np
import pytest

from twostage import contest as ct
from twostage.contest._scores import _quantile

# --------------------------------------------------------------------------- toys


def quadratic(controller, tasks, seeds):
    """cost = (a - 3)^2 + (b - 1)^2 + task, 'a' as a second index (for a constraint)."""
    a, b = controller
    cost = np.array([[(a - 3) ** 2 + (b - 1) ** 2 + t for _ in seeds] for t in tasks])
    return {"cost": cost, "a": np.full((len(tasks), len(seeds)), a)}


QUAD = ct.Problem("quadratic", quadratic,
                  indices=(ct.Index("cost"), ct.Index("a")),
                  constraints=(ct.Constraint("a", upper=2.0),),
                  objective=ct.Objective("cost", aggregate="mean"))
AB = ct.Space([ct.Parameter("a", -5.0, 5.0), ct.Parameter("b", -5.0, 5.0)])


def ab_candidate(name="ab", family=ct.SINGLE, **kw):
    return ct.Candidate(name, family, AB, build=lambda p: (p["a"], p["b"]), **kw)


def tracking(controller, tasks, seeds):
    """A design of 'reach' r has error |task - r| per task; noise adds seed/100."""
    err = np.array([[abs(t - controller) + s / 100.0 for s in seeds] for t in tasks])
    return {"error": err}


TRACK = ct.Problem("tracking", tracking, indices=(ct.Index("error"),),
                   objective=ct.Objective("error", aggregate="median"))


def fixed(name, family, reach):
    return ct.Candidate(name, family, ct.Space([]), build=lambda p, r=reach: r)


# --------------------------------------------------------------------------- spaces


def test_parameter_scales_round_trip():
    lin = ct.Parameter("x", -1.0, 3.0)
    log = ct.Parameter("k", 0.01, 100.0, scale="log")
    integer = ct.Parameter("n", 1, 20, integer=True)
    assert lin.from_unit(0.5) == 1.0
    assert log.from_unit(0.5) == pytest.approx(1.0, rel=1e-12)   # geometric middle
    assert integer.from_unit(0.49) == 10 and isinstance(integer.from_unit(0.49), int)
    for u in (0.0, 0.3, 1.0):
        assert log.to_unit(log.from_unit(u)) == pytest.approx(u, abs=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    ({"name": "x", "low": 2.0, "high": 1.0}, "low must be < high"),
    ({"name": "x", "low": 0.0, "high": 1.0, "scale": "log"}, "log scale needs low > 0"),
    ({"name": "x", "low": 0.0, "high": 1.0, "scale": "cubic"}, "scale must be one of"),
    ({"name": "x", "low": 1.0, "high": 9.0, "scale": "log", "integer": True}, "linear scale"),
])
def test_parameter_rejects_bad_bounds(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ct.Parameter(**kwargs)


def test_space_rejects_duplicate_names_and_non_parameters():
    with pytest.raises(ValueError, match="unique"):
        ct.Space([ct.Parameter("a", 0, 1), ct.Parameter("a", 0, 2)])
    with pytest.raises(TypeError, match="Parameter objects"):
        ct.Space([("a", 0, 1)])


def test_candidate_checks_family_and_default():
    with pytest.raises(ValueError, match="family must be one of"):
        ct.Candidate("x", "three stage", ct.Space([]), build=lambda p: 0)
    with pytest.raises(ValueError, match="not in its space"):
        ct.Candidate("x", ct.SINGLE, AB, build=lambda p: 0, default={"c": 1})
    with pytest.raises(ValueError, match="no value for parameters"):
        ab_candidate(default={"a": 1.0}).make()


def test_taskset_needs_both_halves():
    with pytest.raises(ValueError, match="held_out"):
        ct.TaskSet("t", tuning=(1,), held_out=())
    ts = ct.TaskSet("t", tuning=[1, 2], held_out=[3])
    assert ts.all == (1, 2, 3) and ts.with_(held_out=(4,)).held_out == (4,)


def test_problem_checks_evaluate_output():
    bad_shape = ct.Problem("p", lambda c, t, s: {"e": np.zeros(3)}, indices=(ct.Index("e"),))
    with pytest.raises(ValueError, match=r"shape \(n_tasks, n_seeds\) = \(2, 1\)"):
        bad_shape.run(None, (1, 2), (0,))
    missing = ct.Problem("p", lambda c, t, s: {}, indices=(ct.Index("e"),))
    with pytest.raises(ValueError, match="returned no 'e'"):
        missing.run(None, (1,), (0,))
    with pytest.raises(ValueError, match="not one of the problem's indices"):
        ct.Problem("p", quadratic, indices=(ct.Index("cost"),),
                   constraints=(ct.Constraint("overshoot", upper=1),))


# --------------------------------------------------------------------------- tuner


def test_tuner_finds_constrained_optimum():
    # min (a-3)^2 + (b-1)^2 s.t. a <= 2: the constraint is active, optimum (2, 1), cost 1 + mean
    # task. Tolerance 0.05: DE with 600 evaluations in 2-D converges to ~1e-3 on a quadratic;
    # 0.05 leaves room for the budget while a tuner ignoring the constraint lands at a = 3.
    res = ct.tune(ab_candidate(), QUAD, (0.0, 1.0), budget=600, seed=3)
    assert res.feasible and res.violation == 0
    assert res.params["a"] == pytest.approx(2.0, abs=0.05)
    assert res.params["b"] == pytest.approx(1.0, abs=0.05)
    assert res.objective == pytest.approx(1.5, abs=0.01)
    assert res.n_evaluations <= 600 and len(res.history) == res.n_evaluations


def test_tuner_ranks_every_feasible_point_before_infeasible_ones():
    res = ct.tune(ab_candidate(), QUAD, (0.0,), budget=200, seed=0)
    better_but_infeasible = [t for t in res.history
                             if t.violation > 0 and t.objective < res.objective]
    assert better_but_infeasible, "the toy must offer a tempting infeasible point"
    assert res.feasible


def test_tuner_is_deterministic_for_a_seed():
    a = ct.tune(ab_candidate(), QUAD, (0.0,), budget=150, seed=7)
    b = ct.tune(ab_candidate(), QUAD, (0.0,), budget=150, seed=7)
    assert a.params == b.params and a.n_evaluations == b.n_evaluations


def test_tuner_integer_and_log_parameters():
    space = ct.Space([ct.Parameter("n", 1, 30, integer=True),
                      ct.Parameter("k", 1e-3, 1e3, scale="log")])
    cand = ct.Candidate("nk", ct.SINGLE, space, build=lambda p: (p["n"], p["k"]))
    prob = ct.Problem("nk", lambda c, t, s: {
        "cost": np.full((len(t), len(s)), abs(c[0] - 7) + abs(math.log10(c[1]) - 1.0))},
        indices=(ct.Index("cost"),))
    res = ct.tune(cand, prob, (0,), budget=400, seed=1)
    assert res.params["n"] == 7                              # an integer: exact
    # integers come from rounding in Parameter.from_unit (the tuner passes integrality=None):
    # every point the builder saw holds a whole number
    assert all(isinstance(t.params["n"], int) for t in res.history)
    assert res.params["k"] == pytest.approx(10.0, rel=0.05)  # log10 k = 1 within 0.02 decades
    # the memo: no integer-and-k point is evaluated twice
    keys = [(t.params["n"], round(t.params["k"], 12)) for t in res.history]
    assert len(keys) == len(set(keys))


def test_tuner_maximises_a_higher_is_better_index():
    prob = ct.Problem("hi", lambda c, t, s: {"rate": np.full((len(t), len(s)), -(c - 0.3) ** 2)},
                      indices=(ct.Index("rate", better="higher"),))
    cand = ct.Candidate("r", ct.SINGLE, ct.Space([ct.Parameter("r", 0.0, 1.0)]),
                        build=lambda p: p["r"])
    res = ct.tune(cand, prob, (0,), budget=200, seed=0)
    assert res.params["r"] == pytest.approx(0.3, abs=0.02)   # the maximum, not the minimum at 1
    assert res.objective == pytest.approx(0.0, abs=1e-3)


def test_fixed_design_is_evaluated_once():
    res = ct.tune(fixed("f", ct.SINGLE, 2.0), TRACK, (1.0, 4.0), budget=50)
    assert res.n_evaluations == 1 and res.params == {}
    assert res.objective == pytest.approx(1.5)               # median of |1-2|, |4-2|


def test_tuner_errors():
    with pytest.raises(ValueError, match="at least 5 evaluations per parameter"):
        ct.tune(ab_candidate(), QUAD, (0,), budget=9)
    nan = ct.Problem("nan", lambda c, t, s: {"e": np.full((len(t), len(s)), np.nan)},
                     indices=(ct.Index("e"),), objective=ct.Objective("e", aggregate="mean"))
    with pytest.raises(RuntimeError, match="no evaluation .* gave a finite objective"):
        ct.tune(fixed("f", ct.SINGLE, 0.0), nan, (0,))
    with pytest.raises(TypeError, match="candidate must be a Candidate"):
        ct.tune("ab", QUAD, (0,))


# --------------------------------------------------------------------------- summaries


def test_summary_statistics_and_failures():
    idx = ct.Index("settling", unit="T*", failure=lambda x: x > 1.5)
    s = ct.summarize([1.0, 1.2, 1.4, 2.0, np.inf], idx)
    # the failed run (inf) ranks worst: it stays in the distribution instead of being dropped
    assert s.median == 1.4 and s.q25 == pytest.approx(1.2) and s.q75 == 2.0
    assert s.worst == np.inf and s.best == 1.0
    assert s.failures == 2 and s.n == 5                      # 2.0 > 1.5 and the inf
    assert s.mean == pytest.approx(1.4) and s.iqr == pytest.approx(0.8)   # mean of the finite
    hi = ct.summarize([0.2, 0.9], ct.Index("success", better="higher"))
    assert hi.worst == 0.2 and hi.best == 0.9


@pytest.mark.parametrize("seed", range(5))
def test_quantile_matches_numpy_on_finite_values(seed):
    x = np.random.default_rng(seed).normal(size=7 + seed)
    for q in (0.25, 0.5, 0.75):
        assert _quantile(x, q) == pytest.approx(np.percentile(x, 100 * q), abs=1e-12)


# --------------------------------------------------------------------------- verdict


def scores(name, values, family=ct.TWO, index=None):
    values = np.asarray(values, dtype=float).reshape(-1, 1)
    return ct.Scores(name, family, {}, tuple(range(values.shape[0])), (0,), {"e": values},
                     (index or ct.Index("e"),))


@pytest.mark.parametrize("two, rival, margin, word", [
    ([1.0, 1.0, 1.0], [2.0, 2.0, 2.0], 0.5, "pays"),     # gain 1 > 0.5
    ([2.0, 2.0, 2.0], [1.0, 1.0, 1.0], 0.5, "loses"),    # gain -1 < -0.5
    ([1.0, 1.0, 1.0], [1.2, 1.2, 1.2], 0.5, "ties"),
    ([1.0, 1.0, 1.0], [1.5, 1.5, 1.5], 0.5, "ties"),     # gain == margin: strict, no allowance
    ([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], 0.0, "ties"),     # zero margin, zero gain
    ([1.0, 1.0, 5.0], [2.0, 2.0, 0.0], 0.5, "pays"),     # median, not mean (mean gain -1)
])
def test_verdict_rule(two, rival, margin, word):
    v = ct.verdict(scores("two", two), scores("rival", rival, ct.SINGLE), "e", margin=margin)
    assert v.word == word


def test_verdict_relative_and_counts():
    v = ct.verdict(scores("two", [0.9, 0.9, 1.1]), scores("r", [1.0, 1.0, 1.0], ct.SINGLE), "e",
                   margin=0.05, relative=True)
    assert v.median == pytest.approx(0.1) and v.word == "pays"
    assert (v.wins, v.losses, v.n) == (2, 1, 3)
    assert v.worst == pytest.approx(-0.1)


def test_verdict_failed_runs_count_against_who_failed():
    v = ct.verdict(scores("two", [np.inf, np.inf, 1.0]), scores("r", [1.0, 1.0, 1.0], ct.SINGLE),
                   "e", margin=0.0)
    assert v.word == "loses" and v.worst == -np.inf


def test_verdict_needs_the_same_tasks():
    a = scores("two", [1.0, 2.0])
    b = scores("r", [1.0, 2.0, 3.0], ct.SINGLE)
    with pytest.raises(ValueError, match="same tasks and seeds"):
        ct.verdict(a, b, "e", margin=0.1)
    with pytest.raises(ValueError, match="margin must be non-negative"):
        ct.verdict(a, a, "e", margin=-1.0)


# --------------------------------------------------------------------------- comparison, flips

# The two-stage design reaches far (r = 4); the near rival reaches 1, the far rival 3. On
# far tasks (3..5) the two-stage design wins; on near tasks (0..2) the near rival wins.
FAR = ct.TaskSet("far", tuning=(3.0, 5.0), held_out=(3.5, 4.0, 4.5))
NEAR = ct.TaskSet("near", tuning=(0.0, 2.0), held_out=(0.5, 1.0, 1.5))
CANDS = (fixed("two-stage", ct.TWO, 4.0), fixed("near rival", ct.SINGLE, 1.0),
         fixed("far rival", ct.SINGLE, 3.0))


def test_comparison_picks_the_strongest_rival_and_judges():
    out = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1, seeds=(0, 1)).run()
    assert out.two_stage == "two-stage"
    assert out.rival == "far rival"          # the near rival is worse on far tasks
    # errors: two-stage |4.0-{3.5,4,4.5}| = .5, 0, .5; far rival .5, 1, 1.5 -> gains 0, 1, 1
    assert out.verdict.word == "pays" and out.verdict.median == pytest.approx(1.0)
    table = out.table()
    assert list(table.index) == ["two-stage", "near rival", "far rival"]
    assert table.loc["far rival", "median"] == pytest.approx(1.005)


def test_comparison_tunes_every_candidate_alike():
    tunable = ct.Candidate("tuned rival", ct.SINGLE, ct.Space([ct.Parameter("r", 0.0, 6.0)]),
                           build=lambda p: p["r"])
    out = ct.Comparison("toy", (CANDS[0], tunable), TRACK, FAR, margin=0.1, budget=200,
                        seed=2).run()
    # the tuned rival settles between the tuning tasks 3 and 5 (median error minimal at any r
    # in [3, 5]); the verdict on held-out tasks is then a tie or better for the rival
    assert 3.0 - 1e-6 <= out.params["tuned rival"]["r"] <= 5.0 + 1e-6
    assert out.tuned["tuned rival"].budget == 200 and out.tuned["tuned rival"].seed == 2


def test_shipped_parameters_skip_the_tuner():
    tunable = ct.Candidate("tuned rival", ct.SINGLE, ct.Space([ct.Parameter("r", 0.0, 6.0)]),
                           build=lambda p: p["r"])
    out = ct.Comparison("toy", (CANDS[0], tunable), TRACK, FAR, margin=0.1,
                        tuned={"tuned rival": {"r": 1.0}}).run()
    assert out.tuned["tuned rival"] is None and out.params["tuned rival"] == {"r": 1.0}
    assert out.verdict.word == "pays"        # the shipped (poor) rival loses on far tasks


def test_flip_table_flips_on_a_change_built_to_flip():
    comp = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1)
    flips = ct.flip_table(comp, [
        ct.Change("near tasks", "tasks 0..2 instead of 3..5", lambda c: c.with_(tasks=NEAR)),
        ct.Change("bigger margin", "margin 0.1 -> 0.2", lambda c: c.with_(margin=0.2)),
        ct.Change("huge margin", "margin 0.1 -> 5", lambda c: c.with_(margin=5.0)),
    ])
    assert flips.base.word == "pays"
    words = {r.change: (r.verdict.word, r.flipped) for r in flips.rows}
    assert words == {"near tasks": ("loses", True), "bigger margin": ("pays", False),
                     "huge margin": ("ties", True)}
    assert flips.flipped == ("near tasks", "huge margin")
    frame = flips.to_frame()
    assert list(frame["verdict"]) == ["pays", "loses", "pays", "ties"]


def test_flips_view_has_reader_headers_and_the_gain_in_its_unit():
    comp = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1)
    flips = ct.flip_table(comp, [
        ct.Change("near tasks", "tasks 0..2 instead of 3..5", lambda c: c.with_(tasks=NEAR))])
    frame = ct.flips_view(flips).data
    # one two-stage design in every row: its column goes (the page names it once)
    assert list(frame.columns) == ["change", "what", "rival", "median gain (%)", "verdict",
                                   "flips?"]
    assert list(frame["flips?"]) == ["no", "yes"]
    # the base's median gain is 1.0 (the errors above): 100 % in the default unit
    assert frame["median gain (%)"].iloc[0] == pytest.approx(100.0)
    pp = ct.flips_view(flips.to_frame(), gain_label="median gain (pp)", scale=1.0).data
    assert pp["median gain (pp)"].iloc[0] == pytest.approx(1.0)
    with pytest.raises(TypeError, match="FlipTable or its frame"):
        ct.flips_view([1, 2])


def test_an_infeasible_pair_makes_the_outcome_void():
    # max error <= 0.5 on the tuning tasks 3 and 5: the two-stage design (reach 4) has 1,
    # so it breaks the constraint (and so does every rival): the verdict is void
    track = TRACK.with_(constraints=(ct.Constraint("error", upper=0.5, aggregate="max"),))
    out = ct.Comparison("toy", CANDS, track, FAR, margin=0.1).run()
    assert not out.feasible["two-stage"] and out.void
    ok = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1).run()
    assert not ok.void


def test_a_void_change_is_listed_as_void_never_as_a_flip():
    # the change imposes max error <= 0.5 on the tuning tasks, which no pair meets: its
    # outcome is void, so its word (whatever it says) is no flip; the other change flips
    tight = ct.Constraint("error", upper=0.5, aggregate="max")
    comp = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1)
    flips = ct.flip_table(comp, [
        ct.Change("tight bound", "max error <= 0.5",
                  lambda c: c.with_(problem=c.problem.with_(constraints=(tight,)))),
        ct.Change("near tasks", "tasks 0..2 instead of 3..5", lambda c: c.with_(tasks=NEAR)),
    ])
    row = flips.rows[0]
    assert row.void and not row.flipped
    assert flips.voided == ("tight bound",) and flips.flipped == ("near tasks",)
    view = ct.flips_view(flips).data
    assert list(view["verdict"])[1] == "void" and list(view["flips?"]) == ["no", "–", "yes"]
    with pytest.raises(ValueError, match="void verdict cannot be a flip"):
        ct.FlipRow("x", "", flips.base, True, True)


def test_comparison_needs_both_families():
    with pytest.raises(ValueError, match="single-stage and one two-stage"):
        ct.Comparison("toy", CANDS[1:], TRACK, FAR, margin=0.1)
    with pytest.raises(ValueError, match="unique"):
        ct.Comparison("toy", CANDS + (CANDS[0],), TRACK, FAR, margin=0.1)


def test_study_needs_costs_of_both_designs():
    comp = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1)
    out = comp.run()
    flips = ct.flip_table(comp, [], base=out)
    costs = {"two-stage": ct.Cost(2.0, detail="two stages"), "far rival": ct.Cost(1.0)}
    study = ct.Study("toy", "reaching far pays", out, flips, costs, margin_reason="toy")
    assert study.verdict.word == "pays"
    with pytest.raises(ValueError, match="Cost for 'far rival'"):
        ct.Study("toy", "x", out, flips, {"two-stage": ct.Cost(2.0)}, margin_reason="toy")
    with pytest.raises(ValueError, match="evaluations must be non-negative"):
        ct.Cost(-1.0)


def test_the_papers_claim_is_judged_on_its_own_design_and_index():
    comp = ct.Comparison("toy", CANDS, TRACK, FAR, margin=0.1)
    out = comp.run()
    flips = ct.flip_table(comp, [], base=out)
    costs = {"two-stage": ct.Cost(2.0), "far rival": ct.Cost(1.0)}
    # the paper compared against the near rival: far tasks, errors two-stage .5/0/.5,
    # near rival 2.5/3/3.5, so the paper's claim pays by a median of 3
    study = ct.Study("toy", "x", out, flips, costs, margin_reason="toy",
                     paper_claim="reaching far pays", paper_rival="near rival")
    assert study.paper_verdict().word == "pays"
    assert study.paper_verdict().median == pytest.approx(3.0)
    # the paper's own design is the far rival here (a stand-in): against the near rival
    # its errors .5/1/1.5 beat 2.5/3/3.5 by 2
    mine = ct.Study("toy", "x", out, flips, costs, margin_reason="toy",
                    paper_rival="near rival", paper_design="far rival", paper_index="error")
    assert mine.paper_verdict().median == pytest.approx(2.0)
    assert ct.Study("toy", "x", out, flips, costs, margin_reason="t").paper_verdict() is None
    with pytest.raises(ValueError, match="paper_design must name a candidate"):
        ct.Study("toy", "x", out, flips, costs, margin_reason="t", paper_design="nope")
    with pytest.raises(ValueError, match="index"):
        ct.Study("toy", "x", out, flips, costs, margin_reason="t", paper_index="nope")
    # the price the paper concedes: the same pair judged on the price's index (the toy has
    # one index, so the price is the claim's verdict itself)
    priced = ct.Study("toy", "x", out, flips, costs, margin_reason="toy",
                      paper_rival="near rival", paper_design="far rival",
                      paper_price_index="error")
    assert priced.paper_price().median == pytest.approx(2.0)
    assert (priced.paper_price().two_stage, priced.paper_price().rival) == ("far rival",
                                                                            "near rival")
    assert study.paper_price() is None
    with pytest.raises(ValueError, match="paper_price_index needs a paper_rival"):
        ct.Study("toy", "x", out, flips, costs, margin_reason="t", paper_price_index="error")
    with pytest.raises(ValueError, match="index"):
        ct.Study("toy", "x", out, flips, costs, margin_reason="t", paper_rival="near rival",
                 paper_price_index="nope")


# --------------------------------------------------------------------------- data, cost


def test_save_and_load_tuned(tmp_path):
    res = ct.tune(ab_candidate(), QUAD, (0.0,), budget=100, seed=0)
    path = tmp_path / "tuned.json"
    ct.save_tuned(path, {"ab": res})
    assert ct.load_tuned(path) == {"ab": res.params}
    entry = json.loads(path.read_text())["ab"]
    assert entry["budget"] == 100 and entry["seed"] == 0
    with pytest.raises(TypeError, match="must be a TuneResult"):
        ct.save_tuned(path, {"ab": res.params})


def test_time_per_call_is_a_positive_time():
    t = ct.time_per_call(sum, (1, 2, 3), repeats=3, number=10)
    assert t > 0 and math.isfinite(t)
    with pytest.raises(TypeError, match="fn must be callable"):
        ct.time_per_call(3)
