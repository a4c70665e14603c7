"""Tests of twostage.cdm's chapter studies and their figures (the logic the page calls).

Reference data
==============

=======================================  ===================  ==================================
quantity                                 value                source
=======================================  ===================  ==================================
Lipatov–Sokolov boundary, n = 5,         x^2 = 0.4655712...   x^3 + x = 1 (derivation: equal
equal lambda_i                                                lambda_i; the book's claim)
paper design (printed)                   eqs. 4, 14–21        Giernacki, Sec. 3
census of 4000 polynomials (seed 1)      867 / 2448 / 685     our run (regression: the book
                                         / 0 / 0              prints it), contradictions = 0 is
                                                              the claim
CDM on the LB600 model                   0 % overshoot        the book's comparison (Sec.
                                                              "Beyond the paper")
=======================================  ===================  ==================================
"""

import control
import matplotlib.pyplot as plt
import numpy as np
import pytest

from printed import assert_printed
from twostage import cdm
from twostage.identification import REFERENCE_MODEL

X_REAL = float(np.roots([1.0, 0.0, 1.0, -1.0])[2].real)       # the real root of x^3 + x = 1


def test_lipatov_sokolov_boundary_is_the_sharp_constant():
    # bisection to rtol 1e-10 on c: the boundary lambda agrees with x^2 to that precision
    x2 = X_REAL ** 2
    assert cdm.lipatov_sokolov_boundary() == pytest.approx(x2, rel=1e-9)
    assert cdm.lipatov_sokolov_boundary(0.5) == pytest.approx(x2, rel=1e-9)
    with pytest.raises(ValueError, match="bracket"):
        cdm.lipatov_sokolov_boundary(low=2.2, high=2.3)
    with pytest.raises(ValueError, match="a must be positive"):
        cdm.lipatov_sokolov_boundary(0.0)


def test_stability_census_never_contradicts_the_roots():
    c = cdm.stability_census(300, seed=5)
    assert c.sufficient_stable + c.sufficient_unstable + c.grey_zone == 300
    assert c.contradictions == 0 and c.manabe_112_contradicted == 0
    assert min(c.sufficient_stable, c.sufficient_unstable, c.grey_zone) > 0
    table = c.table()
    assert list(table.index) == ["300 random polynomials"]
    assert table.loc["300 random polynomials", "grey zone"] == c.grey_zone


@pytest.mark.slow
def test_stability_census_of_the_book():
    c = cdm.stability_census(4000, seed=1)
    counts = (c.sufficient_stable, c.sufficient_unstable, c.grey_zone, c.contradictions,
              c.manabe_112_contradicted)
    assert counts == (867, 2448, 685, 0, 0)


@pytest.mark.parametrize("kwargs, match", [
    ({"n": 0}, "n must be"), ({"degrees": (5, 4)}, "degrees must be"),
    ({"degrees": (2, 4)}, "degrees must be"), ({"gamma_range": (3.0, 1.0)}, "gamma_range must"),
])
def test_stability_census_checks_its_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cdm.stability_census(**kwargs)


def test_paper_comparison_reproduces_every_printed_cell():
    d = cdm.design(cdm.paper_plant(), settling_time=4.0)
    table = cdm.paper_comparison(d)
    ours = table["this book (rounded as printed)"]
    for q in ("τ (eq. 4)", "P_T (eq. 18)", "A (eq. 19)", "B (eq. 20)", "F (eq. 21)"):
        assert ours[q] == table.loc[q, "paper"], q
    assert ours["γ* (eq. 15)"] == "[0.5, 0.9, 0.5]"
    with pytest.raises(TypeError, match="d must be a CDMDesign"):
        cdm.paper_comparison("design")


def test_format_polynomial():
    assert cdm.format_polynomial([1.0, 0.0, 2.5], [0, 0, 1]) == "1 s^2 + 2.5"
    assert cdm.format_polynomial([0.5, 1.25], [1, 2]) == "0.5 s + 1.25"
    with pytest.raises(ValueError, match="one precision per coefficient"):
        cdm.format_polynomial([1.0, 2.0], [1])


@pytest.mark.slow
def test_saturated_runs_wind_up_only_without_the_loop():
    G = cdm.paper_plant()
    loop = cdm.tau_for_saturation(G, u_max=1.5)
    runs = cdm.saturated_runs(G, {"fast": 0.6, "loop": loop.tau}, u_max=1.5)
    fast, slow = runs["fast"], runs["loop"]
    assert np.max(np.abs(fast.u)) == pytest.approx(1.5)       # the limit is applied ...
    assert np.max(np.abs(fast.v)) > 10.0                      # ... to a request far beyond it
    assert np.max(np.abs(fast.y[-200:] - 1.0)) > 1.0          # wound-up oscillation
    # the loop's tau: the linear peak equals u_max (1e-3 bisection); sampling adds ~1 %
    assert np.max(np.abs(slow.v)) < 1.5 * 1.02
    assert np.max(np.abs(slow.y[-200:] - 1.0)) < 1e-6         # settled
    axes = cdm.plot_saturated_runs(runs, u_max=1.5)
    assert len(axes[0].lines) == 2 and axes[1].get_ylabel() == "applied u"
    with pytest.raises(ValueError, match="u_max must be positive"):
        cdm.saturated_runs(G, {"x": 1.0}, u_max=0.0)


