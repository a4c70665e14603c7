"""Tests of twostage.fuzzy: memberships, partitions, rule bases, Wang–Mendel learning.

Reference data and where it comes from

=========================  ==========================================================
quantity                   source
=========================  ==========================================================
truck partitions           Wang & Mendel (1992), truck backer-upper example, as the
                           truck chapter uses them:
                           x: trap[0 0 1.5 7], tri[4 7 10], tri[9 10 11],
                           tri[10 13 16], trap[13 18.5 20 20];
                           phi: tri[-115 -65 -15], [-45 0 45], [15 52.5 90],
                           [80 90 100], [90 127.5 165], [135 180 225], [195 245 295];
                           theta: tri[-60 -40 -20], [-33 -20 -7], [-14 -7 0],
                           [-4 0 4], [0 7 14], [7 20 33], [20 40 60]
membership values          by hand from the piecewise-linear definitions; the
                           chosen points give dyadic fractions (0, 1/2, 1), so the
                           float results are exact and compared with ==
centre average             by hand with fractions.Fraction (e.g. 25/19 below)
learned rule table         known by construction: pairs at the set centres carry
                           the table's output centre (degree 1); off-centre pairs
                           with other outputs must lose their conflicts (Step 4)
=========================  ==========================================================
"""

import math
from fractions import Fraction

import numpy as np
import pandas as pd
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from twostage.fuzzy import (
    Membership,
    Partition,
    RuleBase,
    left_shoulder,
    right_shoulder,
    trapezoid,
    triangle,
    wang_mendel,
)

EPS = np.finfo(float).eps

X_SETS = {"S2": (0, 0, 1.5, 7), "S1": (4, 7, 10), "CE": (9, 10, 11), "B1": (10, 13, 16),
          "B2": (13, 18.5, 20, 20)}
PHI_SETS = {"S3": (-115, -65, -15), "S2": (-45, 0, 45), "S1": (15, 52.5, 90),
            "CE": (80, 90, 100), "B1": (90, 127.5, 165), "B2": (135, 180, 225),
            "B3": (195, 245, 295)}
THETA_SETS = {"S3": (-60, -40, -20), "S2": (-33, -20, -7), "S1": (-14, -7, 0),
              "CE": (-4, 0, 4), "B1": (0, 7, 14), "B2": (7, 20, 33), "B3": (20, 40, 60)}


def _partition(sets, name):
    make = {3: triangle, 4: trapezoid}
    return Partition(tuple(sets), tuple(make[len(p)](*p) for p in sets.values()), name=name)


X_PART = _partition(X_SETS, "x")
PHI_PART = _partition(PHI_SETS, "phi")
THETA_PART = _partition(THETA_SETS, "theta")

# A rule table for the truck grid, known by construction (rows x S2..B2, columns
# phi S3..B3, entries theta set indices); every output set occurs.
TRUE_TABLE = np.array([[6, 6, 5, 4, 3, 2, 1],
                       [6, 5, 4, 3, 2, 1, 0],
                       [5, 4, 3, 4, 3, 2, 1],
                       [6, 5, 4, 3, 2, 1, 0],
                       [5, 4, 3, 2, 1, 0, 0]])


# --------------------------------------------------------------------------- memberships


def test_triangle_exact_values_at_and_between_breakpoints():
    mu = triangle(4, 7, 10)
    z = [3, 4, 5.5, 7, 8.5, 10, 11]
    # exact: (z - a)/(b - a) with these numbers is 0, 1/2 or 1
    np.testing.assert_array_equal(mu(z), [0, 0, 0.5, 1, 0.5, 0, 0])
    assert mu.centre == 7.0
    assert mu(7) == 1.0 and isinstance(mu(7), float)


def test_trapezoid_with_vertical_edges_is_a_boundary_shoulder():
    s2 = trapezoid(*X_SETS["S2"])
    np.testing.assert_array_equal(s2([-1e-9, 0, 0.75, 1.5, 4.25, 7, 8]),
                                  [0, 1, 1, 1, 0.5, 0, 0])
    b2 = trapezoid(*X_SETS["B2"])
    np.testing.assert_array_equal(b2([13, 15.75, 18.5, 19, 20, 20 + 1e-9]),
                                  [0, 0.5, 1, 1, 1, 0])
    # Wang & Mendel's centre: the point of smallest |z| where mu = 1 (Step 5)
    assert (s2.centre, b2.centre) == (0.0, 18.5)
    assert trapezoid(-3, -2, -1, 5).centre == -1.0
    assert trapezoid(-3, -2, 2, 5).centre == 0.0


