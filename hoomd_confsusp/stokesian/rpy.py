"""FTS Rotne-Prager-Yamakawa grand mobility, free space and Ewald-summed.

Conventions (units: lengths in any unit, viscosity ``eta_f = 1``, so a mobility
entry is in units of ``1/eta_f`` times the appropriate length power):

The generalised velocity and force of particle ``i`` are the 11-vectors

    V_i = (U_i - U_inf(x_i), Omega_i - Omega_inf, -E_inf),   # 3 + 3 + 5
    F_i = (F_i, L_i, S_i),

where ``F_i`` and ``L_i`` are the force and torque the particle exerts on the
fluid (minus the hydrodynamic force and torque) and ``S_i`` is the first moment
of the force density the particle exerts on the fluid (symmetric, traceless).
``S_i`` is therefore minus the Batchelor stresslet: the particle-phase stress is
``-n <S_i>`` in this module's convention; :mod:`.viscosity` reports the
Batchelor sign. The grand mobility ``M`` with ``V = M F`` is symmetric and
positive definite (``F . V`` is the dissipation rate). Symmetric traceless
tensors are stored in the orthonormal basis :data:`STRESSLET_BASIS`
(``A:B = sum_k a_k b_k``).

Every coupling is a Faxen operator applied to the Oseen tensor
``8 pi eta G_ab = (delta_ab lap - d_a d_b) chi`` with ``chi = r``:

    M_UF = (1 + a_i^2 lap/6)(1 + a_j^2 lap/6) G
    M_UL = -1/2 eps_bcd d_c G_ad (1 + a_i^2 lap/6)
    M_OmF = 1/2 eps_acd d_c G_db (1 + a_j^2 lap/6)
    M_OmL = -1/4 eps_acd eps_bef d_c d_e G_df
    M_US = -d_c G_ab (1 + a_i^2 lap/6)(1 + a_j^2 lap/10)      (sym. in bc)
    M_OmS = -1/2 eps_ade d_d d_c G_eb (1 + a_j^2 lap/10)
    M_EF = d_a G_bc (1 + a_i^2 lap/10)(1 + a_j^2 lap/6)       (sym. in ab)
    M_EL = -1/2 eps_cde d_a d_d G_be (1 + a_i^2 lap/10)
    M_ES = -d_a d_d G_bc (1 + a_i^2 lap/10)(1 + a_j^2 lap/10)  (sym. in ab, cd)

evaluated at ``r = x_i - x_j``, with the exact single-sphere self terms
``1/(6 pi a)``, ``1/(8 pi a^3)`` and ``3/(20 pi a^3)``. For overlapping pairs
(``r < a_i + a_j``) the translation-translation, translation-rotation and
rotation-rotation blocks are replaced by the overlapping-sphere RPY forms
(Rotne & Prager 1969; Zuk, Wajnryb, Mizerski & Szymczak, J. Fluid Mech. 741, R5,
2014; Wajnryb, Mizerski, Zuk & Szymczak, J. Fluid Mech. 731, R3, 2013), see
:func:`overlap_correction`; the stresslet couplings keep the non-overlapping
expressions (documented limitation).

Periodic boxes use Beenakker's (J. Chem. Phys. 85, 1581, 1986) Ewald splitting
with Hasimoto's screening function ``phi(k) = (1 + k^2/4xi^2 + k^4/8xi^4)
exp(-k^2/4xi^2)``: ``M = sum_n M_real(r_ij + n) + M_recip + self``, the
``k = 0`` term omitted (zero mean disturbance velocity, a uniform pressure
gradient balancing any net force). The real-space and reciprocal-space
cut-offs are chosen from a requested accuracy ``tol`` (see :func:`ewald_cutoffs`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache

import numpy as np

from . import _kernels

__all__ = [
    "STRESSLET_BASIS",
    "Box",
    "as_cell",
    "image_pairs",
    "RPYMobility",
    "ewald_cutoffs",
    "pair_blocks",
    "self_blocks",
    "sym_to_vec5",
    "vec5_to_sym",
]

_S2 = np.sqrt(2.0)
_S6 = np.sqrt(6.0)

#: Orthonormal basis of symmetric traceless 3x3 tensors, shape (5, 3, 3):
#: (xx - yy)/sqrt2, (xx + yy - 2zz)/sqrt6, (xy + yx)/sqrt2, (xz + zx)/sqrt2, (yz + zy)/sqrt2.
STRESSLET_BASIS = np.zeros((5, 3, 3))
STRESSLET_BASIS[0, 0, 0], STRESSLET_BASIS[0, 1, 1] = 1 / _S2, -1 / _S2
STRESSLET_BASIS[1, 0, 0] = STRESSLET_BASIS[1, 1, 1] = 1 / _S6
STRESSLET_BASIS[1, 2, 2] = -2 / _S6
STRESSLET_BASIS[2, 0, 1] = STRESSLET_BASIS[2, 1, 0] = 1 / _S2
STRESSLET_BASIS[3, 0, 2] = STRESSLET_BASIS[3, 2, 0] = 1 / _S2
STRESSLET_BASIS[4, 1, 2] = STRESSLET_BASIS[4, 2, 1] = 1 / _S2

_EPS = np.zeros((3, 3, 3))
for _a, _b, _c in itertools.permutations(range(3)):
    _EPS[_a, _b, _c] = np.linalg.det(np.eye(3)[[_a, _b, _c]])
_DELTA = np.eye(3)


def sym_to_vec5(t):
    """Project symmetric tensors ``t[..., 3, 3]`` onto :data:`STRESSLET_BASIS`.

    Args:
        t: Array of shape (..., 3, 3).

    Returns:
        Array of shape (..., 5), ``t_k = t : e_k`` (the trace part is dropped).
    """
    return np.einsum("...ab,kab->...k", t, STRESSLET_BASIS)


def vec5_to_sym(v):
    """Inverse of :func:`sym_to_vec5` for traceless symmetric tensors."""
    return np.einsum("...k,kab->...ab", v, STRESSLET_BASIS)


@dataclass(frozen=True)
class Box:
    """Triply periodic cell given by its lattice vectors.

    Attributes:
        matrix: (3, 3) array whose rows are the lattice vectors ``a_1, a_2, a_3``.
    """

    matrix: np.ndarray

    def __post_init__(self):
        try:
            m = np.array(self.matrix, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("box: the lattice matrix cannot be read as numbers") from None
        if m.shape != (3, 3):
            raise ValueError(f"box: the lattice matrix must be 3 x 3, got shape {m.shape}")
        if not np.all(np.isfinite(m)):
            raise ValueError(f"box: the lattice vectors contain NaN or infinity: {m.tolist()}")
        lengths = np.linalg.norm(m, axis=1)
        vol = abs(np.linalg.det(m))
        if np.any(lengths <= 0) or not vol > 1e-12 * np.prod(lengths):
            raise ValueError(
                f"box: the lattice vectors must be non-zero and span a volume, got {m.tolist()}"
            )
        object.__setattr__(self, "matrix", m)

    @classmethod
    def orthorhombic(cls, lx, ly, lz, xy_shift=0.0):
        """Orthorhombic box with an optional Lees-Edwards shift.

        Args:
            lx: Edge length along x.
            ly: Edge length along y.
            lz: Edge length along z.
            xy_shift: x-offset of the image one period up in y (Lees-Edwards
                shift ``gamma * Ly``, wrapped to ``[-lx/2, lx/2)``).

        Raises:
            ValueError: an edge length that is not finite and positive, or a shift that
                is not finite (the message names it: ``box.Lx`` ...).
        """
        from hoomd_confsusp import _validate

        lx = _validate.positive("box.Lx", lx)
        ly = _validate.positive("box.Ly", ly)
        lz = _validate.positive("box.Lz", lz)
        try:
            xy_shift = float(xy_shift)
        except (TypeError, ValueError):
            raise ValueError(f"box: xy_shift must be a number, got {xy_shift!r}") from None
        if not np.isfinite(xy_shift):
            raise ValueError(f"box: xy_shift must be finite, got {xy_shift!r}")
        shift = (xy_shift + lx / 2) % lx - lx / 2
        return cls(np.array([[lx, 0.0, 0.0], [shift, ly, 0.0], [0.0, 0.0, lz]]))

    @property
    def volume(self):
        """Cell volume."""
        return abs(np.linalg.det(self.matrix))

    @property
    def reciprocal(self):
        """Rows ``b_i`` with ``a_i . b_j = 2 pi delta_ij``."""
        return 2 * np.pi * np.linalg.inv(self.matrix).T

    def wrap(self, d):
        """Nearest-image wrapping of displacement vectors (exact for orthorhombic)."""
        frac = d @ np.linalg.inv(self.matrix)
        frac -= np.round(frac)
        return frac @ self.matrix


def as_cell(box, y_period=None):
    """A triply periodic :class:`Box` from either box type the project uses.

    Args:
        box: :class:`Box` (returned as is), ``None``, or the project's
            :class:`hoomd_confsusp.box.Box`: ``"lees_edwards"`` gives the sheared
            cell ``[[Lx, 0, 0], [strain Ly (wrapped), Ly, 0], [0, 0, Lz]]``;
            ``"slab"`` needs ``y_period`` (the y period of the cell that holds the
            walls and an outer solvent region, > the wall-to-wall extent).
        y_period: y period for a slab box.

    Returns:
        :class:`Box` or ``None``.
    """
    if box is None or isinstance(box, Box):
        return box
    from hoomd_confsusp.box import Box as ProjectBox

    if not isinstance(box, ProjectBox):
        raise TypeError("box must be a hoomd_confsusp.box.Box, a stokesian Box or None")
    if box.kind == "lees_edwards":
        return Box.orthorhombic(box.Lx, box.Ly, box.Lz, xy_shift=box.x_offset)
    if y_period is None:
        raise ValueError("a slab box is not periodic in y: give y_period (confined problem)")
    return Box.orthorhombic(box.Lx, float(y_period), box.Lz)


# ----------------------------------------------------------------------------
# radial-function tensor algebra


@cache
def _pairings(m):
    """All ways to choose disjoint index pairs among ``m`` indices.

    Returns a tuple of (pairs, singles); the term for a pairing with ``p`` pairs
    multiplies ``f_{m-p}``.
    """
    out = []

    def rec(rest, pairs):
        out.append(
            (tuple(pairs), tuple(i for i in range(m) if i not in {k for pr in pairs for k in pr}))
        )
        for ia in range(len(rest)):
            for ib in range(ia + 1, len(rest)):
                a, b = rest[ia], rest[ib]
                if pairs and (a, b) <= pairs[-1]:
                    continue
                rec([x for x in rest if x > a and x != b], [*pairs, (a, b)])

    rec(list(range(m)), [])
    # remove duplicates caused by the ordering rule
    seen, uniq = set(), []
    for pr, si in out:
        key = tuple(sorted(pr))
        if key not in seen:
            seen.add(key)
            uniq.append((key, si))
    return tuple(uniq)


def _radial_derivative(fn, x, m):
    """Cartesian derivative tensor ``d^m f(|x|)`` of a radial function.

    Uses ``d_{i1..im} f = sum_pairings (prod delta)(prod x) f_{m-p}`` with
    ``f_n = ((1/r) d/dr)^n f``.

    Args:
        fn: Array (5, P) of ``f_n`` values, n = 0..4.
        x: Array (P, 3) of separation vectors.
        m: Derivative order (0..4).

    Returns:
        Array of shape (P,) + (3,) * m.
    """
    npair = x.shape[0]
    out = np.zeros((npair,) + (3,) * m)
    letters = "abcdefgh"[:m]
    for pairs, singles in _pairings(m):
        n = m - len(pairs)
        ops, subs = [fn[n]], ["p"]
        for a, b in pairs:
            ops.append(_DELTA)
            subs.append(letters[a] + letters[b])
        for s in singles:
            ops.append(x)
            subs.append("p" + letters[s])
        out += np.einsum(",".join(subs) + "->p" + letters, *ops, optimize=True)
    return out


def _faxen(coefs, terms):
    """Sum ``sum_q coefs[q] * terms[q]`` with per-pair coefficients."""
    out = 0.0
    for q, c in enumerate(coefs):
        cq = np.asarray(c)
        out = out + cq.reshape(cq.shape + (1,) * (terms[q].ndim - cq.ndim)) * terms[q]
    return out


def pair_blocks(F, x, ai, aj):
    """Mobility blocks for pairs ``(i, j)`` from radial kernel derivatives.

    Args:
        F: Array (4, 5, P): ``F[p, n] = ((1/r) d/dr)^n lap^p chi`` at ``|x|``
            (from :mod:`._kernels`).
        x: Separations ``x_i - x_j``, shape (P, 3).
        ai: Radii of the target particles i, shape (P,).
        aj: Radii of the source particles j, shape (P,).

    Returns:
        Array (P, 11, 11): ``M_ij`` (viscosity 1), rows (U, Omega, E) of ``i``,
        columns (F, L, S) of ``j``.
    """
    npair = x.shape[0]
    ai2, aj2 = ai**2, aj**2
    # G derivatives: Gd[m][q] = d^m (delta lap psi_q - dd psi_q) with psi_q = lap^q chi
    cache = {}

    def D(p, m):
        if (p, m) not in cache:
            cache[(p, m)] = _radial_derivative(F[p], x, m)
        return cache[(p, m)]

    def Gd(m, q):
        dm = D(q + 1, m)
        return np.einsum("p...,ab->p...ab", dm, _DELTA) - D(q, m + 2)

    E5 = STRESSLET_BASIS
    one = np.ones(npair)
    out = np.zeros((npair, 11, 11))
    # UF
    G0 = [Gd(0, q) for q in range(3)]
    out[:, 0:3, 0:3] = _faxen([one, (ai2 + aj2) / 6, ai2 * aj2 / 36], G0)
    # first-derivative blocks: index order (c, a, b)
    G1 = [Gd(1, q) for q in range(3)]
    g1_ti = _faxen([one, ai2 / 6], G1)
    out[:, 0:3, 3:6] = -0.5 * np.einsum("bcd,pcad->pab", _EPS, g1_ti)
    g1_tj = _faxen([one, aj2 / 6], G1)
    out[:, 3:6, 0:3] = 0.5 * np.einsum("acd,pcdb->pab", _EPS, g1_tj)
    g1_us = _faxen([one, ai2 / 6 + aj2 / 10, ai2 * aj2 / 60], G1)
    out[:, 0:3, 6:11] = -np.einsum("pcab,kbc->pak", g1_us, E5)
    g1_ef = _faxen([one, ai2 / 10 + aj2 / 6, ai2 * aj2 / 60], G1)
    out[:, 6:11, 0:3] = np.einsum("pabc,kab->pkc", g1_ef, E5)
    # second-derivative blocks: index order (c, e, a, b)
    G2 = [Gd(2, q) for q in range(3)]
    out[:, 3:6, 3:6] = -0.25 * np.einsum("acd,bef,pcedf->pab", _EPS, _EPS, G2[0], optimize=True)
    g2_tj = _faxen([one, aj2 / 10], G2)
    out[:, 3:6, 6:11] = -0.5 * np.einsum("ade,pdceb,kbc->pak", _EPS, g2_tj, E5, optimize=True)
    g2_ti = _faxen([one, ai2 / 10], G2)
    out[:, 6:11, 3:6] = -0.5 * np.einsum("cde,padbe,kab->pkc", _EPS, g2_ti, E5, optimize=True)
    g2_es = _faxen([one, (ai2 + aj2) / 10, ai2 * aj2 / 100], G2)
    out[:, 6:11, 6:11] = -np.einsum("padbc,kab,lcd->pkl", g2_es, E5, E5, optimize=True)
    return out / (8 * np.pi)


def image_pairs(x, box, r_cut):
    """All ``(i, j, d)`` with ``i <= j``, ``d = x_i - x_j + n`` and ``0 < |d| < r_cut``.

    ``n`` runs over the lattice vectors of the (possibly sheared) cell, so
    ``r_cut`` may exceed the box; found with a k-d tree over the periodic images
    of the wrapped positions that can lie within ``r_cut`` of the primary cell.

    Args:
        x: (N, 3) positions.
        box: :class:`Box`.
        r_cut: Cut-off distance.

    Returns:
        (i, j, d): index arrays and separations (P, 3).

    Raises:
        ValueError: two distinct particles at the same point.
    """
    from scipy.spatial import cKDTree

    lat = box.matrix
    frac = x @ np.linalg.inv(lat)
    xw = (frac - np.floor(frac)) @ lat
    nmax = np.ceil(r_cut * np.linalg.norm(box.reciprocal, axis=1) / (2 * np.pi))
    rng = [np.arange(-int(m) - 1, int(m) + 2) for m in nmax]
    ints = np.array(np.meshgrid(*rng, indexing="ij")).reshape(3, -1).T
    shifts = ints @ lat
    centre = 0.5 * lat.sum(axis=0)
    half_diag = max(np.linalg.norm(c @ lat - centre) for c in itertools.product((0, 1), repeat=3))
    shifts = shifts[np.linalg.norm(shifts, axis=1) < r_cut + 2 * half_diag]
    n = x.shape[0]
    pts = (xw[None, :, :] + shifts[:, None, :]).reshape(-1, 3)
    sdm = cKDTree(xw).sparse_distance_matrix(cKDTree(pts), r_cut, output_type="ndarray")
    i = sdm["i"].astype(np.int64)
    jimg = sdm["j"].astype(np.int64)
    j = jimg % n
    keep = i <= j
    i, j, jimg = i[keep], j[keep], jimg[keep]
    d = xw[i] - pts[jimg]
    r = np.linalg.norm(d, axis=1)
    zero = r <= 1e-12 * r_cut
    if np.any(zero & (i != j)):
        raise ValueError("coincident particle centres: the mobility is singular")
    nz = ~zero
    return i[nz], j[nz], d[nz]


@cache
def _pair_frame_table():
    """Exact factorisation of :func:`pair_blocks` in the pair frame.

    With the separation along ``e_z`` (``x = r e_z``) every block entry is a
    polynomial ``sum F[p, n](r) r^m a_i^(2 alpha) a_j^(2 beta) C`` with
    ``m <= 4`` and ``alpha, beta <= 1`` (the Faxen operators). The coefficients
    ``C`` are recovered by evaluating :func:`pair_blocks` at 20 sample points
    per unit kernel and solving the Vandermonde system (exact up to rounding,
    relative 2e-14 measured); only 44 features and 25 of the 121 entries are
    non-zero (axial symmetry).

    Returns:
        (pn, m, al, be, C, entries): feature indices (p*5+n, power of r, of
        a_i^2, of a_j^2), the coefficient matrix (n_features, n_entries) and the
        flat 11x11 indices of the non-zero entries.
    """
    rs = np.array([0.5, 0.75, 1.0, 1.25, 1.5])
    asq = np.array([0.5, 1.5])
    R, A, B = (g.ravel() for g in np.meshgrid(rs, asq, asq, indexing="ij"))
    combos = [(m, al, be) for m in range(5) for al in range(2) for be in range(2)]
    vand = np.stack([R**m * A**al * B**be for m, al, be in combos], axis=1)
    x = np.zeros((R.size, 3))
    x[:, 2] = R
    coef = np.zeros((20, len(combos), 121))
    for q in range(20):
        F = np.zeros((4, 5, R.size))
        F[q // 5, q % 5] = 1.0
        blk = pair_blocks(F, x, np.sqrt(A), np.sqrt(B)).reshape(R.size, 121)
        coef[q] = np.linalg.solve(vand, blk)
    big = np.abs(coef).max()
    coef[np.abs(coef) < 1e-13 * big] = 0.0
    feat = np.abs(coef).max(axis=2) > 0
    entries = np.nonzero(np.abs(coef).max(axis=(0, 1)) > 0)[0]
    q_idx, c_idx = np.nonzero(feat)
    combos = np.array(combos)
    C = coef[q_idx, c_idx][:, entries]
    return q_idx, combos[c_idx, 0], combos[c_idx, 1], combos[c_idx, 2], C, entries


def pair_frame_rotation(x):
    """11x11 rotations ``Q = diag(R, R, T5)`` taking pair-frame blocks to the lab.

    ``R`` has columns ``(e_1, e_2, x/|x|)`` (right-handed); ``T5[k, l] =
    e_k : (R e_l R^T)`` acts on 5-vectors in :data:`STRESSLET_BASIS`.

    Args:
        x: Separations (P, 3), non-zero.

    Returns:
        Array (P, 11, 11).
    """
    r = np.linalg.norm(x, axis=1)
    ez = x / r[:, None]
    trial = np.where(np.abs(ez[:, [0]]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    e1 = np.cross(ez, trial)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(ez, e1)
    rot = np.stack([e1, e2, ez], axis=2)  # (P, 3, 3), columns
    # T5 = E (R kron R) E^T with E the (5, 9) flattened basis
    kron = (rot[:, :, None, :, None] * rot[:, None, :, None, :]).reshape(-1, 9, 9)
    e59 = STRESSLET_BASIS.reshape(5, 9)
    t5 = e59 @ kron @ e59.T
    q = np.zeros((x.shape[0], 11, 11))
    q[:, 0:3, 0:3] = rot
    q[:, 3:6, 3:6] = rot
    q[:, 6:11, 6:11] = t5
    return q


def pair_blocks_fast(F, x, ai, aj):
    """Same as :func:`pair_blocks`, evaluated in the pair frame and rotated.

    ``M_ij = Q M'(r) Q^T`` with ``M'`` from :func:`_pair_frame_table` and ``Q``
    from :func:`pair_frame_rotation`; about 20 times faster than the generic
    tensor algebra and equal to it to ~1e-14 relative.

    Args:
        F: Array (4, 5, P) of radial kernel values.
        x: Separations (P, 3), non-zero.
        ai: Radii of particles i (P,).
        aj: Radii of particles j (P,).

    Returns:
        Array (P, 11, 11).
    """
    q_idx, m, al, be, C, entries = _pair_frame_table()
    r = np.linalg.norm(x, axis=1)
    Ff = F.reshape(20, -1)
    rpow = np.stack([np.ones_like(r), r, r * r, r**3, r**4])  # (5, P)
    ai2, aj2 = np.stack([np.ones_like(r), ai * ai]), np.stack([np.ones_like(r), aj * aj])
    phi = Ff[q_idx] * rpow[m] * ai2[al] * aj2[be]  # (n_features, P)
    loc = np.zeros((x.shape[0], 121))
    loc[:, entries] = phi.T @ C
    loc = loc.reshape(-1, 11, 11)
    q = pair_frame_rotation(x)
    return q @ loc @ np.swapaxes(q, 1, 2)


def self_blocks(a):
    """Exact single-sphere mobility ``diag(1/(6 pi a), 1/(8 pi a^3), 3/(20 pi a^3))``.

    Args:
        a: Radii, shape (N,).

    Returns:
        Array (N, 11, 11).
    """
    a = np.asarray(a, dtype=float)
    out = np.zeros((a.size, 11, 11))
    i3, i5 = np.arange(3), np.arange(5)
    out[:, i3, i3] = (1 / (6 * np.pi * a))[:, None]
    out[:, 3 + i3, 3 + i3] = (1 / (8 * np.pi * a**3))[:, None]
    out[:, 6 + i5, 6 + i5] = (3 / (20 * np.pi * a**3))[:, None]
    return out


def _recip_self_blocks(a, xi):
    """Reciprocal-space kernel at ``r = 0`` (subtracted from the self term)."""
    F0 = _kernels.recip_at_zero(xi)
    n = np.size(a)
    Fz = np.repeat(F0[:, :, None], n, axis=2)
    # at x = 0 only fully paired terms survive; _radial_derivative handles this
    return pair_blocks(Fz, np.zeros((n, 3)), np.asarray(a, float), np.asarray(a, float))


# ----------------------------------------------------------------------------
# overlapping spheres


def overlap_correction(x, ai, aj):
    """Overlapping-sphere RPY minus the free-space non-overlapping formula.

    For ``r < a_i + a_j``: the translation-translation block is the
    polydisperse overlapping form of Zuk et al. (2014),

        (1/(6 pi a_i a_j)) [ (16 r^3 (a_i + a_j) - ((a_i - a_j)^2 + 3 r^2)^2) I
                             + 3 ((a_i - a_j)^2 - r^2)^2 rr ] / (32 r^3),

    and ``I / (6 pi max(a_i, a_j))`` when one sphere lies inside the other. The
    rotation-rotation and rotation-translation blocks use the equal-radius forms
    of Wajnryb et al. (2013) with ``a = (a_i + a_j)/2`` (exact for equal radii,
    continuous at contact otherwise):

        M_OmL = (1/(8 pi a^3)) [(1 - 27r/32a + 5r^3/64a^3) I + (9r/32a - 3r^3/64a^3) rr],
        |M_OmF| = (1/(16 pi a^2)) (r/a - 3r^2/8a^2)    (same tensor form as r > 2a).

    Stresslet couplings keep the non-overlapping expressions.

    Args:
        x: Separations (P, 3) with ``0 < |x| < a_i + a_j``.
        ai: Radii of particles i (P,).
        aj: Radii of particles j (P,).

    Returns:
        Array (P, 11, 11) to add to the non-overlapping blocks (viscosity 1).
    """
    r = np.linalg.norm(x, axis=1)
    rh = x / r[:, None]
    rr = np.einsum("pa,pb->pab", rh, rh)
    eye = np.broadcast_to(_DELTA, rr.shape)
    free = pair_blocks(_kernels.free(r), x, ai, aj)
    out = np.zeros_like(free)
    amax, amin = np.maximum(ai, aj), np.minimum(ai, aj)
    ov = np.empty_like(rr)
    inside = r <= amax - amin
    ov[inside] = eye[inside] / (6 * np.pi * amax[inside, None, None])
    part = ~inside
    if np.any(part):
        rp, a1, a2 = r[part], ai[part], aj[part]
        pre = 1 / (6 * np.pi * 32 * a1 * a2 * rp**3)
        c1 = 16 * rp**3 * (a1 + a2) - ((a1 - a2) ** 2 + 3 * rp**2) ** 2
        c2 = 3 * ((a1 - a2) ** 2 - rp**2) ** 2
        ov[part] = (pre * c1)[:, None, None] * eye[part] + (pre * c2)[:, None, None] * rr[part]
    out[:, 0:3, 0:3] = ov - free[:, 0:3, 0:3]
    a = 0.5 * (ai + aj)
    q = r / a
    f = (1 - 27 * q / 32 + 5 * q**3 / 64) / (8 * np.pi * a**3)
    g = (9 * q / 32 - 3 * q**3 / 64) / (8 * np.pi * a**3)
    out[:, 3:6, 3:6] = f[:, None, None] * eye + g[:, None, None] * rr - free[:, 3:6, 3:6]
    ratio = (q - 3 * q**2 / 8) / (16 * np.pi * a**2) * (8 * np.pi * r**2) - 1.0
    out[:, 3:6, 0:3] = ratio[:, None, None] * free[:, 3:6, 0:3]
    out[:, 0:3, 3:6] = ratio[:, None, None] * free[:, 0:3, 3:6]
    return out


# ----------------------------------------------------------------------------
# Ewald parameters


def ewald_cutoffs(xi, tol=1e-10):
    """Real- and reciprocal-space cut-offs for splitting parameter ``xi``.

    The real-space kernels decay as ``P(xi r) exp(-xi^2 r^2)`` with ``P`` a
    polynomial of degree up to 13 (stresslet-stresslet coupling), the
    reciprocal ones as ``Q(k/2xi) exp(-k^2/4xi^2)``. With ``t`` the root of
    ``t^8 exp(-t^2) = tol`` we take ``r_c = t/xi`` and ``k_c = 2 xi t``; the
    measured relative truncation error of the grand mobility is below ``tol``
    (tested for ``tol >= 1e-12``).

    Args:
        xi: Splitting parameter (inverse length).
        tol: Target relative accuracy.

    Returns:
        (r_cut, k_cut).
    """
    t = np.sqrt(-np.log(tol))
    for _ in range(50):
        t = np.sqrt(-np.log(tol) + 8 * np.log(max(t, 1.0)))
    return t / xi, 2 * xi * t


def _syrk(w, acc):
    """``acc + w w^T`` (upper triangle only) with BLAS ``dsyrk``: half a GEMM's flops."""
    from scipy.linalg.blas import dsyrk

    out = dsyrk(1.0, w, beta=1.0, c=acc, trans=0, lower=0, overwrite_c=1)
    return out


