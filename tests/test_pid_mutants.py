"""Defaults of twostage.pid found unpinned by mutation testing.

The rules are the docstrings': default_tracking_time gives sqrt(Ti Td) for a PID and Ti/2 for
a PI (Td defaults to 0: a PI); DiscretePID(K, Ti, dt=...) is a PI (Td = 0 by default) and so
gets T_t = Ti/2. Ti = 9 separates the two rules (9/2 != sqrt(9 * 1)); values are exact.
"""

import math

from twostage.pid import DiscretePID, default_tracking_time


def test_default_tracking_time_of_a_pi_is_half_the_integral_time():
    assert default_tracking_time(9.0) == 4.5
    assert default_tracking_time(9.0, 4.0) == 6.0           # PID: sqrt(9 * 4)
    assert default_tracking_time(math.inf) == math.inf      # no integral action: no tracking


def test_discrete_pid_without_td_is_a_pi():
    pid = DiscretePID(2.0, 9.0, dt=0.1)
    assert pid.parameters.Td == 0.0 and pid.Tt == 4.5
    # no derivative: a measurement step changes u by -K dy only (plus the integral of e h/Ti)
    u0 = pid(0.0, 0.0)
    u1 = pid(0.0, 1.0)
    assert u0 == 0.0 and u1 == -2.0
