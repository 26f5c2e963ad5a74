"""The embedded engine: lubrication-repulsion dynamics of a sheared cell.

``run_shear(spec, out_dir)`` builds the cell of a :class:`~hoomd_confsusp.models.ShearCellSpec`,
shears it with the chosen protocol and integrator, and writes

* ``trajectory.gsd``: frames in the HOOMD schema (types for species and walls, diameters
  in every frame, velocities, angular momenta, images, and the logged scalars of the frame
  under ``log/confsusp/``),
* ``log.gsd``: log-only frames, one per stress sample (same ``log/confsusp/`` names),
* ``checkpoint.npz``: the full double-precision state at the last frame (resume point),
* ``summary.json``: the run's parameters and its rheology.

All writes are atomic (temporary file + rename, or appended GSD frames that are flushed
before the checkpoint that records them). Calling ``run_shear`` again on the same folder
resumes from the checkpoint; the overdamped integrator then gives the same result as an
uninterrupted run.

Forces (units: a, eta_f, time 1/gammadot_0). Suspension spheres interact pairwise by
lubrication and contact repulsion; with rough walls also by contact (and optionally
lubrication) with the wall particles; with smooth walls by contact with the planes. Each
sphere also feels the isolated-sphere Stokes drag ``-self_drag (6 pi a (U - U_inf),
8 pi a^3 (w - w_inf))`` relative to the linear profile ``U_inf`` between the walls (bulk:
the imposed flow), which keeps the overdamped problem non-singular.

Stresses (each the ``[y, x]`` component of ``-W/V``): ``stress_xy_hydro`` (pair
lubrication, including pairs with wall particles), ``stress_xy_contact`` (pair and wall
contacts), their sum ``stress_xy`` (the seed's particle stress, from which ``eta_star``
follows), ``stress_xy_drag`` (the virial of the one-body drags D, see
:func:`drag_stress_xy`: the stress the model's mean-field solvent carries), and
``stress_xy_wall = (F_top - F_bottom)_x / (2 A)`` from the forces the walls exert on the
suspension. For a force-balanced (overdamped) cell, ``stress_xy_wall = stress_xy +
stress_xy_drag`` at every instant; the wall traction equals the pair stress when the
one-body drag is negligible. All of them are invariant under a rigid translation of the
cell (walls included; in a Lees-Edwards box, of the spheres). Overdamped runs also log the
split by cause (``stress_xy_hydro_contact_driven``, ``stress_xy_contact_total``,
``stress_xy_hydro_flow_driven``; see ``ShearCell._sample_velocities`` and
``docs/physics.md``).
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import pathlib
import sys
import time
import zipfile

import gsd.hoomd
import numpy as np
import scipy.sparse

from hoomd_confsusp import __version__, _core
from hoomd_confsusp.box import Box
from hoomd_confsusp.cell import Cell, build_cell
from hoomd_confsusp.forces import compute_forces, resistance_matrix
from hoomd_confsusp.io import atomic_write_bytes, atomic_write_json
from hoomd_confsusp.models import (
    ACCURATE_MAX_DISPLACEMENT,
    ACCURATE_MAX_STRAIN_STEP,
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    shear_direction,
)
from hoomd_confsusp.neighbors import neighbor_pairs
from hoomd_confsusp.resistance import pair_resistance
from hoomd_confsusp.rheology import complex_viscosity
from hoomd_confsusp.shear.sampling import (
    LOG_PREFIX,
    _gsd_length,
    _log_frame,
    _read_log,
    _truncate_gsd,
    drag_stress_xy,
)
from hoomd_confsusp.shear.solve import ReusedCholesky, solve_spd, solve_spd_many


@dataclasses.dataclass
class Evaluation:
    """Forces on the suspension and the stresses of one configuration and velocity field."""

    force_hydro: np.ndarray
    force_contact: np.ndarray
    torque: np.ndarray
    force_drag: np.ndarray
    torque_drag: np.ndarray
    virial_hydro: np.ndarray
    virial_contact: np.ndarray
    wall_force_bottom: np.ndarray  # force of the bottom wall on the suspension (3,)
    wall_force_top: np.ndarray
    overlap_sum: float
    overlap_max: float
    n_contacts: int
    wall_contact_bottom_y: float = 0.0  # y contact force of the bottom wall on the suspension
    wall_contact_top_y: float = 0.0


class ShearCell:
    """A shear cell being integrated (the state of the embedded engine).

    Args:
        spec: what to simulate.
        cell: an already built initial configuration (default: ``build_cell(spec)``).
    """

    def __init__(self, spec: ShearCellSpec, cell: Cell | None = None):
        self.spec = spec
        self.cell = cell if cell is not None else build_cell(spec)
        #: the normal load that sets the gap (None: a fixed gap)
        self.load = spec.normal_load
        #: the gap the wall displacement is prescribed from, u = gamma H_drive
        self.H_drive = float(self.cell.H)
        #: dH/dt of a load-controlled gap (the walls move at -+W/2)
        self.gap_rate = 0.0
        if self.load is not None:
            # this run moves the walls: its own copy of the geometry
            walls = [dataclasses.replace(w) for w in self.cell.walls]
            self.cell = dataclasses.replace(self.cell, walls=walls)
        c = self.cell
        self.radii = c.radii
        self.n = len(c.radii)
        self.positions = c.positions.copy()
        self.velocities = np.zeros((self.n, 3))
        self.omegas = np.zeros((self.n, 3))
        # warm start of the implicit solve (and the gap rate, last, under a load)
        self.nonaffine = np.zeros(6 * self.n + (self.load is not None))
        self._factor = ReusedCholesky()  # an earlier step's factor, preconditions CG
        self.time = 0.0
        self.step = 0
        self.lub = spec.lubrication
        self.con = spec.contact
        self.wall_lub = dataclasses.replace(
            spec.lubrication, enabled=spec.lubrication.enabled and spec.wall.lubrication
        )
        self.skin = 0.2 * float(self.radii.min())
        #: unit vector of the wall motion (cos theta, 0, sin theta)
        self.direction = shear_direction(spec.protocol)
        #: run the inertial integrator's steps in C++ where it can (bulk, rough walls,
        #: shear along x)
        self.use_native = True
        self._pairs = None
        self._pairs_ref = None
        self._wall_pairs = None
        self._wall_ref = None
        eta = self.lub.viscosity
        drag = spec.integrator.self_drag
        self.drag_t = drag * 6.0 * math.pi * eta * self.radii
        self.drag_r = drag * 8.0 * math.pi * eta * self.radii**3
        if isinstance(spec.integrator, Inertial):
            # St = rho gammadot_0 a^2 / eta_f with a = gammadot_0 = 1
            rho = spec.integrator.stokes_number * self.lub.viscosity
            self.mass = rho * 4.0 / 3.0 * math.pi * self.radii**3
            self.inertia = 0.4 * self.mass * self.radii**2
            self.dt_inertial = self._stable_time_step()

    # -- kinematics of the walls and the imposed flow ---------------------------------
    def strain(self, t: float) -> float:
        """Imposed strain gamma(t)."""
        return self.spec.protocol.strain(t)

    def strain_rate(self, t: float) -> float:
        """Imposed strain rate dgamma/dt."""
        return self.spec.protocol.strain_rate(t)

    def wall_displacements(self, t: float) -> tuple[float, float]:
        """X displacement of the bottom and the top wall, u = gamma H between them."""
        u = self.strain(t) * self.H_drive
        return (-0.5 * u, 0.5 * u) if self.spec.protocol.moving == "both" else (0.0, u)

    def wall_velocities(self, t: float) -> tuple[float, float]:
        """Velocity of the bottom and the top wall along the shear direction."""
        v = self.strain_rate(t) * self.H_drive
        return (-0.5 * v, 0.5 * v) if self.spec.protocol.moving == "both" else (0.0, v)

    def set_gap(self, H: float) -> None:
        """Move the walls symmetrically to the wall-to-wall distance H.

        For a load-controlled gap: the wall planes, the wall lattices, the slab box and the
        stress volume follow.
        """
        c = self.cell
        H = float(H)
        if not H > 2.0 * float(self.radii.max()) * 0.5:
            raise FloatingPointError(f"the load closed the gap to H = {H:.4g}")
        c.H = H
        if c.walls:
            r_w = c.walls[0].radius
            for w in c.walls:
                w.y = w.side * (H / 2 + r_w)
            c.box = Box(c.box.Lx, H + 4 * r_w, c.box.Lz, "slab")
            c.stress_volume = c.box.Lx * c.box.Lz * (H + 2 * r_w)
        else:
            c.box = Box(c.box.Lx, H, c.box.Lz, "slab")
            c.stress_volume = c.box.Lx * c.box.Lz * H

    def wall_offsets(self, t: float) -> list[tuple[float, float]]:
        """In-plane displacement (dx, dz) of the bottom and the top wall."""
        d = self.direction
        return [(u * d[0], u * d[2]) for u in self.wall_displacements(t)]

    def box_at(self, t: float) -> Box:
        """The box at time t (Lees-Edwards images follow the imposed strain)."""
        b = self.cell.box
        if b.kind == "lees_edwards":
            return Box(b.Lx, b.Ly, b.Lz, "lees_edwards", self.strain(t), self.strain_rate(t))
        return b

    def imposed_flow(self, positions: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """U_inf and w_inf at the sphere centres: the linear profile between the walls.

        Along the shear direction d = (cos theta, 0, sin theta): U_inf = u(y) d, and the
        vorticity of that profile, w_inf = gammadot/2 (d_z, 0, -d_x).
        """
        gd = self.strain_rate(t)
        d = self.direction
        if self.spec.bulk:
            speed = gd * positions[:, 1]
        else:
            ub, ut = self.wall_velocities(t)
            y0, y1 = self.cell.y_surfaces
            speed = ub + (positions[:, 1] - y0) / (y1 - y0) * (ut - ub)
        u = speed[:, None] * d
        w = np.zeros_like(positions)
        w[:, 0] = 0.5 * gd * d[2]
        w[:, 2] = -0.5 * gd * d[0]
        return u, w

    # -- neighbour lists ---------------------------------------------------------------
    def _suspension_pairs(self, box: Box):
        pos = self.positions
        if self._pairs is not None:
            moved = np.max(np.linalg.norm(pos - self._pairs_ref[0], axis=1))
            shift = abs(box.x_offset - self._pairs_ref[1]) if box.kind == "lees_edwards" else 0
            shift = min(shift, box.Lx - shift)
            if 2 * moved + shift < self.skin:
                return self._pairs
        self._pairs = neighbor_pairs(pos, self.radii, box, self.lub, skin=self.skin)
        self._pairs_ref = (pos.copy(), box.x_offset)
        return self._pairs

    def _wall_candidates(self, t: float):
        """Per rough wall: (sphere index, wall particle index) pairs within reach."""
        disp = self.wall_displacements(t)
        offsets = self.wall_offsets(t)
        pos = self.positions
        if self._wall_pairs is not None:
            moved = np.max(np.linalg.norm(pos - self._wall_ref[0], axis=1))
            wall_moved = max(abs(d - d0) for d, d0 in zip(disp, self._wall_ref[1], strict=True))
            wall_moved += 0.5 * abs(self.cell.H - self._wall_ref[2])
            if 2 * moved + wall_moved < self.skin:
                return self._wall_pairs
        out = []
        for wall in self.cell.walls:
            a_max = float(self.radii.max())
            reach = a_max + wall.radius + self.lub.h_max * a_max + self.skin
            y_gap = np.abs(pos[:, 1] - wall.y)
            near = np.nonzero(y_gap < self.radii + wall.radius + self.lub.h_max + self.skin)[0]
            side = 0 if wall.side < 0 else 1
            cand = wall.candidates(pos[near], reach, offsets[side])
            out.append(np.column_stack([near[cand[:, 0]], cand[:, 1]]) if len(cand) else cand)
        self._wall_pairs = out
        self._wall_ref = (pos.copy(), disp, self.cell.H)
        # per wall: the wall particles in the list and the pairs indexing the suspension
        # then those particles (fixed until the next rebuild)
        self._wall_index = []
        for pairs in out:
            uniq, local = np.unique(pairs[:, 1], return_inverse=True)
            cp = (pairs[:, 0].astype(np.int32), (self.n + local).astype(np.int32))
            self._wall_index.append((uniq, cp))
        return out

    def refresh_neighbors(self) -> None:
        """Forget the cached lists (they are rebuilt at the next evaluation)."""
        self._pairs = None
        self._wall_pairs = None

    # -- forces ------------------------------------------------------------------------
    #: radius of the virtual sphere that stands for a smooth wall, in units of the
    #: largest suspension radius: its resistances are those of a sphere-plane pair to
    #: O(a / R_WALL) (Jeffrey-Onishi at lambda -> infinity)
    SMOOTH_WALL_RADIUS = 1.0e6

    def _wall_partners(self, t: float, gap_rate: float = 0.0):
        """Per wall: the suspension spheres near it and their partners on the wall.

        Rough walls: the wall particles within reach. Smooth walls: for each sphere near
        the plane, a virtual sphere of radius ``SMOOTH_WALL_RADIUS`` tangent to the plane
        behind it, whose contact and lubrication with the sphere are those of the plane.

        Returns:
            per side (bottom, top) ``None`` or ``(pairs, positions, radii, velocities,
            lever)``, with pairs indexing the suspension then the partners, and ``lever``
            the shift (3,) from the virial's partner centre to the wall plane.
        """
        if self.spec.bulk:
            return [None, None]
        out = []
        offsets = self.wall_offsets(t)
        wv = self.wall_velocities(t)
        d = self.direction
        # per side: the wall's velocity, along the shear and (load) apart at -+W/2
        wvel = [wv[side] * d + np.array([0.0, (side - 0.5) * gap_rate, 0.0])
                for side in (0, 1)]  # fmt: skip
        if self.cell.walls:
            lists = self._wall_candidates(t)
            for side, (wall, pairs, (uniq, cp)) in enumerate(
                zip(self.cell.walls, lists, self._wall_index, strict=True)
            ):
                if len(pairs) == 0:
                    out.append(None)
                    continue
                m = len(uniq)
                out.append((cp, wall.positions(offsets[side], uniq), np.full(m, wall.radius),
                            np.tile(wvel[side], (m, 1)), np.zeros(3)))  # fmt: skip
            return out
        big = self.SMOOTH_WALL_RADIUS * float(self.radii.max())
        reach = self.lub.h_max * float(self.radii.max()) + self.skin
        for side, y_plane in enumerate(self.cell.y_surfaces):
            sign = 1.0 if side == 0 else -1.0  # the fluid lies at sign * (y - y_plane) > 0
            dist = sign * (self.positions[:, 1] - y_plane)
            near = np.nonzero(dist - self.radii < reach)[0]
            if len(near) == 0:
                out.append(None)
                continue
            ppos = self.positions[near].copy()
            ppos[:, 1] = y_plane - sign * big
            m = len(near)
            cp = (near.astype(np.int32), (self.n + np.arange(m)).astype(np.int32))
            lever = np.array([0.0, sign * big, 0.0])
            out.append((cp, ppos, np.full(m, big), np.tile(wvel[side], (m, 1)), lever))
        return out

    def evaluate(self, vel: np.ndarray, omg: np.ndarray, t: float,
                 gap_rate: float = 0.0) -> Evaluation:  # fmt: skip
        """All forces on the suspension for velocities (vel, omg) at time t.

        ``gap_rate``: the walls moving apart at dH/dt (a load-controlled gap).
        """
        pos, rad = self.positions, self.radii
        box = self.box_at(t)
        V = self.cell.stress_volume
        ss = compute_forces(pos, rad, box, vel, omg, self.lub, self.con,
                            pairs=self._suspension_pairs(box), volume=V)  # fmt: skip
        f_h, f_c, torque = ss.force_hydro.copy(), ss.force_contact.copy(), ss.torque.copy()
        w_h, w_c = ss.virial_hydro.copy(), ss.virial_contact.copy()
        ov_sum, ov_max, n_c = ss.overlap_mean * ss.n_contacts, ss.overlap_max, ss.n_contacts
        walls_force = [np.zeros(3), np.zeros(3)]
        walls_contact_y = [0.0, 0.0]
        for side, partners in enumerate(self._wall_partners(t, gap_rate)):
            if partners is None:
                continue
            pairs, ppos, prad, pvel, lever = partners
            m = len(prad)
            cpos = np.vstack([pos, ppos])
            crad = np.concatenate([rad, prad])
            cvel = np.vstack([vel, pvel])
            comg = np.vstack([omg, np.zeros((m, 3))])
            sw = compute_forces(cpos, crad, box, cvel, comg, self.wall_lub, self.con,
                                pairs=pairs, volume=V)  # fmt: skip
            f_h += sw.force_hydro[: self.n]
            f_c += sw.force_contact[: self.n]
            torque += sw.torque[: self.n]
            # measure the virial from the wall plane (not a virtual sphere's centre)
            w_h += sw.virial_hydro - np.outer(lever, sw.force_hydro[: self.n].sum(axis=0))
            w_c += sw.virial_contact - np.outer(lever, sw.force_contact[: self.n].sum(axis=0))
            walls_force[side] = -sw.force[self.n :].sum(axis=0)
            walls_contact_y[side] = -float(sw.force_contact[self.n :, 1].sum())
            ov_sum += sw.overlap_mean * sw.n_contacts
            ov_max = max(ov_max, sw.overlap_max)
            n_c += sw.n_contacts
        u_inf, w_inf = self.imposed_flow(pos, t)
        f_d = -self.drag_t[:, None] * (vel - u_inf)
        t_d = -self.drag_r[:, None] * (omg - w_inf)
        return Evaluation(f_h, f_c, torque, f_d, t_d, w_h, w_c, walls_force[0], walls_force[1],
                          ov_sum, ov_max, n_c, *walls_contact_y)  # fmt: skip

    # -- integrators -------------------------------------------------------------------
    def _stable_time_step(self) -> float:
        """Time step of the inertial integrator from the stiffest damping and spring."""
        a = self.radii
        a_min = float(a.min())
        m_min = float(self.mass.min())
        sizes = [a_min, float(a.max())] + [w.radius for w in self.cell.walls]
        if not self.spec.bulk and not self.cell.walls and self.wall_lub.enabled:
            sizes.append(self.SMOOTH_WALL_RADIUS * float(a.max()))  # the plane is stiffest
        worst = 0.0
        for ai in (a_min, float(a.max())):
            for aj in sizes:
                scale = self.lub.gap_scale_length(ai, aj)
                worst = max(worst, pair_resistance(ai, aj, self.lub.h_min * scale).squeeze)
        # the pair's reduced mass (m/2 for equal spheres) sets the relative damping rate
        damping = 0.5 * m_min / (self.lub.viscosity * worst)
        spring = math.sqrt(m_min / self.con.stiffness)
        return self.spec.integrator.safety * min(damping, spring)

    def _solve(self, t: float, exact: bool = False):
        """Velocities of the overdamped suspension at time t.

        ``exact``: do not reuse an earlier factor (the logged samples, whose force balance
        must hold to round-off); otherwise the integrator's solver, which with a reused
        factor stops at its tolerance.
        """
        A, ev, u_inf, w_inf = self._system(t)
        rhs = self._rhs(ev, t)
        # without a factor to reuse, solve_spd factorises afresh (or runs its CG path)
        x = solve_spd(A, rhs, self._integrator, x0=self.nonaffine, n=self.n,
                      factor=None if exact else self._factor)  # fmt: skip
        self.nonaffine = x
        U = x[: 6 * self.n].reshape(self.n, 6)
        if self.load is not None:
            self.gap_rate = float(x[6 * self.n])
        return u_inf + U[:, :3], w_inf + U[:, 3:]

    @property
    def _integrator(self):
        # the block-Jacobi CG path knows 6 unknowns per sphere only: a load-controlled gap
        # (one more unknown) solves with the reused Cholesky factor
        integ = self.spec.integrator
        if self.load is not None and integ.solver in ("auto", "cg"):
            return dataclasses.replace(integ, solver="reused_cholesky")
        return integ

    def _rhs(self, ev: Evaluation, t: float, contact_only: bool = False) -> np.ndarray:
        """Right-hand side of the solve.

        The forces and torques on the spheres at the imposed motion, and under a load the
        generalised force on the gap, Q - P_N A (``contact_only``: their contact parts).
        """
        if contact_only:
            rhs = np.column_stack([ev.force_contact, np.zeros((self.n, 3))]).ravel()
        else:
            rhs = np.column_stack([ev.force_hydro + ev.force_contact, ev.torque]).ravel()
        if self.load is None:
            return rhs
        q = self._gap_force(ev, contact_only)
        if not contact_only:
            q -= self.load.at(t) * self.spec.Lx * self.spec.Lz
        return np.append(rhs, q)

    @staticmethod
    def _gap_force(ev: Evaluation, contact_only: bool = False) -> float:
        """Q = (F_top - F_bottom)_y / 2: the suspension's push on the walls (or contacts').

        The evaluation holds the walls' forces on the suspension, -F.
        """
        if contact_only:
            return 0.5 * float(ev.wall_contact_bottom_y - ev.wall_contact_top_y)
        return 0.5 * float(ev.wall_force_bottom[1] - ev.wall_force_top[1])

    def _system(self, t: float):
        """The overdamped problem at time t: A U' = F with U' the non-affine velocities.

        Returns:
            ``(A, ev, u_inf, w_inf)``: the resistance matrix plus the one-body drags (6N x
            6N, rows (U, omega) per sphere), the evaluation at the imposed motion (whose
            hydrodynamic and contact forces and torques make the right-hand side), and
            that motion.
        """
        pos, rad = self.positions, self.radii
        box = self.box_at(t)
        u_inf, w_inf = self.imposed_flow(pos, t)
        ev = self.evaluate(u_inf, w_inf, t)  # hydrodynamic forces of the affine motion
        R = resistance_matrix(pos, rad, box, self.lub, self._suspension_pairs(box))
        drag = np.column_stack([np.repeat(self.drag_t[:, None], 3, 1),
                                np.repeat(self.drag_r[:, None], 3, 1)]).ravel()  # fmt: skip
        if self.load is not None:
            return self._loaded_system(t, R, drag), ev, u_inf, w_inf
        if self.wall_lub.enabled and not self.spec.bulk:
            R = R + self._wall_resistance(t)
        return (R + scipy.sparse.diags(drag)).tocsr(), ev, u_inf, w_inf

    def _loaded_system(self, t: float, R, drag) -> scipy.sparse.csr_matrix:
        """The (6N + 1) system of a load-controlled gap.

        The unknowns are the spheres' velocities and the gap rate W = dH/dt, the walls
        moving rigidly at -+W/2 along y. With the walls' particles (or a smooth wall's
        virtual spheres) in the resistance matrix and E the rigid motion that W gives
        them (+-1/2 on their y velocities), the spheres feel R_sw E W and the gap the
        generalised force E^T F_w, so

            [[R_ss + Z, R_sw E], [E^T R_ws, E^T R_ww E + zeta_w]] (U', W)
                = (F_s, Q - P_N A),

        symmetric positive definite.
        """
        n6 = 6 * self.n
        coupling = np.zeros(n6)
        gap_resistance = self.load.drag_per_area * self.spec.Lx * self.spec.Lz
        if self.wall_lub.enabled:
            for side, partners in enumerate(self._wall_partners(t)):
                if partners is None:
                    continue
                pairs, ppos, prad, _, _ = partners
                m = len(prad)
                full = resistance_matrix(np.vstack([self.positions, ppos]),
                                         np.concatenate([self.radii, prad]), self.box_at(t),
                                         self.wall_lub, pairs).tocsr()  # fmt: skip
                R = R + full[:n6, :n6]
                rigid = np.zeros(6 * m)
                rigid[1::6] = side - 0.5  # the bottom wall moves at -W/2, the top at +W/2
                coupling += full[:n6, n6:] @ rigid
                gap_resistance += float(rigid @ (full[n6:, n6:] @ rigid))
        A = scipy.sparse.bmat([[R + scipy.sparse.diags(drag), coupling[:, None]],
                               [coupling[None, :], np.array([[gap_resistance]])]])  # fmt: skip
        return A.tocsr()

    def _sample_velocities(self, t: float):
        """Velocities at t and the lubrication virial of the part the contacts drive.

        The non-affine velocities are linear in the forces: U' = A^-1 (F_flow + F_contact),
        so the lubrication stress splits into the response to the imposed flow and the
        response to the contact forces, R_SU A^-1 F_contact (the "GU" term that LF_DEM and
        Mari et al. 2014 book with the contact stress). Both solves are exact.

        Returns:
            ``(vel, omg, virial)`` with ``virial`` the (3, 3) lubrication virial of the
            contact-driven velocities.
        """
        A, ev, u_inf, w_inf = self._system(t)
        rhs, rhs_contact = self._rhs(ev, t), self._rhs(ev, t, contact_only=True)
        x, x_contact = solve_spd_many(A, (rhs, rhs_contact), self._integrator, n=self.n)
        self.nonaffine = x
        n6 = 6 * self.n
        U, Uc = x[:n6].reshape(self.n, 6), x_contact[:n6].reshape(self.n, 6)
        w_contact = 0.0
        if self.load is not None:
            self.gap_rate, w_contact = float(x[n6]), float(x_contact[n6])
        driven = self.evaluate(u_inf + Uc[:, :3], w_inf + Uc[:, 3:], t, gap_rate=w_contact)
        return u_inf + U[:, :3], w_inf + U[:, 3:], driven.virial_hydro - ev.virial_hydro

    def _wall_resistance(self, t: float):
        """Diagonal resistance blocks of the suspension from lubrication with the walls."""
        total = scipy.sparse.csr_matrix((6 * self.n, 6 * self.n))
        for partners in self._wall_partners(t):
            if partners is None:
                continue
            pairs, ppos, prad, _, _ = partners
            cpos = np.vstack([self.positions, ppos])
            crad = np.concatenate([self.radii, prad])
            mobile = np.arange(len(crad)) < self.n
            total = total + resistance_matrix(cpos, crad, self.box_at(t), self.wall_lub, pairs,
                                              mobile=mobile)  # fmt: skip
        return total

    def advance(self, t_target: float, max_steps: int | None = None) -> None:
        """Integrate until ``t_target`` (steps are shortened to land on it exactly).

        Args:
            t_target: time to reach.
            max_steps: stop earlier after this many steps (for benchmarks).
        """
        integ = self.spec.integrator
        first = self.step
        # a fresh factor at every call: a run resumed from a checkpoint (taken between
        # calls) then repeats exactly the solves of an uninterrupted one
        self._factor.reset()
        along_x = self.direction[2] == 0.0 and self.direction[0] > 0.0
        if (isinstance(integ, Inertial) and self.use_native and along_x
                and (self.spec.bulk or self.cell.walls)):  # fmt: skip
            self._advance_native(t_target, max_steps)
            return
        while self.time < t_target - 1e-12:
            if max_steps is not None and self.step - first >= max_steps:
                return
            if isinstance(integ, Inertial):
                dt = min(self.dt_inertial, t_target - self.time)
                self._verlet_step(dt)
            else:
                vel, omg = self._solve(self.time)
                self.velocities, self.omegas = vel, omg
                u_inf, _ = self.imposed_flow(self.positions, self.time)
                na = np.max(np.linalg.norm(vel - u_inf, axis=1))
                dt = t_target - self.time
                if na > 0:
                    dt = min(dt, integ.max_displacement / na)
                gd = abs(self.strain_rate(self.time))
                if gd > 0:
                    dt = min(dt, integ.max_strain_step / gd)
                if self.load is not None and self.gap_rate != 0.0:
                    # each wall moves at most max_displacement per step too
                    dt = min(dt, 2.0 * integ.max_displacement / abs(self.gap_rate))
                self.positions = self.positions + vel * dt
                if self.load is not None:
                    self.set_gap(self.cell.H + self.gap_rate * dt)
                self.time += dt
                self._wrap()
            self.step += 1

    def _advance_native(self, t_target: float, max_steps: int | None) -> None:
        """Velocity-Verlet steps in C++ (bulk and rough walls); same scheme as _verlet_step."""
        dt = self.dt_inertial
        first = self.step
        while self.time < t_target - 1e-12:
            left = None if max_steps is None else max_steps - (self.step - first)
            if left is not None and left <= 0:
                return
            n_full = int(np.floor((t_target - self.time) / dt + 1e-9))
            if n_full == 0:  # the remainder to land on t_target exactly
                self._verlet_step(t_target - self.time)
                self.step += 1
                continue
            if left is not None:
                n_full = min(n_full, left)
            if not hasattr(self, "_force"):
                self._force = self._total_force(self.velocities, self.omegas, self.time)
            self.refresh_neighbors()
            t0 = self.time
            box = self.box_at(t0)
            ss_i, ss_j = self._suspension_pairs(box)
            ppos, prad, pside, sp_i, sp_k = [np.zeros((0, 3))], [np.zeros(0)], [], [], []
            offset = 0
            if not self.spec.bulk:
                disp = self.wall_displacements(t0)
                for side, (wall, pairs) in enumerate(
                    zip(self.cell.walls, self._wall_candidates(t0), strict=True)
                ):
                    if len(pairs) == 0:
                        continue
                    uniq, local = np.unique(pairs[:, 1], return_inverse=True)
                    ppos.append(wall.positions(disp[side], uniq))
                    prad.append(np.full(len(uniq), wall.radius))
                    pside.append(np.full(len(uniq), side, dtype=np.int32))
                    sp_i.append(pairs[:, 0])
                    sp_k.append(offset + local)
                    offset += len(uniq)
            as_i32 = lambda parts: np.ascontiguousarray(  # noqa: E731
                np.concatenate(parts) if parts else np.zeros(0), dtype=np.int32
            )
            state = [np.ascontiguousarray(a, dtype=np.float64) for a in
                     (self.positions, self.velocities, self.omegas, *self._force)]  # fmt: skip
            p = self.spec.protocol
            y0, y1 = self.cell.y_surfaces if not self.spec.bulk else (0.0, 1.0)
            steps = _core.verlet_run(
                *state, self.radii, 1.0 / self.mass, 1.0 / self.inertia, self.drag_t, self.drag_r,
                np.ascontiguousarray(np.vstack(ppos)), np.concatenate(prad), as_i32(pside),
                ss_i, ss_j, as_i32(sp_i), as_i32(sp_k), *self.lub.core_args(),
                self.lub.enabled, self.wall_lub.enabled, *self.con.core_args(),
                box.kind_code, box.Lx, box.Ly, box.Lz, self.spec.bulk,
                p.moving == "both", self.cell.H, y0, y1, isinstance(p, OscillatoryShear),
                getattr(p, "gamma0", 1.0), getattr(p, "omega", 1.0), t0, dt, n_full, self.skin,
            )  # fmt: skip
            self.positions, self.velocities, self.omegas = state[0], state[1], state[2]
            self._force = (state[3], state[4])
            self.step += int(steps)
            self.time = t0 + steps * dt
            self._check_stable()

    def _check_stable(self) -> None:
        """Stop with a clear message when the explicit integration has blown up."""
        scale = max(1.0, abs(self.strain_rate(self.time)) * self.cell.box.Ly)
        if not np.all(np.isfinite(self.velocities)) or np.abs(self.velocities).max() > 1e4 * scale:
            raise FloatingPointError(
                f"inertial integration unstable at t = {self.time:.6g} "
                f"(dt = {self.dt_inertial:.3g}): lower integrator.safety or the contact stiffness"
            )

    def _verlet_step(self, dt: float) -> None:
        if not hasattr(self, "_force"):
            self._force = self._total_force(self.velocities, self.omegas, self.time)
        f, tq = self._force
        v_half = self.velocities + 0.5 * dt * f / self.mass[:, None]
        w_half = self.omegas + 0.5 * dt * tq / self.inertia[:, None]
        self.positions = self.positions + v_half * dt
        self.time += dt
        self._wrap(v_half)  # with the images of the new time
        # velocity-dependent forces are evaluated with the half-step velocities
        f, tq = self._total_force(v_half, w_half, self.time)
        self.velocities = v_half + 0.5 * dt * f / self.mass[:, None]
        self.omegas = w_half + 0.5 * dt * tq / self.inertia[:, None]
        self._force = (f, tq)
        if self.step % 100 == 0:
            self._check_stable()

    def _total_force(self, vel, omg, t):
        ev = self.evaluate(vel, omg, t)
        return (ev.force_hydro + ev.force_contact + ev.force_drag, ev.torque + ev.torque_drag)

    def _wrap(self, velocities=None) -> None:
        """Keep Lees-Edwards positions in the primary box (shifting x and velocities)."""
        box = self.box_at(self.time)
        if box.kind != "lees_edwards":
            return
        k = np.floor(self.positions[:, 1] / box.Ly + 0.5)
        if np.any(k):
            self.positions[:, 1] -= k * box.Ly
            self.positions[:, 0] -= k * self.strain(self.time) * box.Ly
            for v in (velocities, self.velocities):
                if v is not None:
                    v[:, 0] -= k * box.velocity_jump

    # -- observables -------------------------------------------------------------------
    def sample(self) -> dict[str, float]:
        """The logged scalars at the current state."""
        t = self.time
        overdamped = not isinstance(self.spec.integrator, Inertial)
        if overdamped:
            # velocities of the current configuration (the last solve was a step ago)
            self.velocities, self.omegas, w_driven = self._sample_velocities(t)
        ev = self.evaluate(self.velocities, self.omegas, t, gap_rate=self.gap_rate)
        V = self.cell.stress_volume
        area = self.spec.Lx * self.spec.Lz
        y_mid = None if self.spec.bulk else 0.5 * sum(self.cell.y_surfaces)
        drag_xy, drag_zy = (drag_stress_xy(self.positions[:, 1], ev.force_drag[:, k], V, y_mid,
                                           self.cell.box.Ly) for k in (0, 2))  # fmt: skip
        s_h = -ev.virial_hydro / V
        s_c = -ev.virial_contact / V
        out = {
            "time": t,
            "step": float(self.step),
            "strain": self.strain(t),
            "strain_rate": self.strain_rate(t),
            "wall_displacement": self.wall_displacements(t)[1] - self.wall_displacements(t)[0],
            "stress_xy_hydro": float(s_h[1, 0]),
            "stress_xy_contact": float(s_c[1, 0]),
            "stress_xy_drag": drag_xy,
            "normal_stress_yy_hydro": float(s_h[1, 1]),
            "normal_stress_yy_contact": float(s_c[1, 1]),
            "pressure_hydro": -float(np.trace(s_h)) / 3.0,
            "pressure_contact": -float(np.trace(s_c)) / 3.0,
            "wall_force_bottom_x": float(ev.wall_force_bottom[0]) / area,
            "wall_force_bottom_y": float(ev.wall_force_bottom[1]) / area,
            "wall_force_top_x": float(ev.wall_force_top[0]) / area,
            "wall_force_top_y": float(ev.wall_force_top[1]) / area,
            "drag_force_x": float(ev.force_drag[:, 0].sum()) / area,
            # the transverse components (z, y): the response across an x drive, and the
            # second column of the in-plane viscosity tensor for other directions
            "stress_zy_hydro": float(s_h[1, 2]),
            "stress_zy_contact": float(s_c[1, 2]),
            "stress_zy_drag": drag_zy,
            "wall_force_bottom_z": float(ev.wall_force_bottom[2]) / area,
            "wall_force_top_z": float(ev.wall_force_top[2]) / area,
            "drag_force_z": float(ev.force_drag[:, 2].sum()) / area,
            "overlap_mean": ev.overlap_sum / ev.n_contacts if ev.n_contacts else 0.0,
            "overlap_max": ev.overlap_max,
            "contacts": float(ev.n_contacts),
        }
        # the seed's particle stress: the volume-averaged pair virial, hydrodynamic + contact
        out["stress_xy"] = out["stress_xy_hydro"] + out["stress_xy_contact"]
        if overdamped:
            # the other split (LF_DEM's): contacts with the lubrication stress of the motion
            # they drive, and the lubrication stress of the motion the imposed flow drives
            for c, k in (("x", 0), ("z", 2)):
                driven = float(-w_driven[1, k] / V)
                out[f"stress_{c}y_hydro_contact_driven"] = driven
                out[f"stress_{c}y_contact_total"] = out[f"stress_{c}y_contact"] + driven
                out[f"stress_{c}y_hydro_flow_driven"] = out[f"stress_{c}y_hydro"] - driven
        out["stress_xy_wall"] = 0.5 * (out["wall_force_top_x"] - out["wall_force_bottom_x"])
        out["stress_zy"] = out["stress_zy_hydro"] + out["stress_zy_contact"]
        if not self.spec.bulk:
            # the mean outward push of the suspension on the walls per area, Q / A (the
            # normal stress a load must balance), and the gap
            out["normal_stress_walls"] = 0.5 * (out["wall_force_bottom_y"]
                                                - out["wall_force_top_y"])  # fmt: skip
            out["gap_H"] = float(self.cell.H)
        if self.load is not None:
            out["normal_load"] = self.load.at(t)
            out["gap_rate"] = self.gap_rate
        out["stress_zy_wall"] = 0.5 * (out["wall_force_top_z"] - out["wall_force_bottom_z"])
        return out

    def frame(self, log: dict[str, float]) -> gsd.hoomd.Frame:
        """A GSD frame (HOOMD schema) of the current state with the given log entries."""
        c = self.cell
        box = self.box_at(self.time)
        pos = [self.positions]
        typeid = [c.typeid]
        diam = [2 * self.radii]
        vel = [self.velocities]
        # HOOMD schema: angmom = 2 q x (0, I w) with q the identity orientation here
        inertia = 0.4 * self._frame_mass() * self.radii**2
        moment = [np.repeat(inertia[:, None], 3, 1)]
        angmom = [np.column_stack([np.zeros(self.n), 2.0 * inertia[:, None] * self.omegas])]
        offsets = self.wall_offsets(self.time)
        wv = self.wall_velocities(self.time)
        for side, wall in enumerate(c.walls):
            pos.append(wall.positions(offsets[side]))
            typeid.append(np.full(wall.n, c.types.index(wall.type_name), dtype=np.int32))
            diam.append(np.full(wall.n, 2 * wall.radius))
            vel.append(np.tile(wv[side] * self.direction
                               + np.array([0.0, (side - 0.5) * self.gap_rate, 0.0]),
                               (wall.n, 1)))  # fmt: skip
            angmom.append(np.zeros((wall.n, 4)))
            moment.append(np.zeros((wall.n, 3)))
        pos = np.vstack(pos)
        L = np.array([box.Lx, box.Ly + (0 if box.kind == "lees_edwards" else 2.0), box.Lz])
        image = np.zeros_like(pos, dtype=np.int32)
        # a Lees-Edwards frame is a tilted box (xy = x_offset / Ly): wrap x along it
        tilt = box.x_offset / box.Ly if box.kind == "lees_edwards" else 0.0
        for ax in (0, 2):
            shear = tilt * pos[:, 1] if ax == 0 else 0.0
            image[:, ax] = np.floor((pos[:, ax] - shear) / L[ax] + 0.5).astype(np.int32)
            pos[:, ax] -= image[:, ax] * L[ax]
        f = gsd.hoomd.Frame()
        f.configuration.step = self.step
        f.configuration.box = [L[0], L[1], L[2], box.x_offset / box.Ly if box.kind ==
                               "lees_edwards" else 0.0, 0.0, 0.0]  # fmt: skip
        f.particles.N = len(pos)
        f.particles.types = list(c.types)
        f.particles.typeid = np.concatenate(typeid)
        f.particles.position = pos.astype(np.float32)
        f.particles.diameter = np.concatenate(diam).astype(np.float32)
        f.particles.velocity = np.vstack(vel).astype(np.float32)
        f.particles.image = image
        f.particles.orientation = np.tile([1.0, 0, 0, 0], (len(pos), 1)).astype(np.float32)
        f.particles.angmom = np.vstack(angmom).astype(np.float32)
        f.particles.moment_inertia = np.vstack(moment).astype(np.float32)
        f.particles.mass = np.concatenate(
            [self._frame_mass()] + [np.zeros(w.n) for w in c.walls]
        ).astype(np.float32)
        y0, y1 = c.y_surfaces if not self.spec.bulk else (-box.Ly / 2, box.Ly / 2)
        f.log = {LOG_PREFIX + k: np.array([v], dtype=np.float64) for k, v in log.items()}
        f.log[LOG_PREFIX + "wall_bottom_y"] = np.array([y0])
        f.log[LOG_PREFIX + "wall_top_y"] = np.array([y1])
        return f

    def _frame_mass(self) -> np.ndarray:
        """Masses written to GSD: the inertial ones, else those of unit density."""
        if hasattr(self, "mass"):
            return self.mass
        return 4.0 / 3.0 * math.pi * self.radii**3

    # -- checkpoints -------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Everything needed to continue the integration exactly."""
        return {
            "time": np.array(self.time), "step": np.array(self.step),
            "positions": self.positions, "velocities": self.velocities,
            "omegas": self.omegas, "nonaffine": self.nonaffine,
            "gap_H": np.array(self.cell.H), "gap_rate": np.array(self.gap_rate),
        }  # fmt: skip

    def restore(self, st) -> None:
        """Inverse of :meth:`state`."""
        self.time = float(st["time"])
        self.step = int(st["step"])
        if not math.isfinite(self.time) or self.step < 0:
            raise ValueError("checkpoint: time or step is not valid")
        for name in ("positions", "velocities", "omegas", "nonaffine"):
            arr = np.array(st[name], dtype=np.float64)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"checkpoint: {name} contains NaN or infinity")
            if arr.shape != getattr(self, name).shape:
                raise ValueError(f"checkpoint: {name} has shape {arr.shape}, expected "
                                 f"{getattr(self, name).shape}; the run folder belongs to "
                                 "another state point")  # fmt: skip
            setattr(self, name, arr)
        if self.load is not None:
            if "gap_H" not in st:
                raise ValueError("checkpoint: no gap_H for a load-controlled gap")
            self.set_gap(float(st["gap_H"]))
            self.gap_rate = float(st["gap_rate"])
        self.refresh_neighbors()
        self._factor.reset()
        if hasattr(self, "_force"):
            del self._force


