"""Edge tests of twostage.fuzzy found by mutation testing.

Each test checks a rule the docstrings state (error messages are matched by the argument
and the rule they name, house style).
"""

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
