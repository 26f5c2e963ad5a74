"""Two-sphere resistance scalars at any size ratio from the twin-multipole series.

Jeffrey & Onishi (J. Fluid Mech. 139, 261, 1984) expand the flow around two rigid
spheres (radii ``a_1``, ``a_2 = lambda a_1``, centre distance ``r``) in twin
multipoles; every resistance scalar becomes a power series in
``t = 1/(s (1 + lambda))``, ``s = 2 r/(a_1 + a_2)``,

    f_11 = sum_k f_k(lambda) t^k  (one parity of k),
    f_12 ~ sum_k f_k(lambda) t^k  (the other parity),

whose coefficients ``f_k(lambda) = c 2^k sum_q P_{n (k-q) q} lambda^q`` follow from
linear recurrences for the multipole amplitudes ``P_{npq}, V_{npq}, Q_{npq}``
(``n`` the multipole order, ``p, q`` the powers of ``a_1`` and ``a_2``). The
recurrences are those of Jeffrey & Onishi (1984) for ``X^A, Y^A, Y^B, X^C,
Y^C`` and of Jeffrey (Phys. Fluids A 4, 16, 1992) for ``X^G, Y^G, Y^H, X^M,
Y^M, Z^M``; the generic form used here is::

    P_{npq} = sum_{s=1}^{q} B_ns / (n+1) [ a1 P_{s,q-s,p-n+1} + a2 P_{s,q-s,p-n-1}
                                         + a3 V_{s,q-s-2,p-n+1} + a4 Q_{s,q-s-1,p-n+1} ],
    V_{npq} = P_{npq} + b1 sum_{s=1}^{q} B_ns P_{s,q-s,p-n-1},
    Q_{npq} = sum_{s=1}^{q} B_ns / (n+1) [ s Q_{s,q-s-1,p-n} + c2 P_{s,q-s,p-n} ],

with ``B_ns`` a binomial coefficient and ``a1 .. c2`` rational functions of
``(n, s)`` per problem (:data:`_PROBLEMS`). The amplitudes do not depend on
``lambda``; they are computed once (float64, up to order ``k_max``) and stored in
``data/twin_multipole_coefficients.npz`` (regenerate with
``python -m hoomd_confsusp.stokesian.twin_multipole``).

Near contact the plain series converges slowly (the scalars are singular at
``s = 2``, i.e. ``u = 2/s = 1``). As Jeffrey & Onishi do, the singular part is
subtracted analytically: with the exact near-field coefficients ``g_1, g_2, g_3``
of :func:`.nearfield.singular_part` (``f ~ g_1/xi + g_2 ln(1/xi) + g_3 xi ln(1/xi)``)
each scalar is written as

    f(u) = g_1 sigma_1(u) + g_2 sigma_2(u) + g_3 sigma_3(u) + sum_m (c_m - d_m) u^m,

``c_m`` the twin-multipole coefficients in powers of ``u``, ``d_m`` the Taylor
coefficients of the model singular functions (even series, the 11 functions of
``X^A`` etc.: ``1/(1-u^2)``, ``-ln(1-u^2)``, ``-(1-u^2) ln(1-u^2)``; odd series:
``u/(1-u^2)``, ``ln((1+u)/(1-u))``, ``(1-u^2) ln((1+u)/(1-u))``). These have the
same ``1/xi``, ``ln(1/xi)``, ``xi ln(1/xi)`` behaviour as ``xi = s - 2 -> 0``, so the
remainder coefficients decay like ``m^-3`` and the sum converges for every
``s >= 2`` (at ``s = 2`` to the Jeffrey-Onishi constant ``A(lambda)``).

Normalisation: the output follows the tables in ``data/`` (Kim & Karrila, 11 and
12 scalars both scaled by ``a_1``): Jeffrey-Onishi's 12 scalars are scaled by
``(a_1 + a_2)/2``, so theirs times ``((1 + lambda)/2)^n`` (``n = 1`` for ``A``,
2 for ``B, G``, 3 for ``C, H, M``) is what is returned.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from math import comb

import numpy as np

__all__ = [
    "FAMILIES",
    "coefficients",
    "contact_constants",
    "far_field_series",
    "resistance_scalars",
    "series_coefficients",
]

#: Scalar families in the column order of :data:`.resistance.SCALARS`.
FAMILIES = ("XA", "YA", "YB", "XC", "YC", "XG", "YG", "YH", "XM", "YM", "ZM")
_DATA = "twin_multipole_coefficients.npz"
_KMAX_DEFAULT = 240


def _x_coef(n, s):
    """Axisymmetric (X) problem: X^A, X^G (initial n = 1), X^M (n = 2)."""
    return dict(
        a1=n * (2 * n + 1) * (2 * n * s - n - s + 2) / (2 * (2 * s - 1) * (n + s)),
        a2=-n * (2 * n - 1) / 2,
        a3=-n * (4 * n * n - 1) / (2 * (2 * s + 1)),
        a4=0.0,
        b1=-2 * n / ((n + 1) * (2 * n + 3)),
        c2=0.0,
    )


def _y_coef(n, s):
    """Transverse (Y) problem: Y^A, Y^B, Y^G (P = V = 1) and Y^C, Y^H (Q = 1)."""
    return dict(
        a1=(2 * n + 1)
        / 2
        * (3 * (n + s) - (n * s + 1) * (2 * n * s - s - n + 2))
        / (s * (n + s) * (2 * s - 1)),
        a2=n * (2 * n - 1) / 2,
        a3=n * (4 * n * n - 1) / (2 * (2 * s + 1)),
        a4=-2 * (4 * n * n - 1) / 3,
        b1=2 * n / ((n + 1) * (2 * n + 3)),
        c2=-3 / (2 * n * s),
    )


def _ym_coef(n, s):
    """Y^M problem (stresslet-strain, transverse), Jeffrey (1992)."""
    return dict(
        a1=(2 * n + 1)
        / 2
        * ((n * s + 4) * (n + s) - 2 * (n * s + 1) ** 2)
        / (s * (2 * s - 1) * (n + s)),
        a2=n * (2 * n - 1) / 2,
        a3=n * (4 * n * n - 1) / (2 * (2 * s + 1)),
        a4=-(4 * n * n - 1),
        b1=2 * n / ((n + 1) * (2 * n + 3)),
        c2=-1 / (n * s),
    )


def _zm_coef(n, s):
    """Z^M problem (stresslet-strain, m = 2 azimuthal mode), Jeffrey (1992)."""
    return dict(
        a1=(2 * n + 1)
        / 2
        * ((n * s + 16) * (n + s) - 2 * (n * s + 4) * (n * s + 1))
        / (s * (2 * s - 1) * (n + s)),
        a2=n * (2 * n - 1) / 2,
        a3=n * (4 * n * n - 1) / (2 * (2 * s + 1)),
        a4=-2 * (4 * n * n - 1),
        b1=2 * n / ((n + 1) * (2 * n + 3)),
        c2=-2 / (n * s),
    )


def _xc_coef(n, s):
    """X^C problem (axial rotation): only Q, ``Q_npq = sum C(n+s,n) s/(n+1) Q_{s,q-s-1,p-n}``."""
    return dict(a1=0.0, a2=0.0, a3=0.0, a4=0.0, b1=0.0, c2=0.0)


#: problem -> (coefficient function, binomial shift m in C(n+s, n+m)).
_PROBLEMS = {
    "X": (_x_coef, 0),
    "Y": (_y_coef, 1),
    "YM": (_ym_coef, 1),
    "Z": (_zm_coef, 2),
    "XC": (_xc_coef, 0),
}

#: family -> (problem, initial amplitude "PV" (P_n00 = V_n00 = 1) or "Q" (Q_n00 = 1),
#: initial n, output array, output n, factor c in f_k = c 2^k sum_q A_{n,k-q,q} lam^q,
#: parity of the 11 series (0 even, 1 odd), sign of the 12 series in table units).
_FAMILY_SPEC = {
    "XA": ("X", "PV", 1, "P", 1, 1.0, 0, -1.0),
    "XG": ("X", "PV", 1, "P", 2, 0.75, 1, -1.0),
    "XM": ("X", "PV", 2, "P", 2, 1.0, 0, 1.0),
    "YA": ("Y", "PV", 1, "P", 1, 1.0, 0, -1.0),
    "YB": ("Y", "PV", 1, "Q", 1, 2.0, 1, -1.0),
    "YG": ("Y", "PV", 1, "P", 2, 0.75, 1, -1.0),
    "YC": ("Y", "Q", 1, "Q", 1, 1.0, 0, 1.0),
    "YH": ("Y", "Q", 1, "P", 2, -0.375, 0, 1.0),
    "XC": ("XC", "Q", 1, "Q", 1, 1.0, 0, -1.0),
    "YM": ("YM", "PV", 2, "P", 2, 1.0, 0, 1.0),
    "ZM": ("Z", "PV", 2, "P", 2, 1.0, 0, -1.0),
}


def _solve_problem(problem, init, n0, kmax):
    """Amplitudes ``P, V, Q`` (arrays [n, p, q]) of one recurrence up to ``p + q = kmax``.

    Only entries with ``n + p + q <= kmax + 2`` are computed: the recurrence maps an
    entry with ``D = n + p + q`` onto entries with ``D' <= D - 1``, and the outputs
    need ``n <= 2``, so larger ``D`` never contribute.
    """
    coef_fn, shift = _PROBLEMS[problem]
    nn = kmax + 2
    P = np.zeros((nn + 1, kmax + 1, kmax + 1))
    V = np.zeros_like(P)
    Q = np.zeros_like(P)
    if init == "PV":
        P[n0, 0, 0] = V[n0, 0, 0] = 1.0
    else:
        Q[n0, 0, 0] = 1.0
    # coefficient tables (n, s)
    tab = {key: np.zeros((nn + 1, kmax + 1)) for key in ("a1", "a2", "a3", "a4", "b1", "c2", "B")}
    for n in range(1, nn + 1):
        for s in range(1, kmax + 1):
            c = coef_fn(n, s)
            for key in ("a1", "a2", "a3", "a4", "b1", "c2"):
                tab[key][n, s] = c[key]
            tab["B"][n, s] = float(comb(n + s, n + shift)) if n + s >= n + shift else 0.0
    for i in range(1, kmax + 1):
        # all pairs (q, s) with 1 <= s <= q <= i
        qq, ss = np.nonzero(np.tri(i + 1, i + 1, 0, dtype=bool))
        qq, ss = qq[ss >= 1], ss[ss >= 1]
        pp = i - qq
        nmax_i = min(i + 1, kmax + 2 - i)
        for n in range(1, nmax_i + 1):
            B = tab["B"][n, ss] / (n + 1)
            if not np.any(B):
                continue
            t1 = pp - n + 1  # third index of the P, V, Q terms
            t2 = pp - n - 1
            t0 = pp - n
            m1, m2, m0 = t1 >= 0, t2 >= 0, t0 >= 0
            j1, j2, j0 = np.where(m1, t1, 0), np.where(m2, t2, 0), np.where(m0, t0, 0)
            r = qq - ss
            rv, rq = r - 2, r - 1
            mv, mq = rv >= 0, rq >= 0
            jv, jq = np.where(mv, rv, 0), np.where(mq, rq, 0)
            p_t1 = np.where(m1, P[ss, r, j1], 0.0)
            p_t2 = np.where(m2, P[ss, r, j2], 0.0)
            v_t1 = np.where(m1 & mv, V[ss, jv, j1], 0.0)
            q_t1 = np.where(m1 & mq, Q[ss, jq, j1], 0.0)
            termP = B * (
                tab["a1"][n, ss] * p_t1
                + tab["a2"][n, ss] * p_t2
                + tab["a3"][n, ss] * v_t1
                + tab["a4"][n, ss] * q_t1
            )
            termV = tab["b1"][n, ss] * tab["B"][n, ss] * p_t2
            q_t0 = np.where(m0 & mq, Q[ss, jq, j0], 0.0)
            p_t0 = np.where(m0, P[ss, r, j0], 0.0)
            termQ = B * (ss * q_t0 + tab["c2"][n, ss] * p_t0)
            sumP = np.bincount(qq, termP, minlength=i + 1)
            sumV = np.bincount(qq, termV, minlength=i + 1)
            sumQ = np.bincount(qq, termQ, minlength=i + 1)
            q_all = np.arange(i + 1)
            P[n, i - q_all, q_all] = sumP
            V[n, i - q_all, q_all] = sumP + sumV
            Q[n, i - q_all, q_all] = sumQ
    return {"P": P, "V": V, "Q": Q}


def series_coefficients(kmax=_KMAX_DEFAULT):
    """Compute the lambda-independent coefficient arrays from the recurrences.

    Args:
        kmax: Highest power of ``t`` kept.

    Returns:
        dict family -> array (kmax+1, kmax+1), ``C[k, q]`` with
        ``f_k(lambda) t^k = u^k sum_q C[k, q] mu^q nu^(k-q)``, ``u = 2/s``,
        ``mu = lambda/(1+lambda)``, ``nu = 1/(1+lambda)``.
    """
    solved = {}
    out = {}
    for fam, (prob, init, n0, arr, nout, c, _, _) in _FAMILY_SPEC.items():
        key = (prob, init, n0)
        if key not in solved:
            solved[key] = _solve_problem(prob, init, n0, kmax)
        A = solved[key][arr]
        C = np.zeros((kmax + 1, kmax + 1))
        for k in range(kmax + 1):
            q = np.arange(k + 1)
            C[k, q] = c * A[nout, k - q, q]
        out[fam] = C
    return out


@lru_cache(maxsize=1)
def coefficients():
    """The stored coefficient arrays (see :func:`series_coefficients`), shape (11, K+1, K+1)."""
    path = resources.files(__package__).joinpath("data", _DATA)
    with path.open("rb") as fh, np.load(fh) as z:
        return np.stack([z[f] for f in FAMILIES])


def _u_coefficients(lam, C):
    """Coefficients ``c_m(lambda)`` of the series in ``u = 2/s``, shape (L, 11, K+1)."""
    lam = np.atleast_1d(np.asarray(lam, float))
    K = C.shape[-1] - 1
    mu, nu = lam / (1 + lam), 1 / (1 + lam)
    k = np.arange(K + 1)
    # W[l, k, q] = mu^q nu^(k-q) for q <= k (log form avoids over/underflow)
    e = k[:, None] - k[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        logw = k[None, None, :] * np.log(mu)[:, None, None] + e[None] * np.log(nu)[:, None, None]
    W = np.where(e[None] >= 0, np.exp(np.where(e[None] >= 0, logw, 0.0)), 0.0)
    return np.einsum("fkq,lkq->lfk", C, W)


#: 12 scalars that carry an extra factor lambda in the table normalisation
#: (established against the tables at lambda = 0.01 .. 100; all C, H, M scalars).
_LAM12 = np.array([f in ("XC", "YC", "YH", "XM", "YM", "ZM") for f in FAMILIES])


def _parity_split(c, lam=None):
    """Split ``c_m`` (..., 11, K+1) into the 11 and 12 series in table units."""
    K = c.shape[-1] - 1
    m = np.arange(K + 1)
    par11 = np.array([_FAMILY_SPEC[f][6] for f in FAMILIES])
    sgn12 = np.array([_FAMILY_SPEC[f][7] for f in FAMILIES])
    even = (m % 2 == 0)[None, :]
    mask11 = np.where(par11[:, None] == 0, even, ~even)
    c11 = np.where(mask11, c, 0.0)
    c12 = np.where(mask11, 0.0, c) * sgn12[:, None]
    if lam is not None:
        # the tables scale the 12 rotation/stresslet scalars (C, H, M) by one more lam
        c12 = c12 * np.where(_LAM12, lam, 1.0)[:, None]
    return np.stack([c11, c12], axis=-3)  # (..., 2, 11, K+1)


def far_field_series(s, lam, kmax=None):
    """Plain twin-multipole series (no singular subtraction), table normalisation.

    Args:
        s: ``s = 2 r/(a_1 + a_2)`` (P,), > 2 (converges slowly near 2).
        lam: Size ratio ``a_2/a_1`` (scalar).
        kmax: Highest power kept (default: all stored).

    Returns:
        Array (P, 2, 11).
    """
    C = coefficients()
    if kmax is not None:
        C = C[:, : kmax + 1, : kmax + 1]
    c = _parity_split(_u_coefficients(lam, C)[0], float(lam))  # (2, 11, K+1)
    u = 2.0 / np.atleast_1d(np.asarray(s, float))
    up = u[:, None] ** np.arange(c.shape[-1])[None, :]
    return np.einsum("gfk,pk->pgf", c, up)


def _singular_coefficients(lam):
    """``g_1, g_2, g_3`` of all 22 scalars, shape (3, 2, 11), from :func:`.nearfield.singular_part`.

    The singular part is exactly ``g_1/xi + g_2 L + g_3 xi L + g_0`` for ``xi < 1``
    (``L = ln(1/xi)``); four gaps determine the coefficients.
    """
    from .nearfield import singular_part

    xi = np.array([0.05, 0.1, 0.2, 0.4])
    L = -np.log(xi)
    basis = np.stack([1 / xi, L, xi * L, np.ones_like(xi)], axis=1)
    vals = singular_part(xi, lam).reshape(4, 22)
    g = np.linalg.solve(basis, vals)  # (4, 22)
    return g[:3].reshape(3, 2, 11)


def _model_taylor(K):
    """Taylor coefficients in ``u`` of the model singular functions, shape (2 parities, 3, K+1)."""
    m = np.arange(K + 1)
    d = np.zeros((2, 3, K + 1))
    ev = m % 2 == 0
    j = m // 2
    # even: 1/(1-u^2), -ln(1-u^2), -(1-u^2) ln(1-u^2)
    d[0, 0, ev] = 1.0
    d[0, 1, ev & (m > 0)] = 1.0 / j[ev & (m > 0)]
    d[0, 2, m == 2] = 1.0
    sel = ev & (m >= 4)
    d[0, 2, sel] = -1.0 / (j[sel] * (j[sel] - 1))
    # odd: u/(1-u^2), ln((1+u)/(1-u)), (1-u^2) ln((1+u)/(1-u))
    od = ~ev
    d[1, 0, od] = 1.0
    d[1, 1, od] = 2.0 / m[od]
    d[1, 2, m == 1] = 2.0
    sel = od & (m >= 3)
    d[1, 2, sel] = -4.0 / (m[sel] * (m[sel] - 2))
    return d


def _model_functions(u):
    """Closed forms of the model singular functions, shape (2 parities, 3, P)."""
    one = 1.0 - u * u
    lg_e = -np.log(one)
    lg_o = np.log((1 + u) / (1 - u))
    return np.array([[1 / one, lg_e, one * lg_e], [u / one, lg_o, one * lg_o]])


def resistance_scalars(xi, lam, kmax=None):
    """All 22 two-sphere resistance scalars at gaps ``xi`` for one size ratio.

    The twin-multipole series with the near-field singularity subtracted
    analytically (module docstring); valid for every ``xi > 0``, the truncation
    error decaying like ``K^-3 u^K/(1-u)`` (``u = 2/(2+xi)``) and like ``K^-2`` at
    contact.

    Args:
        xi: Scaled gaps ``s - 2`` (P,), positive.
        lam: Size ratio ``a_2/a_1`` (scalar).
        kmax: Highest power kept (default: all stored).

    Returns:
        Array (P, 2, 11) in the normalisation of the tables (``[:, 0]`` 11, ``[:, 1]`` 12).
    """
    C = coefficients()
    if kmax is not None:
        C = C[:, : kmax + 1, : kmax + 1]
    K = C.shape[-1] - 1
    c = _parity_split(_u_coefficients(lam, C)[0], float(lam))  # (2, 11, K+1)
    g = _singular_coefficients(float(lam))  # (3, 2, 11)
    par11 = np.array([_FAMILY_SPEC[f][6] for f in FAMILIES])
    parity = np.stack([par11, 1 - par11])  # (2, 11): parity of the 11 / 12 series
    dmod = _model_taylor(K)  # (2, 3, K+1)
    d = np.einsum("jgf,gfjk->gfk", g, dmod[parity])
    e = c - d  # remainder coefficients (2, 11, K+1)
    xi = np.atleast_1d(np.asarray(xi, float))
    u = 2.0 / (2.0 + xi)
    up = u[:, None] ** np.arange(K + 1)[None, :]
    rem = np.einsum("gfk,pk->pgf", e, up)
    mf = _model_functions(u)  # (2, 3, P)
    sing = np.einsum("jgf,gfjp->pgf", g, mf[parity])
    return rem + sing


def contact_constants(lam, kmax=None):
    """Jeffrey-Onishi constants ``A(lambda) = lim (f - g_1/xi - g_2 ln(1/xi) - g_3 xi ln(1/xi))``.

    From the singularity-subtracted series at ``u = 1``: ``A = sum_m (c_m - d_m) + a``
    with ``a`` the finite part of the model functions at contact (even series
    ``3 g_1/4``; odd series ``g_1/4 + g_2 ln 4``). The neglected tail of the sum
    (coefficients ``~ m^-3``) is estimated from the last terms and added.

    Args:
        lam: Size ratio (scalar).
        kmax: Highest power kept (default: all stored).

    Returns:
        Array (2, 11); X^C's constant is included in :func:`.nearfield.singular_part`
        and is subtracted here as well (so ``f_sing + A`` is the contact form).
    """
    from .nearfield import singular_part

    C = coefficients()
    if kmax is not None:
        C = C[:, : kmax + 1, : kmax + 1]
    K = C.shape[-1] - 1
    c = _parity_split(_u_coefficients(lam, C)[0], float(lam))
    g = _singular_coefficients(float(lam))
    par11 = np.array([_FAMILY_SPEC[f][6] for f in FAMILIES])
    parity = np.stack([par11, 1 - par11])
    e = c - np.einsum("jgf,gfjk->gfk", g, _model_taylor(K)[parity])
    total = e.sum(axis=-1)
    # tail: the non-zero coefficients (one parity) behave as alpha m^-3; fit alpha on
    # the last quarter and add alpha * sum_{m > K, same parity} m^-3
    m = np.arange(K + 1)
    tail_m = np.arange(K + 1, 40 * K)
    for gi in range(2):
        for f in range(11):
            par = parity[gi, f]
            sel = (m % 2 == par) & (m > 3 * K // 4)
            alpha = np.mean(e[gi, f, sel] * m[sel] ** 3.0)
            mt = tail_m[tail_m % 2 == par]
            total[gi, f] += alpha * np.sum(mt**-3.0) + alpha * (40 * K) ** -2.0 / 4
    finite = np.where(parity == 0, 0.75 * g[0], 0.25 * g[0] + np.log(4.0) * g[1])
    # singular_part's own constant (X^C) is part of f_sing
    xi = np.array([0.05, 0.1, 0.2, 0.4])
    L = -np.log(xi)
    basis = np.stack([1 / xi, L, xi * L, np.ones_like(xi)], axis=1)
    g0 = np.linalg.solve(basis, singular_part(xi, float(lam)).reshape(4, 22))[3].reshape(2, 11)
    return total + finite - g0


def _main():  # pragma: no cover - offline generation
    import argparse
    import time

    ap = argparse.ArgumentParser(description="regenerate the twin-multipole coefficients")
    ap.add_argument("--kmax", type=int, default=_KMAX_DEFAULT)
    args = ap.parse_args()
    t0 = time.perf_counter()
    co = series_coefficients(args.kmax)
    path = resources.files(__package__).joinpath("data", _DATA)
    np.savez_compressed(str(path), kmax=args.kmax, **co)
    print(f"wrote {path} (kmax={args.kmax}) in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":  # pragma: no cover
    _main()
