"""Chapter 5's rows and guide, read from contest studies (toy studies with known verdicts).

Two toy chapters: in "near" the two-stage design (reach 4) loses to a near rival on near
tasks; in "far" it pays on far tasks and a second, weaker two-stage candidate (reach 2.5)
ties. The guide must name exactly the rows its statements hold for.
"""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from twostage import contest as ct
from twostage.synthesis import figures as F
from twostage.synthesis import protocol as sp


def tracking(controller, tasks, seeds):
    return {"error": np.array([[abs(t - controller) for _ in seeds] for t in tasks])}


PROBLEM = ct.Problem("tracking", tracking, indices=(ct.Index("error"),))


def fixed(name, family, reach):
    return ct.Candidate(name, family, ct.Space([]), build=lambda p, r=reach: r)


CANDS = (fixed("two-stage", ct.TWO, 4.0), fixed("two-stage weak", ct.TWO, 2.6),
         fixed("near rival", ct.SINGLE, 1.0), fixed("far rival", ct.SINGLE, 3.0))
FAR = ct.TaskSet("far", tuning=(3.0, 5.0), held_out=(3.5, 4.0, 4.5))
NEAR = ct.TaskSet("near", tuning=(0.0, 2.0), held_out=(0.5, 1.0, 1.5))


def study(chapter, tasks, changes):
    comp = ct.Comparison(chapter, CANDS, PROBLEM, tasks, margin=0.1)
    out = comp.run()
    flips = ct.flip_table(comp, changes, base=out)
    costs = {c.name: ct.Cost(2.0 if c.family == ct.TWO else 1.0, detail="toy")
             for c in CANDS}
    return ct.Study(chapter, f"{chapter} claim", out, flips, costs, margin_reason="toy",
                    paper_claim=f"the paper says {chapter} pays", paper_rival="near rival")


@pytest.fixture(scope="module")
def synthesis():
    far = study("far", FAR, [ct.Change("near", "near tasks", lambda c: c.with_(tasks=NEAR))])
    near = study("near", NEAR, [ct.Change("margin", "bigger", lambda c: c.with_(margin=0.2))])
    return sp.synthesize([far, near])


def test_rows_cover_every_two_stage_candidate(synthesis):
    assert [r.key for r in synthesis.rows] == [
        ("far", "two-stage"), ("far", "two-stage weak"),
        ("near", "two-stage"), ("near", "two-stage weak")]  # candidate order of the study
    far = synthesis.row("far", "two-stage")
    assert far.best and far.rival == "far rival" and far.word == "pays"
    # the weaker candidate is judged against the same rival by the same rule:
    # errors |2.6 - {3.5, 4, 4.5}| = .9, 1.4, 1.9 against .5, 1, 1.5 -> gain -0.4: loses
    weak = synthesis.row("far", "two-stage weak")
    assert not weak.best and weak.word == "loses"
    assert weak.verdict.median == pytest.approx(-0.4)
    # its own flips, from the same runs: on near tasks against the near rival its errors
    # 2.1/1.6/1.1 against .5/0/.5 still lose (-1.6), so the one change flips nothing
    assert weak.flipped_by == () and weak.n_changes == 1 and weak.robust is True


def test_a_design_that_is_not_the_best_gets_its_own_flips():
    drop_far = ct.Change("rival: near", "the far rival left out", lambda c: c.with_(
        candidates=tuple(x for x in c.candidates if x.name != "far rival")))
    far = study("far", FAR, [drop_far,
                             ct.Change("near", "near tasks", lambda c: c.with_(tasks=NEAR))])
    syn = sp.synthesize([far])
    # the weak design against the near rival (1.0) on far tasks: errors .9/1.4/1.9 against
    # 2.5/3/3.5, gain +1.6: pays, where it lost to the far rival; on near tasks it loses
    weak = syn.row("far", "two-stage weak")
    assert weak.flipped_by == ("rival: near",) and weak.n_changes == 2
    assert weak.robust is False
    # the chapter's verdict (the best design under each change) flips only on near tasks,
    # where the weak design is the best two-stage one and loses
    assert syn.row("far", "two-stage").flipped_by == ("near",)
    # per design, the same runs: the changed comparison's best design has its verdict
    for r in far.flips.rows:
        own = {n: v for n, v, _ in r.designs}
        assert set(own) == {"two-stage", "two-stage weak"}
        assert own[r.verdict.two_stage].median == r.verdict.median
    assert syn.details().loc[(sp.chapter_label("far"), "two-stage weak (not the best)"),
                             "flips"] == "1 of 2"


