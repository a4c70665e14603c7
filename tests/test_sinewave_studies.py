"""Tests of the sine-wave chapter's studies and figures that the page calls.

Reference data
==============

=====================================  ==================================  ====================
quantity                               value                               source
=====================================  ==================================  ====================
relay point magnitude K_c |G(jω̂)|      1 (ratio of fundamentals)          Åström & Hägglund
                                                                           1984, describing fn.
relay point phase                      -180° + asin(ε/a) + ω̂ h            same, plus the
                                                                           sampled relay's delay
"100 % steady-state accuracy"          steady error < 1e-6 V after the     paper Sec. 6, Fig. 7
                                       load step
robust stability (43)                  holds for both designs              paper Table 1 case
=====================================  ==================================  ====================
"""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from printed import assert_printed
from twostage import sinewave
from twostage.pid import DiscretePID, PIDParameters
from twostage.simulate import simulate_loop
from twostage.sinewave import identification, studies
from twostage.sinewave._lti import experiment_plant


@pytest.fixture(scope="module")
def campaign():
    return sinewave.identification_campaign(omega_ratio=0.5, noise_std=0.01, seed=0)


@pytest.fixture(scope="module")
def designs(campaign):
    return {pm: sinewave.robust_pid(campaign.points, campaign.omega, pm) for pm in (50.0, 70.0)}


@pytest.mark.slow
def test_relay_accuracy_table(campaign):
    G = sinewave.motor_model("medium")
    clean = sinewave.relay_experiment(G, setpoint=4.0, amplitude=4.8, t_final=30.0,
                                      bias=sinewave.operating_input(4.0))
    table = sinewave.relay_accuracy(G, {"clean": clean, "noisy": campaign.relay})
    assert list(table.index) == ["exact (model)", "clean", "noisy"]
    exact = table.loc["exact (model)"]
    assert exact["ω_c error (%)"] == 0.0 and exact["K_c |G(jω̂)|"] == 1.0
    # each test measures a true point: magnitude right to 1 % without noise (harmonics),
    # 4.2 % measured with noise and hysteresis (allow 5 %); phase as predicted by the
    # describing function with hysteresis and the one-sample lag to 1.5°
    assert table.loc["clean", "K_c |G(jω̂)|"] == pytest.approx(1.0, abs=0.01)
    assert table.loc["noisy", "K_c |G(jω̂)|"] == pytest.approx(1.0, abs=0.05)
    np.testing.assert_allclose(table["arg G(jω̂) (deg)"], table["predicted (deg)"], atol=1.5)
    assert table.loc["clean", "ω_c (rad/s)"] == clean.omega_c
    with pytest.raises(TypeError, match=r"tests\['x'\] must be a RelayExperiment"):
        sinewave.relay_accuracy(G, {"x": 1.0})


@pytest.mark.slow
def test_spread_limit_brackets_the_loss_of_43():
    r = sinewave.spread_limit(50.0, low=1.0, high=12.0, tol=0.05)
    assert not r.circles.robust
    assert sinewave.spread_study(r.spread - 0.05, phase_margin=50.0).circles.robust
    # a larger phi_M tolerates a wider spread
    assert sinewave.spread_limit(70.0, tol=0.05).spread > r.spread
    with pytest.raises(ValueError, match="must hold at low"):
        sinewave.spread_limit(50.0, low=8.0, high=12.0)
    with pytest.raises(ValueError, match="tol must be positive"):
        sinewave.spread_limit(50.0, tol=0.0)


@pytest.mark.slow
def test_plot_robust_designs(designs):
    plants = [sinewave.motor_model(z) for z in sinewave.LOADS]
    axes = sinewave.plot_robust_designs(designs, plants)
    assert len(axes) == 2
    assert [ax.get_title() for ax in axes] == ["φ_M = 50°, δ0 = 50°", "φ_M = 70°, δ0 = 70°"]
    plt.close("all")


@pytest.mark.slow
def test_plot_comparison_runs():
    cmp = sinewave.compare_designs({"a": sinewave.robust_pid([0.3 - 0.5j, 0.2 - 0.45j],
                                                             1.0, 50.0).pid},
                                   loads=("minimum",), t_final=80.0, load_time=40.0)
    axes = sinewave.plot_comparison_runs(cmp, ["a"], loads=("minimum",))
    assert axes.shape == (2, 2) and axes[0, 0].get_title() == "a"
    plt.close("all")


@pytest.mark.slow
def test_book_comparison_claims(campaign, designs):
    # the chapter's Fig. 7 comparison: every loop stable, no steady error after the load
    zn = sinewave.ziegler_nichols_pid(campaign.relay.critical_gain, campaign.relay.period)
    exact = campaign.crossover
    zn_exact = sinewave.ziegler_nichols_pid(exact.critical_gain, exact.period)
    # the page's call, its labels too (the tables below print them)
    comparison = sinewave.compare_designs({"sine, φ_M = 50°": designs[50.0].pid,
                                           "sine, φ_M = 70°": designs[70.0].pid,
                                           "ZN from relay": zn, "ZN, exact K_c and T_c": zn_exact})
    table = comparison.table
    assert (table["steady error (V)"] < 1e-6).all(), table["steady error (V)"].max()
    assert table["stable"].all() and (table["encirclements"] == 0).all()
    assert all(d.circles.robust for d in designs.values())            # condition (43)
    # issue 29 item 4: the page's three tables of this comparison, at its rounding
    by_load = table.set_index(["design", "load"])
    assert_printed(by_load[["PM (deg)", "GM", "PM sampled (deg)", "GM sampled", "max |S|",
                            "stable"]].round(2).style, "sinewave_margins")
    assert_printed(by_load[["overshoot (%)", "load dip (V)", "settling (s)", "saturated"]]
                   .round(2).style, "sinewave_time_domain")
    assert_printed(comparison.worst_case().rename(columns={
        "PM (deg)": "PM (°)", "PM sampled (deg)": "PM samp. (°)", "GM sampled": "GM samp.",
        "overshoot (%)": "OS (%)", "load dip (V)": "dip (V)"}).round(3).style, "sinewave_worst")