def test_shoulders_stay_at_one_outside():
    left, right = left_shoulder(0, 2), right_shoulder(0, 2)
    z = np.array([-math.inf, -5, 0, 1, 2, 3, math.inf])
    np.testing.assert_array_equal(left(z), [1, 1, 1, 0.5, 0, 0, 0])
    np.testing.assert_array_equal(right(z), [0, 0, 0, 0.5, 1, 1, 1])
    assert (left.centre, right.centre) == (0.0, 2.0)
    assert left.support == (-math.inf, 2.0)
    assert repr(left) == "left_shoulder(0.0, 2.0)"
    assert repr(triangle(1, 2, 3)) == "triangle(1.0, 2.0, 3.0)"


@pytest.mark.parametrize("mu", [triangle(0, 1, 2), trapezoid(0, 0, 1, 3), left_shoulder(0, 1),
                                right_shoulder(0, 1), trapezoid(0, 0, 1, 1)])
def test_memberships_are_vectorised_and_propagate_nan(mu):
    rng = np.random.default_rng(1)
    z = rng.uniform(-1, 3, size=(2, 3, 4))
    out = mu(z)
    assert isinstance(out, np.ndarray) and out.shape == (2, 3, 4)
    np.testing.assert_array_equal(out, np.vectorize(mu)(z))   # same as element by element
    assert np.all((out >= 0) & (out <= 1))
    assert math.isnan(mu(math.nan))
    assert mu([]).shape == (0,)


@pytest.mark.parametrize("mu", [triangle(0, 1, 2), trapezoid(0, 0, 1, 3), left_shoulder(0, 1),
                                right_shoulder(0, 1), trapezoid(0, 0, 1, 1), triangle(-1, 0, 0),
                                Membership("trapezoid", (-math.inf, -math.inf, math.inf,
                                                         math.inf))])
def test_one_float_gives_the_array_paths_value_to_the_bit(mu):
    # a float takes a faster path (supervisors call a membership at every sample): the
    # defining property is the array path's value, sign of zero included (bytes equal)
    z = [-0.0, 0.0, 1.0, 2.0, 3.0, -1.0, 0.5, 1e-300, -5e-324, math.inf, -math.inf, 1e308]
    z += np.random.default_rng(2).uniform(-2, 4, 200).tolist()
    for x in z:
        one, ref = mu(x), mu(np.asarray(x))
        assert type(one) is float and type(mu(np.float64(x))) is float
        assert np.float64(one).tobytes() == np.float64(ref).tobytes(), x


@pytest.mark.parametrize("make, args, match", [
    (triangle, (5, 3, 10), "triangle needs a <= b <= c: b must be >= a"),
    (triangle, (0, 5, 4), "triangle needs a <= b <= c: c must be >= b"),
    (triangle, (1, 1, 1), "triangle: c must be > a"),
    (triangle, (0, math.inf, 1), "triangle: b must be finite"),
    (triangle, (0, math.nan, 1), "b must not be NaN"),
    (trapezoid, (0, 2, 1, 3), "trapezoid needs a <= b <= c <= d: c must be >= b"),
    (trapezoid, (0, 1, 2, 1.5), "trapezoid needs a <= b <= c <= d: d must be >= c"),
    (trapezoid, (2, 1, 3, 4), "trapezoid needs a <= b <= c <= d: b must be >= a"),
    (trapezoid, (1, 1, 1, 1), "trapezoid: d must be > a"),
    (left_shoulder, (2, 1), "left_shoulder needs a <= b: b must be >= a"),
    (left_shoulder, (1, 1), "left_shoulder: b must be > a"),
    (right_shoulder, (1, 1), "right_shoulder: b must be > a"),
])
def test_bad_breakpoints_name_the_argument(make, args, match):
    with pytest.raises(ValueError, match=match):
        make(*args)


def test_breakpoints_must_be_real():
    with pytest.raises(TypeError, match="a must be a real number"):
        triangle("0", 1, 2)


# --------------------------------------------------------------------------- partitions


def test_triangles_through_neighbouring_centres_form_a_partition_of_unity():
    centres = THETA_PART.centres                     # -40 -20 -7 0 7 20 40
    by_hand = Partition(tuple("abcdefg"), (left_shoulder(-40, -20),)
                        + tuple(triangle(*centres[i - 1:i + 2]) for i in range(1, 6))
                        + (right_shoulder(20, 40),))
    z = np.concatenate([np.linspace(-80, 80, 2001), centres])
    for p in (by_hand, Partition.from_centres(tuple("abcdefg"), centres)):
        total = p.memberships(z).sum(axis=0)
        # two neighbouring ramps (z-a)/(b-a) + (c-z)/(c-b): a few roundings of
        # values <= 1, so the sum is 1 to within 4 eps
        np.testing.assert_allclose(total, 1.0, rtol=0, atol=4 * EPS)
    mirrored = Partition.from_centres(("a", "b", "c"), (0, 1, 3), shoulders=False)
    assert repr(mirrored.sets[0]) == "triangle(-1.0, 0.0, 1.0)"
    assert repr(mirrored.sets[2]) == "triangle(1.0, 3.0, 5.0)"
    np.testing.assert_allclose(mirrored.memberships(np.linspace(0, 3, 31)).sum(0), 1.0,
                               atol=4 * EPS)


