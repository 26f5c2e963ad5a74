"""Two-sphere resistance functions and the two-body lubrication correction.

The scalars ``X^A, Y^A, Y^B, X^C, Y^C, X^G, Y^G, Y^H, X^M, Y^M, Z^M`` (the ``11``
and ``12`` functions, Kim & Karrila, *Microhydrodynamics*, ch. 11) are read from
the tables in ``data/`` (provenance in ``data/README.md``): the exact values
(``two_sphere_resistance.csv``) and the same with the two-body far field
(inverse of the two-sphere RPY mobility) subtracted
(``two_sphere_resistance_minus_farfield.csv``), the lubrication correction
``R_2B - R_2B,inf`` of Stokesian dynamics.

Nondimensionalisation (table convention, checked in the tests): for the pair
(alpha, beta) with ``lambda = a_beta / a_alpha``, multiply ``A`` by
``6 pi eta a_alpha``, ``B, G`` by ``4 pi eta a_alpha^2``, ``C, H`` by
``8 pi eta a_alpha^3`` and ``M`` by ``(20/3) pi eta a_alpha^3``;
``s' = 2 r / (a_alpha + a_beta)``, ``xi = s' - 2`` the scaled gap.

Evaluation (:class:`TwoSphereTable`): every scalar is written as
``f = w(xi) f_sing(xi, lambda) + r(xi, lambda)``, ``f_sing`` the exact
Jeffrey-Onishi singular part (``1/xi``, ``ln(1/xi)``, ``xi ln(1/xi)`` terms)
for the actual size ratio (:mod:`.nearfield`, core coefficients for ``X^A, Y^A,
Y^B, Y^C``) and ``w`` a smooth switch from 1 (``xi < 0.05``) to 0
(``xi > 0.5``). The bounded remainder ``r``:

- at the tabulated ratios (0.01, 0.1, 1, 10, 100): a cubic spline in ``ln xi``
  through the table's gaps (the table is reproduced at its nodes);
- at any other ratio (default ``midfield="series"``): computed at the actual
  ``lambda`` from the Jeffrey-Onishi / Jeffrey twin-multipole series with the
  singularity subtracted (:mod:`.twin_multipole`), blended near contact
  (``taper(xi, 0.01, 0.05)``) into the Jeffrey-Onishi contact form
  ``f_sing + A(lambda)``, ``A`` from the same series (the construction of the
  tables themselves: contact form near, exact solution beyond). For the
  lubrication correction the inverse two-sphere RPY resistance
  (:func:`rpy_resistance_scalars`) is subtracted. Nothing is interpolated in
  ``lambda``; per ratio the remainder is splined in ``ln xi`` on 121 gaps and
  cached (about 0.5 s per new ratio).
- ``midfield="interpolate"``: the previous method, a cubic spline of ``r`` in
  ``ln lambda`` between the tabulated ratios (12 scalars divided by
  ``((1+lambda)/2)^n`` first); kept for comparison.

Leave-one-out (``lambda = 1`` removed from the tables and predicted; error of the
22 x 22 correction relative to ``max |R_exact|``) is at most 4e-4 with the
series (at ``xi = 0.025``, where the tables switch method) against up to 0.38
with the interpolation (``tests/stokesian/test_stokesian_twin_multipole.py``).
Below the innermost gap (``xi < 1e-5``) ``r`` is held at its innermost value,
i.e. ``f = f_sing + A(lambda) + O(xi)`` (the Jeffrey-Onishi form); beyond
``s' = 4.5`` the lubrication correction is zero (its largest component there,
``X^A_11 - X^A_11,inf``, is about 1e-3 of ``X^A_11``).

Overlapping or touching pairs (``xi <= xi_min``) are regularised to
``xi = xi_min`` (default ``1e-5``, the table's innermost gap); the number of
regularised pairs is reported by :func:`lubrication_correction`.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

import numpy as np
from scipy.interpolate import CubicSpline

from .nearfield import singular_part, taper
from .rpy import _EPS, STRESSLET_BASIS

__all__ = [
    "SCALARS",
    "TwoSphereTable",
    "lubrication_correction",
    "near_field_pairs",
    "pair_resistance_blocks",
    "rpy_resistance_scalars",
]

#: Column order of the scalars in the tables.
SCALARS = ("XA", "YA", "YB", "XC", "YC", "XG", "YG", "YH", "XM", "YM", "ZM")
_XI_TABLE_MIN = 1e-5


class TwoSphereTable:
    """Two-sphere resistance scalars at any gap and size ratio.

    Each scalar is split as ``f = w(xi) f_sing(xi, lambda) + r(xi, lambda)``
    with ``f_sing`` the exact Jeffrey-Onishi singular part for the actual
    ``lambda`` (:func:`.nearfield.singular_part`) and ``w`` a smooth switch
    (:func:`.nearfield.taper`, 1 for ``xi < 0.05``, 0 for ``xi > 0.5``). The
    bounded remainder ``r`` is tabulated at the table's gaps and ratios and
    splined in ``ln xi``. For untabulated ``lambda`` it comes from the
    twin-multipole series at that ``lambda`` (:meth:`series_remainder`,
    default) or, with ``midfield="interpolate"``, from a cubic spline in
    ``ln lambda`` between the tabulated ratios (12 scalars divided by
    ``((1 + lambda)/2)^n`` first, ``n`` the power of ``a`` in their
    Jeffrey-Onishi normalisation). At tabulated ratios the result reproduces
    the table at its nodes; below the innermost gap ``r`` is held at its
    innermost value (its limit ``A(lambda)`` to O(xi)).

    Args:
        kind: ``"minus_farfield"`` (lubrication correction) or ``"exact"``.
        exclude: Size ratios to leave out of the table (leave-one-out
            validation at an untabulated ratio).
        midfield: ``"series"`` or ``"interpolate"`` (see above).
    """

    def __init__(self, kind="minus_farfield", exclude=(), midfield="series"):
        if midfield not in ("series", "interpolate"):
            raise ValueError("midfield must be 'series' or 'interpolate'")
        self.kind = kind
        self.midfield = midfield
        name = {
            "minus_farfield": "two_sphere_resistance_minus_farfield.csv",
            "exact": "two_sphere_resistance.csv",
        }[kind]
        path = resources.files(__package__).joinpath("data", name)
        lines = path.read_text().splitlines()
        rows = [ln.split(",") for ln in lines if ln.strip() and _isnum(ln.split(",")[0])]
        raw = np.array(rows, dtype=float)
        for lam in exclude:
            raw = raw[~np.isclose(raw[:, 1], lam, rtol=1e-10)]
        self.lambdas = np.unique(raw[:, 1])
        self.s = np.unique(raw[:, 0])
        ns, nl = self.s.size, self.lambdas.size
        vals = np.empty((nl, 2, ns, 11))
        for row in raw:
            il = np.searchsorted(self.lambdas, row[1])
            isd = np.searchsorted(self.s, row[0])
            vals[il, int(row[2]), isd] = row[3:]
        self.values = vals
        self.xi_nodes = self.s - 2.0
        self.s_max = self.s[-1]
        w = taper(self.xi_nodes)[:, None, None]
        rem = np.empty_like(vals)
        for il, lam in enumerate(self.lambdas):
            r = np.moveaxis(vals[il], 1, 0) - w * singular_part(self.xi_nodes, lam)
            r[:, 1] /= _scale12(lam)
            rem[il] = np.moveaxis(r, 0, 1)
        self.remainder = rem
        self._spl = CubicSpline(np.log(self.xi_nodes), rem, axis=2)
        self._series_cache = {}

    def remainder_at_table_lambdas(self, xi):
        """Scaled remainder ``r`` at the tabulated ratios.

        Args:
            xi: Scaled gaps (P,), positive.

        Returns:
            Array (n_lambda, 2, P, 11); zero beyond the table's largest ``s'``.
        """
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        lo = np.log(np.clip(xi, self.xi_nodes[0], self.xi_nodes[-1]))
        out = self._spl(lo)
        out[:, :, xi > self.xi_nodes[-1]] = 0.0
        return out

    def at_table_lambdas(self, xi):
        """Scalars at the tabulated size ratios.

        Args:
            xi: Scaled gaps (P,), positive.

        Returns:
            Array (n_lambda, 2, P, 11); zero beyond the table's largest ``s'``.
        """
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        out = self.remainder_at_table_lambdas(xi)
        w = taper(xi)[:, None, None]
        for il, lam in enumerate(self.lambdas):
            sp = w * singular_part(xi, lam)  # (P, 2, 11)
            out[il, 1] *= _scale12(lam)
            out[il] += np.moveaxis(sp, 1, 0)
        out[:, :, xi > self.xi_nodes[-1]] = 0.0
        return out

    def __call__(self, xi, lam):
        """Scalars at gaps ``xi`` and size ratios ``lam`` (any, within the table's range).

        Args:
            xi: Scaled gaps (P,), positive.
            lam: Size ratios ``a_beta / a_alpha`` (P,), within [0.01, 100].

        Returns:
            Array (P, 2, 11): ``[:, 0]`` the alpha-alpha (11) scalars, ``[:, 1]`` the
            alpha-beta (12) scalars.
        """
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        lam = np.broadcast_to(np.asarray(lam, dtype=float), xi.shape)
        lo_l, hi_l = self.lambdas[0], self.lambdas[-1]
        if np.any((lam < lo_l * (1 - 1e-12)) | (lam > hi_l * (1 + 1e-12))):
            raise ValueError(f"size ratio outside the tabulated range {lo_l:g} .. {hi_l:g}")
        rem = self.remainder_at_table_lambdas(xi)  # (nl, 2, P, 11)
        wts = _spline_weights(np.log(self.lambdas), np.log(lam))  # (P, nl)
        # snap exactly tabulated ratios to one-hot weights (bitwise table values)
        hit = np.isclose(lam[:, None], self.lambdas[None, :], rtol=1e-10)
        rows = hit.any(axis=1)
        wts[rows] = hit[rows].astype(float)
        out = np.einsum("pl,lgpk->pgk", wts, rem)
        out[:, 1] *= _scale12(lam)
        if self.midfield == "series":
            # untabulated ratios: remainder from the twin-multipole series at the
            # actual lambda (no interpolation in lambda)
            for lu in np.unique(lam[~rows]):
                sel = (lam == lu) & ~rows
                out[sel] = self.series_remainder(lu)(np.log(np.clip(xi[sel], *self._xi_range)))
        out += taper(xi)[:, None, None] * singular_part(xi, lam)
        out[xi > self.xi_nodes[-1]] = 0.0
        return out

    _xi_range = (_XI_TABLE_MIN, 2.5)

    def series_remainder(self, lam):
        """Spline (in ``ln xi``) of the remainder ``f - w f_sing`` from the series at ``lam``.

        Built on 121 gaps log-spaced over ``1e-5 .. 2.5`` and cached per ratio.
        The remainder is ``r = b(xi) r_contact + (1 - b(xi)) r_series`` with
        ``r_series = f_series - w f_sing`` the twin-multipole scalars
        (:func:`.twin_multipole.resistance_scalars`), ``r_contact = A(lambda)``
        the Jeffrey-Onishi contact form (:func:`.twin_multipole.contact_constants`;
        the tables' own near-field definition) and ``b = taper(xi, 0.01, 0.05)``.
        For the ``minus_farfield`` kind the inverse two-sphere RPY resistance
        (:func:`rpy_resistance_scalars`) is subtracted as well.

        Args:
            lam: Size ratio (scalar).

        Returns:
            Callable of ``ln xi`` returning (P, 2, 11).
        """
        key = float(lam)
        spl = self._series_cache.get(key)
        if spl is None:
            from . import twin_multipole as tm

            xi = np.geomspace(*self._xi_range, 121)
            w = taper(xi)[:, None, None]
            sing = singular_part(xi, key)
            r_series = tm.resistance_scalars(xi, key) - w * sing
            r_contact = tm.contact_constants(key)[None] + (1 - w) * sing
            b = taper(xi, 0.01, 0.05)[:, None, None]
            r = b * r_contact + (1 - b) * r_series
            if self.kind == "minus_farfield":
                # the tables subtract R_2B,inf frozen near contact (matches them to
                # 1e-4 absolute for xi < 1e-3, where R_2B ~ 1/xi dominates anyway)
                r = r - rpy_resistance_scalars(np.maximum(xi, 1e-3), key)
            spl = CubicSpline(np.log(xi), r, axis=0)
            if len(self._series_cache) > 256:
                self._series_cache.clear()
            self._series_cache[key] = spl
        return spl


#: Power of ((1 + lambda)/2) in the Jeffrey-Onishi normalisation of each 12 scalar.
_NPOW12 = np.array([1, 1, 2, 3, 3, 2, 2, 3, 3, 3, 3])


def _scale12(lam):
    """``((1 + lambda)/2)^n`` per scalar, shape lam.shape + (11,)."""
    return ((1.0 + np.asarray(lam, float)[..., None]) / 2.0) ** _NPOW12


def _isnum(s):
    try:
        float(s)
    except ValueError:
        return False
    return True


def _spline_weights(nodes, x):
    """Weights ``w[..., l]`` with ``spline(x) = sum_l w_l y_l`` (not-a-knot cubic spline)."""
    eye = np.eye(nodes.size)
    return CubicSpline(nodes, eye, axis=0)(np.asarray(x, float))


@lru_cache(maxsize=64)
def _design(lam):
    """Linear map from the 44 scalars of a pair (a_i = 1, a_j = lam) to its 22 x 22 blocks."""
    d = np.array([[0.3, -0.5, 0.8]]) / np.linalg.norm([0.3, -0.5, 0.8])
    eye = np.eye(44)  # one unit scalar per row, assembled in one batch
    blocks = _assemble_pair(
        eye[:, :22].reshape(44, 2, 11),
        eye[:, 22:].reshape(44, 2, 11),
        np.repeat(d, 44, axis=0),
        np.ones(44),
        np.full(44, lam),
    )
    return d[0], blocks.reshape(44, -1).T


def rpy_resistance_scalars(xi, lam):
    """Scalars of the two-sphere far-field resistance ``R_2B,inf = (M_RPY)^-1``.

    The inverse of the free-space two-sphere RPY (FTS) mobility of :mod:`.rpy`,
    projected on the 22 scalars of row particle 1 (``a_1 = 1``, ``a_2 = lam``) by
    least squares on the tensor forms of :func:`pair_resistance_blocks`.

    Args:
        xi: Scaled gaps (P,), positive.
        lam: Size ratio (scalar).

    Returns:
        Array (P, 2, 11) in the table normalisation.
    """
    from . import _kernels
    from .rpy import pair_blocks_fast, self_blocks

    d, D = _design(float(lam))
    xi = np.atleast_1d(np.asarray(xi, float))
    n = xi.size
    r = (2.0 + xi) * (1.0 + lam) / 2.0
    x = -r[:, None] * d[None]  # x_1 - x_2
    a1, a2 = np.ones(n), np.full(n, float(lam))
    m = np.zeros((n, 22, 22))
    m[:, :11, :11] = self_blocks(a1)
    m[:, 11:, 11:] = self_blocks(a2)
    m12 = pair_blocks_fast(_kernels.free(r), x, a1, a2)
    m[:, :11, 11:] = m12
    m[:, 11:, :11] = np.swapaxes(m12, 1, 2)
    m = 0.5 * (m + np.swapaxes(m, 1, 2))
    rinv = np.linalg.inv(m).reshape(n, -1)
    sol = rinv @ np.linalg.pinv(D).T  # least squares, (n, 44)
    return sol[:, :22].reshape(n, 2, 11)


@lru_cache(maxsize=2)
def _table(kind):
    return TwoSphereTable(kind)


def _blocks_from_scalars(sc, d, a):
    """Dimensional K&K tensors for row particle alpha, all in the SPD convention.

    Args:
        sc: (P, 11) scalars (one of the 11 or 12 sets).
        d: (P, 3) unit vectors from alpha to beta.
        a: (P,) radius of alpha.

    Returns:
        dict of tensors A (P,3,3), B (P,3,3), C, G (P,3,3,3), H (P,3,3,3), M (P,5,5).
    """
    X = dict(zip(SCALARS, sc.T, strict=True))
    eye = np.eye(3)
    dd = np.einsum("pi,pj->pij", d, d)
    perp = eye - dd
    fa, fb, fc, fm = 6 * np.pi * a, 4 * np.pi * a**2, 8 * np.pi * a**3, 20 / 3 * np.pi * a**3

    def s(v, f):
        return (v * f)[:, None, None]

    A = s(X["XA"], fa) * dd + s(X["YA"], fa) * perp
    B = s(X["YB"], fb) * np.einsum("ijk,pk->pij", _EPS, d)
    C = s(X["XC"], fc) * dd + s(X["YC"], fc) * perp
    # G, H and M contracted with the 5-basis by hand (the basis tensors E_l are symmetric,
    # traceless and orthonormal; the rank-3 and rank-4 tensors are never formed): with
    # u_l = E_l d and v_l = d . E_l d, K&K's
    #   G_ijk = XG (d_i d_j - delta_ij/3) d_k + YG (d_i delta_jk + d_j delta_ik - 2 d_i d_j d_k)
    #   H_ijk = YH (eps_ikm d_m d_j + eps_jkm d_m d_i)
    # give E_l : G = XG v_l d + YG (2 u_l - 2 v_l d) and E_l : H = -2 YH u_l x d (as rows
    # (P, 5, 3); the same contraction over the other index pair is their transpose), and
    # E:d0:E = 1.5 v v^T, E:d1:E = 2 u.u^T - 2 v v^T, E:d2:E = I - 2 u.u^T + v v^T / 2
    u = np.einsum("kij,pj->pki", STRESSLET_BASIS, d)
    v = np.einsum("pki,pi->pk", u, d)
    vd = v[:, :, None] * d[:, None, :]
    G5 = s(X["XG"], fb) * vd + s(X["YG"], fb) * (2 * u - 2 * vd)
    H5 = s(X["YH"], fc) * (-2 * np.cross(u, d[:, None, :]))
    vv = v[:, :, None] * v[:, None, :]
    uu = np.einsum("pki,pni->pkn", u, u)

    M = (s(X["XM"], fm) * (1.5 * vv) + s(X["YM"], fm) * (2 * uu - 2 * vv)
         + s(X["ZM"], fm) * (np.eye(5) - 2 * uu + 0.5 * vv))  # fmt: skip
    return {"A": A, "B": B, "C": C, "G5": G5, "H5": H5, "M": M}


def pair_resistance_blocks(xi_pos, ai, aj, d, kind="minus_farfield"):
    """Two-sphere resistance blocks in the SPD convention of :mod:`.rpy`.

    For each pair (i, j) returns the 22 x 22 matrix relating
    ``(F_i, L_i, S_i, F_j, L_j, S_j)`` (exerted on the fluid; ``S`` = minus the
    Batchelor stresslet, 5-basis) to ``(U_i - U_inf, Omega_i - Omega_inf,
    -E_inf, U_j - ..., ...)``. This equals Kim & Karrila's grand resistance with
    their sign conventions (hydrodynamic force, Batchelor stresslet, ``U_inf - U``).

    Args:
        xi_pos: Scaled gaps ``2 r/(a_i + a_j) - 2`` (P,), positive.
        ai: Radii of particles i (P,).
        aj: Radii of particles j (P,).
        d: Unit vectors from i to j (P, 3).
        kind: ``"minus_farfield"`` (``R_2B - R_2B,inf``) or ``"exact"`` (``R_2B``).

    Returns:
        Array (P, 22, 22), viscosity 1.
    """
    tab = _table(kind)
    ai = np.asarray(ai, dtype=float)
    aj = np.asarray(aj, dtype=float)
    s_i = tab(xi_pos, aj / ai)  # rows i: 11 and 12
    s_j = tab(xi_pos, ai / aj)  # rows j
    return _assemble_pair(s_i, s_j, d, ai, aj)


def _assemble_pair(s_i, s_j, d, ai, aj):
    """22 x 22 pair blocks from the scalars of both rows (linear in the 44 scalars).

    Args:
        s_i: (P, 2, 11) scalars of row particle i (``lambda = a_j/a_i``).
        s_j: (P, 2, 11) scalars of row particle j (``lambda = a_i/a_j``).
        d: (P, 3) unit vectors from i to j.
        ai: (P,) radii of i.
        aj: (P,) radii of j.

    Returns:
        Array (P, 22, 22).
    """
    blk = {
        (0, 0): _blocks_from_scalars(s_i[:, 0], d, ai),
        (0, 1): _blocks_from_scalars(s_i[:, 1], d, ai),
        (1, 1): _blocks_from_scalars(s_j[:, 0], -d, aj),
        (1, 0): _blocks_from_scalars(s_j[:, 1], -d, aj),
    }
    P = d.shape[0]
    out = np.zeros((P, 22, 22))
    for al in range(2):
        for be in range(2):
            b, bt = blk[(al, be)], blk[(be, al)]
            r0, c0 = 11 * al, 11 * be
            out[:, r0 : r0 + 3, c0 : c0 + 3] = b["A"]
            out[:, r0 : r0 + 3, c0 + 3 : c0 + 6] = np.swapaxes(bt["B"], 1, 2)  # B~
            out[:, r0 + 3 : r0 + 6, c0 : c0 + 3] = b["B"]
            out[:, r0 + 3 : r0 + 6, c0 + 3 : c0 + 6] = b["C"]
            # G~_ijk = G_jki (of the transposed pair): F_i = G~_ijk E_jk, whose 5-basis
            # form is the transpose of E_l : G
            out[:, r0 : r0 + 3, c0 + 6 : c0 + 11] = np.swapaxes(bt["G5"], 1, 2)
            out[:, r0 + 3 : r0 + 6, c0 + 6 : c0 + 11] = np.swapaxes(bt["H5"], 1, 2)
            out[:, r0 + 6 : r0 + 11, c0 : c0 + 3] = b["G5"]
            out[:, r0 + 6 : r0 + 11, c0 + 3 : c0 + 6] = b["H5"]
            out[:, r0 + 6 : r0 + 11, c0 + 6 : c0 + 11] = b["M"]
    return out


def lubrication_correction(
    positions,
    radii,
    box=None,
    xi_min=_XI_TABLE_MIN,
    pairs=None,
    return_blocks=False,
    displacements=None,
):
    """Pairwise lubrication correction ``R_2B - R_2B,inf`` for a configuration.

    In a periodic cell the sum runs over every pair of spheres within the lubrication
    range ``s' < 4.5``, periodic images included: a pair may lubricate through more than
    one image, and a sphere lubricates with its own images when the cell is shorter than
    the range (``L < 4.5 (a_i + a_j) / 2``). A sphere and its image move together, so the
    pair block of ``(i, i + n)`` (listed for ``n`` and ``-n``, each with weight 1/2) adds
    all four of its sub-blocks to ``R_ii``.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`.rpy.Box` or ``None`` (free space).
        xi_min: Gaps ``xi = 2r/(a_i+a_j) - 2`` below this (including overlaps)
            are regularised to ``xi_min``.
        pairs: Optional (P, 2) candidate pairs ``i <= j``; default every pair and
            periodic image within range (:func:`.rpy.image_pairs`).
        return_blocks: Return ``(i, j, blocks (P, 22, 22), xi (P,))`` instead of the
            dense matrix (for sparse assembly); self-image blocks carry their weight 1/2.
        displacements: (P, 3) separations ``x_j + n - x_i`` of the given ``pairs``
            (their periodic images); without them the minimum image is used.

    Returns:
        (R, info): R the dense (11N, 11N) correction, particle-major like
        :class:`.rpy.RPYMobility`; info a dict with ``n_pairs`` (pairs within
        ``s' < 4.5``, each periodic image of a pair counted), ``n_self_image_pairs``,
        ``n_regularised`` and ``min_xi`` (before regularising).
    """
    x = np.asarray(positions, dtype=float).reshape(-1, 3)
    a = np.broadcast_to(np.asarray(radii, dtype=float), (x.shape[0],))
    n = x.shape[0]
    tab = _table("minus_farfield")
    if pairs is None and box is not None:
        ii, jj, d = near_field_pairs(x, a, box)
    else:
        if pairs is None:
            ii, jj = np.triu_indices(n, 1)
        else:
            ii, jj = np.asarray(pairs, dtype=np.int64).reshape(-1, 2).T
        if displacements is not None:
            d = np.asarray(displacements, dtype=float).reshape(-1, 3)
        else:
            d = x[jj] - x[ii]
            if box is not None:
                d = box.wrap(d)
    r = np.linalg.norm(d, axis=1)
    sdash = 2 * r / (a[ii] + a[jj])
    keep = sdash < tab.s_max
    ii, jj, d, r, sdash = ii[keep], jj[keep], d[keep], r[keep], sdash[keep]
    xi = sdash - 2
    # a sphere's own image is listed at +n and -n: half weight each
    weight = np.where(ii == jj, 0.5, 1.0)
    info = {
        "n_pairs": int(round(weight.sum())),
        "n_self_image_pairs": int(round(weight[ii == jj].sum())),
        "n_regularised": int(round(weight[xi < xi_min].sum())),
        "min_xi": float(xi.min()) if xi.size else np.inf,
    }
    xi_raw = xi
    xi = np.maximum(xi, xi_min)
    if ii.size:
        blocks = pair_resistance_blocks(xi, a[ii], a[jj], d / r[:, None])
        blocks *= weight[:, None, None]
    else:
        blocks = np.zeros((0, 22, 22))
    if return_blocks:
        return (ii, jj, blocks, xi_raw), info
    R = np.zeros((n, 11, n, 11))
    if ii.size:
        b4 = blocks.reshape(-1, 2, 11, 2, 11)
        np.add.at(R, (ii, slice(None), ii), b4[:, 0, :, 0, :])
        np.add.at(R, (ii, slice(None), jj), b4[:, 0, :, 1, :])
        np.add.at(R, (jj, slice(None), ii), b4[:, 1, :, 0, :])
        np.add.at(R, (jj, slice(None), jj), b4[:, 1, :, 1, :])
    return R.reshape(11 * n, 11 * n), info


def near_field_pairs(positions, radii, box):
    """Every pair within the lubrication range ``s' < 4.5`` in a periodic cell.

    Periodic images included (:func:`.rpy.image_pairs`): a pair of spheres appears once
    per image within range, and a sphere's own images appear as ``i == j`` at ``n`` and
    ``-n``.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`.rpy.Box`.

    Returns:
        (i, j, d): index arrays with ``i <= j`` and the separations ``x_j + n - x_i``
        (P, 3) of the image of ``j`` from ``i``.
    """
    from .rpy import image_pairs

    a = np.asarray(radii, float)
    r_cut = _table("minus_farfield").s_max * float(a.max())
    ii, jj, d = image_pairs(np.asarray(positions, float), box, r_cut)
    return ii, jj, -d
