"""Edge tests of twostage.fuzzy found by mutation testing.

Each test checks a rule the docstrings state (error messages are matched by the argument
and the rule they name, house style).
"""

import math

import numpy as np
import pytest

from twostage.fuzzy import Membership, Partition, RuleBase, triangle, wang_mendel


def test_unknown_label_names_the_partition_or_says_this_partition():
    # Partition.index: "ValueError naming the known labels" and the partition (by name if
    # it has one)
    named = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="e")
    with pytest.raises(ValueError, match=r"'Z' is not a set of partition 'e'; known labels"):
        named.index("Z")
    unnamed = Partition.from_centres(("N", "P"), (-1.0, 1.0))
    with pytest.raises(ValueError, match=r"'Z' is not a set of this partition; known labels"):
        unnamed.index("Z")


def test_inputs_that_do_not_broadcast_are_named_by_their_shapes():
    e = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="e")
    rb = RuleBase([e, e], e, [["N", "P"], ["P", "N"]])
    with pytest.raises(ValueError,
                       match=r"inputs must broadcast together, got shapes \[\(2,\), \(3,\)\]"):
        rb(np.zeros(2), np.zeros(3))


def test_rule_table_of_three_inputs_has_the_last_input_as_columns():
    # rule_table: rows a MultiIndex over inputs 1 .. k-1, columns the sets of the last input
    a = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="a")
    b = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="b")
    c = Partition.from_centres(("L", "M", "H"), (-1.0, 0.0, 1.0), name="c")
    rb = RuleBase([a, b, c], c, np.zeros((2, 2, 3), dtype=int))
    table = rb.rule_table()
    assert table.columns.name == "c" and list(table.columns) == ["L", "M", "H"]
    assert list(table.index.names) == ["a", "b"] and table.shape == (4, 3)


def test_from_centres_keeps_the_given_centres_as_consequents():
    # the end shoulders of centres (1, 2, 3) have their plateau's point nearest zero at 1 and
    # 3 anyway, but a left shoulder's .centre is clip(0, -inf, 1) = 0: from_centres must pass
    # the peaks themselves ("centres: peaks of the sets")
    p = Partition.from_centres(("a", "b", "c"), (1.0, 2.0, 3.0))
    np.testing.assert_array_equal(p.centres, [1.0, 2.0, 3.0])
    assert p.sets[0].centre == 0.0                           # what a default would give
    with pytest.raises(TypeError, match=r"^centres must be array-like"):
        Partition.from_centres(("a", "b"), ["x", 1.0])


def test_a_single_string_is_one_label():
    p = Partition("ZE", triangle(-1.0, 0.0, 1.0))
    assert p.labels == ("ZE",) and len(p) == 1


def test_default_centres_are_floats():
    class Peak:
        """A vectorised membership with an integer .centre."""

        centre = 1

        def __call__(self, z):
            return np.clip(1.0 - np.abs(np.asarray(z, dtype=float) - 1.0), 0.0, 1.0)

    p = Partition(("one",), (Peak(),))
    assert p.centres.dtype == float and p.centres.tolist() == [1.0]


def test_an_example_outside_the_output_sets_names_y():
    # wang_mendel: "an example lying outside every set of some variable (naming it)";
    # an unnamed output is called y
    z = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="z")
    u = Partition(("A",), (triangle(-1.0, 0.0, 1.0),))
    with pytest.raises(ValueError, match=r"example 1 \(y = 5\.0\) lies outside every set of y"):
        wang_mendel([z], u, [0.0, 0.5], [0.0, 5.0])


def test_membership_corners_must_be_ordered_from_the_first():
    with pytest.raises(ValueError, match=r"corners must be four values a <= b <= c <= d"):
        Membership("trapezoid", (1.0, 0.0, 2.0, 3.0))          # a > b


def test_rule_base_stores_inputs_as_a_tuple_and_degrees_as_floats():
    # "`table` is stored as a read-only int array, `inputs` as a tuple"; degrees are floats
    # (with_rule sets a changed cell's degree to NaN, which an int array cannot hold)
    e = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="e")
    rb = RuleBase(e, e, ["P", "N"], degrees=[1, 1])
    assert rb.inputs == (e,) and isinstance(rb.inputs, tuple)
    assert rb.degrees.dtype == float and not rb.degrees.flags.writeable
    changed = rb.with_rule(("N",), "N")
    assert np.isnan(changed.degrees[0]) and changed.degrees[1] == 1.0


def test_nan_gives_nan_when_only_a_vertical_edge_meets_an_open_side():
    # "NaN entries give NaN": a set of corners (a, a, c, inf) (vertical rise, open on the
    # right) or (-inf, b, d, d) has no edge that carries z, so NaN must be restored (it
    # gave 0 before this was fixed)
    for corners in [(0.0, 0.0, 1.0, math.inf), (-math.inf, 0.0, 1.0, 1.0)]:
        mu = Membership("trapezoid", corners)
        out = mu(np.array([np.nan, 0.5]))
        assert math.isnan(out[0]) and out[1] == 1.0


def test_a_scalar_gives_a_float():
    out = triangle(0.0, 1.0, 2.0)(0.5)
    assert type(out) is float and out == 0.5


def test_memberships_ignore_underflow_whatever_the_callers_errstate():
    # a tiny (z - a) / (b - a) underflows to a subnormal: the membership is still computed
    with np.errstate(all="raise"):
        assert 0.0 < triangle(0.0, 3.0, 6.0)(1e-320) < 1e-300


def test_at_most_twenty_six_inputs():
    # one einsum letter per input: 26 inputs are allowed, 27 are not
    one = Partition(("A",), (triangle(-1.0, 0.0, 1.0),))
    rb = RuleBase([one] * 26, one, np.zeros((1,) * 26, dtype=int))
    assert len(rb.inputs) == 26 and rb(*([0.0] * 26)) == 0.0
    with pytest.raises(ValueError, match=r"inputs: at most 26 inputs, got 27"):
        RuleBase([one] * 27, one, np.zeros((1,) * 27, dtype=int))


def test_the_table_is_a_read_only_copy_and_default_a_float():
    # "`table` is stored as a read-only int array": the caller's array is neither frozen
    # nor shared
    e = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="e")
    table = np.array([1, 0])
    rb = RuleBase([e], e, table, default=3)
    assert table.flags.writeable and not rb.table.flags.writeable
    table[0] = 0
    assert rb.table.tolist() == [1, 0]
    assert type(rb.default) is float and rb.default == 3.0


def test_an_empty_label_table_fails_the_shape_check():
    e = Partition.from_centres(("N", "P"), (-1.0, 1.0), name="e")
    with pytest.raises(ValueError, match=r"table must have shape \(2,\)"):
        RuleBase([e], e, np.array([], dtype=str))