def test_truck_partitions_cover_their_domains():
    # Between consecutive breakpoints every membership is linear and so is either
    # identically zero or positive in the open interval: checking the breakpoints,
    # the midpoints and a dense grid makes "some mu > 0" an exact check.
    for part, sets, lo, hi in ((X_PART, X_SETS, 0, 20), (PHI_PART, PHI_SETS, -90, 270)):
        knots = np.unique([p for s in sets.values() for p in s if lo <= p <= hi] + [lo, hi])
        z = np.concatenate([knots, (knots[1:] + knots[:-1]) / 2, np.linspace(lo, hi, 3601)])
        assert part.memberships(z).max(axis=0).min() > 0, part.name
    assert len(X_PART) == 5 and len(PHI_PART) == 7 and len(THETA_PART) == 7
    np.testing.assert_array_equal(THETA_PART.centres, [-40, -20, -7, 0, 7, 20, 40])
    np.testing.assert_array_equal(X_PART.centres, [0, 7, 10, 13, 18.5])
    assert X_PART.memberships(np.zeros((4, 3))).shape == (5, 4, 3)


def test_partition_with_plain_callables_needs_centres():
    p = Partition(("lo", "hi"), (lambda z: np.clip(1 - z, 0, 1), lambda z: np.clip(z, 0, 1)),
                  centres=(0, 1))
    np.testing.assert_array_equal(p.memberships([0.25, 2]), [[0.75, 0], [0.25, 1]])
    with pytest.raises(ValueError, match="centres must be given"):
        Partition(("lo",), (lambda z: z,))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"labels": (), "sets": ()}, ValueError, "labels must name at least one set"),
    ({"labels": ("a", "a"), "sets": (triangle(0, 1, 2),) * 2}, ValueError, "distinct"),
    ({"labels": ("a", ""), "sets": (triangle(0, 1, 2),) * 2}, TypeError, "non-empty strings"),
    ({"labels": ("a", "b"), "sets": (triangle(0, 1, 2),)}, ValueError, "one membership per"),
    ({"labels": ("a",), "sets": (3.0,)}, TypeError, "sets must be callables"),
    ({"labels": ("a",), "sets": (triangle(0, 1, 2),), "centres": (1, 2)}, ValueError,
     "centres must have 1 elements"),
    ({"labels": ("a",), "sets": (triangle(0, 1, 2),), "name": 3}, TypeError, "name must be"),
])
def test_bad_partitions_raise(kwargs, error, match):
    with pytest.raises(error, match=match):
        Partition(**kwargs)


def test_partition_index_and_from_centres_errors():
    assert X_PART.index("CE") == 2
    with pytest.raises(ValueError, match="label 'ZZ' is not a set of partition 'x'"):
        X_PART.index("ZZ")
    with pytest.raises(ValueError, match="strictly increasing"):
        Partition.from_centres(("a", "b"), (1, 1))


# --------------------------------------------------------------------------- rule base


def _truck_rules(table=TRUE_TABLE, **kwargs):
    return RuleBase((X_PART, PHI_PART), THETA_PART, table, **kwargs)


def test_single_firing_rule_returns_its_centre():
    rb = _truck_rules()
    # x = 10 and phi = 90 are the peaks of CE/CE and the feet of every neighbour:
    # only cell (CE, CE) fires, with weight 1, so the output is its centre exactly
    assert rb(10.0, 90.0) == THETA_PART.centres[TRUE_TABLE[2, 3]] == 7.0
    w = rb.firing(10.0, 90.0)
    assert w.shape == (5, 7) and w[2, 3] == 1 and w.sum() == 1
    # off the peaks, with a single rule in the table: y = (c w)/w, three roundings
    one = np.full((5, 7), -1)
    one[1, 2] = 5
    y = _truck_rules(one)(8.2, 60.1)
    np.testing.assert_allclose(y, 20.0, rtol=4 * EPS)


def test_two_rules_give_the_hand_computed_weighted_average():
    # x = 8.5: only S1 (1/2). phi = 95: CE (1/2) and B1 (5/37.5 = 2/15).
    # w(S1, CE) = 1/4 -> B1 (7), w(S1, B1) = 1/15 -> S2 (-20)
    table = np.full((5, 7), -1)
    table[1, 3], table[1, 4] = 4, 1
    w1, w2 = Fraction(1, 4), Fraction(1, 15)
    expected = (w1 * 7 + w2 * -20) / (w1 + w2)
    assert expected == Fraction(25, 19)
    y = _truck_rules(table)(8.5, 95.0)
    # a handful of roundings on numbers of order 10: 1e-14 relative is generous
    np.testing.assert_allclose(y, float(expected), rtol=1e-14)
    w = _truck_rules(table).firing(8.5, 95.0)
    np.testing.assert_allclose(w[1, 3:5], [1 / 4, 1 / 15], rtol=2 * EPS)
    # one-input version: z = 0.25 between peaks 0 and 1 -> 3/4 and 1/4, exact
    z = Partition.from_centres(("a", "b", "c"), (0, 1, 2))
    assert RuleBase([z], THETA_PART, [0, 5, 3])(0.25) == 0.75 * -40 + 0.25 * 20


