"""Tests of twostage.cdm.rivals: the CDM loop against the best PI and PID at equal M_s.

Reference data: the chapter's LB600 comparison (twostage.cdm.lb600_comparison: the same
sampled loop, simulated step by step) and the independent check of issue 33 (measured with
other code; load IAE of the -0.5 input load step over 200 s, M_s with the exact delay):

==========================================  =====================  ==============
quantity                                    issue 33               tolerance
==========================================  =====================  ==============
CDM (tau = 20 s): load IAE, M_s, hf gain    2.14, 1.96, 6.1        printed digits
best PI at the CDM's M_s: load IAE          2.96                   1 %: optimiser
best PID, hf gain <= 6.1: load IAE          2.40                   3 %: optimiser
==========================================  =====================  ==============
"""

import control
import numpy as np
import pytest

from printed import assert_printed
from twostage import cdm
from twostage import contest as ct
from twostage.cdm import rivals
from twostage.identification import REFERENCE_MODEL
from twostage.tuning import FOPDT


@pytest.mark.slow
def test_loop_figures_is_the_chapters_sampled_loop():
    # the linear-filter loop equals the step-by-step simulation of lb600_comparison (same
    # Tustin controller, ZOH plant, delay buffer): to rounding (1e-8 relative; the two
    # realisations of the Tustin controller round differently, 1.4e-9 measured)
    lb = cdm.lb600_comparison(rules=())
    run = lb.run("CDM (τ = 20 s, Padé 2)")
    f = rivals.loop_figures(rivals.cdm_controller(rivals.LB600_TAU), REFERENCE_MODEL)
    assert f.load_iae == pytest.approx(run.iae_load, rel=1e-8)
    # M_s is loop_margins' own (one computation)
    assert f.peak_sensitivity == run.margins.peak_sensitivity
    assert f.stable
    # issue 33's independent numbers, to their printed digits
    assert round(f.load_iae, 2) == 2.14 and round(f.peak_sensitivity, 2) == 1.96
    assert round(f.hf_gain, 1) == 6.1


def test_hf_gain_and_tustin():
    C = rivals.pid_controller(2.0, 0.1, 3.0, 0.5)
    # parallel PID with filtered derivative: |C(j inf)| = Kp + Kd / Tf
    assert rivals.loop_figures(C, REFERENCE_MODEL).hf_gain == pytest.approx(2.0 + 3.0 / 0.5)
    assert rivals.loop_figures(rivals.pi_controller(2.0, 0.1), REFERENCE_MODEL).hf_gain == 2.0
    assert rivals._hf_gain(np.array([1.0]), np.array([1.0, 1.0])) == 0.0
    assert rivals._hf_gain(np.array([1.0, 0.0, 1.0]), np.array([1.0, 1.0])) == np.inf
    # the bilinear substitution equals python-control's Tustin discretisation (normalised)
    nz, dz = rivals._tustin(np.asarray(C.num[0][0]), np.asarray(C.den[0][0]), 0.1)
    ref = control.c2d(C, 0.1, method="tustin")
    np.testing.assert_allclose(nz / dz[0], ref.num[0][0] / ref.den[0][0][0], rtol=1e-12)
    np.testing.assert_allclose(dz / dz[0], ref.den[0][0] / ref.den[0][0][0], rtol=1e-12)


def test_unstable_sampled_loop_is_a_failure():
    # proportional gain far above the ultimate gain (about 6 for this plant): unstable, inf
    f = rivals.loop_figures(rivals.pi_controller(20.0, 0.1), REFERENCE_MODEL)
    assert not f.stable and f.load_iae == np.inf