def test_flips_and_costs_reach_the_rows(synthesis):
    far = synthesis.row("far", "two-stage")
    assert far.flipped_by == ("near",) and far.robust is False
    near_best = [r for r in synthesis.rows if r.chapter == "near" and r.best][0]
    assert near_best.robust is True and near_best.extra_evaluations == 1.0


def test_guide_statements_name_exactly_their_rows(synthesis):
    best = [r for r in synthesis.rows if r.best]
    guide = synthesis.guide()
    assert guide, "the guide must say something"
    for st in guide:
        scope = best if st.scope == "best" else [r for r in synthesis.rows if not r.best]
        assert set(st.rows) == {r.key for r in scope if st.holds(r)}, st.text
        for chapter, design in st.rows:
            assert chapter in st.text and design in st.text
    pays = guide[0]
    assert pays.rows == (("far", "two-stage"),)


def test_main_table_one_row_per_study(synthesis):
    table = synthesis.table()
    # near: the best two-stage is the weak one (2.6 is nearer the tasks 0.5..1.5), errors
    # 2.1, 1.6, 1.1 against the near rival's 0.5, 0, 0.5 -> gain -1.6 (median): loses, and a
    # bigger margin (0.2) does not flip it
    assert list(table["two-stage design"]) == ["two-stage", "two-stage weak"]
    assert list(table["verdict"]) == ["pays", "loses"]
    assert list(table["flips"]) == ["1 of 1", "0 of 1"]


def test_claims_table_judges_against_the_papers_rival(synthesis):
    claims = synthesis.claims_table()
    assert list(claims.index) == ["far", "near"]
    # far: two-stage (4) against the paper's near rival (1) on far tasks: a large gain
    assert claims.loc["far", "against the paper's rival"].startswith("pays")


def test_rows_from_rejects_other_objects():
    with pytest.raises(TypeError, match="contest.Study"):
        sp.rows_from({"verdict": "pays"})
    with pytest.raises(ValueError, match="at least one"):
        sp.synthesize([])


# ------------------------------------------------------------------ costs, budget, figure

#: Measured seconds per step of the toy candidates (made up: the rule is under test).
SECONDS = {"two-stage": 4e-6, "two-stage weak": 2e-6, "near rival": 1e-6, "far rival": 3e-6}


@pytest.fixture(scope="module")
def timed(synthesis):
    costs = {s.chapter: {n: ct.Cost(c.evaluations, SECONDS[n], c.detail)
                         for n, c in s.costs.items()} for s in synthesis.studies}
    return synthesis.with_costs(costs)


def test_with_costs_keeps_verdicts_and_fills_seconds(synthesis, timed):
    assert [r.word for r in timed.rows] == [r.word for r in synthesis.rows]
    table = timed.cost_table(measured=True)
    assert table.loc[("far", "near rival"), "µs per step (measured)"] == pytest.approx(1.0)
    # the deterministic table has no measured column (the page prints it untagged)
    assert "µs per step (measured)" not in synthesis.cost_table().columns


def test_within_budget_ranks_by_the_contests_rule(timed):
    # far tasks 3.5..4.5: held-out median errors: two-stage 0.5, far rival 1.0, weak 1.4,
    # near rival 3.0. Each budget admits the candidates at most that fast.
    assert timed.within_budget(0.5e-6) == {"far": None, "near": None}
    assert timed.within_budget(1e-6)["far"] == "near rival"
    assert timed.within_budget(2.5e-6)["far"] == "two-stage weak"      # 1.4 beats 3.0
    assert timed.within_budget(3e-6)["far"] == "far rival"
    assert timed.within_budget(1.0)["far"] == "two-stage"
    # near tasks 0.5..1.5: the near rival (median error 0.5) wins once it fits
    assert timed.within_budget(1.0)["near"] == "near rival"
    with pytest.raises(ValueError, match="seconds"):
        timed.within_budget(0.0)