def test_batch_evaluation_equals_pointwise_and_broadcasts():
    rng = np.random.default_rng(7)
    table = rng.integers(-1, 7, size=(5, 7))
    rb = _truck_rules(table, default=0.0)
    x, phi = rng.uniform(0, 20, 3000), rng.uniform(-90, 270, 3000)
    y = rb(x, phi)
    assert y.shape == (3000,)
    pointwise = np.array([rb(float(a), float(b)) for a, b in zip(x[:50], phi[:50],
                                                                  strict=True)])
    # the same arithmetic on one sample: equal to rounding (different contraction order
    # inside BLAS), 1e-12 absolute on outputs of at most 40
    np.testing.assert_allclose(y[:50], pointwise, rtol=0, atol=1e-12)
    assert rb(x.reshape(30, 100), phi.reshape(30, 100)).shape == (30, 100)
    assert rb(x[:4, None], phi[None, :6]).shape == (4, 6)
    assert rb.firing(x[:4, None], phi[None, :6]).shape == (5, 7, 4, 6)
    assert math.isnan(rb(math.nan, 90.0))


def test_no_rule_fires_returns_default_or_names_the_inputs():
    x = np.array([10.0, 25.0, 30.0])
    phi = np.array([90.0, 90.0, 90.0])
    np.testing.assert_array_equal(_truck_rules(default=-1.5)(x, phi), [7.0, -1.5, -1.5])
    with pytest.raises(ValueError, match=r"no rule fires at x=25\.0, phi=90\.0 \(2 of 3"):
        _truck_rules()(x, phi)
    # inside the domain but in a cell without a rule: the same rule applies
    empty = TRUE_TABLE.copy()
    empty[2, 3] = -1
    with pytest.raises(ValueError, match="no rule fires at x=10.0, phi=90.0"):
        _truck_rules(empty)(10.0, 90.0)
    assert _truck_rules(empty, default=3.0)(10.0, 90.0) == 3.0
    z = Partition.from_centres(("a", "b"), (0, 1))
    with pytest.raises(ValueError, match="no rule fires at z1=0.0"):
        RuleBase([z], z, [-1, 1])(0.0)


def test_rule_table_has_the_set_labels_and_blanks():
    table = TRUE_TABLE.copy()
    table[0, 0] = -1
    df = _truck_rules(table).rule_table()
    assert isinstance(df, pd.DataFrame) and df.shape == (5, 7)
    assert list(df.index) == list(X_SETS) and list(df.columns) == list(PHI_SETS)
    assert (df.index.name, df.columns.name) == ("x", "phi")
    assert df.loc["S2", "S3"] == "" and df.loc["CE", "CE"] == "B1"
    assert df.T.loc["B3", "B2"] == "S3"                      # phi down the rows
    # labels in, labels out
    again = _truck_rules(df.to_numpy())
    np.testing.assert_array_equal(again.table, table)
    z = Partition.from_centres(("a", "b", "c"), (0, 1, 2), name="w")
    three = RuleBase((X_PART, PHI_PART, z), THETA_PART, np.zeros((5, 7, 3), dtype=int))
    df3 = three.rule_table()
    assert df3.shape == (35, 3) and df3.index.names == ["x", "phi"]
    with pytest.raises(ValueError, match="degrees is None"):
        three.degree_table()


def test_with_rule_returns_a_new_rule_base():
    rb = _truck_rules()
    new = rb.with_rule(("CE", "CE"), "B3")
    assert new.table[2, 3] == 6 and rb.table[2, 3] == 4      # the original is unchanged
    assert new.with_rule((2, 3), 0).table[2, 3] == 0
    assert new.with_rule(("CE", 3), "").table[2, 3] == -1
    assert new.with_rule((2, 3), None).table[2, 3] == -1
    assert new(10.0, 90.0) == 40.0
    with pytest.raises(ValueError, match="read-only"):
        rb.table[0, 0] = 1
    with pytest.raises(ValueError, match="one entry per input"):
        rb.with_rule(("CE",), "B3")
    with pytest.raises(ValueError, match=r"cell\[1\] must be a label"):
        rb.with_rule(("CE", 7), "B3")
    with pytest.raises(ValueError, match="label 'XX' is not a set of partition 'x'"):
        rb.with_rule(("XX", "CE"), "B3")
    with pytest.raises(ValueError, match="rule must be an output label"):
        rb.with_rule(("CE", "CE"), 7)