def bulk_normal_stress(run_dir) -> float:
    """The normal stress -sigma_yy a bulk reference run's particles carry (the reservoir).

    The mean of ``-(normal_stress_yy_hydro + normal_stress_yy_contact)`` over the run's
    analysed cycles (or strain): the load per area that holds a confined gap at the
    reservoir's normal stress (``NormalLoad(pressure=bulk_normal_stress(...))``).

    Args:
        run_dir: folder of a finished bulk run (``spec.json`` and ``log.gsd``).

    Raises:
        ValueError: if the folder holds no finished bulk run.
    """
    run_dir = pathlib.Path(run_dir)
    try:
        spec = ShearCellSpec.from_dict(json.loads((run_dir / "spec.json").read_text()))
    except (OSError, ValueError, TypeError, KeyError) as err:
        raise ValueError(f"{run_dir}: no readable spec.json of a shear run ({err})") from None
    if not spec.bulk:
        raise ValueError(f"{run_dir}: holds a confined run; the reference is a bulk run")
    log = _read_log(run_dir / "log.gsd")
    if "normal_stress_yy_contact" not in log or len(log.get("time", [])) == 0:
        raise ValueError(f"{run_dir}: no stress log (log.gsd); run it first")
    p = spec.protocol
    if isinstance(p, OscillatoryShear):
        start = p.duration - p.analysed_cycles * p.period
    else:
        start = p.duration - p.analysed_strain
    m = log["time"] >= start - 1e-9
    if not np.any(m) or log["time"][-1] < p.duration - 1e-6:
        raise ValueError(f"{run_dir}: the run has not finished its analysed part")
    s_yy = log["normal_stress_yy_hydro"][m] + log["normal_stress_yy_contact"][m]
    return float(-np.mean(s_yy))