def test_gain_figure_gives_every_marker_its_own_line(synthesis):
    pos = F.gain_positions(synthesis)
    ys = [y for _, _, y in pos]
    assert len(set(ys)) == len(synthesis.rows)           # no marker shares a line
    # gain in margins: on far tasks 3.5, 4, 4.5 the rival (3) errs 0.5, 1, 1.5 and the
    # two-stage design (4) 0.5, 0, 0.5: median gain 1 over margin 0.1 = 10 margins, drawn
    # at the axis' edge (limit 6) unless the limit is wider
    far = synthesis.row("far", "two-stage")
    assert far.in_margins == pytest.approx(10.0)
    assert [x for r, x, _ in pos if r is far][0] == pytest.approx(6.0)
    wide = F.gain_positions(synthesis, limit=20.0)
    assert [x for r, x, _ in wide if r is far][0] == pytest.approx(10.0)
    # sign convention: the losing weak design lies left of zero
    weak = synthesis.row("far", "two-stage weak")
    assert [x for r, x, _ in pos if r is weak][0] < 0
    fig = F.gain_figure(synthesis)
    markers = [ln for ln in fig.axes[0].lines if ln.get_marker() in F.VERDICT_MARKERS.values()
               and len(ln.get_ydata()) == 1]
    assert sorted(float(m.get_ydata()[0]) for m in markers) == sorted(ys)
    plt.close(fig)


def test_claims_table_takes_the_chapters_own_paper_verdict(synthesis):
    study = synthesis.study("far")
    own = ct.verdict(study.outcome.scores["two-stage"], study.outcome.scores["near rival"],
                     "error", margin=10.0)
    syn = sp.synthesize(synthesis.studies, paper={"far": own})
    assert syn.claims_table().loc["far", "against the paper's rival"].startswith("ties")


def test_claims_table_judges_the_price_the_paper_concedes(synthesis):
    studies = [dataclasses.replace(s, paper_claim="x", paper_rival="near rival",
                                   paper_price_index="error") if s.chapter == "far" else s
               for s in synthesis.studies]
    study = next(s for s in studies if s.chapter == "far")
    text = sp.synthesize(studies).claims_table().loc["far", "against the paper's rival"]
    claim, price = text.split("; its price: ")
    assert claim == sp._claim_text(study.paper_verdict())
    assert price == sp._claim_text(study.paper_price())
    # without a conceded price the column holds the claim's verdict alone
    plain = sp.synthesize(synthesis.studies).claims_table()
    assert not plain["against the paper's rival"].str.contains("its price").any()


def test_number_text_prints_relative_gains_in_per_cent():
    v = ct.Verdict("pays", "e", "a", "b", 0.25, 0.1, 0.3, -0.1, 3, 1, 4, 0.05, True)
    assert sp.number_text(v, v.median) == "+25 %"
    a = ct.Verdict("ties", "e", "a", "b", -0.5, -1, 0.2, -2, 1, 3, 4, 1.0, False)
    assert sp.number_text(a, a.median) == "-0.5"
    assert sp.number_text(a, -np.inf) == "fails"


def test_a_row_whose_design_breaks_a_constraint_is_void():
    # a constraint no toy design but the far rival meets: reach >= 2.9 (only 3.0 and 4.0
    # meet it; the weak two-stage design at 2.6 does not)
    reach = ct.Index("reach", better="higher")

    def evaluate(controller, tasks, seeds):
        return {**tracking(controller, tasks, seeds),
                "reach": np.full((len(tasks), len(seeds)), float(controller))}
    prob = ct.Problem("reach", evaluate, indices=(ct.Index("error"), reach),
                      constraints=(ct.Constraint("reach", lower=2.9),),
                      objective=ct.Objective("error"))
    comp = ct.Comparison("near", CANDS, prob, NEAR, margin=0.1, index="error")
    out = comp.run()
    flips = ct.flip_table(comp, [], base=out)
    costs = {c.name: ct.Cost(1.0) for c in CANDS}
    syn = sp.synthesize([ct.Study("near", "c", out, flips, costs, margin_reason="toy")])
    weak = syn.row("near", "two-stage weak")
    assert weak.void and weak.shown_word.startswith("void (")
    best = syn.best("near")
    assert best.void == out.void
    void = [st for st in syn.guide() if st.text.startswith("No verdict")][0]
    assert set(void.rows) == {r.key for r in syn.rows if r.best and r.void}