@pytest.mark.parametrize("table, error, match", [
    (np.zeros((5, 6), dtype=int), ValueError, r"table must have shape \(5, 7\)"),
    (np.full((5, 7), 7), ValueError, r"entries must lie in \[-1, 6\]"),
    (np.full((5, 7), -2), ValueError, r"entries must lie in \[-1, 6\]"),
    (np.zeros((5, 7)), TypeError, "table must hold output set indices"),
    (np.full((5, 7), "ZZ"), ValueError, r"labels \['ZZ'\] that are not output sets"),
])
def test_bad_tables_raise(table, error, match):
    with pytest.raises(error, match=match):
        _truck_rules(table)


def test_bad_rule_base_arguments_raise():
    with pytest.raises(TypeError, match="inputs\\[1\\] must be a Partition"):
        RuleBase((X_PART, "phi"), THETA_PART, TRUE_TABLE)
    with pytest.raises(ValueError, match="at least one Partition"):
        RuleBase((), THETA_PART, [])
    with pytest.raises(TypeError, match="output must be a Partition"):
        RuleBase((X_PART, PHI_PART), None, TRUE_TABLE)
    with pytest.raises(TypeError, match="default must be a real number"):
        _truck_rules(default="zero")
    with pytest.raises(ValueError, match="degrees must have the table's shape"):
        _truck_rules(degrees=np.ones(3))
    rb = _truck_rules()
    with pytest.raises(TypeError, match="2 input\\(s\\), got 1 argument"):
        rb(1.0)
    with pytest.raises(ValueError, match="inputs must broadcast together"):
        rb(np.ones(3), np.ones(4))


# --------------------------------------------------------------------------- Wang–Mendel


def _examples_by_construction():
    """Pairs at every set centre (degree 1) plus off-centre pairs that must lose."""
    xc, pc, tc = X_PART.centres, PHI_PART.centres, THETA_PART.centres
    grid = [(xc[i], pc[j], tc[TRUE_TABLE[i, j]]) for i in range(5) for j in range(7)]
    # Conflicting pairs in cells (S1, CE) and (B1, B2), placed BEFORE the centre pairs
    # (so "first wins" would fail) and after them (so "last wins" would fail).
    # x = 8.5: mu_S1 = 1/2; phi = 90: mu_CE = 1; y = 10: mu_B1 = 4/7 -> D = 2/7
    before = [(8.5, 90.0, 10.0)]
    # x = 14.5: mu_B1 = 1/2 (B2: 0.27); phi = 190: mu_B2 = 7/9 (B3: 0); y = -40 (S3)
    after = [(14.5, 190.0, -40.0)]
    return np.array(before + grid + after)


def test_wang_mendel_recovers_a_table_known_by_construction():
    data = _examples_by_construction()
    rb = wang_mendel((X_PART, PHI_PART), THETA_PART, data[:, :2], data[:, 2])
    np.testing.assert_array_equal(rb.table, TRUE_TABLE)
    np.testing.assert_array_equal(rb.degrees, np.ones((5, 7)))     # every winner at centres
    df = rb.rule_table()
    labels = np.array(THETA_PART.labels)[TRUE_TABLE]
    np.testing.assert_array_equal(df.to_numpy(), labels)
    # the rule base reproduces y at the centres exactly (one cell fires there)
    np.testing.assert_array_equal(rb(data[1:-1, 0], data[1:-1, 1]), data[1:-1, 2])
    assert rb.degree_table().shape == (5, 7)


def test_wang_mendel_conflicts_resolved_by_degree():
    # only the two off-centre pairs and a weaker rival in one cell
    X = np.array([[8.5, 90.0], [14.5, 190.0], [7.75, 88.0]])
    y = np.array([10.0, -40.0, -20.0])
    rb = wang_mendel((X_PART, PHI_PART), THETA_PART, X, y)
    expected = np.full((5, 7), -1)
    expected[1, 3] = THETA_PART.index("S2")      # (7.75, 88): 3/4 * 4/5 * 1 = 0.6 > 2/7
    expected[3, 5] = THETA_PART.index("S3")      # (14.5, 190): 1/2 * 7/9 * 1
    np.testing.assert_array_equal(rb.table, expected)
    # degrees by hand; three products of numbers <= 1: 4 eps relative
    deg = np.full((5, 7), np.nan)
    deg[1, 3], deg[3, 5] = 0.75 * 0.8, 0.5 * 7 / 9
    np.testing.assert_allclose(rb.degrees, deg, rtol=4 * EPS)
    assert rb.rule_table().loc["S1", "S2"] == ""
    # the loser alone would have made the rule B1 with degree 2/7
    alone = wang_mendel((X_PART, PHI_PART), THETA_PART, X[:1], y[:1])
    assert alone.rule_table().loc["S1", "CE"] == "B1"
    np.testing.assert_allclose(alone.degrees[1, 3], 2 / 7, rtol=4 * EPS)
    # an a-priori degree of a pair (Step 3) can reverse the decision: 0.6*0.4 < 2/7
    weighted = wang_mendel((X_PART, PHI_PART), THETA_PART, X, y, weights=[1, 1, 0.4])
    assert weighted.rule_table().loc["S1", "CE"] == "B1"


