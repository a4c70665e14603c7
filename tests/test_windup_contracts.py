"""stabilise_ar's default radius is the unit circle (docstring; issue 15)."""

import numpy as np

from twostage.windup.method import stabilise_ar


def test_stabilise_ar_defaults_to_the_unit_circle():
    # z^2 - 2.5 z + 1 = (z - 2)(z - 0.5): the root 2 moves onto |z| = 1, 0.5 stays, so the
    # result is (z - 1)(z - 0.5) = z^2 - 1.5 z + 0.5, i.e. a = (1.5, -0.5)
    np.testing.assert_allclose(stabilise_ar([2.5, -1.0]), [1.5, -0.5], rtol=0, atol=1e-12)
    # z^2 - 3 z + 2 = (z - 1)(z - 2): a radius of 2 keeps both roots; the default radius 1
    # moves the root 2 onto 1, giving (z - 1)^2 = z^2 - 2 z + 1
    np.testing.assert_allclose(stabilise_ar([3.0, -2.0]), [2.0, -1.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(stabilise_ar([3.0, -2.0], radius=2.0), [3.0, -2.0],
                               rtol=0, atol=1e-12)