def _peak_rss_mb() -> float | None:
    """Peak resident memory of this process [MB] (None where the OS does not say)."""
    try:
        import resource
    except ImportError:  # not on Windows
        return None
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux


def rheology_summary(spec: ShearCellSpec, log: dict[str, np.ndarray]) -> dict:
    """Complex viscosities (total, split, wall) from a stress log."""
    p = spec.protocol
    t = log["time"]
    out = {}
    d = shear_direction(p)
    along_x = d[2] == 0.0 and d[0] > 0.0

    def along(suffix):
        # the stress along the shear direction d: sigma_yx d_x + sigma_yz d_z
        xy = log["stress_xy" + suffix]
        return xy if along_x else d[0] * xy + d[2] * log["stress_zy" + suffix]

    parts = {s: along(s) for s in ("", "_hydro", "_contact", "_drag", "_wall")}
    # the contacts-with-their-hydrodynamic-response split (overdamped runs since 0.2)
    for suffix in ("_contact_total", "_hydro_flow_driven"):
        if "stress_xy" + suffix in log and (along_x or "stress_zy" + suffix in log):
            parts[suffix] = along(suffix)
    if "stress_zy" in log:
        # the in-plane viscosity tensor's components for this drive, and the response
        # across it (-d_z sigma_yx + d_x sigma_yz)
        parts["_xy"] = log["stress_xy"]
        parts["_zy"] = log["stress_zy"]
        parts["_transverse"] = -d[2] * log["stress_xy"] + d[0] * log["stress_zy"]
    if isinstance(p, OscillatoryShear):
        for suffix, s in parts.items():
            cv = complex_viscosity(t, s, p.gamma0, p.omega, p.analysed_cycles,
                                   t_end=p.duration)  # fmt: skip
            out["eta_star" + suffix] = cv.eta_star
            out["eta_prime" + suffix] = cv.eta_prime
            out["eta_double_prime" + suffix] = cv.eta_double_prime
            if suffix == "":
                out["phase"] = cv.phase
                out["harmonic_ratio_3"] = cv.harmonic_ratio_3
                out["eta_star_spread"] = cv.spread
                out["eta_star_per_cycle"] = list(cv.per_cycle)
    else:
        m = t >= p.duration - p.analysed_strain - 1e-12
        for suffix, s in parts.items():
            out["eta" + suffix] = float(np.mean(s[m]))
            out["eta_star" + suffix] = out["eta" + suffix]
        # standard error from 5 block means (the samples themselves are correlated)
        blocks = [b.mean() for b in np.array_split(parts[""][m], 5) if len(b)]
        out["eta_star_spread"] = float(np.std(blocks) / np.sqrt(max(1, len(blocks) - 1)))
    return out


