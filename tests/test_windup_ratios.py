"""Tests of the windup ratio study and the robustness scenarios over the seed ensemble (issue 23).

Reference data
==============

=============================================  =====================================  ==========
check                                          expected                               source
=============================================  =====================================  ==========
scoring window at every layer ratio            t >= 80 s; the AR layer's first        issue 23
                                               prediction at the first evaluation     (equal
                                               at or after 80 s                       warm-ups)
prediction horizon at every ratio              about 80 s: |H m h - 80| <= m h / 2    the chapter
slow bias gain at ratio m                      g = m h / 40 s (40 s time constant)    the rule of
                                                                                      BIAS_GAIN
ratio 10 of the ratio study                    the ensemble study's own runs          the paper's
                                                                                      ratio
AR layer at a ratio, in the batch              = compare() of that record alone       batching
AR fitted on member 2 only, on member 2        = the nominal layer (the same fit on   its
                                               the same training record)              definition
counts "k of N"                                = direct counts over the records       issue 23
AR iteration                                   d(k) = sum_i a_i d(k-i), the same      (windup-ar)
                                               sums as np.sum per step, to the bit
=============================================  =====================================  ==========
"""

import math

import numpy as np
import pytest

from twostage.windup import compare, ensemble, model, studies
from twostage.windup.method import predict_ar

T_FINAL = 200.0            # short records: the window 80 .. 200 s still holds saturations


@pytest.fixture(scope="module")
def small_study():
    return ensemble.ensemble_study(2, tt_sweep=(), leads=(), bias_sweep=(), t_final=T_FINAL)


@pytest.fixture(scope="module")
def ratios(small_study):
    return ensemble.ratio_study(small_study, ratios=(3, 5, 10), t_final=T_FINAL)


@pytest.mark.slow
def test_ratio_study_one_window_and_equal_warm_ups(ratios):
    assert ratios.t_start == model.WARMUP and ratios.n_draws == 2
    for m in ratios.ratios:
        period = m * model.DT
        # the warm-up is t_start whatever the ratio: the first prediction is at the layer's
        # first evaluation k m h >= t_start (80.4 s at m = 3, where 80 s is no multiple)
        want = math.ceil(model.WARMUP / period - 1e-9) * period
        assert ratios.first_prediction[m] == pytest.approx(want, abs=1e-9)   # k * DT round-off
        assert model.WARMUP <= ratios.first_prediction[m] < model.WARMUP + period
        assert abs(ratios.horizons[m] * period - ensemble.HORIZON_TIME) <= period / 2
        assert ratios.bias_gains[m] == pytest.approx(period / 40.0, rel=1e-12)
        for s in (ratios.two_stage[m], ratios.slow_bias[m]):
            assert s.mse.shape == s.mean_error.shape == (2, 6)
            assert np.all(np.isfinite(s.mse)) and np.all(s.mse > 0)
        assert ratios.orders[m].shape == (2, 6) and ratios.orders[m].min() >= 1
    assert ratios.bias_gains[10] == studies.BIAS_GAIN           # the rule at the paper's 2 s


@pytest.mark.slow
def test_ratio_ten_is_the_ensemble_study(small_study, ratios):
    # reused: the very runs of the study
    assert ratios.two_stage[10] is small_study.scores["two_stage"]
    assert ratios.anti_windup is small_study.scores["anti_windup"]
    # and a fresh run at ratio 10 (horizon 40, gain 0.05) is the same computation: the same
    # batch of records and the same operations, so the same bits
    fresh = ensemble.ratio_study(ratios=(10,), n_draws=2, t_final=T_FINAL)
    for name in ("two_stage", "slow_bias"):
        np.testing.assert_array_equal(getattr(fresh, name)[10].mse,
                                      small_study.scores[name].mse)
    np.testing.assert_array_equal(fresh.anti_windup.mean_error,
                                  small_study.scores["anti_windup"].mean_error)


