"""CDM characteristic-polynomial algebra: target polynomial, stability indices and limits.

All polynomials are coefficient arrays with the highest power first (as numpy and
python-control write them). Indices follow Manabe and Giernacki: a_i multiplies s^i,
so ``p[::-1][i]`` is a_i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = [
    "LIPATOV_SOKOLOV",
    "LIPATOV_SOKOLOV_MANABE",
    "StabilityReport",
    "standard_gamma",
    "stability_conditions",
    "stability_indices",
    "stability_limits",
    "target_polynomial",
    "tau_from_settling_time",
    "equivalent_time_constant",
    "routh_hurwitz",
]

#: Lipatov and Sokolov's sufficient condition for stability: a polynomial with positive
#: coefficients is Hurwitz if lambda_i = a_{i-1} a_{i+2} / (a_i a_{i+1}) = 1 / (gamma_i
#: gamma_{i+1}) < 0.4655 for every i = 1..n-2. The constant is quoted from the literature
#: (not checked against the 1979 text here); it is sharp: for n = 5 with all lambda_i
#: equal, the stability boundary is lambda = 0.465571 = x^2, x^3 + x = 1 (tested).
LIPATOV_SOKOLOV = 0.4655

#: The form gamma_i > 1.12 gamma_i* (i = 2..n-2) in which CDM texts are said to restate
#: the condition above (quoted from memory, not verified against Manabe's text). It is
#: NOT sufficient: gamma = [4.5, 0.92, 1.67, 2.5] meets it and is unstable (tested).
#: :class:`StabilityReport` reports it as `manabe_112` and never uses it for a verdict.
LIPATOV_SOKOLOV_MANABE = 1.12


def standard_gamma(n):
    """Manabe's standard form of the stability indices (paper eq. 5).

    Parameters
    ----------
    n : int
        Degree of the characteristic polynomial, n >= 1 (n = 1: no index).

    Returns
    -------
    ndarray, shape (n-1,)
        gamma_1 .. gamma_{n-1} = [2.5, 2, ..., 2].

    References
    ----------
    .. [1] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).
    .. [2] W. Giernacki, "Projektowanie układu regulacji odpornej wspomagane algorytmem
       CDM", Pomiary Automatyka Robotyka (``giernacki2cdm``).

    Examples
    --------
    >>> standard_gamma(4).tolist()
    [2.5, 2.0, 2.0]
    """
    n = v.integer(n, "n", minimum=1, what="degree of the characteristic polynomial")
    gamma = np.full(n - 1, 2.0)
    if n >= 2:
        gamma[0] = 2.5                                # Giernacki eq. (5)
    return gamma


def tau_from_settling_time(settling_time, ratio=2.5):
    """Equivalent time constant from the desired settling time (paper eq. 4).

    Parameters
    ----------
    settling_time : float
        Desired settling time t_s of the step response (s).
    ratio : float, optional
        Divisor in tau = t_s / (2.5 ~ 3); the paper's range is [2.5, 3].

    Returns
    -------
    float
        tau (s).

    References
    ----------
    .. [1] W. Giernacki, "Projektowanie układu regulacji odpornej wspomagane algorytmem
       CDM", Pomiary Automatyka Robotyka (``giernacki2cdm``).

    Examples
    --------
    >>> tau_from_settling_time(4.0)
    1.6
    """
    settling_time = v.positive(settling_time, "settling_time", what="desired settling time, s")
    ratio = v.in_range(ratio, "ratio", 2.5, 3.0, what="t_s / tau, paper eq. (4)")
    return settling_time / ratio                      # Giernacki eq. (4)


def _gamma_vector(gamma, name="gamma"):
    gamma = v.vector(gamma, name, what="stability indices gamma_1..gamma_{n-1}")
    if not np.all(gamma > 0):
        raise ValueError(f"{name} must be positive (stability indices), got {gamma.tolist()!r}")
    return gamma


def target_polynomial(tau, gamma, a0=1.0):
    """Target characteristic polynomial P_T(s) of CDM (paper eq. 10).

    .. math::

        P_T(s) = a_0 \\left[\\sum_{i=2}^{n} \\Big(\\prod_{j=1}^{i-1}
        \\frac{1}{\\gamma_{i-j}^{\\,j}}\\Big) (\\tau s)^i + \\tau s + 1\\right]

    Parameters
    ----------
    tau : float
        Equivalent time constant tau = a_1/a_0 (s), > 0.
    gamma : array_like, shape (n-1,)
        Stability indices gamma_1 .. gamma_{n-1} (lowest index first, as in
        the paper's vector (5)); each > 0. Empty for n = 1.
    a0 : float, optional
        Constant term a_0 > 0 (scales the whole polynomial).

    Returns
    -------
    ndarray, shape (n+1,)
        Coefficients a_n .. a_0, highest power first.

    Raises
    ------
    ValueError
        If tau <= 0, a0 <= 0, or gamma has a non-positive entry.

    References
    ----------
    .. [1] W. Giernacki, "Projektowanie układu regulacji odpornej wspomagane algorytmem
       CDM", Pomiary Automatyka Robotyka (``giernacki2cdm``).
    .. [2] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).

    Examples
    --------
    The paper's target (18), tau = 1.6 and the standard form:

    >>> target_polynomial(1.6, [2.5, 2, 2]).round(4).tolist()
    [0.0524, 0.3277, 1.024, 1.6, 1.0]
    """
    tau = v.positive(tau, "tau", what="CDM equivalent time constant, s")
    gamma = _gamma_vector(gamma)
    a0 = v.positive(a0, "a0", what="constant coefficient of P_T")
    n = gamma.size + 1
    a = np.zeros(n + 1)                               # ascending: a[i] multiplies s^i
    for i in range(n + 1):                            # Giernacki eq. (10); i = 0, 1: 1, tau s
        denom = 1.0
        for j in range(1, i):
            denom *= gamma[i - j - 1] ** j
        a[i] = tau**i / denom
    return a0 * a[::-1]


def _positive_coefficients(p, name="p"):
    p = v.vector(p, name, what="polynomial coefficients, highest power first")
    nz = np.flatnonzero(p)
    p = p[nz[0]:] if nz.size else p
    if p.size < 3:
        raise ValueError(f"{name} must have degree >= 2 to define stability indices, "
                         f"got {p.size - 1}")
    if not np.all(p > 0):
        raise ValueError(f"{name} must have all coefficients positive to define stability "
                         f"indices (a polynomial with a non-positive coefficient is not "
                         f"Hurwitz), got {p.tolist()!r}")
    return p


def stability_indices(p):
    """Stability indices gamma_i = a_i^2 / (a_{i+1} a_{i-1}) of a polynomial.

    Parameters
    ----------
    p : array_like
        Coefficients a_n .. a_0 (highest power first), all positive, n >= 2.

    Returns
    -------
    ndarray, shape (n-1,)
        gamma_1 .. gamma_{n-1}, lowest index first.

    Raises
    ------
    ValueError
        If the degree is below 2 or a coefficient is not positive.

    References
    ----------
    .. [1] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).

    Examples
    --------
    >>> stability_indices([0.0524288, 0.32768, 1.024, 1.6, 1.0]).round(6).tolist()
    [2.5, 2.0, 2.0]
    """
    a = _positive_coefficients(p)[::-1]
    return a[1:-1] ** 2 / (a[2:] * a[:-2])            # Manabe's definition of gamma_i


def equivalent_time_constant(p):
    """Equivalent time constant tau = a_1 / a_0 of a polynomial (highest power first).

    Examples
    --------
    >>> equivalent_time_constant([0.0524288, 0.32768, 1.024, 1.6, 1.0])
    1.6
    """
    a = _positive_coefficients(p)[::-1]
    return float(a[1] / a[0])


def stability_limits(gamma):
    """Stability limits gamma_i* = 1/gamma_{i-1} + 1/gamma_{i+1} (paper eq. 6).

    With gamma_0 = gamma_n = infinity, this gives gamma_1* = 1/gamma_2 and
    gamma_{n-1}* = 1/gamma_{n-2}, as the paper states.

    Parameters
    ----------
    gamma : array_like, shape (n-1,)
        gamma_1 .. gamma_{n-1}, each > 0.

    Returns
    -------
    ndarray, shape (n-1,)
        gamma_1* .. gamma_{n-1}*.

    References
    ----------
    .. [1] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).

    Examples
    --------
    >>> stability_limits([2.5, 2, 2]).tolist()
    [0.5, 0.9, 0.5]
    """
    gamma = _gamma_vector(gamma)
    if gamma.size == 0:
        return gamma
    inv = np.r_[0.0, 1.0 / gamma, 0.0]                # 1/gamma_0 = 1/gamma_n = 0
    return inv[:-2] + inv[2:]                         # Giernacki eq. (6)


def routh_hurwitz(p):
    """Routh-Hurwitz test: True when every root of p lies in the open left half-plane.

    Builds the Routh array and checks that its first column has no sign change
    and no zero (a zero means a root on the imaginary axis or a symmetric pair,
    which is not asymptotically stable). Scaling p by a non-zero constant and
    leading zeros do not change the verdict.

    Working precision: an entry of rows s^{n-1} .. s^1 within 1e-12 times the
    largest entry of its row or the row above counts as zero, so that a
    polynomial within rounding of the imaginary axis is reported not stable
    (in most cases: a rounded product with a root pair on the axis can also
    come out just stable). Measured against the Routh array in exact rational
    arithmetic on 40000 random polynomials with roots off the axis, the
    verdict is never a false "stable", and a false "not stable" only when the
    roots' magnitudes span more than nine decades.

    Examples
    --------
    >>> routh_hurwitz([1, 2, 3]), routh_hurwitz([1, 1, 2, 8])
    (True, False)
    """
    p = v.vector(p, "p", what="polynomial coefficients, highest power first")
    nz = np.flatnonzero(p)
    if nz.size == 0:
        raise ValueError("p must have a non-zero coefficient")
    p = p[nz[0]:] / p[nz[0]]
    n = p.size - 1
    if n == 0:
        return True
    if np.all(p > 0):
        # s -> c s with c = (a_0/a_n)^(1/n) balances the coefficients (stability unchanged),
        # so that the zero tests below are meaningful for coefficients spanning many decades;
        # a_n = p[0] = 1 here
        c = p[-1] ** (1.0 / n)
        p = p / c ** np.arange(n + 1)
        p = p / np.max(np.abs(p))
    rows = [p[0::2].copy(), p[1::2].copy()]
    width = rows[0].size
    rows = [np.pad(r, (0, width - r.size)) for r in rows]
    for _ in range(n - 1):
        upper, lower = rows[-2], rows[-1]
        if abs(lower[0]) <= 1e-12 * max(np.max(np.abs(lower)), np.max(np.abs(upper))):
            return False
        new = np.zeros(width)
        new[:-1] = (lower[0] * upper[1:] - upper[0] * lower[1:]) / lower[0]
        rows.append(new)
    # rows 1..n-1 passed the zero test above, row 0 leads with a_n > 0 and row n is a_0
    # carried down: only the signs are left to check
    return bool(np.all(np.array([r[0] for r in rows]) > 0))


@dataclass(frozen=True, eq=False)
class StabilityReport:
    """Stability of a characteristic polynomial read three ways.

    Attributes
    ----------
    p : ndarray
        Coefficients, highest power first.
    gamma, gamma_star : ndarray, shape (n-1,)
        Stability indices and limits (NaN when a coefficient is not positive).
    tau : float
        a_1 / a_0 (s).
    sufficient_stable : bool
        A sufficient condition for stability read off the diagram. For n <= 4
        the exact Routh-Hurwitz conditions (n = 3: gamma_1 gamma_2 > 1; n = 4:
        gamma_2 > gamma_2*); for n >= 5 Lipatov and Sokolov's condition: all
        a_i > 0 and gamma_i gamma_{i+1} > 1/0.4655 for i = 1..n-2.
    sufficient_unstable : bool
        The sufficient condition for instability: some a_i <= 0, or
        gamma_i gamma_{i+1} <= 1 for some i = 1..n-2 (a Hurwitz polynomial has
        a_i a_{i+1} > a_{i-1} a_{i+2}).
    hurwitz : bool
        Routh-Hurwitz verdict.
    max_real_part : float
        Largest real part of the roots (from :func:`numpy.roots`).
    manabe_112 : bool
        The form gamma_i > 1.12 gamma_i*, i = 2..n-2 (all a_i > 0), reported for
        comparison only: it is not a sufficient condition (see
        :data:`LIPATOV_SOKOLOV_MANABE`). False for n < 4 (no such index).
    """

    p: np.ndarray
    gamma: np.ndarray
    gamma_star: np.ndarray
    tau: float
    sufficient_stable: bool
    sufficient_unstable: bool
    hurwitz: bool
    max_real_part: float
    manabe_112: bool = False

    @property
    def stable(self):
        """Every root strictly in the left half-plane: Routh and the roots agree.

        The roots alone cannot decide a marginal case: for (s+1)(s^2+1)
        :func:`numpy.roots` returns max Re = -7.8e-16 for the pair +-j, while the
        Routh test (exact zero in the first column) says not stable. A polynomial
        is reported stable only when both say so.
        """
        return bool(self.hurwitz and self.max_real_part < 0)


def stability_conditions(p):
    """Check a polynomial's stability from the coefficient diagram and cross-check it.

    Parameters
    ----------
    p : array_like
        Coefficients a_n .. a_0, highest power first (degree >= 1; leading zeros are
        dropped, and a negative leading coefficient flips the sign of all).

    Returns
    -------
    StabilityReport

    Raises
    ------
    ValueError
        If every coefficient is zero, or the degree is below 1.

    Notes
    -----
    The conditions of Lipatov and Sokolov :cite:`lipatov1979stability`, written
    in the stability indices: the polynomial is stable if gamma_i gamma_{i+1} >
    1/0.4655 for all i = 1..n-2, and unstable if gamma_i gamma_{i+1} <= 1 for
    some i. Neither is necessary; between them lies a grey zone where only
    Routh-Hurwitz (or the roots) decides. For n = 3 and n = 4 the Hurwitz
    conditions themselves are diagram rules (gamma_1 gamma_2 > 1; gamma_2 >
    gamma_2*, the rule the paper uses in Sec. 4.1). The restatement gamma_i >
    1.12 gamma_i* is evaluated too (`manabe_112`) but is not sufficient.

    References
    ----------
    .. [1] A. V. Lipatov and N. I. Sokolov, "Some sufficient conditions for stability and
       instability of continuous linear stationary systems", Automation and Remote
       Control, 1979 (``lipatov1979stability``).
    .. [2] S. Manabe, "Coefficient diagram method", 14th IFAC Symposium on Automatic
       Control in Aerospace, 1998 (``manabe1998cdm``).

    Examples
    --------
    >>> r = stability_conditions([0.0524288, 0.32768, 1.024, 1.6, 1.0])
    >>> r.sufficient_stable, r.hurwitz, r.stable
    (True, True, True)
    """
    p = v.vector(p, "p", what="polynomial coefficients, highest power first")
    nz = np.flatnonzero(p)
    if nz.size == 0:
        raise ValueError("p must have a non-zero coefficient")
    p = p[nz[0]:]
    n = p.size - 1
    if n < 1:
        raise ValueError(f"p must have degree >= 1, got {n}")
    if p[0] < 0:
        p = -p
    if n == 1:
        ok = bool(np.all(p > 0))
        return StabilityReport(p=p, gamma=np.zeros(0), gamma_star=np.zeros(0),
                               tau=float(p[0] / p[1]) if ok else np.nan,
                               sufficient_stable=ok, sufficient_unstable=not ok,
                               hurwitz=routh_hurwitz(p), max_real_part=float(-p[1] / p[0]))
    roots = np.roots(p)
    max_re = float(np.max(roots.real))
    hurwitz = routh_hurwitz(p)
    if np.all(p > 0):
        gamma = stability_indices(p)
        gamma_star = stability_limits(gamma)
        tau = equivalent_time_constant(p)
        pairs = gamma[:-1] * gamma[1:]                # gamma_i gamma_{i+1} = 1/lambda_i
        unstable = bool(np.any(pairs <= 1.0)) if n >= 3 else False
        inner = slice(1, n - 2)                       # i = 2 .. n-2
        manabe = bool(n >= 4 and np.all(gamma[inner]
                                        > LIPATOV_SOKOLOV_MANABE * gamma_star[inner]))
        if n == 2:
            stable = True
        elif n == 3:
            stable = bool(gamma[0] * gamma[1] > 1.0)
        elif n == 4:
            stable = bool(gamma[1] > gamma_star[1])
        else:
            stable = bool(np.all(pairs * LIPATOV_SOKOLOV > 1.0))
    else:
        gamma = gamma_star = np.full(n - 1, np.nan)
        tau = np.nan
        stable, unstable, manabe = False, True, False
    return StabilityReport(p=p, gamma=gamma, gamma_star=gamma_star, tau=tau,
                           sufficient_stable=stable, sufficient_unstable=unstable,
                           hurwitz=hurwitz, max_real_part=max_re, manabe_112=manabe)
