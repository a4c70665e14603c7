"""Tests of the CDM standard form and loop analysis that a mutation run found unpinned (issue 15).

Each test asserts what `twostage.cdm._standard` or `twostage.cdm._analysis` promises (a
docstring rule, a paper equation, a defining property), not a snapshot of today's output.

References:

- the Routh-Hurwitz theorem in exact rational arithmetic (`_hurwitz_exact` below: every
  float is a rational, so the verdict on the given coefficients is exact, no tolerance);
- degree 2: a s^2 + b s + c is Hurwitz iff a, b, c are non-zero with one sign;
- time scaling: p(s) Hurwitz iff p(s / tau) Hurwitz (the roots scale by tau), and the CDM
  target P_T(s; tau) = P_T(tau s; 1) (Giernacki eq. 10), so its verdict depends on gamma
  only (Manabe);
- Giernacki Sec. 3: t_s = 4 s gives tau = 1.6 s with the divisor 2.5 of eq. (4).
"""

from fractions import Fraction

import control
import numpy as np
import pytest

from twostage import cdm


def _hurwitz_exact(p):
    """Routh-Hurwitz in exact rational arithmetic: True iff the first column is all > 0."""
    p = [Fraction(float(c)) for c in p]
    while p[0] == 0:
        p = p[1:]
    if p[0] < 0:
        p = [-c for c in p]
    upper, lower = p[0::2], p[1::2]
    lower += [Fraction(0)] * (len(upper) - len(lower))
    for _ in range(len(p) - 1):                   # rows s^(n-1) .. s^0
        if lower[0] <= 0:
            return False
        upper, lower = lower, [(lower[0] * u - upper[0] * w) / lower[0]
                               for u, w in zip(upper[1:] + [0], lower[1:] + [0], strict=True)]
    return True


# --- routh_hurwitz --------------------------------------------------------------------------

@pytest.mark.parametrize("p, expected", [
    ([1.0, 2.0, 1.0], True),                      # (s + 1)^2
    ([1.0, 2.0, 3.0, 1.0], True),                 # a_2 a_1 = 6 > a_3 a_0 = 1
    ([1.0, 1.0, 2.0, 8.0], False),                # a_2 a_1 = 2 < a_3 a_0 = 8
    ([1.0, -1.0, 1.0], False),                    # roots (1 +- j sqrt 3) / 2
    ([2.0, 1.0], True),                           # degree 1: root -1/2
])
@pytest.mark.parametrize("k", [1e-200, 1e200, -1e200, -3.0])
def test_routh_hurwitz_ignores_a_constant_factor(p, expected, k):
    # k p has the roots of p; 1e+-200 take the coefficients near the ends of the float range
    assert _hurwitz_exact(p) is expected
    assert cdm.routh_hurwitz(np.multiply(k, p)) is expected


@pytest.mark.parametrize("gamma, expected", [
    ([2.5, 2.0, 2.0, 2.0], True),                 # Manabe's standard form, n = 5
    ([2.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0], True),  # n = 8
    ([1.5, 1.5, 1.5], True),                      # n = 4: gamma_2 = 1.5 > gamma_2* = 4/3
    ([4.5, 0.92, 1.67, 2.5], False),              # test_cdm: a root pair at Re = +0.0032
])
def test_routh_hurwitz_verdict_does_not_depend_on_the_time_scale(gamma, expected):
    # tau from 1e-30 to 1e30: the coefficients a_0 tau^i / prod(...) span up to 240 decades
    assert _hurwitz_exact(cdm.target_polynomial(1.0, gamma)) is expected
    for tau in 10.0 ** np.arange(-30, 31, 2):
        for a0 in (1.0, 1e-7, 1e7):
            assert cdm.routh_hurwitz(cdm.target_polynomial(tau, gamma, a0=a0)) is expected, tau


@pytest.mark.parametrize("p, expected", [
    ([1.0, 1e13, 1.0], True),                     # roots -1e13 and -1e-13
    ([1.0, 1e160, 1.0], True),                    # roots -1e160 and -1e-160
    ([-1.0, -1e160, -1.0], True),
    ([1.0, -1e13, 1.0], False),
    ([1.0, 1e13, -1.0], False),
])
def test_routh_hurwitz_second_degree_is_the_sign_rule(p, expected):
    assert _hurwitz_exact(p) is expected
    assert cdm.routh_hurwitz(p) is expected


