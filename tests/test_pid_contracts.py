"""pid's transfer function at the ends of its range and its float/array contract (issue 15)."""

import math

import numpy as np
import pytest

from twostage.pid import DiscretePID, pid_transfer_function


@pytest.mark.parametrize("Td, N", [(0.0, None), (0.0, 10.0), (0.5, None), (0.5, 10.0)])
def test_a_slow_integral_keeps_its_integrator(Td, N):
    # C = K (1 + 1/(Ti s) + Td s/(1 + Td s/N)): any finite Ti puts a pole at s = 0 (integral
    # action, infinite DC gain), however slow; Ti = 1e14 puts its zero within 1e-14 of it,
    # which a cancellation tolerance (minreal) would remove
    C = pid_transfer_function(2.0, 1e14, Td, N=N)
    assert np.any(C.poles() == 0.0)
    w = 1e-16                      # |C(jw)| = K sqrt(1 + 1/(Ti w)^2) = 2 sqrt(1 + 1e4)
    assert abs(C(1j * w)) == pytest.approx(2.0 * math.hypot(1.0, 1.0 / (1e14 * w)), rel=1e-9)
    # and the formula holds at ordinary frequencies (rounding of the coefficient products)
    for w in (0.1, 1.0, 30.0):
        d = Td * 1j * w / (1.0 + (0.0 if N is None else Td * 1j * w / N))
        assert C(1j * w) == pytest.approx(2.0 * (1 + 1 / (1e14 * 1j * w) + d), rel=1e-12)


def test_pd_and_p_have_no_integrator():
    assert pid_transfer_function(3.0, math.inf, 0.5, N=4.0).poles().tolist() == [-8.0]
    assert pid_transfer_function(3.0, math.inf, 0.5).poles().size == 0
    assert pid_transfer_function(3.0, math.inf)(1j) == 3.0


def test_one_pid_returns_a_float_a_batch_an_array():
    pid = DiscretePID(2.0, 5.0, dt=0.1)
    u = pid(1.0, 0.0)
    assert type(u) is float and u == 2.0
    batch = DiscretePID(2.0, 5.0, dt=0.1)
    u = batch(np.array([1.0, 0.5]), np.zeros(2))
    assert isinstance(u, np.ndarray) and u.tolist() == [2.0, 1.0]