@pytest.mark.slow
def test_the_pages_setpoint_weighting_table_prints_the_pinned_numbers(designs):
    # issue 29 item 4: the page's call on the page's 50° design (this module's fixture is the
    # page's campaign and designs), at the page's rounding, against tests/printed_tables/;
    # the oracle on issue 33's overshoots is test_sinewave_rivals (a 6-digit copy of K, T_i, T_d)
    weighting = sinewave.setpoint_weighting(designs[50.0].pid, (1.0, 0.5, 0.3))
    assert_printed(weighting.round(3).style, "sinewave_setpoint_weighting")


@pytest.mark.slow
@pytest.mark.parametrize("kwargs", [
    {},                                                        # the page's Fig. 7 runs
    {"pid": (12.0, 0.5, 0.12)},                                # ZN-like: hits the ±10 V limits
    {"b": 0.3, "derivative_on": "error", "load": "maximum"},
    {"noise_std": 0.02, "seed": 4, "load": 2.5},
    {"pid": (12.0, 0.5, 0.12), "u_limits": None, "load": "minimum"},
    {"pid": (1.5, float("inf"), 0.0)},                         # P only: no integral update
])
def test_speed_loop_fast_path_is_simulate_loop_bit_for_bit(kwargs):
    # speed_loop runs the loop on Python floats (studies._pid_loop) for speed; the defining
    # property is identity with the general simulate_loop + DiscretePID, to the last bit
    # (np.array_equal, no tolerance), saturated or not, with noise, either derivative
    kwargs = dict(kwargs)
    pid = PIDParameters(*kwargs.pop("pid", (3.0, 1.6, 0.4)))
    load, u_limits = kwargs.pop("load", "medium"), kwargs.pop("u_limits", (-10.0, 10.0))
    noise_std, seed = kwargs.pop("noise_std", 0.0), kwargs.pop("seed", None)
    controller = DiscretePID(pid, dt=0.01, N=10.0, u_limits=u_limits, **kwargs)
    args = (sinewave.motor_model(load), controller, 30.0)
    run = {"dt": 0.01, "reference": lambda t: 1.0 if t >= 1.0 else 0.0,
           "disturbance": lambda t: 0.5 if t >= 20.0 else 0.0, "disturbance_channel": "plant",
           "u_limits": u_limits, "noise_std": noise_std, "seed": seed}
    fast, slow = studies._pid_loop(*args, **run), simulate_loop(*args, **run)
    for name in ("t", "r", "y", "y_measured", "v", "u", "d", "x"):
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.shape == b.shape and np.array_equal(a, b), name
    assert fast.dt == slow.dt
    if u_limits is not None and "b" not in kwargs and pid.K == 12.0:
        assert np.any(np.abs(slow.u) == 10.0)                  # the case really saturates


@pytest.mark.slow
@pytest.mark.parametrize("case", [
    {"plant": "medium"},                                       # the campaign's sine tests
    {"plant": "maximum", "noise_std": 0.05, "seed": 3, "disturbance": 0.2},
    {"plant": "one input", "noise_std": 0.01, "seed": 1, "disturbance": 0.3},
])
def test_sine_experiment_fast_path_is_simulate_loop_bit_for_bit(case):
    # sine_experiment runs its open loop on Python floats (identification._open_loop) for
    # speed; the defining property is identity with simulate_loop, to the last bit
    # (np.array_equal, no tolerance), on both disturbance channels, with noise
    case = dict(case)
    name = case.pop("plant")
    G = sinewave.motor_model("medium")[0, 0] if name == "one input" else sinewave.motor_model(name)
    sys, channel, u_ss = experiment_plant(G, 1.5, case.get("disturbance", 0.0))
    x0 = np.linalg.solve(np.asarray(sys.A), -np.asarray(sys.B) @ u_ss)
    args = (sys, lambda r, y: r, 12.0)
    run = {"dt": 0.01, "reference": lambda t: 1.5 + 2.0 * np.sin(3.0 * t),
           "disturbance": case.get("disturbance", 0.0), "disturbance_channel": channel,
           "x0": x0, "noise_std": case.get("noise_std", 0.0), "seed": case.get("seed")}
    fast, slow = identification._open_loop(*args, **run), simulate_loop(*args, **run)
    assert channel == ("input" if name == "one input" else "plant")
    for attr in ("t", "r", "y", "y_measured", "v", "u", "d", "x"):
        a, b = getattr(fast, attr), getattr(slow, attr)
        assert a.shape == b.shape and np.array_equal(a, b), attr
