"""FOPDT.transfer_function with a Padé delay, found unpinned by mutation testing.

A first-order Padé approximant of e^{-Ls} is (1 - Ls/2) / (1 + Ls/2): it adds a pole at
s = -2/L and a zero at s = +2/L. Only a zero delay returns the rational part alone; L = 1
must get the approximant too. Tolerance 1e-12: roots of small polynomials.
"""

import numpy as np

from twostage.tuning import FOPDT


def test_pade_delay_of_one_second():
    G = FOPDT(gain=2.0, time_constant=4.0, delay=1.0).transfer_function(pade_order=1)
    np.testing.assert_allclose(np.sort(G.poles().real), [-2.0, -0.25], rtol=0, atol=1e-12)
    np.testing.assert_allclose(G.zeros().real, [2.0], rtol=0, atol=1e-12)
    assert float(G.dcgain()) == 2.0
    no_delay = FOPDT(gain=2.0, time_constant=4.0).transfer_function(pade_order=1)
    np.testing.assert_allclose(no_delay.poles().real, [-0.25], rtol=0, atol=1e-12)
