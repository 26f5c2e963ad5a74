"""Stokesian-dynamics viscosity of stored confined configurations (GSD frames).

A frame (:func:`hoomd_confsusp.analysis.frames.read_frame`) holds suspension
particles between two walls normal to y. Walls made of particles in the frame
(types ``wall*``) are used as they are; smooth walls (planes only) are replaced
by square lattices of immobile spheres of radius ``a_w`` whose surfaces touch
the wall planes (centres at ``y_bottom - a_w`` and ``y_top + a_w``), as Nott &
Brady did for channel flow. The mixed problem (walls move rigidly with the
imposed flow ``u = gammadot y e_x``, suspension force- and torque-free) is
solved by :func:`.viscosity.confined_viscosity`, which reports

    eta_wall / eta_f      = 1 + Delta F_x(top - bottom) / (2 A eta_f gammadot),
    eta_stresslet / eta_f = 1 + sum Delta S_xy / (A H eta_f gammadot),

differences from the walls-only cell (units: the frame's length unit, eta_f = 1).

Like for like (:func:`lubrication_repulsion_viscosity`): the same frozen
configuration in the lubrication-repulsion model (pairwise singular
lubrication of :mod:`hoomd_confsusp.lubrication`, one-body Stokes drag on the
velocity relative to the imposed flow, wall particles moving with their wall):
particles force- and torque-free under the imposed shear, and the viscosity
from the model's hydrodynamic pair stress,

    eta_LR / eta_f = 1 + sigma^h_xy / (eta_f gammadot),
    sigma^h = -(1/(A H)) sum_pairs r_ij F^h_ij,

which is what the seed's lubrication-repulsion runs report as the
hydrodynamic viscosity (no Einstein or far-field term beyond the drag).
"""

from __future__ import annotations

import numpy as np

from .viscosity import confined_viscosity, wall_layers

__all__ = [
    "DENSE_COST",
    "DENSE_MEMORY_LIMIT_GIB",
    "DEFAULT_XI_MIN",
    "MATRIX_FREE_ABOVE",
    "MATRIX_FREE_COST",
    "available_memory_bytes",
    "choose_method",
    "dense_memory_bytes",
    "estimated_cpu_seconds",
    "evaluate_bulk",
    "evaluate_configuration",
    "near_contact_pairs",
    "lubrication_repulsion_viscosity",
    "lubrication_repulsion_viscosity_bulk",
    "walls_for",
]

#: CPU seconds (one thread, default tolerances) of the dense path for N particles in all
#: (suspension + wall spheres), ``c0 + c2 N^2 + c3 N^3``: the Ewald assembly of the
#: (11N)^2 mobility grows as N^2, its Cholesky inversion and the mixed solve as N^3.
#: Fitted to measurements of this implementation (bulk phi = 0.45, random packing,
#: ``time.process_time``, OMP_NUM_THREADS=1, 2-core machine under load ~3.5): 0.13, 0.34,
#: 0.70, 0.97, 3.5, 14.3, 23.7 s at N = 25, 50, 75, 100, 200, 400, 500; ``c3`` from the
#: LAPACK part alone (inverse + factorisation of 11N-square SPD matrices: 3.3 s at
#: N = 400). The model is within 21 % of each point.
DENSE_COST = (9.2e-2, 7.8e-5, 5.2e-8)

#: CPU seconds of the matrix-free path at its default Ewald tol 1e-4, ``m0 + m1 N``
#: (spectral-Ewald products, sparse near field and ~50-90 GMRES iterations, all O(N));
#: same cells (median of three, other work on the machine): 0.14, 0.34, 0.39, 0.60, 1.19,
#: 2.31, 2.87, 7.0 s at N = 25, 50, 75, 100, 200, 400, 500, 1000 (within 15 %; at tol
#: 1e-6 the same cells took 0.19 to 10.8 s).
MATRIX_FREE_COST = (0.0, 6.0e-3)

