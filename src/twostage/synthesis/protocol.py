"""Chapter 5 on equal terms: one row per two-stage candidate, read from the chapters' studies.

Every chapter of part one measures its claim with the core protocol
(:mod:`twostage.contest`) and returns it as :class:`twostage.contest.Study`. This module
reads those studies and nothing else, so that every number of chapter 5 is a number of
the protocol: each two-stage candidate of a study is judged against the study's rival by
the same verdict rule (:data:`twostage.contest.VERDICT_RULE`) on the same held-out tasks
and seeds, costs are kept in their two units (evaluations per control step; measured
seconds per control step, never mixed), and the decision guide is derived from the rows,
each statement naming the rows that support it (:meth:`Synthesis.guide`;
``tests/test_synthesis_protocol.py`` checks every statement against them).

Sign convention: a gain is positive when the two-stage design is better, in every row and
every column (the index's own direction decides what "better" means).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import contest as ct

__all__ = ["ProtocolRow", "Statement", "Synthesis", "rows_from", "synthesize", "CHAPTER_NUMBER",
           "rank_key", "gain_text", "number_text", "Phrase", "chapter_label"]

class Phrase(str):
    """A string that prints without quotes (for ``glue`` into prose).

    Examples
    --------
    >>> Phrase("ties")
    ties
    """

    def __repr__(self):
        return str(self)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))


#: Chapter numbers of part one (a row is labelled "2 truck").
CHAPTER_NUMBER = {"robot": 1, "truck": 2, "servo": 3, "windup": 4}


def chapter_label(chapter):
    """'2 truck' for a chapter of part one, the name itself otherwise.

    Examples
    --------
    >>> chapter_label("truck"), chapter_label("toy")
    ('2 truck', 'toy')
    """
    n = CHAPTER_NUMBER.get(chapter)
    return chapter if n is None else f"{n} {chapter}"


@dataclass(frozen=True, eq=False)
class ProtocolRow:
    """One two-stage candidate of one study against the study's rival.

    Attributes
    ----------
    chapter : str
    claim : str
        The study's claim.
    design, rival : str
        Candidate names (the rival is the study's: the strongest single-stage candidate).
    best : bool
        Whether this is the study's best two-stage candidate (the one its flips are for).
    verdict : twostage.contest.Verdict
        On the held-out tasks and seeds of the study.
    flipped_by : tuple of str or None
        The stated changes that flip the verdict. For the best design, the chapter's
        verdict under each change (the best design of the changed comparison against its
        rival); for another design, its own verdict against each changed comparison's
        rival, from the same runs (:meth:`twostage.contest.FlipTable.for_design`). None
        when no change was tried with the design.
    n_changes : int
        How many changes were tried (with this design among the candidates).
    n_void : int
        How many of them gave no verdict (their pair breaks a constraint,
        :attr:`twostage.contest.FlipRow.void`): neither a flip nor a confirmation.
    cost, rival_cost : twostage.contest.Cost or None
    bound : str
        The study's analytic cap on the gain ("" if none).
    """

    chapter: str
    claim: str
    design: str
    rival: str
    best: bool
    verdict: ct.Verdict
    flipped_by: tuple | None
    n_changes: int
    cost: ct.Cost | None
    rival_cost: ct.Cost | None
    bound: str
    margin_reason: str
    feasible: bool = True
    n_void: int = 0

    @property
    def key(self):
        return (self.chapter, self.design)

    @property
    def word(self):
        return self.verdict.word

    @property
    def void(self):
        """True when the design or its rival breaks a constraint on the tuning tasks: the
        pair is not on equal terms and the verdict's word is not a result
        (:attr:`twostage.contest.Outcome.void`)."""
        return not self.feasible

    @property
    def shown_word(self):
        """The verdict as the page prints it: 'void (pays)' for a void pair."""
        return f"void ({self.word})" if self.void else self.word

    @property
    def robust(self):
        """True when no stated change flips the verdict (None when flips were not run)."""
        return None if self.flipped_by is None else not self.flipped_by

    @property
    def in_margins(self):
        """The median gain in units of the margin: the rule says pays above 1, loses below -1."""
        return self.verdict.median / self.verdict.margin

    @property
    def label(self):
        """'3 servo: two-stage, look-ahead' (chapter number, chapter, design)."""
        return f"{chapter_label(self.chapter)}: {self.design}"

    @property
    def extra_evaluations(self):
        """Evaluations per step over the rival's (None when a cost is missing)."""
        if self.cost is None or self.rival_cost is None:
            return None
        return self.cost.evaluations - self.rival_cost.evaluations


def rows_from(study):
    """Every two-stage candidate of ``study`` against its rival, as :class:`ProtocolRow`."""
    if not isinstance(study, ct.Study):
        raise TypeError(f"study must be a twostage.contest.Study, got {type(study).__name__}")
    out = study.outcome
    comp = out.comparison
    index = out.verdict.index
    rival = out.scores[out.rival]
    rows = []
    for c in comp.candidates:
        if c.family != ct.TWO:
            continue
        best = c.name == out.two_stage
        judged = out.verdict if best else ct.verdict(out.scores[c.name], rival, index,
                                                      margin=comp.margin,
                                                      relative=comp.relative)
        if best:            # the chapter's verdict: the best design under each change
            flipped, tried, voided = (study.flips.flipped, study.flips.rows,
                                      study.flips.voided)
        else:               # this design against each change's rival, from the same runs
            flipped, tried, voided = study.flips.for_design(c.name, judged.word)
        rows.append(ProtocolRow(
            chapter=study.chapter, claim=study.claim, design=c.name, rival=out.rival,
            best=best, verdict=judged,
            flipped_by=flipped if best or tried else None,
            n_changes=len(tried), n_void=len(voided),
            cost=study.costs.get(c.name), rival_cost=study.costs.get(out.rival),
            bound=study.bound, margin_reason=study.margin_reason,
            feasible=bool(out.feasible[c.name] and out.feasible[out.rival])))
    return rows


@dataclass(frozen=True, eq=False)
class Statement:
    """One statement of the decision guide and the rows that support it.

    ``holds(row)`` is the statement's predicate; the guide names exactly the rows of its
    ``scope`` for which it holds (tested): ``"best"``, the chapters' best two-stage
    designs (the verdicts), or ``"others"``, the other two-stage candidates.
    """

    text: str
    rows: tuple
    holds: object
    scope: str = "best"


def rank_key(outcome, name):
    """The contest's ranking of a candidate: (infeasible, held-out objective, best first).

    The same rule :meth:`twostage.contest.Comparison.run` uses to pick the strongest rival
    and the best two-stage design: feasibility on the tuning tasks first, then the
    objective aggregated over the held-out scores (a non-finite value ranks last).
    """
    prob = outcome.comparison.problem
    obj = prob.objective
    values = np.asarray(outcome.scores[name].values[obj.index], dtype=float)
    agg = {"median": np.median, "mean": np.mean, "max": np.max}[obj.aggregate]
    val = float(agg(values)) if np.all(np.isfinite(values)) else math.inf
    sign = -1.0 if prob.index(obj.index).better == "higher" else 1.0
    val = math.inf if not math.isfinite(val) else sign * val
    return (not outcome.feasible[name], val)


@dataclass(frozen=True, eq=False)
class Synthesis:
    """The rows of chapter 5, read from the studies, and what the page prints of them.

    ``paper`` holds, per chapter, the verdict on the paper's own claim where the chapter
    computes it on another index than its own claim's (the robot: exposure); elsewhere the
    paper's claim is judged on the study's index against ``Study.paper_rival``.
    """

    studies: tuple
    rows: tuple
    paper: dict = dataclasses.field(default_factory=dict)

    def row(self, chapter, design):
        for r in self.rows:
            if r.key == (chapter, design):
                return r
        raise KeyError(f"no row {(chapter, design)!r}; rows: {[r.key for r in self.rows]}")

    def best(self, chapter):
        """The row of the chapter's best two-stage design (the one its verdict is about)."""
        for r in self.rows:
            if r.chapter == chapter and r.best:
                return r
        raise KeyError(f"no study of chapter {chapter!r}")

    def study(self, chapter):
        for s in self.studies:
            if s.chapter == chapter:
                return s
        raise KeyError(f"no study of chapter {chapter!r}")

    def with_costs(self, costs):
        """The same synthesis with the costs replaced: ``{chapter: {candidate: Cost}}``.

        Used for the measured seconds (:func:`twostage.synthesis.studies.measured_costs`):
        verdicts do not change, only the cost columns and the explorer.
        """
        studies = tuple(dataclasses.replace(s, costs={**s.costs, **costs.get(s.chapter, {})})
                        for s in self.studies)
        return synthesize(studies, paper=self.paper)

    # ------------------------------------------------------------------ tables
    def table(self):
        """The main table: one row per study's best two-stage design (fits a screen)."""
        recs = []
        for r in self.rows:
            if not r.best:
                continue
            v = r.verdict
            recs.append({
                "chapter": chapter_label(r.chapter),
                "two-stage design": r.design, "strongest rival": r.rival,
                "index": v.index + (" (relative)" if v.relative else ""),
                "median gain (IQR)": f"{number_text(v, v.median)} ({_iqr(v)})",
                "margin": number_text(v, v.margin, sign=False),
                "verdict": r.shown_word,
                "flips": _flips_count(r)})
        return pd.DataFrame(recs).set_index("chapter")

    def details(self):
        """Every two-stage candidate (the collapsed table): gain, verdict, its own flips.

        Each row is against its chapter's strongest rival (named in :meth:`table`); every
        candidate's evaluations per step are in :meth:`cost_table`.
        """
        recs = []
        for r in self.rows:
            v = r.verdict
            recs.append({
                "chapter": chapter_label(r.chapter),
                "two-stage design": r.design + ("" if r.best else " (not the best)"),
                "median gain": number_text(v, v.median), "IQR": _iqr(v),
                "better / worse of": f"{v.wins} / {v.losses} of {v.n}",
                "verdict": r.shown_word,
                "flips": _flips_count(r) if r.flipped_by is not None else "–",
            })
        return pd.DataFrame(recs).set_index(["chapter", "two-stage design"])

    def flips(self):
        """Every stated change of every study: the verdict it gives and whether it flips.

        A change whose pair breaks a constraint on its tuning tasks gives no verdict: it
        reads "void" and "–" (:attr:`twostage.contest.FlipRow.void`), as in the chapters.
        """
        recs = []
        for s in self.studies:
            for fr in s.flips.rows:
                v = fr.verdict
                recs.append({"chapter": chapter_label(s.chapter),
                             "change": f"{fr.change}: {fr.description}",
                             "pair": f"{v.two_stage} against {v.rival}",
                             "median gain": number_text(v, v.median),
                             "verdict": "void" if fr.void else v.word,
                             "flips?": "–" if fr.void else ("yes" if fr.flipped else "no")})
        return pd.DataFrame(recs).set_index(["chapter", "change"])

    def reasons(self, caps=None):
        """Per chapter: the verdict, the margin's reason and the analytic cap on the gain.

        ``caps`` (``{chapter: text}``, e.g. :func:`twostage.synthesis.studies.analytic_caps`)
        adds the cap computed from the rival's scores where the chapter has one.
        """
        caps = caps or {}
        recs = []
        for s in self.studies:
            rec = {"chapter": chapter_label(s.chapter),
                   "verdict": self.best(s.chapter).shown_word,
                   "why this margin": s.margin_reason,
                   "analytic cap on the gain": s.bound or "none stated"}
            if caps:
                rec["the cap, computed"] = caps.get(s.chapter, "")
            recs.append(rec)
        return pd.DataFrame(recs).set_index("chapter")

    def cost_table(self, *, measured=False):
        """Costs in their own units: evaluations per step, and (if measured) µs per step.

        The two units are never combined: no weight converts an evaluation into seconds.
        """
        recs = []
        for s in self.studies:
            for name, cost in s.costs.items():
                rec = {"chapter": chapter_label(s.chapter),
                       "candidate": name,
                       "family": s.outcome.comparison.candidate(name).family,
                       "evaluations per step": float(cost.evaluations),
                       "what is counted": cost.detail}
                if measured:
                    rec["µs per step (measured)"] = (np.nan if cost.seconds is None
                                                     else 1e6 * cost.seconds)
                recs.append(rec)
        return pd.DataFrame(recs).set_index(["chapter", "candidate"])

    # ------------------------------------------------------------------ explorer
    def within_budget(self, seconds):
        """Per chapter, the candidate the contest's rule ranks first among the feasible
        ones whose measured time per control step is at most ``seconds``.

        Returns
        -------
        dict
            ``{chapter: candidate name or None}`` (None: no feasible candidate fits the
            budget). Candidates without a measured time, and candidates that fail the
            chapter's constraints on its tuning tasks, never win.
        """
        if not (isinstance(seconds, (int, float)) and seconds > 0):
            raise ValueError(f"seconds must be a positive number, got {seconds!r}")
        out = {}
        for s in self.studies:
            fit = [n for n, c in s.costs.items()
                   if c.seconds is not None and c.seconds <= seconds
                   and n in s.outcome.scores and s.outcome.feasible[n]]
            out[s.chapter] = min(fit, key=lambda n, o=s.outcome: rank_key(o, n)) if fit else None
        return out

    # ------------------------------------------------------------------ guide
    def guide(self):
        """The decision guide, derived from the rows (every statement names its rows).

        Returns
        -------
        list of Statement
            Each statement's ``rows`` are exactly the rows of its scope for which
            ``holds`` is true.
        """
        best = [r for r in self.rows if r.best]
        others = [r for r in self.rows if not r.best]

        def named(pred):
            return tuple(r.key for r in best if pred(r))

        def listing(keys):
            return "; ".join(f"{c} ({d})" for c, d in keys) if keys else "no chapter"

        def pays(r):
            return r.word == "pays" and not r.void

        def pays_robustly(r):
            return pays(r) and r.robust is True

        def ties(r):
            return r.word == "ties" and not r.void

        def loses(r):
            return r.word == "loses" and not r.void

        def void(r):
            return r.void

        def fragile(r):
            return r.robust is False

        def costs_more(r):
            return r.extra_evaluations is not None and r.extra_evaluations > 0

        def pays_and_costs_more(r):
            return pays(r) and costs_more(r)

        out = []
        for pred, text in (
                (pays, "Add a second stage where it pays on the chapter's held-out tasks: "),
                (pays_robustly, "It still pays under every stated change in: "),
                (ties, "Keep the best single stage where the second stage only ties: "),
                (loses, "Use the single-stage rival where the second stage loses: "),
                (void, "No verdict (a design of the pair breaks the chapter's constraints) "
                       "in: "),
                (fragile, "The verdict flips under at least one stated change in: "),
                (costs_more, "The second stage costs more evaluations per step than its "
                             "rival in: "),
                (pays_and_costs_more, "Where it pays, check that the gain is worth the "
                                      "extra evaluations: ")):
            keys = named(pred)
            out.append(Statement(text + listing(keys) + ".", keys, pred))

        def pays_where_best_does_not(r):
            # the best is ranked by the chapter's objective (e.g. its worst task), the
            # verdict by the median paired gain: another candidate can pay where it does not
            return pays(r) and not pays(self.best(r.chapter))

        keys = tuple(r.key for r in others if pays_where_best_does_not(r))
        out.append(Statement(
            "Another two-stage candidate pays against the same rival where the chapter's "
            "best (ranked by the chapter's objective, not by the verdict) does not: "
            + listing(keys) + ".", keys, pays_where_best_does_not, scope="others"))
        return out

    def claims_table(self):
        """The paper's claims beside the measured verdict against the paper's own rival
        and against the strongest rival, with the changes that flip the latter."""
        recs = []
        for s in self.studies:
            if not s.paper_claim:
                continue
            out = s.outcome
            if s.chapter in self.paper:
                paper = _claim_text(self.paper[s.chapter])
            elif s.paper_rival:
                paper = _claim_text(s.paper_verdict())
            else:
                paper = "the paper's rival is not a candidate"
            if s.paper_price() is not None:     # the price the paper concedes, judged alike
                paper += f"; its price: {_claim_text(s.paper_price())}"
            recs.append({"chapter": chapter_label(s.chapter),
                         "the paper's claim": s.paper_claim,
                         "against the paper's rival": paper,
                         "against the strongest rival": _claim_text(out.verdict,
                                                                    void=out.void),
                         "changes that flip it": ", ".join(s.flips.flipped) or "none"})
        return pd.DataFrame(recs).set_index("chapter")


def number_text(v, x, *, sign=True, unit=True):
    """A gain (or margin) of verdict ``v`` as printed: % when relative, else its index's units.

    Examples
    --------
    >>> from twostage import contest as ct
    >>> v = ct.Verdict("pays", "settling", "a", "b", 0.123, 0.1, 0.2, 0.0, 3, 1, 4, 0.05, True)
    >>> number_text(v, v.median), number_text(v, v.margin, sign=False)
    ('+12.3 %', '5 %')
    """
    if not np.isfinite(x):
        return "fails" if x < 0 else "rival fails"
    if v.relative:
        x = 100.0 * x
    text = f"{x:+.3g}" if sign else f"{x:.3g}"
    return text + (" %" if v.relative and unit else "")


def _claim_text(v, *, void=False):
    """'pays (exposure: median gain +37 %; 1b, fuzzy against the classic law)'.

    'void (pays) (...)' when the pair breaks a constraint (its word is no result).
    """
    word = f"void ({v.word})" if void else v.word
    return f"{word} ({v.index}: {gain_text(v)}; {v.two_stage} against {v.rival})"


def _flips_count(row):
    """'1 of 15' or, with void changes, '1 of 15 (2 void)'."""
    text = f"{len(row.flipped_by or ())} of {row.n_changes}"
    return text + (f" ({row.n_void} void)" if row.n_void else "")


def _iqr(v):
    return f"{number_text(v, v.q25, unit=False)} to {number_text(v, v.q75)}"


def gain_text(v):
    """'median gain +12.3 %' (relative) or 'median gain +1.5' (in the index's units)."""
    return f"median gain {number_text(v, v.median)}"


def synthesize(studies, *, paper=None):
    """Rows of every study (in the order given), as a :class:`Synthesis`."""
    studies = tuple(studies)
    if not studies:
        raise ValueError("studies must hold at least one twostage.contest.Study")
    rows = []
    for s in studies:
        rows += rows_from(s)
    return Synthesis(studies, tuple(rows), dict(paper or {}))
