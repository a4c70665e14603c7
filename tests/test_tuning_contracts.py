"""tuning's documented defaults and the SIMC integral-time cap (issue 15).

References: Skogestad (2003), Table 1 (SIMC: T_i = min{T, 4 (tau_c + L)}, tau_c = L by
default); Åström and Hägglund (2006), eq. 7.6 (AMIGO PID); Cohen and Coon (1953).
"""

import math

import numpy as np
import pytest

from twostage.tuning import FOPDT, amigo, cohen_coon, simc

LB600 = FOPDT(1.7, 64.5, 6.0)          # Obstawski (2013), eq. (5)


def _same(a, b):
    return (a.K, a.Ti, a.Td) == (b.K, b.Ti, b.Td)


def test_simc_integral_time_is_capped_at_four_times_tau_c_plus_l():
    # lag-dominant: T = 64.5 > 4 (6 + 6) = 48, so T_i = 48; the gain T / (K (tau_c + L))
    p = simc(LB600)
    assert p.Ti == pytest.approx(4.0 * (6.0 + 6.0), rel=1e-15)
    assert p.K == pytest.approx(64.5 / (1.7 * 12.0), rel=1e-15)
    # delay-dominant: T = 10 < 4 (6 + 6), so T_i = T
    assert simc(FOPDT(1.7, 10.0, 6.0)).Ti == 10.0
    # the cap moves with tau_c: 4 (2 + 6) = 32
    assert simc(LB600, tau_c=2.0).Ti == pytest.approx(32.0, rel=1e-15)


def test_rules_default_to_the_pid_row():
    # amigo and cohen_coon: controller="PID" by default (a derivative time > 0)
    for rule in (amigo, cohen_coon):
        p = rule(LB600)
        assert _same(p, rule(LB600, "PID")) and p.Td > 0
        assert not _same(p, rule(LB600, "PI"))
    # AMIGO PID, eq. 7.6: K_c = (0.2 + 0.45 T/L)/K
    assert amigo(LB600).K == pytest.approx((0.2 + 0.45 * 64.5 / 6.0) / 1.7, rel=1e-12)


def test_fopdt_step_response_defaults_to_a_unit_step_at_zero():
    # y(t) = K du (1 - exp(-(t - t_step - L)/T)) after t_step + L, 0 before
    t = np.array([0.0, 3.0, 6.0, 10.0, 70.5, 200.0])
    expected = 1.7 * np.where(t > 6.0, 1.0 - np.exp(-(t - 6.0) / 64.5), 0.0)
    np.testing.assert_allclose(LB600.step_response(t), expected, rtol=1e-14, atol=0)
    np.testing.assert_allclose(LB600.step_response(t, t_step=0.0, du=1.0), expected,
                               rtol=1e-14, atol=0)
    assert LB600.step_response(np.array([70.5]))[0] == pytest.approx(1.7 * (1 - math.exp(-1)))