def test_wang_mendel_conflict_keeps_the_highest_degree_not_the_first_pair():
    # Wang & Mendel 1992, Step 4: of the conflicting rules in one cell keep the one
    # of maximal degree. Here the weaker pair comes first, so "keep the first pair"
    # (or "keep the last") gives the other answer in one order or the other.
    z = Partition.from_centres(("N", "Z", "P"), (-1, 0, 1), name="z")
    u = Partition.from_centres(("NB", "ZE", "PB"), (-2, 0, 2), name="u")
    X, y = [0.6, 0.9], [2.0, -2.0]     # D = 0.6 * mu_PB(2) = 0.6, D = 0.9 * mu_NB(-2) = 0.9
    for order in ([0, 1], [1, 0]):     # the winner first and last
        rb = wang_mendel([z], u, np.take(X, order), np.take(y, order))
        assert rb.rule_table().loc["P", "u"] == "NB"
        # one product of two memberships (each exact at these points): 1 eps relative
        np.testing.assert_allclose(rb.degrees[2], 0.9, rtol=EPS)


def test_wang_mendel_ties_keep_the_first_set_and_the_first_pair():
    z = Partition.from_centres(("a", "b", "c"), (0, 1, 2), name="z")
    # z = 0.5 is 1/2 in a and b: Step 2 takes the first set; the two pairs then tie
    # on degree (1/2 * 1) and the first pair's output is kept
    rb = wang_mendel([z], z, [0.5, 0.5], [2.0, 1.0])
    np.testing.assert_array_equal(rb.table, [2, -1, -1])
    np.testing.assert_array_equal(rb.degrees, [0.5, np.nan, np.nan])
    assert wang_mendel([z], z, [[0.5]], [1.0], default=9.0)(2.0) == 9.0


@pytest.mark.parametrize("X, y, kwargs, match", [
    (np.zeros((0, 2)), np.zeros(0), {}, r"no examples \(m = 0\)"),
    (np.zeros((3, 3)), np.zeros(3), {}, r"X must have shape \(m, 2\).*got \(3, 3\)"),
    (np.zeros(3), np.zeros(3), {}, r"X must have shape \(m, 2\)"),
    (np.zeros((3, 2)), np.zeros(4), {}, r"y must have shape \(3,\)"),
    (np.zeros((3, 2)), np.zeros((3, 1)), {}, r"y must have shape \(3,\)"),
    (np.array([[1.0, np.nan]]), np.zeros(1), {}, "must be finite"),
    (np.array([[10.0, 90.0], [25.0, 90.0]]), np.zeros(2), {},
     r"example 1 \(x = 25\.0\) lies outside every set of x"),
    (np.array([[10.0, 90.0]]), np.array([70.0]), {}, r"example 0 \(theta = 70\.0\)"),
    (np.array([[10.0, 90.0]]), np.zeros(1), {"weights": [0.0]}, "weights must be 1 values"),
    (np.array([[10.0, 90.0]]), np.zeros(1), {"weights": [1, 1]}, "weights must be 1 values"),
])
def test_wang_mendel_bad_examples_raise(X, y, kwargs, match):
    with pytest.raises(ValueError, match=match):
        wang_mendel((X_PART, PHI_PART), THETA_PART, X, y, **kwargs)


def test_wang_mendel_argument_types():
    with pytest.raises(TypeError, match="output must be a Partition"):
        wang_mendel((X_PART,), "theta", [1.0], [0.0])
    # a single Partition is accepted as the one input, X may then be 1-D
    rb = wang_mendel(X_PART, THETA_PART, [10.0], [0.0])
    assert rb.table.shape == (5,) and rb.table[2] == 3


# --------------------------------------------------------------------------- properties


@st.composite
def rule_bases(draw):
    """Random 2-input rule bases on random triangle/shoulder partitions."""
    def centres(n):
        steps = draw(st.lists(st.floats(0.1, 10), min_size=n - 1, max_size=n - 1))
        start = draw(st.floats(-20, 20))
        return start + np.concatenate([[0.0], np.cumsum(steps)])

    n1, n2, n_out = (draw(st.integers(2, 5)) for _ in range(3))
    p1 = Partition.from_centres(tuple("abcde")[:n1], centres(n1))
    p2 = Partition.from_centres(tuple("abcde")[:n2], centres(n2), shoulders=draw(st.booleans()))
    out = Partition(tuple("abcde")[:n_out], tuple(triangle(c - 1, c, c + 1) for c in
                                                  draw(st.lists(st.floats(-50, 50),
                                                                min_size=n_out,
                                                                max_size=n_out))))
    table = np.array(draw(st.lists(st.integers(-1, n_out - 1), min_size=n1 * n2,
                                   max_size=n1 * n2))).reshape(n1, n2)
    return RuleBase((p1, p2), out, table, default=math.nan)