@pytest.mark.parametrize("p", [
    # roots -1e8, -4.9e-9 +- 0.1j, -4.9e-11 +- 1e-3j (numpy.roots); the later rows of the
    # Routh array are small beside the first two
    [1.0, 1e8, 1.0, 1e6, 1e-4, 1.0],
    # a_2 a_1 = 1e400 > a_3 a_0: products of two coefficients overflow unless scaled first
    [1.0, 1e200, 1e200, 1.0],
])
def test_routh_hurwitz_wide_coefficients(p):
    assert _hurwitz_exact(p)                      # (numpy.roots returns a 0 for the cubic)
    assert cdm.routh_hurwitz(p) is True


def test_routh_hurwitz_roots_twelve_decades_apart():
    # (s^2 + 1e6 s + 1e12)(s^2 + 1e-6 s + 1e-12) + O(1) terms: numpy.roots gives two pairs with
    # damping ratio 0.5 at |s| = 1e6 and 1e-6. The balanced leading coefficient is 1e-12 of
    # the s^2 coefficient: a relative zero test on row s^n called this "not stable" (bug)
    p = [1.0, 1e6, 1e12, 1e6, 1.0]
    assert _hurwitz_exact(p)
    assert np.max(np.roots(p).real) < 0
    assert cdm.routh_hurwitz(p) is True


@pytest.mark.parametrize("p", [[1.0, 2.0, 0.0], [1.0, 3.0, 2.0, 0.0], [3.0, 0.0]])
def test_routh_hurwitz_root_at_the_origin(p):
    # a_0 = 0 with every other coefficient positive: a root at s = 0, not stable
    assert not _hurwitz_exact(p)
    assert cdm.routh_hurwitz(p) is False


# --- tau_from_settling_time, target_polynomial ----------------------------------------------

def test_tau_from_settling_time_default_ratio_is_the_papers():
    # Giernacki Sec. 3: t_s = 4 s, tau = t_s / 2.5 = 1.6 s (eq. 4); the default is 2.5
    assert cdm.tau_from_settling_time(4.0) == pytest.approx(1.6, rel=1e-15)   # one rounding


@pytest.mark.parametrize("gamma", [[], [2.5], [2.5, 2.0, 2.0]])
def test_target_polynomial_low_coefficients(gamma):
    # eq. (10): P_T = a_0 [... + tau s + 1], whatever gamma
    p = cdm.target_polynomial(3.0, gamma, a0=2.0)
    assert p[-2:].tolist() == [6.0, 2.0] and p.size == len(gamma) + 2


# --- closed_loop_rhp_roots, pade_check ------------------------------------------------------

@pytest.mark.parametrize("delay", np.linspace(0.05, 3.0, 60))
def test_rhp_count_with_a_fourth_degree_b(delay):
    # C = 0.9 (s+1)^4, G = 1/(s+1)^5: Q = (s+1)^4 (s + 1 + 0.9 e^{-Ls}). On s = jw,
    # |jw + 1| >= 1 > 0.9 = |0.9 e^{-jwL}|, so the factor never reaches the imaginary axis
    # for any L, and at L = 0 its root is -1.9: no right-half-plane root for every delay.
    # deg b = 4: the end correction must use b(j w_top), where |b/a| <= 0.1 was checked
    C = control.tf(0.9 * np.poly([-1.0] * 4), [1.0])
    G = control.tf([1.0], np.poly([-1.0] * 5))
    assert cdm.closed_loop_rhp_roots(C, G, delay=delay) == 0


def test_pade_check_default_horizon_is_ten_tau():
    # order 1, tau = 16 s on LB600 with a 6 s delay, sampled at dt = 6 s: the sampled loop's
    # deviation from the model still grows after 10 tau, so the horizon shows in the result
    plant = control.tf([1.7], [64.5, 1.0])                   # Obstawski eq. (5)
    m = cdm.pade_model(plant, 6.0, order=1)
    d = cdm.design(m.model, tau=16.0)
    ten = cdm.pade_check(m, d, dt=6.0, t_final=160.0)
    assert cdm.pade_check(m, d, dt=6.0, t_final=176.0).max_deviation > ten.max_deviation
    assert cdm.pade_check(m, d, dt=6.0).max_deviation == ten.max_deviation


def test_routh_hurwitz_working_precision_boundary_is_inclusive():
    # docstring: an entry of rows s^{n-1} .. s^1 WITHIN 1e-12 times the largest entry of its
    # row or the row above counts as zero. s^2 + eps s + 1: row s^1 is [eps], the row above
    # [1, 1], so eps = 1e-12 sits exactly on the rule (zero: not stable) and 2e-12 is past it
    assert cdm.routh_hurwitz([1.0, 1e-12, 1.0]) is False
    assert cdm.routh_hurwitz([1.0, 2e-12, 1.0]) is True