@pytest.mark.slow
def test_lb600_comparison():
    lb = cdm.lb600_comparison()
    table = lb.table()
    assert list(table.index) == ["CDM (τ = 20 s, Padé 2)", "Ziegler-Nichols PID",
                                 "Cohen-Coon PID", "AMIGO PID", "LB600 autotune (ZN) PID"]
    cdm_run, zn = lb.run("CDM (τ = 20 s, Padé 2)"), lb.run("Ziegler-Nichols PID")
    assert cdm_run.overshoot < 0.1 and zn.overshoot > 50.0          # the book's claims
    assert cdm_run.margins.gain_margin > 1.5 * zn.margins.gain_margin
    assert table["stable"].all()
    # issue 29 item 4: the page's two tables (its call: these defaults), every printed cell
    split = cdm.comparison_tables(table)
    assert_printed(split.performance, "cdm_lb600_performance")
    assert_printed(split.robustness, "cdm_lb600_robustness")
    # the autotuner's ZN gain equals the true model's: both errors share one factor
    assert lb.autotune_pid.K == pytest.approx(1.2 * 64.5 / (1.7 * 6.0), rel=0.01)   # 1.2 T/(k L)
    axes = cdm.plot_delay_runs(lb.runs[:4], u_range=(-4, 14))
    assert len(axes[0].lines) == 4 and axes[1].get_ylim() == (-4.0, 14.0)
    with pytest.raises(KeyError, match="no controller"):
        lb.run("PI")
    with pytest.raises(TypeError, match="model must be an FOPDT"):
        cdm.lb600_comparison(cdm.paper_plant())
    plt.close("all")


@pytest.mark.slow
def test_gamma_sweep_follows_the_explorer():
    # the table behind the gamma_2 explorer text: faster and oscillatory towards the limit
    # gamma_2* = 0.9, no overshoot at the standard form 2, a small one above it
    t = cdm.gamma_sweep((0.95, 2.0, 3.0), t_final=80.0, n=4000)
    assert list(t.index) == [0.95, 2.0, 3.0]
    assert t.loc[0.95, "γ_2/γ_2*"] == pytest.approx(0.95 / 0.9)
    assert t.loc[0.95, "settling 2 % (s)"] > 5 * t.loc[2.0, "settling 2 % (s)"]
    assert t.loc[2.0, "overshoot (%)"] < 0.05 < 0.5 < t.loc[3.0, "overshoot (%)"]   # 0.016, 0.80
    with pytest.raises(ValueError, match="unstable loop"):
        cdm.gamma_sweep((0.5,))
    with pytest.raises(ValueError, match="index must be one of 1..3"):
        cdm.gamma_sweep((2.0,), index=4)


@pytest.mark.slow
def test_pade_table_carries_ms_and_the_guard():
    # step 9 on the LB600 model (the chapter's table): each row is pade_check's, M_s with
    # the exact delay; "passed" is the guard plus the 5 % deviation
    t = cdm.pade_table(taus=(20.0, 30.0))
    for (order, tau), row in t.iterrows():
        m = cdm.pade_model(REFERENCE_MODEL.rational_part(), 6.0, order=order)
        chk = cdm.pade_check(m, cdm.design(m.model, tau=tau))
        assert row["M_s"] == chk.peak_sensitivity and row["passed"] == chk.ok
    # issue 33: order 2 passes at 20 s (M_s 1.96) and not at 30 s (M_s 2.01, RHP zero)
    assert t.loc[(2, 20.0), "passed"] and not t.loc[(2, 30.0), "passed"]
    assert round(t.loc[(2, 30.0), "M_s"], 2) == 2.01
    # order 1 is stable at both, but never within M_s <= 2; order 3 passes at both
    assert t.loc[1, "stable"].all() and (t.loc[1, "M_s"] > cdm.MS_MAX).all()
    assert t.loc[3, "passed"].all()
    with pytest.raises(TypeError, match="model must be an FOPDT"):
        cdm.pade_table(control.tf([1.0], [1.0, 1.0]))


@pytest.mark.slow
def test_tau_rule_table():
    # issue 33: M_s 1.96 / 1.93 / 2.01 / 3.03 / 15.7, a RHP zero from 30 s, the loop
    # sampled at 0.1 s diverging at 60 s; the control peak falls monotonically (the rule's aim)
    t = cdm.tau_rule()
    assert t["M_s"].round(2).tolist()[:4] == [1.96, 1.93, 2.01, 3.03]
    assert round(t.loc[60.0, "M_s"], 1) == 15.7
    assert (t["RHP zeros"] != "–").tolist() == [False, False, True, True, True]
    assert t.loc[60.0, "RHP poles"] != "–" and t.loc[40.0, "RHP poles"] == "–"
    assert t.loc[60.0, "sampled loop"] == "diverges"
    assert t["sampled loop"].iloc[:4].str.startswith("follows").all()
    # issue 29 item 4: the page's table (its call: these defaults, its view)
    assert_printed(cdm.tau_rule_view(t), "cdm_tau_rule")
    assert np.all(np.diff(t["max |u|"]) < 0)
    assert t["guard passes"].tolist() == [True, True, False, False, False]
    with pytest.raises(TypeError, match="model must be an FOPDT"):
        cdm.tau_rule(control.tf([1.0], [1.0, 1.0]))