@settings(max_examples=150, deadline=None)
@given(rb=rule_bases(), z1=st.lists(st.floats(-40, 80), min_size=1, max_size=20),
       seed=st.integers(0, 2**32 - 1))
@pytest.mark.slow
def test_output_lies_between_the_fired_consequents(rb, z1, seed):
    z1 = np.array(z1)
    z2 = np.random.default_rng(seed).uniform(-40, 80, z1.size)
    y = rb(z1, z2)
    w = rb.firing(z1, z2)                                        # (n1, n2, m)
    fired = (w > 0) & (rb.table >= 0)[..., None]
    c = rb.output.centres[np.maximum(rb.table, 0)][..., None]
    lo = np.where(fired, c, np.inf).min(axis=(0, 1))
    hi = np.where(fired, c, -np.inf).max(axis=(0, 1))
    some = fired.any(axis=(0, 1))
    # a convex combination computed in floating point: at most a few ulps of the
    # largest |centre| (<= 50) outside the hull
    tol = 1e-12
    assert np.all(y[some] >= lo[some] - tol) and np.all(y[some] <= hi[some] + tol)
    assert np.all(np.isnan(y[~some]))                            # default=nan where none fires


def test_membership_class_is_public_and_validated():
    assert isinstance(triangle(0, 1, 2), Membership)
    assert Membership("triangle", (0, 1, 1, 2))(0.5) == 0.5
    everywhere = Membership("trapezoid", (-math.inf, -math.inf, math.inf, math.inf))
    np.testing.assert_array_equal(everywhere([-1e300, 0, math.inf, math.nan]),
                                  [1, 1, 1, math.nan])
    with pytest.raises(ValueError, match="kind must be one of"):
        Membership("gauss", (0, 1, 1, 2))
    with pytest.raises(ValueError, match="corners must be four values"):
        Membership("trapezoid", (0, 2, 1, 3))


@settings(max_examples=200, deadline=None)
@given(points=st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4),
       z=st.lists(st.floats(-2e3, 2e3), min_size=1, max_size=30))
@pytest.mark.slow
def test_memberships_lie_in_the_unit_interval_and_peak_on_the_core(points, z):
    a, b, c, d = sorted(points)
    assume(a < d)
    mu = trapezoid(a, b, c, d)
    values = mu(np.array(z))
    assert np.all((values >= 0) & (values <= 1))
    assert mu(b) == 1 and mu(c) == 1 and mu(mu.centre) == 1
    assert mu(a - 1) == 0 and mu(d + 1) == 0


def test_three_inputs_match_the_firing_weights():
    rng = np.random.default_rng(3)
    w3 = Partition.from_centres(("a", "b", "c"), (0, 1, 2), name="w")
    table = rng.integers(-1, 7, size=(5, 7, 3))
    rb = RuleBase((X_PART, PHI_PART, w3), THETA_PART, table, default=1.0)
    x, phi, w = rng.uniform(0, 20, 500), rng.uniform(-90, 270, 500), rng.uniform(-1, 3, 500)
    weights = rb.firing(x, phi, w)                                  # (5, 7, 3, 500)
    # the firing weights are the outer product of the partitions' memberships
    outer = np.einsum("as,bs,cs->abcs", X_PART.memberships(x), PHI_PART.memberships(phi),
                      w3.memberships(w))
    np.testing.assert_array_equal(weights, outer)
    mask = (table >= 0)[..., None]
    c = THETA_PART.centres[np.maximum(table, 0)][..., None]
    num, den = (weights * c * mask).sum((0, 1, 2)), (weights * mask).sum((0, 1, 2))
    ref = np.where(den > 0, num / np.where(den > 0, den, 1), 1.0)
    # same sums in another order: 1e-12 absolute on outputs of at most 40
    np.testing.assert_allclose(rb(x, phi, w), ref, rtol=0, atol=1e-12)


def _wang_mendel_by_loop(inputs, output, X, y):
    """Steps 2-4 written out pair by pair (the oracle for the vectorised version)."""
    best = {}
    for p, (row, out) in enumerate(zip(X, y, strict=True)):
        cell, degree = [], 1.0
        for part, value in zip(inputs, row, strict=True):
            mu = [float(s(value)) for s in part.sets]
            cell.append(mu.index(max(mu)))                          # first maximum
            degree *= max(mu)
        mu_out = [float(s(out)) for s in output.sets]
        degree *= max(mu_out)
        if tuple(cell) not in best or degree > best[tuple(cell)][1]:  # strict: first kept
            best[tuple(cell)] = (mu_out.index(max(mu_out)), degree, p)
    return best