def step_warnings(spec: ShearCellSpec) -> list[str]:
    """Warnings for overdamped steps beyond what the accuracy check allows.

    Args:
        spec: the state point.

    Returns:
        One message per step parameter above :data:`~hoomd_confsusp.models.
        ACCURATE_MAX_STRAIN_STEP` or :data:`~hoomd_confsusp.models.ACCURATE_MAX_DISPLACEMENT`
        (empty for the inertial integrator, whose step follows from its stability).
    """
    integ = spec.integrator
    if not isinstance(integ, Overdamped):
        return []
    out = []
    if integ.max_strain_step > ACCURATE_MAX_STRAIN_STEP:
        out.append(
            f"integrator.max_strain_step = {integ.max_strain_step:g} exceeds "
            f"{ACCURATE_MAX_STRAIN_STEP:g}, the largest step the accuracy check allows: on a "
            "22-sphere cell at H/2a = 2.5, |eta*| was within 3.1 % of a 1e-3-step reference up "
            "to 0.01 and 11 to 19 % low at 0.02 to 0.1; use --max-strain-step "
            f"{ACCURATE_MAX_STRAIN_STEP:g} or less (default 0.001)"
        )
    if integ.max_displacement > ACCURATE_MAX_DISPLACEMENT:
        out.append(
            f"integrator.max_displacement = {integ.max_displacement:g} a exceeds "
            f"{ACCURATE_MAX_DISPLACEMENT:g} a, a fifth of the lubrication range (0.05 a "
            "between equal spheres): one step can jump through the near field; the accuracy "
            "check covers steps up to 0.01 a; use --max-displacement "
            f"{ACCURATE_MAX_DISPLACEMENT:g} or less (default 0.001)"
        )
    return out