#: peak memory of the dense path in units of one 11N x 11N float64 matrix (measured with
#: tracemalloc on confined frames: 4.7 at 297 particles, 3.9 at 521)
DENSE_MATRICES_AT_PEAK = 4

#: largest dense-path memory estimate (GiB) that :func:`choose_method` accepts by default
DENSE_MEMORY_LIMIT_GIB = 4.0

_GIB = 1024.0**3


def estimated_cpu_seconds(n_particles, method):
    """Predicted CPU time (one thread, default tolerances) of one solve.

    Args:
        n_particles: Every particle of the problem: suspension and wall spheres.
        method: ``"dense"`` or ``"matrix_free"``.

    Returns:
        Seconds, from :data:`DENSE_COST` or :data:`MATRIX_FREE_COST`.
    """
    n = float(n_particles)
    if method == "dense":
        c0, c2, c3 = DENSE_COST
        return c0 + c2 * n**2 + c3 * n**3
    if method == "matrix_free":
        m0, m1 = MATRIX_FREE_COST
        return m0 + m1 * n
    raise ValueError(f"method: expected 'dense' or 'matrix_free', got {method!r}")


def _crossover():
    """Largest particle count at which the cost model does not prefer the matrix-free path.

    (Below ~12 particles the model's dense constant ``c0`` exceeds the matrix-free
    time, which has no constant term; both are under 0.2 s there and the exact dense
    path is kept.)
    """
    n = np.arange(1, 100001, dtype=float)
    c0, c2, c3 = DENSE_COST
    m0, m1 = MATRIX_FREE_COST
    ok = c0 + c2 * n**2 + c3 * n**3 <= m0 + m1 * n
    return int(n[ok].max()) if ok.any() else 0


#: particle count (suspension + wall spheres) up to which :func:`choose_method` picks the
#: dense path: where :func:`estimated_cpu_seconds` of the two paths cross (53; the
#: measured times cross between 25 and 75 particles, within the models' scatter: the
#: choice costs at most ~25 % there, and the dense path is exact)
MATRIX_FREE_ABOVE = _crossover()


def dense_memory_bytes(n_particles):
    """Estimated peak memory (bytes) of the dense path for ``n_particles`` spheres.

    Args:
        n_particles: Every particle of the problem: suspension and wall spheres.

    Returns:
        ``DENSE_MATRICES_AT_PEAK * 8 * (11 n_particles)^2``.
    """
    return DENSE_MATRICES_AT_PEAK * 8.0 * (11.0 * n_particles) ** 2


