"""Gridded (spectral-Ewald) reciprocal part of the FTS RPY grand mobility.

The reciprocal part of the Beenakker/Hasimoto Ewald sum (:mod:`.rpy`) is, for the
generalised forces ``F_j = (F_j, L_j, S_j)`` of N spheres in a periodic cell of
volume ``V`` (viscosity ``eta_f = 1``),

    g(k)   = sum_j exp(-i k.x_j) [ t_j(k) F_j + (i/2) k x L_j - i tau_j(k) S_j k ],
    u(k)   = phi(k) / (k^2 V) (I - khat khat) g(k),
    U_i    = sum_{k != 0} exp(i k.x_i) t_i(k) u(k),
    Omega_i = sum_k exp(i k.x_i) (i/2) k x u(k),
    E_i    = sum_k exp(i k.x_i) tau_i(k) sym(i k u(k)),

with the Faxen factors ``t_j = 1 - a_j^2 k^2/6``, ``tau_j = 1 - a_j^2 k^2/10`` and
Hasimoto's screening ``phi(k) = (1 + u + 2 u^2) exp(-u)``, ``u = k^2/(4 xi^2)``; the
sum runs over ``0 < |k| < k_c`` exactly as :meth:`.rpy.RPYMobility.recip_factors`.
Evaluated directly this costs O(N n_k) per product; here (the non-uniform FFT idea of
Lindbo & Tornberg's spectral Ewald, J. Comput. Phys. 229, 8994, 2010; also the
particle-mesh part of Fiore & Swan's PSE/fast SD) it costs O(N n_w + M log M), ``n_w`` the
window's grid points per particle:

1. *Spread*: every particle puts a Gaussian window ``w(x - x_j)``, truncated to a sphere,
   and its
   Cartesian gradient on a uniform grid of ``M_1 x M_2 x M_3`` points in the cell's
   fractional coordinates (so sheared Lees-Edwards cells work as they are). The
   couplings become derivative windows, since the Fourier transform of ``d_b w`` is
   ``i k_b w^(k)``; two vector fields are spread,

       g_a(x) = sum_j [ F_ja w + ((1/2) eps_abc L_jc - S_jab) d_b w ](x - x_j),
       h_a(x) = sum_j a_j^2 [ F_ja w - (3/5) S_jab d_b w ](x - x_j),

   and the source is ``g^(k) - (k^2/6) h^(k)``, which carries the Faxen factors
   ``t_j`` and ``tau_j`` exactly (the ``k^2`` is applied on the grid, not through
   Laplacian windows, whose aliasing error is amplified by ``(a k_grid)^2``). The four
   window functions of a particle (``w``, ``grad w``) are evaluated at every product in
   the compiled module (``plugin_src/core/gaussian_window.hpp``); ``kernel="sparse"``
   stores them once in a sparse matrix instead (the earlier implementation, the tests'
   reference).
2. FFT the six components, form the source, multiply by ``phi(k)/(k^2 V)
   (I - khat khat)`` divided by the squared window transform ``w^(k)^2`` (the window is
   applied once when spreading and once when gathering), and inverse FFT ``u`` and
   ``-(k^2/6) u``.
3. *Gather* with the transpose of the spreading matrix: the adjoint operators give
   ``U``, ``Omega = curl/2`` and ``E = sym grad`` with their Faxen factors. The
   discrete operator is therefore exactly symmetric positive semi-definite, like the
   direct sum (tested).

The window is separable in fractional coordinates,
``w = prod_d exp(-(M_d s_d)^2 / (2 sigma^2))`` (``sigma`` in grid spacings), with
transform ``w^(m) = prod_d (sqrt(2 pi) sigma / M_d) exp(-2 pi^2 sigma^2 (m_d/M_d)^2)``
for the integer wavevector ``m`` (``k = m_1 b_1 + m_2 b_2 + m_3 b_3``). The grid just
resolves every ``|k| < k_c`` (``M_d > 2 k_c |a_d| / (2 pi)``, so the Nyquist planes lie
outside the cut-off sphere and are never used); the width and support follow from the
window accuracy ``window_tol`` (default: the Ewald ``tol``) as in
:func:`window_parameters`: ``2 pi^2 sigma^2 = 2 ln(1/window_tol)``, and the window is
kept within the sphere ``|delta| <= R`` (grid spacings),
``exp(-R^2/(2 sigma^2)) = window_tol / 40``: R = 7.0 (``n_w`` ~ 1440 points) for 1e-6,
9.1 (~3140) for 1e-8, instead of the cubes 13^3 = 2197 and 17^3 = 4913 cut at
``window_tol`` (same accuracy, measured; the cube's corners hold ``window_tol^3``).

Accuracy (measured, ``tests/stokesian/test_stokesian_spectral_ewald.py``; 24
polydisperse spheres in a sheared cell, Ewald tol 1e-8): the product with the gridded
reciprocal part differs from the direct sum, relative to the full mobility product, by
1.2e-7 (window_tol 1e-6; 13^3 cube: 2.2e-7) and 1.1e-9 (1e-8; cube 2.4e-9) at
``xi a_max = 0.7``, 5e-7 / 1.5e-8 at ``xi a_max = 1`` (cube: the same), 1e-5 / 3e-7 at
1.4; the error grows with ``xi a`` (the derivative windows' aliasing grows
with the grid wavenumber), which is why the default ``xi`` of :mod:`.matrixfree` is
capped at ``0.8 / a_max``.

Costs per product: ``N n_w`` window points times six components to spread and as many
to gather, two or three multiply-adds each (particles visited in grid order for cache
locality), six real FFTs forward and six back on 7-smooth grid sizes. Measured (N = 500,
phi = 0.52, one thread, the compiled windows against the stored sparse matrix): at
window_tol 1e-4 (n_w = 494, 40^3 grid) 14.9 against 15.0 ms per product (the twelve
FFTs about 5 ms of it, spreading and gathering about 4); at 1e-6 (n_w = 1437, 45^3) 20.5
against 32.6 ms. Memory: the grid fields and the
k-space factors; the sparse kernel adds ``4 N n_w`` doubles and int32 indices (0.19 GB
for N = 2800 at window_tol 1e-6).
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft
import scipy.sparse as sp

from hoomd_confsusp import _core

from .rpy import STRESSLET_BASIS

__all__ = ["SpectralEwaldReciprocal", "window_parameters"]

# eps_abc for the torque coupling and its adjoint
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0
#: the same tensors laid out for matrix products: _EPS_BA_C[c, 3 b + a] = eps_abc (the
#: (j, b, a) field of 0.5 eps_abc L_jc is L @ _EPS_BA_C), _STRESSLET_BA_L[3 b + a, l] =
#: STRESSLET_BASIS[l, a, b]
_EPS_BA_C = np.transpose(_EPS, (2, 1, 0)).reshape(3, 9)
_STRESSLET_BA_L = np.transpose(STRESSLET_BASIS, (2, 1, 0)).reshape(9, 5)


#: The spherical window is cut where it has fallen to ``window_tol / SPHERE_MARGIN``:
#: outside a sphere a Gaussian loses more of its mass than outside the cube of the same
#: half-width (whose corners it keeps), and this margin (measured) makes the sphere as
#: accurate as the cube ``P = ceil(2 sigma sqrt(2 ln(1/tol)))`` with 35 % fewer points.
SPHERE_MARGIN = 40.0


def window_parameters(window_tol, width_factor=2.0):
    """Gaussian width, spherical cut-off radius and cube support for an accuracy.

    With the grid just resolving ``k_c`` (the cut-off sphere touches the Nyquist
    planes), the aliasing error of a mode at a fraction ``nu`` of the grid frequency is
    ``exp(-2 pi^2 sigma^2 (1 - 2 nu))`` while the kernel there has decayed by
    ``exp(-ln(1/tol) (2 nu)^2)``; their product stays below ``window_tol`` for every
    ``nu`` when ``2 pi^2 sigma^2 = 2 ln(1/window_tol)`` (``width_factor = 2``).

    The window is kept on the grid points within a sphere of radius ``R`` (grid
    spacings) around the particle, ``exp(-R^2 / (2 sigma^2)) = window_tol / 40``
    (:data:`SPHERE_MARGIN`), inside a cube of ``P = floor(2 R) + 1`` points per direction
    (``P > 2 R``, so the cube holds the sphere).
    For ``window_tol = 1e-6``: ``sigma = 1.18``, ``R = 7.0``, about 1430 points per
    particle instead of the 13^3 = 2197 of the cube cut at ``window_tol`` (whose corners
    hold values of order ``window_tol^3``), at the same or smaller error (measured
    against the direct sum, ``xi a = 0.7-1``): spreading and gathering, which stream
    the stored window values, are 35 % cheaper.

    Args:
        window_tol: Target relative accuracy of the window, ``0 < window_tol < 1``.
        width_factor: ``lambda`` in ``2 pi^2 sigma^2 = lambda ln(1/window_tol)``.

    Returns:
        (sigma, support, radius): ``sigma = sqrt(lambda ln(1/tol) / (2 pi^2))``,
        ``P = floor(2 R) + 1`` (at least 4) and
        ``R = sigma sqrt(2 ln(SPHERE_MARGIN / tol))``.

    Raises:
        ValueError: ``window_tol`` outside (0, 1) or ``width_factor`` not positive.
    """
    if not 0.0 < window_tol < 1.0:
        raise ValueError(f"window_tol must lie in (0, 1), got {window_tol!r}")
    if not width_factor > 0:
        raise ValueError(f"width_factor must be positive, got {width_factor!r}")
    lg = -np.log(window_tol)
    sigma = np.sqrt(width_factor * lg / (2 * np.pi**2))
    radius = sigma * np.sqrt(2 * (lg + np.log(SPHERE_MARGIN)))
    support = max(4, int(np.floor(2 * radius)) + 1)  # P > 2 R: the cube holds the sphere
    return float(sigma), support, float(radius)


def _fast_len(n):
    """Smallest 7-smooth integer ``>= n`` (prime factors 2, 3, 5, 7 only).

    pocketfft's own choice (``next_fast_len``) also admits 11, but its radix-11 passes
    are slow here: 88^3 (8 x 11) takes 0.18 s for six forward and inverse transforms,
    90^3 0.15 s (measured); 105, 56 and 70 (radix 7) are as fast as their 5-smooth
    neighbours. A slightly finer grid only lowers the aliasing.
    """
    m = int(n)
    while True:
        r = m
        for p in (2, 3, 5, 7):
            while r % p == 0:
                r //= p
        if r == 1:
            return m
        m += 1


def _grid_shape(box, k_cut, support, oversampling=1.0):
    """Smallest fast grid with ``M_d > s (2 k_c |a_d| / (2 pi) + 1)`` and ``M_d >= P``."""
    lengths = np.linalg.norm(box.matrix, axis=1)
    mmax = np.floor(k_cut * lengths / (2 * np.pi)).astype(int)
    return tuple(
        _fast_len(max(int(np.ceil(oversampling * (2 * int(m) + 2))), support)) for m in mmax
    )


class SpectralEwaldReciprocal:
    """Reciprocal part of the Ewald-summed FTS RPY mobility on an FFT grid.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii (polydisperse).
        box: :class:`.rpy.Box` (any triclinic cell; Lees-Edwards cells included).
        xi: Ewald splitting parameter (inverse length).
        k_cut: Reciprocal cut-off: only ``0 < |k| < k_cut`` contribute (as in the
            direct sum of :class:`.rpy.RPYMobility`).
        window_tol: Window accuracy (see :func:`window_parameters`).
        support: Override the window support ``P`` (grid points per direction); without
            ``radius`` the whole ``P^3`` cube is kept.
        sigma: Override the Gaussian width (grid spacings).
        radius: Override the spherical cut-off radius (grid spacings; ``inf``: the cube).
        grid: Override the grid shape ``(M_1, M_2, M_3)``.

        kernel: ``"compiled"`` (default): the windows are evaluated on the fly in the
            compiled module (``plugin_src/core/gaussian_window.hpp``) at every product;
            ``"sparse"``: they are stored once in a sparse matrix and streamed (the
            earlier implementation, kept as the tests' independent reference).

    Raises:
        ValueError: the grid cannot resolve ``k_cut`` (Nyquist inside the cut-off
            sphere), the support exceeds the grid or is below 2, or ``sigma`` is not
            positive.
    """

    def __init__(
        self,
        positions,
        radii,
        box,
        xi,
        k_cut,
        window_tol=1e-6,
        width_factor=2.0,
        support=None,
        sigma=None,
        grid=None,
        oversampling=1.0,
        radius=None,
        kernel="compiled",
    ):
        self.x = np.asarray(positions, dtype=float).reshape(-1, 3)
        n = self.x.shape[0]
        self.a = np.broadcast_to(np.asarray(radii, dtype=float), (n,)).copy()
        self.box = box
        self.xi = float(xi)
        self.k_cut = float(k_cut)
        s0, p0, r0 = window_parameters(window_tol, width_factor)
        self.sigma = s0 if sigma is None else float(sigma)
        self.support = p0 if support is None else int(support)
        # an explicit support without a radius means the full cube
        self.radius = float(radius) if radius is not None else (r0 if support is None else np.inf)
        if not self.sigma > 0:
            raise ValueError(f"sigma must be positive, got {sigma!r}")
        if self.support < 2:
            raise ValueError(f"support must be at least 2 grid points, got {support!r}")
        lengths = np.linalg.norm(box.matrix, axis=1)
        need = np.floor(self.k_cut * lengths / (2 * np.pi)).astype(int)
        if grid is None:
            grid = _grid_shape(box, self.k_cut, self.support, oversampling)
        grid = tuple(int(g) for g in grid)
        if len(grid) != 3:
            raise ValueError(f"grid must have three sizes, got {grid!r}")
        for d, (m, lim) in enumerate(zip(grid, need, strict=True)):
            if m <= 2 * lim + 1:
                raise ValueError(
                    f"grid size {m} along lattice vector {d} cannot resolve k_cut = "
                    f"{self.k_cut:.4g} (needs more than {2 * lim + 1} points: |m_{d}| up to "
                    f"{lim}); use a larger grid or a smaller k_cut (larger xi r_c product)"
                )
            if self.support > m:
                raise ValueError(
                    f"window support {self.support} exceeds the grid size {m} along lattice "
                    f"vector {d}; use a smaller support or a finer grid"
                )
        self.grid = grid
        if kernel not in ("compiled", "sparse"):
            raise ValueError(f"kernel must be 'compiled' or 'sparse', got {kernel!r}")
        self.kernel = kernel
        self._place_particles()
        if kernel == "sparse":
            self._build_windows()
        else:
            self.window_points = (
                _core.gaussian_window_points(*self._window_args()) / self.n if self.n else 0.0
            )
        self._build_multiplier()

    @property
    def n(self):
        """Number of particles."""
        return self.x.shape[0]

    @property
    def grid_points(self):
        """Total number of grid points ``M_1 M_2 M_3``."""
        return int(np.prod(self.grid))

    @property
    def memory_bytes(self):
        """Memory of the window matrix and the k-space multiplier (bytes)."""
        grid = self._mult.nbytes * 4  # the multiplier, k^2/6 and khat
        if self.kernel == "compiled":
            return int(self._u.nbytes + grid)
        w = self._w
        return int(w.data.nbytes + w.indices.nbytes + w.indptr.nbytes + grid)

    # -- setup ------------------------------------------------------------------
    def _place_particles(self):
        """Grid coordinates of the particles, their grid order and the gradient factors.

        ``u = M s`` (grid units) with ``s = x Hinv`` the fractional coordinates in
        [0, 1); the particles are ordered by their window's first grid point
        (lexicographic in the grid), so that consecutive particles touch overlapping
        grid neighbourhoods and spreading and gathering stay in cache (measured
        1.3-1.5x faster for N = 2000-4000 than the packing's order; only the
        summation order changes). ``cd = Hinv M / sigma^2``: the window's Cartesian
        gradient is ``d_a w = -sum_d cd[a, d] delta_d w``.
        """
        M = np.array(self.grid)
        hinv = np.linalg.inv(self.box.matrix)
        s = self.x @ hinv
        s -= np.floor(s)
        u = s * M  # grid units
        gm = np.ceil(u - self.support / 2).astype(np.int64) % M
        self._order = np.argsort((gm[:, 0] * M[1] + gm[:, 1]) * M[2] + gm[:, 2], kind="stable")
        self._u = np.ascontiguousarray(u[self._order])
        self._cd = np.ascontiguousarray(hinv * (M / self.sigma**2)[None, :])

    def _window_args(self):
        """The compiled window kernels' description of the particles and the grid."""
        return (self._u, np.asarray(self.grid, dtype=np.int64), self.sigma, self.radius,
                self.support, self._cd)  # fmt: skip

    def _build_windows(self, chunk=256):
        """Sparse (4N, M) matrix of the window basis ``w, d_x w, d_y w, d_z w``.

        Row ``4 r + beta`` holds basis function ``beta`` of the r-th particle of
        ``self._order`` at its grid points within the radius ``R`` (inside the ``P^3``
        cube). With ``Hinv`` the inverse lattice matrix (``s = x Hinv``) and
        ``delta_d = M_d (s_grid - s_j)_d`` (grid spacings):

            w = exp(-|delta|^2 / (2 sigma^2))   for |delta| <= R,
            d_a w = q_a w,   q_a = -sum_d Hinv[a, d] M_d delta_d / sigma^2.

        Rows follow the particles' grid order (:meth:`_place_particles`). Built in
        chunks of particles to bound the temporary memory.
        """
        n, P, sig = self.n, self.support, self.sigma
        M = np.array(self.grid)
        order = self._order
        u = np.empty_like(self._u)
        u[order] = self._u
        g0 = np.ceil(u - P / 2).astype(np.int64)
        off = np.arange(P)
        cd = self._cd  # (3 Cartesian, 3 fractional)
        r2 = self.radius**2
        data, cols, counts = [], [], []
        for start in range(0, n, chunk):
            sel = order[start : start + chunk]
            c = sel.size
            delta = g0[sel, :, None] + off[None, None, :] - u[sel, :, None]  # (c, 3, P)
            w1 = np.exp(-(delta**2) / (2 * sig**2))
            d2 = (
                delta[:, 0, :, None, None] ** 2
                + delta[:, 1, None, :, None] ** 2
                + delta[:, 2, None, None, :] ** 2
            ).reshape(c, -1)
            keep = d2 <= r2
            w = (
                w1[:, 0, :, None, None] * w1[:, 1, None, :, None] * w1[:, 2, None, None, :]
            ).reshape(c, -1)
            basis = np.empty((c, 4, P**3))
            basis[:, 0] = w
            for a_ in range(3):
                q = -(
                    cd[a_, 0] * delta[:, 0, :, None, None]
                    + cd[a_, 1] * delta[:, 1, None, :, None]
                    + cd[a_, 2] * delta[:, 2, None, None, :]
                )
                basis[:, 1 + a_] = q.reshape(c, -1) * w
            idx = [(g0[sel, d, None] + off[None, :]) % M[d] for d in range(3)]
            flat = (
                idx[0][:, :, None, None] * (M[1] * M[2])
                + idx[1][:, None, :, None] * M[2]
                + idx[2][:, None, None, :]
            ).reshape(c, -1)
            keep4 = np.broadcast_to(keep[:, None, :], basis.shape)
            data.append(basis[keep4])
            cols.append(np.broadcast_to(flat[:, None, :], basis.shape)[keep4].astype(np.int32))
            counts.append(np.repeat(keep.sum(1), 4))
        data = np.concatenate(data)
        indptr = np.r_[0, np.cumsum(np.concatenate(counts))]
        indptr = indptr.astype(np.int32 if indptr[-1] < 2**31 else np.int64)
        self._w = sp.csr_matrix((data, np.concatenate(cols), indptr), shape=(4 * n, int(M.prod())))
        self._wt = self._w.T  # CSC view of the same arrays: spreading
        self.window_points = self._w.nnz / (4 * n)  # mean grid points per particle

    def _build_multiplier(self):
        """k-space factor ``phi(k)/(k^2 V) / (M_tot w^(m)^2)`` on the rfft half grid."""
        M = self.grid
        rec = self.box.reciprocal
        m1 = np.fft.fftfreq(M[0], 1.0 / M[0])
        m2 = np.fft.fftfreq(M[1], 1.0 / M[1])
        m3 = np.arange(M[2] // 2 + 1, dtype=float)
        mm = np.stack(np.meshgrid(m1, m2, m3, indexing="ij"), axis=-1)  # (.., 3)
        k = mm @ rec
        k2 = np.einsum("...a,...a->...", k, k)
        keep = (k2 > 0) & (k2 < self.k_cut**2)
        uu = np.where(keep, k2 / (4 * self.xi**2), 0.0)
        phi = (1 + uu + 2 * uu**2) * np.exp(-uu)
        sig = self.sigma
        nu2 = sum((mm[..., d] / M[d]) ** 2 for d in range(3))
        # M_tot w^2 = (2 pi sigma^2)^3 / M_tot exp(-4 pi^2 sigma^2 |nu|^2)
        what2 = (2 * np.pi * sig**2) ** 3 / np.prod(M) * np.exp(-4 * np.pi**2 * sig**2 * nu2)
        mult = np.zeros_like(k2)
        mult[keep] = phi[keep] / (k2[keep] * self.box.volume * what2[keep])
        khat = np.zeros_like(k)
        khat[keep] = k[keep] / np.sqrt(k2[keep])[:, None]
        self._mult = mult
        self._k2_6 = np.where(keep, k2 / 6, 0.0)
        self._khat = khat
        # the compiled k-space step's view: one entry (three for khat) per mode
        self._flat_multiplier = (np.ascontiguousarray(mult).reshape(-1),
                                 np.ascontiguousarray(self._k2_6).reshape(-1),
                                 np.ascontiguousarray(khat).reshape(-1, 3))  # fmt: skip
        self.n_modes = int(2 * keep.sum())  # both halves of the spectrum, roughly

    # -- products ---------------------------------------------------------------
    def _coefficients(self, f):
        """Window-basis weights (N, 4, 6) of the two spread vector fields g and h.

        ``g_a = sum_j [F_ja w + ((1/2) eps_abc L_jc - S_jab) d_b w]`` and
        ``h_a = sum_j a_j^2 [F_ja w - (3/5) S_jab d_b w]``; in k-space the source is
        ``g - (k^2/6) h``, which carries the Faxen factors ``t_j`` and ``tau_j``.
        """
        n, a2 = self.n, self.a**2
        f = f.reshape(n, 11)
        F, L = f[:, 0:3], f[:, 3:6]
        # matrix products instead of einsum: the same sums, 4 times faster at N = 500
        S = (f[:, 6:11] @ STRESSLET_BASIS.reshape(5, 9)).reshape(n, 3, 3)
        c = np.empty((n, 4, 6))
        c[:, 0, 0:3] = F
        c[:, 1:4, 0:3] = 0.5 * (L @ _EPS_BA_C).reshape(n, 3, 3) - np.swapaxes(S, 1, 2)
        c[:, 0, 3:6] = F * a2[:, None]
        c[:, 1:4, 3:6] = -0.6 * a2[:, None, None] * np.swapaxes(S, 1, 2)
        return c

    def _adjoint(self, y):
        """Generalised velocities (N, 11) from window integrals y (N, 4, 6).

        The exact transpose of :meth:`_coefficients`, so the operator is symmetric.
        """
        n, a2 = self.n, self.a**2
        out = np.empty((n, 11))
        out[:, 0:3] = y[:, 0, 0:3] + a2[:, None] * y[:, 0, 3:6]
        out[:, 3:6] = 0.5 * (y[:, 1:4, 0:3].reshape(n, 9) @ _EPS_BA_C.T)
        grad = y[:, 1:4, 0:3] + 0.6 * a2[:, None, None] * y[:, 1:4, 3:6]  # (j, b, a)
        out[:, 6:11] = -(grad.reshape(n, 9) @ _STRESSLET_BA_L)
        return out

    def matvec(self, f):
        """Reciprocal-space ``M_recip @ f`` for f of shape (11N,) or (11N, k)."""
        f = np.asarray(f, dtype=float)
        if f.ndim == 2:
            return np.stack([self.matvec(f[:, c]) for c in range(f.shape[1])], axis=1)
        M = self.grid
        order = self._order
        if self.kernel == "compiled":
            return self._matvec_compiled(f)
        c = self._coefficients(f)[order].reshape(4 * self.n, 6)
        gh = (self._wt @ c).reshape(M[0], M[1], M[2], 6)
        gk = sfft.rfftn(gh, axes=(0, 1, 2), workers=1)
        del gh
        src = gk[..., 0:3] - self._k2_6[..., None] * gk[..., 3:6]
        kh = self._khat
        src -= kh * np.einsum("...a,...a->...", kh, src)[..., None]
        src *= self._mult[..., None]
        gk[..., 0:3] = src
        gk[..., 3:6] = src * (-self._k2_6[..., None])
        del src
        u = sfft.irfftn(gk, s=M, axes=(0, 1, 2), workers=1)
        del gk
        y = np.empty((self.n, 4, 6))
        y[order] = (self._w @ u.reshape(-1, 6)).reshape(self.n, 4, 6)
        return self._adjoint(y).reshape(-1)

    def _matvec_compiled(self, f):
        """The product with the windows evaluated in the compiled module.

        The fields are stored as (M_1, M_2, M_3, 6), the components of a grid point
        together; the k-space step is one compiled pass over the modes.
        """
        args = self._window_args()
        order = self._order
        c = np.ascontiguousarray(self._coefficients(f)[order])
        gh = _core.gaussian_window_spread(args[0], c, *args[1:])
        gk = np.ascontiguousarray(sfft.rfftn(gh, axes=(0, 1, 2), workers=1))
        del gh
        _core.reciprocal_multiply(gk.view(np.float64).reshape(-1), *self._flat_multiplier)
        u = np.ascontiguousarray(sfft.irfftn(gk, s=self.grid, axes=(0, 1, 2), workers=1))
        del gk
        y = np.empty((self.n, 4, 6))
        y[order] = _core.gaussian_window_gather(args[0], u, *args[1:])
        return self._adjoint(y).reshape(-1)
