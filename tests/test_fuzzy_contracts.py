"""Membership's repr names the constructor that rebuilds it, for every kind (issue 15)."""

from twostage import fuzzy


def test_repr_of_every_kind_rebuilds_the_set():
    for m in (fuzzy.triangle(1, 2, 3), fuzzy.trapezoid(0, 1, 2, 3), fuzzy.left_shoulder(0, 2),
              fuzzy.right_shoulder(-1, 4)):
        rebuilt = eval(repr(m), {k: getattr(fuzzy, k) for k in fuzzy.__all__})  # noqa: S307
        assert rebuilt.kind == m.kind and rebuilt.corners == m.corners
    assert repr(fuzzy.right_shoulder(-1, 4)) == "right_shoulder(-1.0, 4.0)"