def test_loop_figures_validation():
    C = rivals.pi_controller(1.0, 0.01)
    with pytest.raises(TypeError, match="plant must be an FOPDT"):
        rivals.loop_figures(C, control.tf([1.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match="whole number of samples"):
        rivals.loop_figures(C, FOPDT(1.7, 64.5, 6.05))


def test_tasks_hold_out_one_at_a_time_mismatch():
    t = rivals.lb600_tasks()
    assert t.tuning == (REFERENCE_MODEL,) and len(t.held_out) == 7
    gains = sorted({p.gain for p in t.held_out})
    assert gains == pytest.approx([1.7 / 1.25, 1.7, 1.7 * 1.25])
    assert sorted({p.delay for p in t.held_out}) == [5.0, 6.0, 7.0]


@pytest.fixture(scope="module")
def shipped():
    tuned, starts = rivals.load_rivals()
    comparison = rivals.rival_comparison(tuned=tuned["base"], starts=starts["base"])
    return tuned, starts, comparison, comparison.run()


@pytest.mark.slow
def test_shipped_comparison_equal_terms(shipped):
    tuned, starts, comparison, out = shipped
    # every candidate meets the same bounds: M_s and hf gain of the CDM design
    ref = rivals.loop_figures(rivals.cdm_controller(rivals.LB600_TAU), REFERENCE_MODEL)
    for c in comparison.candidates:
        f = rivals.loop_figures(c.make(out.params[c.name]), REFERENCE_MODEL)
        assert out.feasible[c.name]
        assert f.peak_sensitivity <= ref.peak_sensitivity and f.hf_gain <= ref.hf_gain
    # the rivals reach issue 33's independent optima (within 1 %: two optimisers, and the
    # issue prints three digits); the tuner starts at best_pid and cannot end worse
    pi = out.scores["PI"].values["load IAE"][0, 0]
    pid = out.scores["PID"].values["load IAE"][0, 0]
    assert pi == pytest.approx(2.96, rel=0.01) and pid == pytest.approx(2.40, rel=0.01)
    start = rivals.loop_figures(rivals.pid_controller(**starts["base"]["PID"]), REFERENCE_MODEL)
    assert pid <= start.load_iae
    # the verdict: CDM against the strongest rival (the PID), stated margin 5 %
    assert out.rival == "PID" and out.verdict.word == "pays"
    assert out.verdict.wins == out.verdict.n == 7


@pytest.mark.slow
def test_flips_no_noise_bound_flips(shipped):
    # issue 33: only a PID with about 9x the noise gain is faster (load IAE 1.67)
    tuned, starts, comparison, out = shipped
    changes = rivals.rival_changes(tuned, starts)
    flips = ct.flip_table(comparison, changes, base=out)
    # issue 29 item 4: the page's flips table (its frame and view, as the page calls them)
    frame = cdm.flips_frame(flips, comparison, changes)
    assert_printed(cdm.flips_view(frame), "cdm_flips")
    # a row's word is void exactly where CDM cannot meet that row's constraints; the base
    # row is the comparison on the page
    assert ((frame["verdict"] == "void") == ~frame["CDM feasible"]).all()
    assert frame.loc[0, "median gain"] == out.verdict.median
    rows = {r.change: r for r in flips.rows}
    assert rows["no noise bound"].flipped and rows["no noise bound"].verdict.word == "loses"
    assert not rows["wider mismatch"].flipped and not rows["PI as the rival"].flipped
    nb = rivals.loop_figures(rivals.pid_controller(**tuned["no noise bound"]["PID"]),
                             REFERENCE_MODEL)
    assert nb.load_iae == pytest.approx(1.67, rel=0.01)
    assert 8.0 < nb.hf_gain / comparison.problem.constraints[1].upper < 10.0
    # M_s <= 1.6 is out of CDM's reach on the order-2 Padé model: infeasible, flagged
    feasible = rivals.cdm_feasible(comparison, changes)
    assert not feasible["M_s ≤ 1.6"] and feasible["no noise bound"] and feasible["M_s ≤ 2.2"]


@pytest.mark.slow
def test_paper_plant_check():
    # issue 33: on the paper's plant CDM 0.317 against an optimised PID 0.296 at matched
    # M_s and hf gain (three printed digits; the PID is another optimiser's: 0.5 %)
    c = rivals.paper_plant_check()
    assert round(c.cdm_iae, 3) == 0.317 and c.pid_iae == pytest.approx(0.296, rel=5e-3)
    assert c.pid.ms <= c.peak_sensitivity * (1 + 1e-9) and c.pid.hf_gain <= c.hf_gain * (1 + 1e-9)
    assert c.verdict.word == "loses"


@pytest.mark.slow
def test_retuning_finds_the_shipped_parameters():
    # the shipped data is what the tuner finds: same budget and seed, deterministic
    tuned, starts = rivals.load_rivals()
    out = rivals.rival_comparison(starts=starts["base"]).run()
    for name, params in tuned["base"].items():
        assert out.params[name] == pytest.approx(params, rel=1e-9)