@pytest.mark.slow
def test_ratio_study_entry_equals_a_direct_run(ratios):
    d = model.disturbance_ensemble(2, t_final=T_FINAL)[1, 4]           # draw 1, member 4
    tr = model.disturbance_ensemble(2, record="training", t_final=T_FINAL)[1, 4]
    run = compare(d, training=tr, every=3, horizon=ratios.horizons[3],
                  bias_gain=ratios.bias_gains[3], loops=("two_stage", "slow_bias"))
    # the batch zero-pads the AR coefficients to a common order: round-off only
    assert ratios.two_stage[3].mse[1, 4] == pytest.approx(run["two_stage"].mse, abs=1e-9)
    assert ratios.two_stage[3].mean_error[1, 4] == pytest.approx(run["two_stage"].mean_error,
                                                                 abs=1e-9)
    assert ratios.slow_bias[3].mse[1, 4] == pytest.approx(run["slow_bias"].mse, abs=1e-12)
    assert run["two_stage"].t_start == run["slow_bias"].t_start == model.WARMUP


@pytest.mark.slow
def test_ratio_table_counts_are_direct_counts(ratios):
    table = ensemble.ratio_table(ratios)
    assert list(table.columns[:2]) == ["layer period", "loop"]
    assert table.iloc[-1]["loop"] == "anti-windup alone"
    assert len(table) == 2 * len(ratios.ratios) + 1
    row = table.iloc[0]                                      # m = 3, the AR layer
    assert row["layer period"] == "0.6\u00a0s\u00a0(m\u00a0=\u00a03)"
    assert row["loop"] == "AR layer"
    two, aw = ratios.two_stage[3], ratios.anti_windup
    assert row["records below anti-windup (of 12): MSE / |ē|"] == \
        f"{int((two.mse < aw.mse).sum())}\u00a0/\u00a0{int((two.abs_error < aw.abs_error).sum())}"
    x = two.family("mse")
    assert row["MSE"] == f"{x.mean():.4f}\u00a0±\u00a0{np.std(x, ddof=1):.4f}"


def test_ratio_study_argument_checks():
    with pytest.raises(ValueError, match="ratios must be >= 2"):
        ensemble.ratio_study(ratios=(1,), n_draws=1, t_final=100.0)
    with pytest.raises(ValueError, match="ratios must hold distinct sampling ratios"):
        ensemble.ratio_study(ratios=(5, 5), n_draws=1, t_final=100.0)
    with pytest.raises(TypeError, match="ratios must be an integer"):
        ensemble.ratio_study(ratios=(2.5,), n_draws=1, t_final=100.0)
    with pytest.raises(TypeError, match="study must be an EnsembleStudy"):
        ensemble.ratio_study("study")


@pytest.fixture(scope="module")
def robust(small_study):
    # the shared AR model from member 2 (A = 0.9, T = 40 s), whose layer corrects within
    # the short window (on member 0 it may never switch on, and any model would do)
    return ensemble.robustness_study(small_study, t_final=T_FINAL, source=2)


@pytest.mark.slow
def test_robustness_scenarios_over_the_ensemble(small_study, robust):
    labels = list(robust.scenarios)
    assert labels[0] == "nominal" and len(labels) == 8       # nominal + 7 scenarios
    assert {"model K_p -20 %, observer d", "model K_p +20 %, measured d",
            "model K_p exact, measured d", "white component, std 0.05"} <= set(labels)
    for label, sc in robust.scenarios.items():
        assert sc["two_stage"].mse.shape == (2, 6), label
        if not label.startswith("white"):          # the disturbance is unchanged: nominal AW
            assert sc["anti_windup"] is small_study.scores["anti_windup"]
    noisy = robust.scenarios["white component, std 0.05"]["anti_windup"]
    assert not np.array_equal(noisy.mse, small_study.scores["anti_windup"].mse)
    assert robust.noisy_orders.shape == (2, 6)
    assert all(len(runs) == 6 for runs in robust.family.values())          # draw 0 only
    # fitted on member 2 only: on member 2 itself it is the nominal layer (the same fit on
    # the same training record of each draw); the batch pads to another common order:
    # round-off only. (A noise-free sum of sinusoids is AR(6) with coefficients set by the
    # frequencies alone, so the fits of the draws, whose phases differ, nearly coincide.)
    one = robust.scenarios["AR fitted on A = 0.9, T = 40 s only"]["two_stage"]
    nominal = small_study.scores["two_stage"]
    np.testing.assert_allclose(one.mse[:, 2], nominal.mse[:, 2], rtol=0, atol=1e-9)
    assert not np.allclose(one.mse[:, [0, 1, 3, 4, 5]], nominal.mse[:, [0, 1, 3, 4, 5]])
    # not vacuous: the layer acts on member 2 (its MSE differs from anti-windup's)
    assert np.all(np.abs(nominal.mse[:, 2] - small_study.scores["anti_windup"].mse[:, 2]) > 1e-3)