class RPYMobility:
    """FTS RPY grand mobility of spheres, free space or triply periodic.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`Box` for a periodic cell, or ``None`` for free space.
        xi: Ewald splitting parameter; default ``5 / V^(1/3)``, which balances the
            dense real-space (per pair and image) and reciprocal-space (per pair and
            wavevector, a matrix product) costs measured on this implementation.
        tol: Requested relative accuracy of the Ewald sums.

    The object exposes :meth:`dense` (the 11N x 11N matrix, particle-major:
    ``[U, Omega, E]`` of particle 0, then particle 1, ...) and :meth:`apply`
    (``M @ F``). A matrix-free far field (spectral Ewald / PSE) can implement
    the same two methods.
    """

    def __init__(self, positions, radii, box=None, xi=None, tol=1e-10, chunk=20000):
        self.x = np.asarray(positions, dtype=float).reshape(-1, 3)
        self.a = np.broadcast_to(np.asarray(radii, dtype=float), (self.x.shape[0],)).copy()
        self.box = box
        self.tol = tol
        self.chunk = chunk
        if box is not None:
            self.xi = 5.0 / box.volume ** (1 / 3) if xi is None else float(xi)
            self.r_cut, self.k_cut = ewald_cutoffs(self.xi, tol)
        else:
            self.xi = None
        self._dense = None
        self.info = {}

    @property
    def n(self):
        """Number of particles."""
        return self.x.shape[0]

    def apply(self, forces):
        """Return ``M @ forces`` for generalised forces of shape (11N,) or (11N, k)."""
        return self.dense() @ forces

    def dense(self):
        """The dense 11N x 11N grand mobility (cached)."""
        if self._dense is None:
            if self.box is None:
                m4 = self._free()
            else:
                m4 = self._ewald()
            n = self.n
            m = m4.transpose(0, 2, 1, 3).reshape(11 * n, 11 * n)
            self._dense = 0.5 * (m + m.T)
        return self._dense

    # -- assembly -------------------------------------------------------------
    def _accumulate(self, m4, ii, jj, xs, kernel):
        """Add ``M_ij(x)`` for pairs with ``i <= j`` and, for ``i < j``, ``M_ji(-x) = M_ij(x)^T``.

        Blocks from :func:`pair_blocks_fast` (overlapping pairs corrected by
        :func:`overlap_correction`); images of the same pair are summed per chunk
        (sort + ``reduceat``) so the dense scatter has unique indices.
        """
        n = self.n
        for s in range(0, ii.size, self.chunk):
            sl = slice(s, s + self.chunk)
            i, j, x = ii[sl], jj[sl], xs[sl]
            r = np.linalg.norm(x, axis=1)
            blocks = pair_blocks_fast(kernel(r), x, self.a[i], self.a[j])
            over = r < self.a[i] + self.a[j]
            if np.any(over):
                blocks[over] += overlap_correction(x[over], self.a[i][over], self.a[j][over])
            key = i.astype(np.int64) * n + j
            order = np.argsort(key, kind="stable")
            key, blocks = key[order], blocks[order]
            start = np.r_[0, np.nonzero(np.diff(key))[0] + 1]
            summed = np.add.reduceat(blocks, start, axis=0)
            ui, uj = np.divmod(key[start], n)
            m4[ui, uj] += summed
            off = ui != uj
            m4[uj[off], ui[off]] += np.swapaxes(summed[off], 1, 2)

    def _free(self):
        n = self.n
        m4 = np.zeros((n, n, 11, 11))
        ii, jj = np.triu_indices(n, 1)
        self._accumulate(m4, ii, jj, self.x[ii] - self.x[jj], _kernels.free)
        m4[np.arange(n), np.arange(n)] += self_blocks(self.a)
        return m4

    def real_space_pairs(self):
        """All ``(i, j, x)`` with ``i <= j`` and ``0 < |x| < r_c`` (see :func:`image_pairs`)."""
        return image_pairs(self.x, self.box, self.r_cut)

    def _ewald(self):
        n, xi = self.n, self.xi
        m4 = np.zeros((n, n, 11, 11))
        ii, jj, xs = self.real_space_pairs()
        self.info["real_pairs"] = int(ii.size)

        def kern(r):
            return _kernels.real(r, xi)

        self._accumulate(m4, ii, jj, xs, kern)
        idx = np.arange(n)
        m4[idx, idx] += self_blocks(self.a) - _recip_self_blocks(self.a, xi)
        self._recip(m4)
        return m4

    def _wavevectors(self):
        rec = self.box.reciprocal
        kmax = np.ceil(self.k_cut * np.linalg.norm(self.box.matrix, axis=1) / (2 * np.pi))
        g = [np.arange(-int(m), int(m) + 1) for m in kmax]
        m = np.array(np.meshgrid(*g, indexing="ij")).reshape(3, -1).T
        # half space: first nonzero integer component positive
        first = np.where(m[:, 0] != 0, m[:, 0], np.where(m[:, 1] != 0, m[:, 1], m[:, 2]))
        m = m[first > 0]
        k = m @ rec
        kn = np.linalg.norm(k, axis=1)
        keep = kn < self.k_cut
        return k[keep], kn[keep]

    def recip_factors(self, kchunk=512):
        """Yield the reciprocal-space factors ``(W_r, W_i)`` chunk by chunk.

        ``M_recip = sum_chunks (W_r W_r^T + W_i W_i^T)``, each ``W`` of shape
        (11N, 2 n_k): per wavevector ``k`` (half space) and each of the two unit
        vectors ``p`` normal to ``k``, the column ``sqrt(2 phi(k)/(k^2 V)) e^{-i k.x_j}
        (t_j p, (i/2) p x k, -i tau_j p . E_l . k)`` with the Faxen factors
        ``t_j = 1 - a_j^2 k^2/6``, ``tau_j = 1 - a_j^2 k^2/10``.
        """
        k, kn = self._wavevectors()
        n, xi, vol = self.n, self.xi, self.box.volume
        a = self.a
        for s in range(0, k.shape[0], kchunk):
            kk, kv = k[s : s + kchunk], kn[s : s + kchunk]
            nk = kk.shape[0]
            u = (kv / (2 * xi)) ** 2
            phi = (1 + u + 2 * u**2) * np.exp(-u)
            amp = np.sqrt(2 * phi / (kv**2 * vol))  # factor 2: +-k pairs
            khat = kk / kv[:, None]
            # two unit vectors perpendicular to k
            trial = np.where(np.abs(khat[:, [0]]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
            p1 = np.cross(khat, trial)
            p1 /= np.linalg.norm(p1, axis=1)[:, None]
            p2 = np.cross(khat, p1)
            perps = np.stack([p1, p2], axis=1) * amp[:, None, None]  # (K, 2, 3)
            k2 = kv**2
            t = 1 - np.outer(a**2, k2) / 6  # (N, K)
            tau = 1 - np.outer(a**2, k2) / 10
            pxk = np.cross(perps, kk[:, None, :])  # (K, 2, 3)
            pek = np.einsum("kpa,lab,kb->kpl", perps, STRESSLET_BASIS, kk)  # (K, 2, 5)
            phase = np.exp(-1j * (self.x @ kk.T))  # (N, K)
            z = np.empty((n, nk, 2, 11), dtype=complex)
            z[..., 0:3] = t[:, :, None, None] * perps[None]
            z[..., 3:6] = 0.5j * pxk[None]
            z[..., 6:11] = -1j * tau[:, :, None, None] * pek[None]
            z *= phase[:, :, None, None]
            w = z.transpose(0, 3, 1, 2).reshape(n * 11, nk * 2)
            yield np.ascontiguousarray(w.real), np.ascontiguousarray(w.imag)

    def _recip(self, m4, kchunk=512):
        n = self.n
        acc = np.zeros((n * 11, n * 11), order="F")
        for wr, wi in self.recip_factors(kchunk):
            acc = _syrk(wr, acc)
            acc = _syrk(wi, acc)
        il = np.tril_indices(n * 11, -1)
        acc[il] = acc.T[il]  # dsyrk fills the upper triangle
        m4 += acc.reshape(n, 11, n, 11).transpose(0, 2, 1, 3)