@settings(max_examples=100, deadline=None)
@given(m=st.integers(1, 60), seed=st.integers(0, 2**32 - 1))
@pytest.mark.slow
def test_wang_mendel_equals_the_pair_by_pair_algorithm(m, seed):
    rng = np.random.default_rng(seed)
    # coarse grid values make ties in membership and in degree frequent
    X = np.column_stack([rng.integers(0, 41, m) / 2, rng.integers(-18, 55, m) * 5.0])
    y = rng.integers(-12, 13, m) * 3.0
    rb = wang_mendel((X_PART, PHI_PART), THETA_PART, X, y)
    best = _wang_mendel_by_loop((X_PART, PHI_PART), THETA_PART, X, y)
    table = np.full((5, 7), -1)
    degrees = np.full((5, 7), np.nan)
    for cell, (out, degree, _) in best.items():
        table[cell], degrees[cell] = out, degree
    np.testing.assert_array_equal(rb.table, table)
    # the same products in the same order: identical floats
    np.testing.assert_array_equal(rb.degrees, degrees)


# --------------------------------------------------------------------------- with_rule edges
# Docstring rules (mutation audit, issue 15): a cell entry is a label or an index in
# [0, n - 1]; a rule is a label, an index in [-1, n - 1] (-1, "" or None: no rule); the new
# rule base keeps the partitions and the default, and the changed cell's degree is NaN.

def _three():
    e = Partition.from_centres(("N", "Z", "P"), (-1.0, 0.0, 1.0))
    return e, RuleBase([e], e, ["P", "Z", "N"], default=0.5, degrees=np.array([1.0, 0.5, 0.25]))


def test_with_rule_index_edges_default_and_degrees():
    e, rb = _three()
    assert rb.with_rule(0, 1).table.tolist() == [1, 1, 0]          # cell index 0 is valid
    assert rb.with_rule((2,), 0).table.tolist() == [2, 1, 0]
    new = rb.with_rule(("Z",), -1)                                 # -1 removes the rule
    assert new.table.tolist() == [2, -1, 0] and new.default == 0.5
    np.testing.assert_array_equal(new.degrees, [1.0, np.nan, 0.25])
    assert new(0.0) == 0.5                                         # the default answers
    assert type(new(-1.0)) is float
    np.testing.assert_array_equal(rb.degrees, [1.0, 0.5, 0.25])    # the original is unchanged
    with pytest.raises(ValueError, match=r"rule must be an output label .* index in \[-1, 2\]"):
        rb.with_rule(0, -2)
    with pytest.raises(ValueError, match=r"cell\[0\] must be a label .* index in \[0, 2\]"):
        rb.with_rule(-1, 0)
    with pytest.raises(ValueError, match=r"cell must have one entry per input \(1\)"):
        rb.with_rule((0, 1), 0)


def test_rule_tables_name_unnamed_inputs_z1_z2_and_the_output():
    a = Partition.from_centres(("L", "H"), (0.0, 1.0))
    b = Partition.from_centres(("L", "H"), (0.0, 1.0))
    rb = RuleBase([a, b], a, [[0, 1], [1, 0]])
    df = rb.rule_table()
    assert (df.index.name, df.columns.name) == ("z1", "z2")
    assert df.loc["H", "L"] == "H" and df.loc["H", "H"] == "L"
    one = RuleBase([a], a, [1, 0]).rule_table()
    assert list(one.columns) == ["output"] and one.index.name == "z1"


def test_normalised_and_read_only_attributes():
    # the frozen dataclasses store normalised values: corners and labels/sets as tuples,
    # centres and degrees as read-only float arrays (a rule base cannot be changed in place)
    m = Membership("trapezoid", [0, 1, 2, 3])
    assert m.corners == (0.0, 1.0, 2.0, 3.0) and type(m.corners) is tuple
    assert repr(m) == "trapezoid(0.0, 1.0, 2.0, 3.0)"
    q = Partition("A", triangle(0, 1, 2))
    assert q.labels == ("A",) and type(q.sets) is tuple and len(q.sets) == 1
    p = Partition.from_centres(("N", "Z", "P"), (-1, 0, 1))
    with pytest.raises(ValueError, match="read-only"):
        p.centres[0] = 5.0
    rb = RuleBase([p], p, ["P", "Z", "N"], degrees=[1, 0.5, 0.25])
    assert rb.degrees.dtype == float
    with pytest.raises(ValueError, match="read-only"):
        rb.degrees[0] = 0.0
    assert type(rb(0.3)) is float
    with pytest.raises(ValueError, match="corners"):
        Membership("trapezoid", (0.0, 0.0, 0.0, 0.0))          # zero width: a < d is needed


def test_wang_mendel_weights_lie_in_zero_to_one():
    p = Partition.from_centres(("N", "Z", "P"), (-1, 0, 1))
    X, y = np.array([[0.0], [0.5]]), np.array([0.0, 0.5])
    with pytest.raises(ValueError, match=r"weights must be 2 values in \(0, 1\]"):
        wang_mendel([p], p, X, y, weights=[1.5, 1.0])
