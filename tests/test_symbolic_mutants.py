"""NUMPY.pack keeps the components' dtype, as np.stack does (found by mutation testing).

pack is the fast stand-in for np.stack on the broadcast components (its comment): the same
values and the same dtype, so integer or boolean components stay integer or boolean and
complex ones keep their imaginary part.
"""

import numpy as np

from twostage.symbolic import NUMPY


def test_pack_is_np_stack_of_the_broadcast_components():
    for parts in [(np.array([1, 2]), 3), (np.array([True, False]), np.array([False, False])),
                  (1j, np.array([2.0, 3.0])), (np.arange(6).reshape(2, 3), 1.5)]:
        expected = np.stack(np.broadcast_arrays(*parts), axis=-1)
        out = NUMPY.pack(*parts)
        assert out.dtype == expected.dtype
        np.testing.assert_array_equal(out, expected)
