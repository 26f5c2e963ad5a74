"""Matrix-free Stokesian dynamics: far field as an operator, iterative mixed solve.

The dense path forms ``R = (M_inf)^-1 + L`` (``L = R_2B - R_2B,inf``) and
factorises it: O((11N)^2) memory and O((11N)^3) time. Here ``M_inf`` is only
applied,

    M_inf f = M_real f + M_self f + M_recip f,

``M_real`` a block-sparse (BSR) matrix of the Ewald real-space pairs within ``r_c``
(a few radii: ``xi`` from :func:`default_xi_spectral`, about 100 neighbours per
particle, memory O(N)), and ``M_recip`` on an FFT grid
(:class:`.spectral_ewald.SpectralEwaldReciprocal`, O(N n_w + M log M) per product, ``n_w``
~ 494 window points per particle at the default tol 1e-4, 1440 at 1e-6).
The direct wavevector sum (factors of :meth:`.rpy.RPYMobility.recip_factors`,
O(N n_k) per product, i.e. O(N^2)) stays available as ``reciprocal="direct"``
(``method="matrix_free_direct"``). ``L`` is a sparse block matrix of the pairs within
``s' < 4.5``.

The mixed problem (force/torque-free mobile particles, prescribed motion of
the others, imposed strain) is written without ``M^-1``: with the far-field
force moments ``g = M^-1 V`` and the particle velocities ``V = P v + V_0``
(``v`` the unknown FT velocities of the mobile particles, ``P`` their
placement, ``V_0`` the known entries)

    [ M     -P         ] [g]   [ V_0          ]
    [ P^T    P^T L P   ] [v] = [ -P^T L V_0   ],

solved by GMRES (relative residual ``rtol``; :mod:`.viscosity` uses 1e-8) with the
near-field preconditioner obtained by replacing ``M`` with its self part
``D`` (exact single-sphere mobilities) and ``L`` by its near-contact pairs
(reduced gap < 0.2): ``S = P^T (D^-1 + L_near) P`` is sparse, SPD and factorised once
(``scipy.sparse.linalg.splu`` with a symmetric minimum-degree ordering, no pivoting:
N = 4000 at phi = 0.52 in 11 s, where the default COLAMD ordering took 54 s); the block
system with ``D`` is then solved exactly.
The total force moments are ``F = g + L V``; stresslets and viscosities follow as in
:mod:`.viscosity`.

Accuracy: Ewald truncation ``tol`` (default 1e-4 on this path) and the window error of
the grid (about ``tol`` of the mobility for ``xi a <= 0.8``); the iterative solve adds
the GMRES residual. Relative eta errors against the dense path (tol 1e-10), measured on
a polydisperse sheared 14-sphere cell, a 200-sphere phi = 0.52 cell (with and without
lubrication) and three spheres between walls (the tests' configurations):

=======  =========================  ==================================
tol      eta error                  CPU s: N = 500 (seed slab, N = 2800)
=======  =========================  ==================================
1e-4     4e-7 to 9e-5 (default)     3.4 (27)
1e-5     8e-9 to 9e-6               3.8
1e-6     6e-9 to 1.3e-6             5.0 (44)
=======  =========================  ==================================

(GMRES rtol 1e-8 throughout; one thread, ``benchmarks/bench_stokesian.py`` cases, the slab
timed with other work on the machine; ``tests/stokesian/test_stokesian_spectral_ewald.py``
checks both ends.) GMRES iterations at phi = 0.52 (rtol 1e-8): 76 (N = 250), 86 (500),
~100 (1000 bulk), 115 for the seed's slab (2000 + 800 wall spheres); they grow slowly
with N and do not depend on tol.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .resistance import lubrication_correction
from .rpy import RPYMobility, _kernels, overlap_correction, pair_blocks_fast, self_blocks

__all__ = [
    "GMRES_MAXITER",
    "GMRESNotConverged",
    "RPYOperator",
    "default_xi_spectral",
    "solve_mixed_matrix_free",
]

#: default GMRES iteration limit of :func:`solve_mixed_matrix_free` (the measured counts
#: are 76-115 at phi = 0.52, see the module notes)
GMRES_MAXITER = 2000


class GMRESNotConverged(RuntimeError):
    """GMRES stopped before reaching the requested relative residual.

    Attributes:
        iterations: GMRES iterations done.
        residual: relative residual ``|b - A z| / |b|`` reached.
        rtol: the requested one.
    """

    def __init__(self, iterations, residual, rtol):
        self.iterations, self.residual, self.rtol = int(iterations), float(residual), rtol
        super().__init__(
            f"GMRES did not converge: relative residual {residual:.2e} after {iterations} "
            f"iterations, above the requested {rtol:g} (a badly conditioned configuration: "
            "check for overlapping or coincident spheres, or use the dense method)"
        )


def _block_sparse(n, ii, jj, blocks, size=11):
    """Block-sparse (BSR) (size N)^2 matrix from (P, size, size) blocks at (ii, jj).

    Duplicate (i, j) blocks (periodic images) are summed; memory is the unique
    blocks' data plus one int32 index per block.
    """
    key = ii.astype(np.int64) * n + jj
    order = np.argsort(key, kind="stable")
    key = key[order]
    start = np.r_[0, np.nonzero(np.diff(key))[0] + 1] if key.size else np.zeros(0, int)
    if start.size == key.size:  # no periodic-image duplicates: skip the (slow) reduceat
        data = blocks[order]
    else:
        data = np.add.reduceat(blocks[order], start, axis=0)
    ui, uj = np.divmod(key[start], n)
    indptr = np.searchsorted(ui, np.arange(n + 1)).astype(np.int32)
    return sp.bsr_matrix(
        (data, uj.astype(np.int32), indptr), shape=(size * n, size * n), blocksize=(size, size)
    )


def default_xi_spectral(n_particles, volume, tol=1e-6, r_cut_spacings=2.9, a_max=None):
    """Ewald splitting parameter for the spectral-Ewald operator.

    Balances the two costs per product, both O(N) at fixed density: real-space
    blocks (``~ n r_c^3`` per particle) and the FFT grid (``~ (k_c/pi)^3`` points per
    volume, ``k_c = 2 xi t``). With ``t`` from :func:`.rpy.ewald_cutoffs` the choice
    ``r_c = t / xi = r_cut_spacings * n^(-1/3)`` (``n = N/V``) gives about
    ``(4 pi/3) r_cut_spacings^3 ~ 100`` real-space neighbours per particle; the
    default was measured to minimise the wall time per product on this
    implementation (seed slab and bulk phi = 0.52).

    Args:
        n_particles: Number of particles in the cell.
        volume: Cell volume.
        tol: Ewald accuracy (sets ``t``).
        r_cut_spacings: Real-space cut-off in mean interparticle spacings.
        a_max: Largest radius; ``xi`` is capped at ``0.8 / a_max`` because the window
            error of the gridded reciprocal part grows with ``xi a`` (Faxen terms on a
            finer grid): measured eta errors ~1e-6 at ``xi a = 0.8`` and 3e-5 at 1.27
            with tol = 1e-6 (confined test case).

    Returns:
        ``xi`` (inverse length).
    """
    from .rpy import ewald_cutoffs

    t = ewald_cutoffs(1.0, tol)[0]
    spacing = (volume / n_particles) ** (1 / 3)
    xi = t / (r_cut_spacings * spacing)
    if a_max is not None:
        xi = min(xi, 0.8 / a_max)
    return xi


class RPYOperator:
    """Ewald-summed FTS RPY grand mobility as a linear operator (never stored densely).

    ``M f = M_real f + M_self f + M_recip f``: the real-space pairs within ``r_c`` as
    11x11 blocks of a block-sparse (BSR) matrix, the self term exactly, and the
    reciprocal part either on an FFT grid (``reciprocal="spectral"``, default,
    :class:`.spectral_ewald.SpectralEwaldReciprocal`: O(N log N) per product) or as
    the direct sum over wavevectors (``"direct"``: O(N n_k), kept for tests and small
    cells).

    Args:
        positions: (N, 3).
        radii: (N,).
        box: :class:`.rpy.Box` (periodic).
        xi: Ewald splitting parameter (default: :func:`default_xi_spectral` for the
            spectral path, as :class:`.rpy.RPYMobility` for the direct one).
        tol: Ewald accuracy (real- and reciprocal-space truncation).
        reciprocal: ``"spectral"`` or ``"direct"``.
        window_tol: Spectral window accuracy (default ``tol``), see
            :func:`.spectral_ewald.window_parameters`.
        support: Override the spectral window support (grid points).
        grid: Override the FFT grid shape.
        kchunk: wavevectors per reciprocal chunk (direct path).
        cache_bytes: keep the direct reciprocal factors between products when they take
            less than this (default 4 GB); otherwise they are regenerated per product.
    """

    def __init__(
        self,
        positions,
        radii,
        box,
        xi=None,
        tol=1e-6,
        reciprocal="spectral",
        window_tol=None,
        support=None,
        grid=None,
        kchunk=256,
        cache_bytes=4e9,
    ):
        if reciprocal not in ("spectral", "direct"):
            raise ValueError(f"reciprocal must be 'spectral' or 'direct', got {reciprocal!r}")
        npart = np.asarray(positions).reshape(-1, 3).shape[0]
        if xi is None and reciprocal == "spectral":
            xi = default_xi_spectral(npart, box.volume, tol, a_max=np.max(radii))
        self.mob = RPYMobility(positions, radii, box, xi=xi, tol=tol)
        self.reciprocal = reciprocal
        self.kchunk = kchunk
        self._factors = None
        self.recip = None
        if reciprocal == "spectral":
            from .spectral_ewald import SpectralEwaldReciprocal

            self.recip = SpectralEwaldReciprocal(
                self.mob.x,
                self.mob.a,
                box,
                self.mob.xi,
                self.mob.k_cut,
                window_tol=tol if window_tol is None else window_tol,
                support=support,
                grid=grid,
            )
            self.recip_bytes = self.recip.memory_bytes
        else:
            nk = self.mob._wavevectors()[0].shape[0]
            self.recip_bytes = 2 * 11 * self.mob.n * 2 * nk * 8
            if self.recip_bytes <= cache_bytes and nk:
                wr, wi = zip(*self.mob.recip_factors(kchunk), strict=True)
                self._factors = (np.hstack(wr), np.hstack(wi))
        n, a = self.mob.n, self.mob.a
        ii, jj, xs = self.mob.real_space_pairs()
        self.n_real_pairs = int(ii.size)
        r = np.linalg.norm(xs, axis=1)
        blocks = pair_blocks_fast(_kernels.real(r, self.mob.xi), xs, a[ii], a[jj])
        over = r < a[ii] + a[jj]
        if np.any(over):
            blocks[over] += overlap_correction(xs[over], a[ii][over], a[jj][over])
        off = ii != jj
        from .rpy import _recip_self_blocks

        selfb = self_blocks(a) - _recip_self_blocks(a, self.mob.xi)
        idx = np.arange(n)
        allb = np.concatenate([blocks, np.swapaxes(blocks[off], 1, 2), selfb])
        del blocks
        all_i = np.concatenate([ii, jj[off], idx])
        all_j = np.concatenate([jj, ii[off], idx])
        self.real = _block_sparse(n, all_i, all_j, allb)
        self.real_bytes = int(self.real.data.nbytes + self.real.indices.nbytes)
        self.n_products = 0

    @property
    def n(self):
        """Number of particles."""
        return self.mob.n

    def info(self):
        """Parameters and sizes of the operator (for result diagnostics)."""
        out = {
            "ewald_xi": self.mob.xi,
            "r_cut": self.mob.r_cut,
            "k_cut": self.mob.k_cut,
            "reciprocal": self.reciprocal,
            "real_pairs": self.n_real_pairs,
            "real_bytes": self.real_bytes,
            "recip_bytes": int(self.recip_bytes),
        }
        if self.recip is not None:
            out.update(
                grid=tuple(self.recip.grid),
                window_support=self.recip.support,
                window_sigma=self.recip.sigma,
                window_radius=self.recip.radius,
                window_points=self.recip.window_points,
            )
        return out

    def matvec(self, f):
        """``M_inf @ f`` for f of shape (11N,) or (11N, k)."""
        self.n_products += 1
        out = self.real @ f
        if self.recip is not None:
            out += self.recip.matvec(f)
            return out
        if self._factors is not None:
            chunks = [self._factors]
        else:
            chunks = self.mob.recip_factors(self.kchunk)
        for wr, wi in chunks:
            out += wr @ (wr.T @ f) + wi @ (wi.T @ f)
        return out


def lubrication_sparse(positions, radii, box, xi_min=1e-5, near_gap=None):
    """Sparse ``R_2B - R_2B,inf`` (BSR, 11N x 11N) and its info dict.

    Args:
        positions: (N, 3).
        radii: (N,).
        box: :class:`.rpy.Box`.
        xi_min: Gap regularisation (see :func:`.resistance.lubrication_correction`).
        near_gap: If given, also return the correction restricted to the pairs with
            reduced gap ``2 h / (a_i + a_j) < near_gap`` (for the preconditioner).

    Returns:
        ``(L, info)``, or ``(L, L_near, info)`` with ``near_gap``.
    """
    a = np.asarray(radii, float)
    x = np.asarray(positions, float)
    n = x.shape[0]
    # every pair and periodic image within range, a sphere's own images included
    (pi, pj, b4, gap), info = lubrication_correction(x, a, box=box, xi_min=xi_min,
                                                     return_blocks=True)  # fmt: skip

    def assemble(sel):
        if not np.any(sel):
            return sp.csr_matrix((11 * n, 11 * n))
        b = b4[sel].reshape(-1, 2, 11, 2, 11)
        p, q = pi[sel], pj[sel]
        rows = np.concatenate([p, p, q, q])
        cols = np.concatenate([p, q, p, q])
        vals = np.concatenate([b[:, 0, :, 0], b[:, 0, :, 1], b[:, 1, :, 0], b[:, 1, :, 1]])
        return _block_sparse(n, rows, cols, vals)

    L = assemble(np.ones(pi.size, bool))
    if near_gap is None:
        return L, info
    near = gap < near_gap
    info["n_pairs_preconditioner"] = int(near.sum())
    return L, assemble(near), info


def solve_mixed_matrix_free(op, L, mobile, v_known, rtol=1e-12, maxiter=None, L_precond=None):
    """Solve the mixed problem with the operator ``op`` and sparse lubrication ``L``.

    Args:
        op: object with ``matvec`` and ``n`` (e.g. :class:`RPYOperator`).
        L: sparse (11N, 11N) lubrication correction.
        mobile: (N,) bool, force/torque-free particles.
        v_known: (N, 11) generalised velocities with the known entries set
            (FT of the non-mobile particles, ``-E_inf`` for all); mobile FT ignored.
        rtol: GMRES relative residual.
        maxiter: GMRES iteration limit, inner iterations of all restart cycles (default
            :data:`GMRES_MAXITER`; restarts every 200).
        L_precond: sparse lubrication used in the preconditioner (default ``L``); the
            near-contact pairs alone give the same iteration count with a far sparser
            factorisation.

    Returns:
        (v, f, info): (N, 11) velocities and total force moments (SPD convention of
        :mod:`.rpy`), info with ``iterations`` and ``products``.

    Raises:
        GMRESNotConverged: the residual did not reach ``rtol`` within ``maxiter``.
    """
    maxiter = GMRES_MAXITER if maxiter is None else int(maxiter)
    n = op.n
    ft = np.arange(n)[:, None] * 11 + np.arange(6)[None, :]
    k_idx = ft[mobile].ravel()
    nk = k_idx.size
    v0 = np.array(v_known, float).reshape(n, 11).copy()
    v0[mobile, :6] = 0.0
    v0 = v0.ravel()
    Lc = L.tocsr()
    Lp = Lc if L_precond is None else L_precond.tocsr()
    Lkk = Lp[k_idx][:, k_idx]
    # inverse single-sphere mobility: 6 pi a, 8 pi a^3, (20/3) pi a^3
    a = op.mob.a[:, None]
    Dinv = np.concatenate(
        [
            np.repeat(6 * np.pi * a, 3, 1),
            np.repeat(8 * np.pi * a**3, 3, 1),
            np.repeat(20 * np.pi / 3 * a**3, 5, 1),
        ],
        axis=1,
    ).ravel()
    S = (sp.diags(Dinv[k_idx]) + Lkk).tocsc()
    # S is symmetric positive definite: a minimum-degree ordering of A^T + A with
    # symmetric mode and no pivoting halves the fill of SuperLU's default (COLAMD,
    # built for unsymmetric A^T A) and factorises 3x faster (N = 2000, phi = 0.52:
    # 2.7 s instead of 8.8 s; the default's superlinear fill made the factorisation
    # a third of the N = 4000 run). Same exact factor, so the same GMRES iterations.
    lu = spla.splu(
        S, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
    )
    rhs = np.concatenate([v0, -(Lc @ v0)[k_idx]])
    m = 11 * n
    # P^T L P once (the mobile FT rows and columns of L: 36/121 of its entries), so an
    # iteration does not multiply the whole 11N x 11N lubrication matrix
    Lfull_kk = Lc[k_idx][:, k_idx].tocsr()

    def A(z):
        g, v = z[:m], z[m:]
        top = op.matvec(g)
        top[k_idx] -= v
        bot = g[k_idx] + Lfull_kk @ v
        return np.concatenate([top, bot])

    def Minv(z):
        r1, r2 = z[:m], z[m:]
        v = lu.solve(r2 - Dinv[k_idx] * r1[k_idx])
        g = Dinv * r1
        g[k_idx] += Dinv[k_idx] * v
        return np.concatenate([g, v])

    its = [0]

    def cb(_):
        its[0] += 1

    restart = max(1, min(200, maxiter))
    Aop = spla.LinearOperator((m + nk, m + nk), matvec=A, dtype=float)
    Pop = spla.LinearOperator((m + nk, m + nk), matvec=Minv, dtype=float)
    z, code = spla.gmres(
        Aop,
        rhs,
        M=Pop,
        rtol=rtol,
        atol=0.0,
        restart=restart,
        maxiter=-(-maxiter // restart),  # scipy counts restart cycles
        callback=cb,
        callback_type="pr_norm",
    )
    if code != 0:
        res = np.linalg.norm(rhs - A(z)) / max(np.linalg.norm(rhs), np.finfo(float).tiny)
        raise GMRESNotConverged(its[0], res, rtol)
    g, v = z[:m], z[m:]
    V = v0.copy()
    V[k_idx] = v
    F = g + Lc @ V
    return V.reshape(n, 11), F.reshape(n, 11), {"iterations": its[0], "products": op.n_products}
