"""The metrics' one-record / batch contract (module docstring of twostage.metrics; issue 15).

A record y of shape (n,) gives a float; a batch of shape (B, n) gives one value per record,
each equal to the value of that record alone.
"""

import math

import numpy as np
import pytest

from twostage.metrics import overshoot, settling_time, total_variation

T = np.linspace(0.0, 10.0, 201)
# three different step responses to 1: overshoots 0, 0.2 and 0.05 at different times
RECORDS = np.array([
    1.0 - np.exp(-T),
    1.0 - np.exp(-T) * (np.cos(2.0 * T) + 0.5 * np.sin(2.0 * T)),
    np.minimum(1.05, T / 2.0) - np.where(T > 4.0, 0.05, 0.0),
])


def test_one_record_gives_a_float():
    for y in RECORDS:
        for value in (settling_time(T, y, 1.0), overshoot(T, y, 1.0), total_variation(y)):
            assert type(value) is float


def test_a_batch_gives_each_record_its_own_value():
    ts, os_, tv = settling_time(T, RECORDS, 1.0), overshoot(T, RECORDS, 1.0), \
        total_variation(RECORDS)
    for values in (ts, os_, tv):
        assert isinstance(values, np.ndarray) and values.shape == (3,)
    for k, y in enumerate(RECORDS):
        assert ts[k] == settling_time(T, y, 1.0)
        assert os_[k] == overshoot(T, y, 1.0)
        assert tv[k] == total_variation(y)
    # the records really differ, so a value pooled over the batch would show
    assert len(set(os_)) == 3 and len(set(ts)) == 3
    # the ramp to 1.05 (t = 2.1 s) held there until 4 s: 5 % overshoot, settled (2 % band)
    # once it is back at 1, at the first sample after 4 s
    assert os_[2] == pytest.approx(0.05, abs=1e-12)
    assert ts[2] == pytest.approx(T[np.argmax(T > 4.0)], abs=1e-12)
    # a record that never settles gives inf in its own entry only
    never = np.vstack([RECORDS[0], np.zeros_like(T)])
    np.testing.assert_array_equal(settling_time(T, never, 1.0),
                                  [settling_time(T, RECORDS[0], 1.0), math.inf])