def run_shear(spec: ShearCellSpec, out_dir, progress: bool = True, max_wall_time=None) -> dict:
    """Run (or resume) one shear-cell simulation and write its outputs to ``out_dir``.

    Args:
        spec: the state point.
        out_dir: folder for trajectory.gsd, log.gsd, checkpoint.npz and summary.json.
        progress: show a tqdm progress bar (strain and ETA).
        max_wall_time: stop cleanly (resumable) after this many seconds.

    Returns:
        The summary dict (also written to ``summary.json``); ``completed`` is False if the
        run stopped early; ``warnings`` lists steps beyond the measured accuracy
        (:func:`step_warnings`), which are also printed to stderr.
    """
    from tqdm.auto import tqdm

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec_path = out / "spec.json"
    if spec_path.exists():
        try:
            old = json.loads(spec_path.read_text())
        except json.JSONDecodeError as err:
            raise ValueError(f"{spec_path}: unreadable ({err}); remove it to start over") from None
        if old != spec.to_dict():
            raise ValueError(f"{out}: holds a run of a different state point; use another folder")
    t_wall0 = time.perf_counter()
    # build (and so validate) the cell before the folder records the state point: a
    # refused geometry leaves the folder free for the corrected request
    sim = ShearCell(spec)
    if not spec_path.exists():
        atomic_write_json(spec_path, spec.to_dict())
    warnings = step_warnings(spec)
    for message in warnings:
        print(f"confsusp shear: warning: {message}", file=sys.stderr)
    traj, logf, ckpt = out / "trajectory.gsd", out / "log.gsd", out / "checkpoint.npz"
    n_frames = n_samples = 0
    # wall-clock seconds of the earlier segments of a resumed run (up to their checkpoint)
    wall_time_before = cpu_time_before = 0.0
    t_cpu0 = time.process_time()
    if ckpt.exists():
        try:
            with np.load(ckpt, allow_pickle=False) as st:
                sim.restore(st)
                n_frames, n_samples = int(st["n_frames"]), int(st["n_samples"])
                if "wall_time_s" in st.files:
                    wall_time_before = float(st["wall_time_s"])
                if "cpu_time_s" in st.files:
                    cpu_time_before = float(st["cpu_time_s"])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
            raise ValueError(
                f"{ckpt}: cannot resume ({err}); move the folder aside to start over"
            ) from None
        for path, count, what in ((traj, n_frames, "frames"), (logf, n_samples, "samples")):
            on_disk = _gsd_length(path)
            if on_disk < count:
                raise ValueError(
                    f"{ckpt}: records {count} {what} but {path.name} holds {on_disk}; the "
                    "folder is inconsistent: move it aside to start over"
                )
            _truncate_gsd(path, count)
    elif traj.exists() or logf.exists():
        traj.unlink(missing_ok=True)
        logf.unlink(missing_ok=True)
    p = spec.protocol
    period = p.period if isinstance(p, OscillatoryShear) else 1.0
    dt_sample = period / spec.samples_per_cycle
    dt_frame = period / spec.frames_per_cycle
    total = p.duration
    events = np.union1d(np.arange(0, total + 1e-9 * period, dt_sample),
                        np.arange(0, total + 1e-9 * period, dt_frame))  # fmt: skip
    bar = tqdm(total=round(abs(total), 6), disable=not progress, unit="t", desc="shear",
               initial=round(sim.time, 6))  # fmt: skip
    stopped = False
    with gsd.hoomd.open(str(traj), "a") as ftraj, gsd.hoomd.open(str(logf), "a") as flog:
        for t_ev in events:
            if t_ev < sim.time - 1e-12 * period:
                continue
            sim.advance(t_ev)
            bar.update(max(0.0, min(round(sim.time, 6), bar.total) - bar.n))
            bar.set_postfix(strain=f"{sim.strain(sim.time):+.3f}")
            k_sample = round(t_ev / dt_sample, 6)
            k_frame = round(t_ev / dt_frame, 6)
            is_sample = abs(k_sample - round(k_sample)) < 1e-6 and round(k_sample) >= n_samples
            is_frame = abs(k_frame - round(k_frame)) < 1e-6 and round(k_frame) >= n_frames
            if not (is_sample or is_frame):
                continue
            log = sim.sample()
            if is_sample:
                flog.append(_log_frame(sim.step, log))
                n_samples += 1
            if is_frame:
                ftraj.append(sim.frame(log))
                n_frames += 1
                ftraj.flush()
                flog.flush()
                wall_time = wall_time_before + time.perf_counter() - t_wall0
                cpu_time = cpu_time_before + time.process_time() - t_cpu0
                st = sim.state() | {"n_frames": np.array(n_frames),
                                    "n_samples": np.array(n_samples),
                                    "wall_time_s": np.array(wall_time),
                                    "cpu_time_s": np.array(cpu_time)}  # fmt: skip
                buf = io.BytesIO()
                np.savez(buf, **st)
                atomic_write_bytes(ckpt, buf.getvalue())
                # identical neighbour lists after a resume and in a continuous run
                sim.refresh_neighbors()
                if max_wall_time is not None and time.perf_counter() - t_wall0 > max_wall_time:
                    stopped = True
                    break
    bar.close()
    log = _read_log(logf, n_samples)
    completed = bool(not stopped and abs(sim.time - total) < 1e-9 * period)
    segment = time.perf_counter() - t_wall0  # one reading: total = earlier + this segment
    summary = {
        "spec": spec.to_dict(),
        "version": __version__,
        # the one-body drag fraction the run used (the API and CLI default is 0.01)
        "self_drag": spec.integrator.self_drag,
        "warnings": warnings,
        "completed": completed,
        "n_particles": sim.n,
        "n_wall_particles": int(sum(w.n for w in sim.cell.walls)),
        "phi": sim.cell.phi,
        "H": sim.cell.H,
        "steps": sim.step,
        "time": sim.time,
        "wall_time_s": wall_time_before + segment,
        "wall_time_segment_s": segment,
        # CPU seconds of this process (one thread), all segments: what a job costs
        "cpu_time_s": cpu_time_before + time.process_time() - t_cpu0,
        "peak_rss_mb": _peak_rss_mb(),
    }
    if "overlap_max" in log:
        summary["overlap_mean"] = float(np.mean(log["overlap_mean"]))
        summary["overlap_max"] = float(np.max(log["overlap_max"]))
    covered = (p.cycles >= p.analysed_cycles if isinstance(p, OscillatoryShear)
               else p.strain_total >= p.analysed_strain)  # fmt: skip
    if completed and covered:
        summary.update(rheology_summary(spec, log))
        summary["eta_star_source"] = (
            "volume-averaged pair stress (hydrodynamic + contact), as in the seed; "
            "eta_star_wall is the walls' traction; both exclude the solvent's eta_f"
        )
        if "eta_prime" in summary:
            # add the solvent: eta_r* = (1 + eta') - i eta''
            summary["eta_star_relative"] = float(
                np.hypot(1.0 + summary["eta_prime"], summary["eta_double_prime"])
            )
        wall, pair = summary.get("eta_star_wall"), summary.get("eta_star")
        if not spec.bulk and wall is not None and pair and abs(wall - pair) > 0.1 * abs(pair):
            summary["stress_balance_warning"] = (
                f"the wall traction (|eta*| = {wall:.4g}) differs from the pair stress "
                f"({pair:.4g}): the one-body drag carries the rest (eta_star_drag); walls "
                "that do not lubricate pass little shear in this model"
            )
        if not spec.bulk:
            summary["effective_strain"] = _effective_strain_record(traj, summary)
            summary["eta_star_effective"] = summary["effective_strain"].get(
                "eta_star_effective")  # fmt: skip
    elif completed:
        summary["rheology"] = "skipped: the run is shorter than the analysed window"
    atomic_write_json(out / "summary.json", summary)
    return summary


def _effective_strain_record(traj, summary: dict) -> dict:
    """The strain the suspension feels over the analysed cycles, and |eta*| with it.

    The walls slip, so the suspension feels less than the imposed strain
    (:func:`hoomd_confsusp.analysis.strain.run_record`); never raises.
    """
    from hoomd_confsusp.analysis.strain import run_record

    try:
        return run_record(traj, summary)
    except Exception as err:  # noqa: BLE001 (a diagnostic must not fail a finished run)
        return {"available": False, "reason": f"{type(err).__name__}: {err}"}
