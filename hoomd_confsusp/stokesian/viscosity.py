"""High-frequency viscosity of a sphere configuration by Stokesian dynamics.

Problem: spheres (radii ``a_i``) in a triply periodic cell (orthorhombic,
optional Lees-Edwards shift), solvent viscosity ``eta_f``, imposed simple shear
``u_inf = gammadot * y * e_x``, i.e.

    E_inf = (gammadot / 2) (e_x e_y + e_y e_x),   Omega_inf = -(gammadot / 2) e_z.

Suspension particles are force- and torque-free; optional wall particles move
rigidly with prescribed velocities (the mixed problem). The grand resistance is

    R = (M_inf)^-1 + (R_2B - R_2B,inf)

(:mod:`.rpy`, :mod:`.resistance`). Writing ``V = (U - U_inf, Omega - Omega_inf,
-E_inf)`` and ``F = (F, L, S')`` (force, torque and force moment exerted on the
fluid, ``F = R V``), force/torque-free particles satisfy ``R_FT,FT V_FT =
-R_FT,E V_E``. The stresslet reported here is Batchelor's,
``S = -S'`` (the fluid's traction on the particle), so that the bulk stress is

    Sigma = -p I + 2 eta_f E_inf + n <S>,

and for a single sphere ``S = (20/3) pi eta_f a^3 E_inf``. The high-frequency
viscosity is

    eta'_inf / eta_f = 1 + n <S_xy> / (eta_f gammadot),   n = N / V,

which gives Einstein's ``1 + 5/2 phi`` for dilute spheres. Units: lengths as
given, ``eta_f = 1``, stresslets in ``eta_f gammadot length^3``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .checks import OverlapError, check_overlaps, overlap_report, particles
from .resistance import lubrication_correction
from .rpy import STRESSLET_BASIS, Box, RPYMobility, as_cell, vec5_to_sym

__all__ = [
    "ConfinedResult",
    "ViscosityResult",
    "confined_viscosity",
    "grand_resistance",
    "high_frequency_viscosity",
    "wall_layers",
]


@dataclass
class ViscosityResult:
    """Result of :func:`high_frequency_viscosity`.

    Attributes:
        eta: ``eta'_inf / eta_f``.
        stresslets: (N, 3, 3) Batchelor stresslets, units ``eta_f gammadot L^3``.
        velocities: (N, 3) particle velocities (lab frame).
        angular_velocities: (N, 3).
        number_density: ``N / V``.
        info: Diagnostics (Ewald parameters, lubrication pairs, regularised pairs).
    """

    eta: float
    stresslets: np.ndarray
    velocities: np.ndarray
    angular_velocities: np.ndarray
    number_density: float
    info: dict = field(default_factory=dict)


@dataclass
class ConfinedResult:
    """Result of :func:`confined_viscosity`.

    Attributes:
        eta_wall: ``1 + (Delta F_top - Delta F_bottom)_x / (2 A eta_f gammadot)``,
            the wall shear force per area relative to the walls-only reference.
        eta_stresslet: ``1 + sum_{suspension and wall} Delta S_xy / (A H eta_f
            gammadot)``, stresslet changes relative to the walls-only reference.
        stresslets: (N, 3, 3) Batchelor stresslets of all particles.
        wall_forces: (N_wall, 3) forces exerted on the fluid by wall particles.
        velocities, angular_velocities: of the suspension particles.
        gap: ``H``, distance between the wall-particle centre planes.
        area: ``A = Lx Lz``.
        info: Diagnostics.
    """

    eta_wall: float
    eta_stresslet: float
    stresslets: np.ndarray
    wall_forces: np.ndarray
    velocities: np.ndarray
    angular_velocities: np.ndarray
    gap: float
    area: float
    info: dict = field(default_factory=dict)


def _check(positions, radii, box, name="positions", radii_name="radii"):
    x, a = particles(positions, radii, name=name, radii_name=radii_name)
    if box is not None and not isinstance(box, Box):
        raise TypeError("box must be a stokesian Box or None here (convert with rpy.as_cell)")
    return x, a


def _check_number(name, value, nonzero=True):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(v) or (nonzero and v == 0.0):
        raise ValueError(f"{name}: must be finite{' and non-zero' if nonzero else ''}, got {v!r}")
    return v


def _spd_inverse(m):
    """Inverse of a symmetric positive definite matrix via Cholesky."""
    c, info = sla.lapack.dpotrf(m, lower=1, overwrite_a=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"matrix not positive definite (dpotrf info={info})")
    inv, info = sla.lapack.dpotri(c, lower=1, overwrite_c=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"dpotri failed (info={info})")
    il = np.tril_indices(inv.shape[0], -1)
    inv[il[1], il[0]] = inv[il]
    return inv


def grand_resistance(
    positions, radii, box=None, lubrication=True, far_field=True, xi=None, tol=1e-10, xi_min=1e-5
):
    """Dense grand resistance ``R = (M_inf)^-1 + (R_2B - R_2B,inf)``.

    Args:
        positions: (N, 3).
        radii: (N,).
        box: :class:`.rpy.Box` or ``None`` (free space).
        lubrication: Add the two-body correction.
        far_field: Include ``(M_inf)^-1``; ``False`` gives the lubrication-only
            (pairwise near-field) model ``R = R_2B - R_2B,inf``.
        xi: Ewald splitting parameter (see :class:`.rpy.RPYMobility`).
        tol: Ewald accuracy.
        xi_min: Gap regularisation of the lubrication correction.

    Returns:
        (R, info), R of shape (11N, 11N), particle-major ``[U, Omega, E]``.
    """
    box = as_cell(box)
    x, a = _check(positions, radii, box)
    info = {}
    if far_field:
        # the overlap refusal shared with the matrix-free path
        check_overlaps(x, a, box)
        mob = RPYMobility(x, a, box=box, xi=xi, tol=tol)
        if box is not None:
            lmin = np.min(np.linalg.norm(box.matrix, axis=1))
            info.update(ewald_xi=mob.xi, r_cut=mob.r_cut, k_cut=mob.k_cut, box_min_length=lmin)
        try:
            R = _spd_inverse(mob.dense())
        except np.linalg.LinAlgError as err:
            report = overlap_report(x, a, box)
            kind = np.linalg.LinAlgError if report == "no overlapping pairs" else OverlapError
            raise kind(f"{err}; {report}") from None
    else:
        R = np.zeros((11 * x.shape[0], 11 * x.shape[0]))
    if lubrication:
        L, linfo = lubrication_correction(x, a, box=box, xi_min=xi_min)
        R += L
        info.update(lubrication=linfo)
    return R, info


def _check_xi_min(xi_min):
    v = _check_number("xi_min", xi_min)
    if not 0 < v < 1:
        raise ValueError(f"xi_min: the regularisation gap must lie in (0, 1), got {v!r}")
    return v


def _strain_vec5(gammadot):
    e = np.zeros((3, 3))
    e[0, 1] = e[1, 0] = gammadot / 2
    return np.einsum("ab,kab->k", e, STRESSLET_BASIS)


def _solve_mixed(R, n, mobile, cases):
    """Solve force/torque-free (mobile) + prescribed-motion (fixed) particles.

    Args:
        R: dense grand resistance (11N, 11N).
        n: number of particles.
        mobile: (N,) bool.
        cases: list of ``(v_fixed_ft, gammadot)``: the prescribed FT velocities of the
            fixed particles and the shear rate; one factorisation serves them all.

    Returns:
        list of (V (N, 11), generalised forces (N, 11)) in the SPD convention.
    """
    ft = np.arange(n)[:, None] * 11 + np.arange(6)[None, :]
    s_idx = (np.arange(n)[:, None] * 11 + 6 + np.arange(5)[None, :]).ravel()
    k_idx = ft[mobile].ravel()
    w_idx = ft[~mobile].ravel()
    known = np.concatenate([w_idx, s_idx])
    c = sla.cho_factor(R[np.ix_(k_idx, k_idx)], lower=True) if k_idx.size else None
    out = []
    for v_fixed_ft, gammadot in cases:
        v = np.zeros((n, 11))
        v[:, 6:] = -_strain_vec5(gammadot)
        v[~mobile, :6] = v_fixed_ft
        if c is not None:
            rhs = -R[np.ix_(k_idx, known)] @ v.ravel()[known]
            vflat = v.ravel()
            vflat[k_idx] = sla.cho_solve(c, rhs)
            v = vflat.reshape(n, 11)
        out.append((v, (R @ v.ravel()).reshape(n, 11)))
    return out


#: methods of the matrix-free path: far field on an FFT grid (spectral Ewald), or the
#: direct wavevector sum (slow; for tests and small cells)
MATRIX_FREE_METHODS = ("matrix_free", "matrix_free_direct")

#: default Ewald accuracy per method: the dense path is cheap to make exact. On the
#: matrix-free path the tolerance sets the FFT grid and the window (494 grid points per
#: particle at 1e-4, 1437 at 1e-6) and so most of the cost; with the default GMRES
#: :data:`MATRIX_FREE_RTOL` it keeps eta within 1e-4 relative of the dense path
#: (measured: 4e-7 to 9e-5 on the test configurations and Brownian frames,
#: :mod:`.matrixfree`), far below the frame-to-frame spread. ``tol=1e-6`` gives 1e-6
#: at 1.5 times the cost.
DEFAULT_TOL = {"dense": 1e-10, "matrix_free": 1e-4, "matrix_free_direct": 1e-4}

#: default GMRES relative residual of the matrix-free methods (the dense path solves
#: directly). The stresslet estimator is not variational: on a confined Brownian frame
#: rtol 1e-6 moved eta_stresslet by 3e-4 relative and 1e-8 by 4e-5 (measured; the
#: wall-force estimator moved 10 times less); 1e-8 costs 86 instead of 66 iterations at
#: N = 500
MATRIX_FREE_RTOL = 1e-8


#: walls-only reference solves of :func:`confined_viscosity`, keyed by the walls, the
#: cell and the numerical parameters (at most four kept)
_REFERENCE_CACHE = {}

#: reduced gap 2h/(a_i+a_j) below which lubrication pairs enter the matrix-free
#: preconditioner (N = 250, phi = 0.52: 93 GMRES iterations with all pairs within
#: s' < 4.5 and with gap < 0.1; 103 with gap < 0.05; the factorisation of the seed slab
#: drops from 35 s to well under a second)
PRECOND_GAP = 0.2


def _default_tol(tol, method):
    if tol is not None:
        return float(tol)
    if method not in DEFAULT_TOL:
        raise ValueError(
            f"method must be 'dense', 'matrix_free' or 'matrix_free_direct', got {method!r}"
        )
    return DEFAULT_TOL[method]


def _solve(
    x, a, box, mobile, v_fixed, gammadot, lubrication, far_field, xi, tol, xi_min, method,
    rtol=1e-10, extra_cases=(),
):  # fmt: skip
    """Dense or matrix-free mixed solve; returns (v, f, info) as :func:`_solve_mixed`.

    ``extra_cases``: further ``(v_fixed, gammadot)`` right-hand sides on the same
    configuration (the matrix or operator is built once); their ``(v, f)`` are returned
    as ``info["extra"]``.
    """
    n = x.shape[0]
    cases = [(v_fixed, gammadot), *extra_cases]
    if method == "dense":
        R, info = grand_resistance(x, a, box, lubrication, far_field, xi, tol, xi_min)
        sols = _solve_mixed(R, n, mobile, cases)
    else:
        sols, info = _solve_matrix_free(
            x, a, box, mobile, cases, lubrication, far_field, xi, tol, xi_min, method, rtol
        )
    if far_field:
        _check_dissipation(x, a, box, *sols[0])
    if extra_cases:
        info["extra"] = sols[1:]
    # the accuracy actually used, so that a record says it even where the defaults change
    info["tol"] = tol
    if method in MATRIX_FREE_METHODS:
        info["rtol"] = rtol
    return (*sols[0], info)


def _check_dissipation(x, a, box, v, f):
    """The solution's dissipation ``V . R V`` must be positive (``R`` is SPD).

    A last guard after either solver: an indefinite grand resistance that slipped past
    :func:`.checks.check_overlaps` shows up as a non-positive dissipation (for the bulk
    problem: ``eta <= 1``).
    """
    work = float(np.sum(v * f))
    scale = float(np.sum(np.abs(v * f)))
    if not work > 1e-10 * scale:
        raise OverlapError(
            f"the solution dissipates no energy (V.F = {work:.3g}): the grand resistance is "
            f"not positive definite; {overlap_report(x, a, box)}"
        )


def _solve_matrix_free(x, a, box, mobile, cases, lubrication, far_field, xi, tol, xi_min,
                       method, rtol):  # fmt: skip
    """The matrix-free path of :func:`_solve`: list of (v, f) and the info dict."""
    n = x.shape[0]
    if method not in MATRIX_FREE_METHODS:
        raise ValueError(
            f"method must be 'dense', 'matrix_free' or 'matrix_free_direct', got {method!r}"
        )
    if not far_field or box is None:
        raise ValueError("the matrix-free path needs the far field and a periodic box")
    # the overlap refusal shared with the dense path
    check_overlaps(x, a, box)
    import scipy.sparse as sp

    from .matrixfree import RPYOperator, lubrication_sparse, solve_mixed_matrix_free

    recip = "direct" if method == "matrix_free_direct" else "spectral"
    op = RPYOperator(x, a, box, xi=xi, tol=tol, reciprocal=recip)
    info = op.info()
    if lubrication:
        # the preconditioner keeps only the near-contact pairs: same iteration count
        # (measured), a much sparser factorisation
        L, L_near, linfo = lubrication_sparse(x, a, box, xi_min=xi_min, near_gap=PRECOND_GAP)
        info["lubrication"] = linfo
    else:
        L = L_near = sp.csr_matrix((11 * n, 11 * n))
    sols = []
    for v_fixed, gammadot in cases:
        vk = np.zeros((n, 11))
        vk[:, 6:] = -_strain_vec5(gammadot)
        vk[~mobile, :6] = v_fixed
        v, f, sinfo = solve_mixed_matrix_free(op, L, mobile, vk, rtol=rtol, L_precond=L_near)
        sols.append((v, f))
        if len(sols) == 1:
            info.update(sinfo)
    return sols, info


def high_frequency_viscosity(
    positions,
    radii,
    box,
    gammadot=1.0,
    lubrication=True,
    far_field=True,
    xi=None,
    tol=None,
    xi_min=1e-5,
    method="dense",
    rtol=MATRIX_FREE_RTOL,
):
    """``eta'_inf / eta_f`` of force- and torque-free spheres in a periodic cell.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`hoomd_confsusp.box.Box` of kind ``"lees_edwards"`` (its strain
            sets the image shift) or a :class:`.rpy.Box`.
        gammadot: Shear rate of ``u_inf = gammadot y e_x``.
        lubrication: Include ``R_2B - R_2B,inf``.
        far_field: Include ``(M_inf)^-1`` (``False``: lubrication only).
        xi: Ewald splitting parameter (default: :class:`.rpy.RPYMobility` for the
            dense path, :func:`.matrixfree.default_xi_spectral` for the matrix-free one).
        tol: Ewald accuracy (default :data:`DEFAULT_TOL`: 1e-10 dense, 1e-4
            matrix-free, which keeps eta within 1e-4 of the dense path).
        xi_min: Lubrication gap regularisation (overlaps are regularised, counted
            in ``info["lubrication"]["n_regularised"]``).
        method: ``"dense"`` (factorise ``R``), ``"matrix_free"`` (far field as an
            operator with the reciprocal part on an FFT grid, GMRES preconditioned by
            the near field, :mod:`.matrixfree`, :mod:`.spectral_ewald`) or
            ``"matrix_free_direct"`` (same with the direct wavevector sum).
        rtol: GMRES relative residual (matrix-free methods, default
            :data:`MATRIX_FREE_RTOL` = 1e-8: eta within 1e-7 of a converged solve at
            phi = 0.52, measured).

    Returns:
        :class:`ViscosityResult`.
    """
    if box is not None and not isinstance(box, Box) and getattr(box, "kind", "") == "slab":
        raise ValueError("a slab box has walls: use confined_viscosity for the bulk-free slab")
    box = as_cell(box)
    x, a = _check(positions, radii, box)
    if box is None:
        raise ValueError("a periodic box is required for the bulk viscosity")
    gammadot = _check_number("gammadot", gammadot)
    xi_min = _check_xi_min(xi_min)
    n = x.shape[0]
    tol = _default_tol(tol, method)
    v, f, info = _solve(
        x,
        a,
        box,
        np.ones(n, bool),
        np.zeros((0, 6)),
        gammadot,
        lubrication,
        far_field,
        xi,
        tol,
        xi_min,
        method,
        rtol,
    )
    S = -vec5_to_sym(f[:, 6:])
    dens = n / box.volume
    eta = 1.0 + dens * S[:, 0, 1].mean() / gammadot
    U = v[:, :3] + gammadot * x[:, [1]] * np.array([1.0, 0, 0])
    Om = v[:, 3:6] + np.array([0, 0, -gammadot / 2])
    return ViscosityResult(eta, S, U, Om, dens, info)


def wall_layers(lx, lz, y_bottom, y_top, radius, spacing=None, layers=1, offset=0.0):
    """Square lattices of wall particles in the planes ``y_bottom`` and ``y_top``.

    Args:
        lx: Periodic length in x (an integer number of lattice cells is used,
            spacing adjusted to fit).
        lz: Periodic length in z (likewise).
        y_bottom: y of the bottom wall-particle centre plane.
        y_top: y of the top wall-particle centre plane.
        radius: Wall particle radius.
        spacing: Lattice spacing (default ``2 * radius``, touching).
        layers: Layers per wall, stacked outward at ``spacing`` (square stacking).
        offset: x/z offset of the lattice.

    Returns:
        (positions (Nw, 3), radii (Nw,), is_top (Nw,) bool).
    """
    spacing = 2 * radius if spacing is None else spacing
    nx, nz = max(1, int(round(lx / spacing))), max(1, int(round(lz / spacing)))
    gx = (np.arange(nx) + 0.5) * lx / nx + offset
    gz = (np.arange(nz) + 0.5) * lz / nz + offset
    X, Z = np.meshgrid(gx, gz, indexing="ij")
    pts, top = [], []
    for k in range(layers):
        for y, sgn, is_top in ((y_bottom, -1, False), (y_top, 1, True)):
            yy = y + sgn * k * spacing
            pts.append(np.stack([X.ravel(), np.full(X.size, yy), Z.ravel()], axis=1))
            top.append(np.full(X.size, is_top))
    pos = np.concatenate(pts)
    return pos, np.full(pos.shape[0], float(radius)), np.concatenate(top)


def confined_viscosity(
    positions,
    radii,
    box,
    wall_positions,
    wall_radii,
    wall_is_top,
    gammadot=1.0,
    lubrication=True,
    xi=None,
    tol=None,
    xi_min=1e-5,
    method="dense",
    rtol=MATRIX_FREE_RTOL,
    reuse_reference=True,
    zero_net_wall_force=False,
):
    """Viscosity of a suspension slab between walls of immobile particles.

    The cell is triply periodic (Lees-Edwards consistent); the imposed flow is
    ``u_inf = gammadot y e_x`` and the wall particles move rigidly with it
    (``U = u_inf(x_w)``, ``Omega = Omega_inf``): the two walls have relative
    velocity ``gammadot H``. Suspension particles are force- and torque-free.
    The region outside the slab (between the top wall and the periodic image of
    the bottom wall) is pure solvent. Both estimators are differences from the
    same cell with the suspension particles removed (walls only), which removes
    the outer region and the walls' own stresslets:

    * ``eta_wall = 1 + (Delta F_top - Delta F_bottom)_x / (2 A eta_f gammadot)``,
      ``F`` the force the wall particles exert on the fluid;
    * ``eta_stresslet = 1 + sum Delta S_xy / (A H eta_f gammadot)`` over all
      particles (suspension and wall).

    Args:
        positions: Suspension particle centres (N, 3).
        radii: Suspension particle radii (N,).
        box: :class:`.rpy.Box` (its y period must exceed the wall-to-wall gap) or
            the project's :class:`hoomd_confsusp.box.Box` of kind ``"slab"`` (the
            cell's y period is then 1.5 times the wall-particle extent).
        wall_positions: Wall particle centres (from :func:`wall_layers`).
        wall_radii: Wall particle radii.
        wall_is_top: Boolean mask of top-wall particles.
        gammadot: Shear rate.
        lubrication: Include the two-body lubrication correction.
        xi: Ewald splitting parameter.
        tol: Ewald accuracy (default :data:`DEFAULT_TOL` of the method).
        xi_min: Lubrication gap regularisation.
        method: ``"dense"``, ``"matrix_free"`` or ``"matrix_free_direct"`` (see
            :func:`high_frequency_viscosity`).
        rtol: GMRES relative residual (matrix-free methods, default
            :data:`MATRIX_FREE_RTOL` = 1e-8: eta within 1e-7 of a converged solve at
            phi = 0.52, measured).
        reuse_reference: Keep the walls-only reference solve (it depends only on the
            walls, the cell and the numerical parameters) and reuse it for the next
            call with the same walls, e.g. the frames of one trajectory.
        zero_net_wall_force: With both walls' velocities prescribed, a configuration
            that is not symmetric makes the wall particles exert a net force on the
            fluid, which the periodic (Ewald) problem balances with a uniform pressure
            gradient over the cell. With this option both walls also translate by a
            common velocity ``c`` (unknown, reported as
            ``info["common_wall_velocity"]``) chosen so that the net wall force
            vanishes: no pressure gradient, equal and opposite wall forces. Costs three
            more solves on the same matrix or operator (unit common translations at
            zero shear). Measured on 32
            spheres at phi = 0.35, H = 6a: eta changes by 0.2-0.9 %.

    Returns:
        :class:`ConfinedResult`.
    """
    xw, aw = particles(wall_positions, wall_radii, "wall_positions", "wall_radii")
    top = np.asarray(wall_is_top, bool).reshape(-1)
    if top.shape != (xw.shape[0],) or top.all() or not top.any():
        raise ValueError(
            "wall_is_top: one flag per wall particle, with particles in both walls "
            f"(got {top.size} flags, {int(top.sum())} top, for {xw.shape[0]} wall particles)"
        )
    if box is None:
        raise ValueError("box: a periodic cell is required for the confined problem")
    if not isinstance(box, Box):
        # project slab box: y period = wall extent + an outer solvent region of half the gap
        ext = np.ptp(xw[:, 1]) + 2 * np.max(aw)
        box = as_cell(box, y_period=1.5 * ext)
    x, a = _check(positions, radii, box)
    gammadot = _check_number("gammadot", gammadot)
    xi_min = _check_xi_min(xi_min)
    gap = xw[top, 1].min() - xw[~top, 1].max()
    area = box.matrix[0, 0] * box.matrix[2, 2]

    nw = xw.shape[0]

    def run(xs, as_, n_mob):
        xa = np.concatenate([xs, xw])
        aa = np.concatenate([as_, aw])
        mobile = np.zeros(xa.shape[0], bool)
        mobile[:n_mob] = True
        # responses to a unit common translation of both walls (no shear): the
        # combination that cancels the net wall force removes the k = 0 pressure
        # gradient of the periodic problem
        unit = []
        if zero_net_wall_force:
            for d in range(3):
                v_walls = np.zeros((nw, 6))
                v_walls[:, d] = 1.0
                unit.append((v_walls, 0.0))
        v, f, info = _solve(
            xa, aa, box, mobile, np.zeros((nw, 6)), gammadot, lubrication, True, xi, tol,
            xi_min, method, rtol, extra_cases=unit,
        )  # fmt: skip
        if zero_net_wall_force:
            responses = info.pop("extra")
            net = np.array([[fd[-nw:, k].sum() for _, fd in responses] for k in range(3)])
            c = np.linalg.solve(net, -f[-nw:, :3].sum(axis=0))
            v = v + sum(ci * vd for ci, (vd, _) in zip(c, responses, strict=True))
            f = f + sum(ci * fd for ci, (_, fd) in zip(c, responses, strict=True))
            info["common_wall_velocity"] = c
        return v, f, info

    tol = _default_tol(tol, method)
    v, f, info = run(x, a, x.shape[0])
    key = (
        xw.tobytes(), aw.tobytes(), box.matrix.tobytes(),
        gammadot, lubrication, xi, tol, xi_min, method, rtol, zero_net_wall_force,
    )  # fmt: skip
    f0 = _REFERENCE_CACHE.get(key) if reuse_reference else None
    info["reference_reused"] = f0 is not None
    if f0 is None:
        _, f0, _ = run(np.zeros((0, 3)), np.zeros(0), 0)
        if reuse_reference:
            if len(_REFERENCE_CACHE) >= 4:
                _REFERENCE_CACHE.pop(next(iter(_REFERENCE_CACHE)))
            _REFERENCE_CACHE[key] = f0
    fw, fw0 = f[-nw:, :3], f0[:, :3]
    dF = fw - fw0
    dft = dF[top, 0].sum() - dF[~top, 0].sum()
    eta_wall = 1.0 + dft / (2 * area * gammadot)
    S = -vec5_to_sym(f[:, 6:])
    S0 = -vec5_to_sym(f0[:, 6:])
    dS = S[:, 0, 1].sum() - S0[:, 0, 1].sum()
    eta_s = 1.0 + dS / (area * gap * gammadot)
    n = x.shape[0]
    U = v[:n, :3] + gammadot * x[:, [1]] * np.array([1.0, 0, 0])
    Om = v[:n, 3:6] + np.array([0, 0, -gammadot / 2])
    info.update(net_wall_force=fw.sum(axis=0), n_wall=nw)
    return ConfinedResult(eta_wall, eta_s, S, fw, U, Om, gap, area, info)