@pytest.mark.slow
def test_robustness_records_are_draw_major_and_match_direct_runs(robust):
    # record 6 j + i is draw j of member i: draw 1, member 2 with K_p 20 % low, measured d
    d = model.disturbance_ensemble(2, t_final=T_FINAL)[1, 2]
    tr = model.disturbance_ensemble(2, record="training", t_final=T_FINAL)[1, 2]
    run = compare(d, training=tr, model_gain=0.8 * model.PLANT.gain, estimate="measured",
                  loops=("two_stage",))["two_stage"]
    s = robust.scenarios["model K_p -20 %, measured d"]["two_stage"]
    assert s.mean_error[1, 2] == pytest.approx(run.mean_error, abs=1e-9)   # padding round-off


@pytest.mark.slow
def test_robustness_table_counts(robust):
    table = ensemble.robustness_table(robust).set_index("scenario")
    assert table.attrs["n_records"] == 12
    for label, sc in robust.scenarios.items():
        lower = sc["two_stage"].abs_error < sc["anti_windup"].abs_error
        assert table.attrs["counts"][label] == int(lower.sum())
        assert table.loc[label, "records with |ē| below anti-windup (of 12)"] == int(lower.sum())
        k = lower.sum(axis=1)                                   # per seed ensemble, of 6
        assert table.loc[label, "of 6 per draw"] == \
            f"{int(np.median(k))} ({k.min()}–{k.max()})"
        assert table.attrs["aw_mse"][label] == pytest.approx(
            sc["anti_windup"].mse.mean(), rel=1e-12)       # the mean of family means
    x = robust.scenarios["model K_p +20 %, observer d"]["two_stage"].family("mean_error")
    assert table.loc["model K_p +20 %, observer d", "mean error"] == \
        f"{x.mean():+.4f}\u00a0±\u00a0{np.std(x, ddof=1):.4f}"


def test_robustness_argument_checks():
    with pytest.raises(ValueError, match="source must index a family member"):
        studies.robustness_runs(source=6, t_final=100.0)
    with pytest.raises(ValueError, match="gain_error must be < 1"):
        studies.robustness_runs(gain_error=1.0, t_final=100.0)
    with pytest.raises(ValueError, match="n_draws must be >= 1"):
        studies.robustness_runs(n_draws=0, t_final=100.0)
    with pytest.raises(TypeError, match="study must be an EnsembleStudy"):
        ensemble.robustness_study([])


def test_predict_ar_is_the_recursion_to_the_bit():
    # eq. (windup-ar): each step is sum_i a_i d(k - i), newest first; the buffer version must
    # give the very sums of np.sum over a fresh window per step (no reordering)
    rng = np.random.default_rng(7)
    for p in (1, 3, 8, 9, 20):
        a = rng.normal(size=(5, p)) * 0.3
        h = rng.normal(size=(5, p + 4))
        window = h[:, -p:][:, ::-1].copy()
        want = np.empty((5, 30))
        for j in range(30):
            want[:, j] = np.sum(a * window, axis=-1)
            window = np.concatenate([want[:, j:j + 1], window[:, :-1]], axis=1)
        np.testing.assert_array_equal(predict_ar(a, h, 30), want)
        np.testing.assert_array_equal(predict_ar(a[0], h[0], 30), want[0])
        np.testing.assert_array_equal(predict_ar(a[0], h, 30)[1:2],       # shared coefficients
                                      predict_ar(a[0], h[1:2], 30))