def available_memory_bytes():
    """The memory the kernel reports as available (``MemAvailable``), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return None


def choose_method(n_suspension, method="auto", n_wall=0, max_dense_gib=DENSE_MEMORY_LIMIT_GIB):
    """The solution method for a configuration: ``"dense"`` or ``"matrix_free"``.

    The choice and the memory estimate count every particle of the problem, suspension
    and wall spheres alike (a frame's rough walls can hold many more spheres than the
    suspension).

    Args:
        n_suspension: Number of suspension particles.
        method: ``"auto"`` (by measured cost, :func:`estimated_cpu_seconds`: dense up to
            :data:`MATRIX_FREE_ABOVE` particles in all when its memory estimate fits,
            matrix-free otherwise), or an explicit method of
            :func:`.viscosity.confined_viscosity`.
        n_wall: Number of wall particles.
        max_dense_gib: Largest dense-path memory estimate (GiB) accepted.

    Returns:
        The method name.

    Raises:
        ValueError: before any allocation, if ``method`` is ``"dense"`` and its memory
            estimate (:func:`dense_memory_bytes`) exceeds ``max_dense_gib`` or the
            available memory; the message gives the estimate and what to change.
    """
    n_total = int(n_suspension) + int(n_wall)
    need = dense_memory_bytes(n_total)
    limit = max_dense_gib * _GIB
    available = available_memory_bytes()
    fits = need <= limit and (available is None or need <= available)
    if method == "auto":
        return "dense" if n_total <= MATRIX_FREE_ABOVE and fits else "matrix_free"
    if method == "dense" and not fits:
        if need > limit:
            why = (
                f"more than the limit of {max_dense_gib:g} GiB; use the matrix-free method "
                "(--method matrix_free, or auto), or raise the limit (--max-dense-memory, "
                "max_dense_gib) on a machine with that much free memory"
            )
        else:
            why = (
                f"more than the {available / _GIB:.1f} GiB of memory available; use the "
                "matrix-free method (--method matrix_free, or auto)"
            )
        raise ValueError(
            f"the dense method needs about {need / _GIB:.1f} GiB for {n_total} particles "
            f"({n_suspension} suspension + {n_wall} wall), {why}"
        )
    return method


#: default contact regularisation: pairs closer than the reduced gap
#: ``xi = 2 h / (a_i + a_j) = 1e-5`` (the two-sphere table's innermost gap; touching and
#: overlapping pairs included) have their lubrication evaluated at ``xi = xi_min``. The
#: lubrication of such a pair grows like ``1/xi``, so eta of a frame with touching pairs
#: depends on it: ``confsusp stokesian --xi-min``
DEFAULT_XI_MIN = 1e-5

_ANNOUNCED = set()


def near_contact_pairs(x, a, xw, aw, box_lengths, xi_min=DEFAULT_XI_MIN):
    """Pairs involving a suspension particle closer than ``xi_min`` (overlaps included).

    These are the pairs whose lubrication the solver evaluates at the regularised gap
    ``xi = xi_min`` (``xi = 2 h / (a_i + a_j)``); wall-wall pairs (touching wall
    lattices) are not counted, since both partners are immobile.

    Args:
        x: (N, 3) suspension centres.
        a: (N,) suspension radii.
        xw: (Nw, 3) wall-particle centres.
        aw: (Nw,) wall-particle radii.
        box_lengths: (Lx, Ly, Lz); x and z periodic, y not.
        xi_min: the regularisation gap.

    Returns:
        (n_suspension_pairs, n_suspension_wall_pairs, smallest xi or inf).
    """
    from scipy.spatial import cKDTree

    lx, _, lz = box_lengths
    pts = np.concatenate([x, xw]) if len(xw) else np.asarray(x, float)
    rad = np.concatenate([a, aw]) if len(aw) else np.asarray(a, float)
    span = np.ptp(pts[:, 1]) + 4 * rad.max() + 1.0
    # y is not periodic: a period far beyond the particles' extent
    q = np.mod(pts - [0.0, pts[:, 1].min() - rad.max(), 0.0], [lx, 2 * span, lz])
    tree = cKDTree(q, boxsize=[lx, 2 * span, lz])
    pairs = tree.query_pairs(2 * rad.max() * (1 + xi_min), output_type="ndarray")
    n = len(x)
    pairs = pairs[pairs[:, 0] < n]  # query_pairs gives i < j: i is a suspension particle
    d = q[pairs[:, 1]] - q[pairs[:, 0]]
    d -= np.array([lx, 2 * span, lz]) * np.round(d / [lx, 2 * span, lz])
    xi = 2 * np.linalg.norm(d, axis=1) / (rad[pairs[:, 0]] + rad[pairs[:, 1]]) - 2
    close = xi < xi_min
    with_wall = pairs[:, 1] >= n
    return (
        int(np.sum(close & ~with_wall)),
        int(np.sum(close & with_wall)),
        float(xi.min()) if xi.size else float("inf"),
    )


def _announce(message):
    """Print a note on stderr once per process (e.g. the automatic method choice)."""
    import sys

    if message not in _ANNOUNCED:
        _ANNOUNCED.add(message)
        print(message, file=sys.stderr)


def walls_for(conf, wall_radius=None, wall_spacing=None, layers=1):
    """Wall particles of a configuration: those in the frame, else generated lattices.

    Args:
        conf: :class:`hoomd_confsusp.analysis.frames.Configuration`.
        wall_radius: radius of generated wall particles (default: the largest
            suspension radius).
        wall_spacing: lattice spacing (default ``2 * wall_radius``, touching).
        layers: layers per wall for generated walls.

    Returns:
        (positions (Nw, 3), radii (Nw,), is_top (Nw,), source) with ``source``
        ``"frame"`` or ``"generated"``.
    """
    wm = conf.wall_mask
    if np.any(wm):
        xw = np.asarray(conf.positions[wm], float)
        aw = 0.5 * np.asarray(conf.diameters[wm], float)
        mid = 0.5 * (conf.wall_bottom_y + conf.wall_top_y)
        return xw, aw, xw[:, 1] > mid, "frame"
    aw = 0.5 * conf.reference_diameter if wall_radius is None else float(wall_radius)
    if not aw > 0:
        raise ValueError("wall_radius must be positive")
    lx, _, lz = conf.box
    xw, rw, top = wall_layers(
        lx,
        lz,
        conf.wall_bottom_y - aw,
        conf.wall_top_y + aw,
        aw,
        spacing=wall_spacing,
        layers=layers,
        offset=-0.5 * lx,
    )
    xw[:, 2] += 0.5 * (lx - lz)  # lattice offset was applied to x and z alike
    return xw, rw, top, "generated"


def lubrication_repulsion_viscosity(
    positions,
    radii,
    wall_positions,
    wall_radii,
    box_lengths,
    gap,
    gammadot=1.0,
    lubrication=None,
    self_drag=1.0,
):
    """Hydrodynamic viscosity of a frozen configuration in the lubrication-repulsion model.

    Args:
        positions: (N, 3) suspension centres.
        radii: (N,) suspension radii.
        wall_positions: (Nw, 3) wall-particle centres (move with ``gammadot y e_x``).
        wall_radii: (Nw,) radii.
        box_lengths: (Lx, Ly, Lz) of the slab (x, z periodic).
        gap: H, the height used for the stress volume ``A H``.
        gammadot: shear rate.
        lubrication: :class:`hoomd_confsusp.lubrication.LubricationModel` (default the seed's).
        self_drag: fraction of the one-body Stokes drag (the engine's default 1).

    Returns:
        dict with ``eta`` (``1 + sigma^h_xy/gammadot``), ``shear_stress_hydro`` and
        ``n_lubricated``.
    """
    from hoomd_confsusp.box import Box as ProjectBox

    x = np.concatenate([np.asarray(positions, float), np.asarray(wall_positions, float)])
    a = np.concatenate([np.asarray(radii, float), np.asarray(wall_radii, float)])
    n, nw = len(positions), len(wall_positions)
    lx, ly, lz = box_lengths
    ext = max(ly, np.ptp(x[:, 1]) + 2 * a.max() + 1e-9)
    box = ProjectBox(lx, ext, lz, kind="slab")
    mobile = np.r_[np.ones(n, bool), np.zeros(nw, bool)]
    return _frozen_lubrication_repulsion(
        x, a, box, mobile, lx * lz * gap, gammadot, lubrication, self_drag
    )


def lubrication_repulsion_viscosity_bulk(
    positions, radii, box, gammadot=1.0, lubrication=None, self_drag=1.0
):
    """:func:`lubrication_repulsion_viscosity` of a bulk (Lees-Edwards) frame.

    Same model and estimator, without walls: every sphere is force- and torque-free
    under the imposed shear ``u = gammadot y e_x``, the Lees-Edwards images moving with
    ``gammadot Ly``, and the stress volume is the box volume.

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`hoomd_confsusp.box.Box` of kind ``"lees_edwards"`` (its ``strain``
            places the images; its ``shear_rate`` is replaced by ``gammadot``).
        gammadot: shear rate.
        lubrication: :class:`hoomd_confsusp.lubrication.LubricationModel` (default the seed's).
        self_drag: fraction of the one-body Stokes drag.

    Returns:
        dict as :func:`lubrication_repulsion_viscosity`.
    """
    import dataclasses

    if box.kind != "lees_edwards":
        raise ValueError(
            f"box: a bulk frame needs a 'lees_edwards' box, got {box.kind!r} "
            "(use lubrication_repulsion_viscosity for slabs)"
        )
    box = dataclasses.replace(box, shear_rate=float(gammadot))
    x = np.asarray(positions, float)
    mobile = np.ones(len(x), bool)
    vol = box.Lx * box.Ly * box.Lz
    return _frozen_lubrication_repulsion(
        x, np.asarray(radii, float), box, mobile, vol, gammadot, lubrication, self_drag
    )


def _frozen_lubrication_repulsion(x, a, box, mobile, volume, gammadot, lubrication, self_drag):
    """Force/torque-free velocities of the mobile spheres and the hydrodynamic stress.

    The immobile spheres move affinely with ``u = gammadot y e_x``; the mobile ones
    solve ``R (U - U_aff) = F^h(U_aff)`` with the lubrication + one-body drag resistance.
    """
    import scipy.sparse.linalg as spla

    from hoomd_confsusp.forces import compute_forces, resistance_matrix

    n = int(np.sum(mobile))
    if not np.all(mobile[:n]):
        raise ValueError("mobile spheres must come first")
    u_aff = np.zeros_like(x)
    u_aff[:, 0] = gammadot * x[:, 1]
    w_aff = np.tile([0.0, 0.0, -0.5 * gammadot], (len(x), 1))
    f0 = compute_forces(x, a, box, u_aff, w_aff, lubrication=lubrication, volume=volume)
    rhs = np.concatenate([f0.force_hydro[:n], f0.torque[:n]], axis=1).ravel()
    R = resistance_matrix(x, a, box, lubrication=lubrication, mobile=mobile, self_drag=self_drag)
    # unknowns per particle (v, w), as R_FU orders them; immobile spheres stay affine
    du = spla.spsolve(R.tocsc(), rhs).reshape(n, 6)
    u = u_aff.copy()
    w = w_aff.copy()
    u[:n] += du[:, :3]
    w[:n] += du[:, 3:]
    f = compute_forces(x, a, box, u, w, lubrication=lubrication, volume=volume)
    return {
        "eta": 1.0 + f.shear_stress_hydro / gammadot,
        "shear_stress_hydro": f.shear_stress_hydro,
        "n_lubricated": f.n_lubricated,
    }


def _announce_method(method, used, n_suspension, n_wall, tol):
    """Say once on stderr that ``auto`` chose the matrix-free path, and why."""
    if method != "auto" or used == "dense":
        return
    n_total = n_suspension + n_wall
    note = ""
    if tol is not None and tol < 1e-8:
        note = f"; an Ewald tol of {tol:g} makes the FFT windows large and slow"
    _announce(
        f"stokesian: {n_total} particles ({n_suspension} suspension + {n_wall} wall): "
        f"estimated {estimated_cpu_seconds(n_total, 'dense'):.3g} s CPU dense "
        f"({dense_memory_bytes(n_total) / _GIB:.2g} GiB) against "
        f"{estimated_cpu_seconds(n_total, 'matrix_free'):.3g} s matrix-free: using the "
        "matrix-free path (spectral-Ewald far field, GMRES with the near-field "
        f"preconditioner{note})"
    )


def evaluate_configuration(
    conf,
    gammadot=1.0,
    lubrication=True,
    wall_radius=None,
    wall_spacing=None,
    wall_layers_per_side=1,
    xi=None,
    tol=None,
    compare_lubrication_repulsion=False,
    method="auto",
    zero_net_wall_force=False,
    max_dense_gib=DENSE_MEMORY_LIMIT_GIB,
    xi_min=DEFAULT_XI_MIN,
):
    """Stokesian-dynamics viscosity of one confined configuration.

    Args:
        conf: :class:`hoomd_confsusp.analysis.frames.Configuration`.
        gammadot: shear rate.
        lubrication: add the two-body lubrication correction.
        wall_radius: radius of generated wall particles (smooth-wall frames).
        wall_spacing: their lattice spacing.
        wall_layers_per_side: their number of layers.
        xi: Ewald splitting parameter.
        tol: Ewald accuracy (default: that of the method, 1e-10 dense, 1e-4
            matrix-free).
        compare_lubrication_repulsion: also evaluate
            :func:`lubrication_repulsion_viscosity` on the same walls.
        method: ``"auto"`` (see :func:`choose_method`), ``"dense"``, ``"matrix_free"``
            or ``"matrix_free_direct"``. The method used is reported in the result
            (``"method"``) and, when chosen automatically for a large frame, announced
            once on stderr.
        zero_net_wall_force: let both walls translate together so that the net wall
            force vanishes (see :func:`.viscosity.confined_viscosity`).
        max_dense_gib: Largest memory estimate (GiB) of the dense path, counting
            suspension and wall particles (see :func:`choose_method`).
        xi_min: Contact regularisation: pairs closer than the reduced gap
            ``2 h / (a_i + a_j) = xi_min`` (touching and overlapping ones included) have
            their lubrication evaluated at ``xi_min`` (see :data:`DEFAULT_XI_MIN`).

    Returns:
        dict (JSON-ready): ``eta_wall``, ``eta_stresslet``, per-particle ``S_xy``,
        ``gap``, ``n``, ``n_wall``, ``wall_source``, ``geometry`` (``"slab"``),
        diagnostics and, on request, ``eta_lubrication_repulsion``.
    """
    from hoomd_confsusp.box import Box as ProjectBox

    d = np.asarray(conf.suspension_diameters(), float)
    if d.size == 0:
        raise ValueError("the frame has no suspension particles")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError(
            "the frame's diameters must be positive (a frame without diameters cannot be evaluated)"
        )
    x = conf.suspension_positions()
    a = 0.5 * d
    xw, aw, top, source = walls_for(conf, wall_radius, wall_spacing, wall_layers_per_side)
    lx, ly, lz = conf.box
    box = ProjectBox(lx, max(ly, conf.gap), lz, kind="slab")
    used = choose_method(x.shape[0], method, n_wall=xw.shape[0], max_dense_gib=max_dense_gib)
    _announce_method(method, used, x.shape[0], xw.shape[0], tol)
    r = confined_viscosity(
        x,
        a,
        box,
        xw,
        aw,
        top,
        gammadot=gammadot,
        lubrication=lubrication,
        xi=xi,
        tol=tol,
        method=used,
        zero_net_wall_force=zero_net_wall_force,
        xi_min=xi_min,
    )
    n_close_ss, n_close_sw, min_xi = near_contact_pairs(x, a, xw, aw, conf.box, xi_min=xi_min)
    out = {
        "geometry": "slab",
        "eta_wall": r.eta_wall,
        "eta_stresslet": r.eta_stresslet,
        "S_xy": r.stresslets[: x.shape[0], 0, 1],
        "gap_wall_centres": r.gap,
        "gap": conf.gap,
        "n": int(x.shape[0]),
        "n_wall": int(xw.shape[0]),
        "wall_source": source,
        "wall_radius": float(np.max(aw)),
        "step": conf.step,
        "lubrication_pairs": r.info.get("lubrication", {}).get("n_pairs"),
        # pairs with a suspension particle whose lubrication is evaluated at xi_min
        "regularised_pairs": n_close_ss + n_close_sw,
        "regularised_suspension_wall_pairs": n_close_sw,
        "min_xi_suspension": min_xi,
        "regularised_pairs_all": r.info.get("lubrication", {}).get("n_regularised"),
        "xi_min": float(xi_min),
        "ewald_xi": r.info.get("ewald_xi"),
        "method": used,
        "tol": r.info.get("tol", tol),
        "gmres_iterations": r.info.get("iterations"),
        "reference_reused": r.info.get("reference_reused"),
        "net_wall_force": r.info.get("net_wall_force"),
    }
    if compare_lubrication_repulsion:
        lr = lubrication_repulsion_viscosity(x, a, xw, aw, conf.box, r.gap, gammadot=gammadot)
        out["eta_lubrication_repulsion"] = lr["eta"]
    return out


def evaluate_bulk(
    positions,
    radii,
    box,
    gammadot=1.0,
    lubrication=True,
    xi=None,
    tol=None,
    compare_lubrication_repulsion=False,
    method="auto",
    max_dense_gib=DENSE_MEMORY_LIMIT_GIB,
    xi_min=DEFAULT_XI_MIN,
):
    """Stokesian-dynamics viscosity ``eta'_inf`` of one bulk (triply periodic) configuration.

    The bulk counterpart of :func:`evaluate_configuration`: no walls, every sphere force-
    and torque-free in the imposed shear, images across y displaced by the box's
    Lees-Edwards offset (:func:`.viscosity.high_frequency_viscosity`).

    Args:
        positions: (N, 3) centres.
        radii: (N,) radii.
        box: :class:`hoomd_confsusp.box.Box` of kind ``"lees_edwards"`` (strain 0 for a
            plain periodic cell).
        gammadot: shear rate.
        lubrication: add the two-body lubrication correction.
        xi: Ewald splitting parameter.
        tol: Ewald accuracy (default that of the method).
        compare_lubrication_repulsion: also evaluate
            :func:`lubrication_repulsion_viscosity_bulk`.
        method: ``"auto"`` (see :func:`choose_method`) or an explicit method.
        max_dense_gib: Largest memory estimate (GiB) of the dense path.
        xi_min: Contact regularisation (see :func:`evaluate_configuration`).

    Returns:
        dict (JSON-ready): ``geometry`` (``"bulk"``), ``eta_stresslet`` (``eta'_inf``),
        per-particle ``S_xy``, ``n``, ``phi``, ``box`` (Lx, Ly, Lz, strain), diagnostics
        and, on request, ``eta_lubrication_repulsion``.
    """
    from .viscosity import high_frequency_viscosity

    if getattr(box, "kind", None) != "lees_edwards":
        raise ValueError("box: a bulk configuration needs a 'lees_edwards' hoomd_confsusp Box")
    x = np.asarray(positions, float)
    a = np.asarray(radii, float)
    used = choose_method(x.shape[0] if x.ndim == 2 else 0, method, max_dense_gib=max_dense_gib)
    _announce_method(method, used, x.shape[0] if x.ndim == 2 else 0, 0, tol)
    r = high_frequency_viscosity(
        x, a, box, gammadot=gammadot, lubrication=lubrication, xi=xi, tol=tol,
        xi_min=xi_min, method=used,
    )  # fmt: skip
    lub = r.info.get("lubrication", {})
    out = {
        "geometry": "bulk",
        "eta_stresslet": float(r.eta),
        "S_xy": r.stresslets[:, 0, 1],
        "n": int(x.shape[0]),
        "n_wall": 0,
        "wall_source": "none (bulk)",
        "box": [box.Lx, box.Ly, box.Lz, box.strain],
        "phi": float(np.sum(4.0 / 3.0 * np.pi * a**3) / box.volume),
        "lubrication_pairs": lub.get("n_pairs"),
        "regularised_pairs": lub.get("n_regularised"),
        "regularised_pairs_all": lub.get("n_regularised"),
        "self_image_pairs": lub.get("n_self_image_pairs"),
        "xi_min": float(xi_min),
        "ewald_xi": r.info.get("ewald_xi"),
        "method": used,
        "tol": r.info.get("tol", tol),
        "gmres_iterations": r.info.get("iterations"),
    }
    if compare_lubrication_repulsion:
        out["eta_lubrication_repulsion"] = lubrication_repulsion_viscosity_bulk(
            x, a, box, gammadot=gammadot
        )["eta"]
    return out