def _reach_comparison(lower):
    """The toy 'near' comparison under the constraint reach >= `lower` (a higher-is-better
    index equal to the candidate's reach)."""
    reach = ct.Index("reach", better="higher")

    def evaluate(controller, tasks, seeds):
        return {**tracking(controller, tasks, seeds),
                "reach": np.full((len(tasks), len(seeds)), float(controller))}
    prob = ct.Problem("reach", evaluate, indices=(ct.Index("error"), reach),
                      constraints=(ct.Constraint("reach", lower=lower),),
                      objective=ct.Objective("error"))
    return ct.Comparison("near", CANDS, prob, NEAR, margin=0.1, index="error")


def _reach_study(lower, changes=()):
    comp = _reach_comparison(lower)
    out = comp.run()
    flips = ct.flip_table(comp, list(changes), base=out)
    costs = {c.name: ct.Cost(1.0) for c in CANDS}
    return ct.Study("near", "c", out, flips, costs, margin_reason="toy",
                    paper_claim="the paper says near pays", paper_rival="near rival")


def test_a_void_change_is_neither_a_flip_nor_a_verdict_in_the_flips_table():
    # reach >= 3.5: only the two-stage design (reach 4) meets it, both rivals (1 and 3)
    # break it, so the changed pair is void (contest.FlipRow.void): 'void' and '–'
    tight = ct.Change("reach 3.5", "tighter", lambda c: _reach_comparison(3.5))
    syn = sp.synthesize([_reach_study(2.9, [tight])])
    assert syn.study("near").flips.voided == ("reach 3.5",)
    row = syn.flips().loc[("near", "reach 3.5: tighter")]
    assert (row["verdict"], row["flips?"]) == ("void", "–")
    assert syn.table().loc["near", "flips"] == "0 of 1 (1 void)"


def test_a_void_pair_reads_void_in_every_table_and_the_figure():
    # reach >= 3.5 in the base comparison: the rival breaks it, the best pair is void
    syn = sp.synthesize([_reach_study(3.5)])
    best = syn.best("near")
    assert best.void and best.word != "void"        # the rule's word, which is no result
    assert syn.reasons().loc["near", "verdict"] == best.shown_word
    assert syn.claims_table().loc["near", "against the strongest rival"].startswith("void (")
    fig = F.gain_figure(syn)
    markers = [ln.get_marker() for ln in fig.axes[0].lines if len(ln.get_ydata()) == 1]
    assert F.VERDICT_MARKERS["void"] in markers     # the void rows' marker, not their word's
    assert "void" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    plt.close(fig)
    assert "void: near: two-stage" in F.gain_alt(syn)


def test_the_guide_names_a_candidate_that_pays_where_the_best_does_not():
    # the best two-stage design is ranked by the objective (here the worst task), the
    # verdict by the median paired gain. Errors on tasks 0, 1, 2 (margin 0.1):
    # rival 1, 1, 1; "steady" 1, .95, .95 (worst 1: the best; gains 0, .05, .05: ties);
    # "uneven" .5, .5, 1.5 (worst 1.5; gains .5, .5, -.5: median .5, pays)
    errors = {"rival": (1.0, 1.0, 1.0), "steady": (1.0, 0.95, 0.95),
              "uneven": (0.5, 0.5, 1.5)}

    def evaluate(controller, tasks, seeds):
        return {"error": np.array([[errors[controller][t % 3] for _ in seeds] for t in tasks])}
    prob = ct.Problem("worst", evaluate, indices=(ct.Index("error"),),
                      objective=ct.Objective("error", aggregate="max"))
    cands = tuple(ct.Candidate(n, f, ct.Space([]), build=lambda p, n=n: n)
                  for n, f in (("steady", ct.TWO), ("uneven", ct.TWO), ("rival", ct.SINGLE)))
    comp = ct.Comparison("toy", cands, prob, ct.TaskSet("t", tuning=(3, 4, 5),
                                                        held_out=(0, 1, 2)), margin=0.1)
    out = comp.run()
    study = ct.Study("toy", "c", out, ct.flip_table(comp, [], base=out),
                     {c.name: ct.Cost(1.0) for c in cands}, margin_reason="toy")
    syn = sp.synthesize([study])
    assert (syn.best("toy").design, syn.best("toy").word) == ("steady", "ties")
    assert syn.row("toy", "uneven").word == "pays"
    other = [st for st in syn.guide() if st.scope == "others"]
    assert [st.rows for st in other] == [(("toy", "uneven"),)]
    assert "toy (uneven)" in other[0].text
