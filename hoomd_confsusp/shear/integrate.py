"""Time integration of a shear cell: overdamped steps and inertial velocity Verlet.

:meth:`Integration.advance` integrates to a target time. Overdamped: each step solves
for the velocities (:mod:`hoomd_confsusp.shear.solve`) and moves the spheres by at most
``max_displacement`` and the strain by at most ``max_strain_step``. Inertial: velocity
Verlet at the stable time step of the stiffest pair damping and contact spring, in C++
(``_core.verlet_run``) for bulk and rough-wall cells sheared along x, else in Python;
with ``Inertial(squeeze="implicit")`` the squeeze damping is backward-Euler in each half
kick (C++ only) and the step is set by the sliding lubrication, the springs and the drag.
"""

from __future__ import annotations

import math

import numpy as np

from hoomd_confsusp import _core
from hoomd_confsusp.models import Inertial, OscillatoryShear
from hoomd_confsusp.resistance import pair_resistance


class Integration:
    """Time steps of a shear cell (``time``, ``step``, positions and velocities).

    Uses the cell's solve (:class:`~hoomd_confsusp.shear.solve.OverdampedSolve`) and
    forces; the inertial integrator reads ``mass``, ``inertia`` and ``dt_inertial``.
    """

    #: Relative residual of the implicit squeeze's conjugate-gradient solves (of the
    #: momentum balance of each kick, relative to the squeeze impulses it removes).
    SQUEEZE_RTOL = 1e-6
    #: The same for the kicks of the whole lubrication (``Inertial(lubrication="implicit")``).
    #: Bulk phi = 0.50, St = 0.01, N = 200, three packings, 40 strains each
    #: (docs/benchmarks.md, "All lubrication implicit"): against the implicit squeeze the
    #: hydrodynamic stress is 1.5 +- 0.9 % lower at 1e-6 and 2.2 +- 1.0 % at 1e-4; the
    #: contact stress agrees within 1 %. With the squeeze network preconditioner a kick
    #: takes 7-8 iterations at 1e-6.
    LUBRICATION_RTOL = 1e-6
    #: With the squeeze implicit, the explicit sliding and rolling rate of a sphere is this
    #: many times that of its stiffest pair: those resistances grow only like ln(1/xi), so
    #: every neighbour in range adds nearly as much as the closest. Measured (phi = 0.52,
    #: monodisperse and the seed's bidisperse r = 3, bulk and between particle walls): the
    #: step with one pair's rate becomes unstable at 0.8-1.0 / rate, so with this factor
    #: and safety 0.5 the default step is 3.2-4 times below the limit, about the margin of
    #: the explicit scheme.
    NEIGHBOUR_FACTOR = 2.0

    def _stable_time_step(self) -> float:
        """Time step of the inertial integrator from the stiffest damping and spring."""
        a = self.radii
        a_min = float(a.min())
        m_min = float(self.mass.min())
        sizes = [a_min, float(a.max())] + [w.radius for w in self.cell.walls]
        if not self.spec.bulk and not self.cell.walls and self.wall_lub.enabled:
            sizes.append(self.SMOOTH_WALL_RADIUS * float(a.max()))  # the plane is stiffest
        eta = self.lub.viscosity
        spring = math.sqrt(m_min / self.con.stiffness)
        if self.spec.integrator.lubrication == "implicit":
            # what stays explicit: the contact spring and the one-body drag
            drag = self._drag_rate()
            return self.spec.integrator.safety * (min(spring, 1.0 / drag) if drag > 0 else spring)
        if self.spec.integrator.squeeze == "implicit":
            return self.spec.integrator.safety * min(self._explicit_damping_time(sizes), spring)
        worst = 0.0
        for ai in (a_min, float(a.max())):
            for aj in sizes:
                scale = self.lub.gap_scale_length(ai, aj)
                worst = max(worst, pair_resistance(ai, aj, self.lub.h_min * scale).squeeze)
        # the pair's reduced mass (m/2 for equal spheres) sets the relative damping rate
        damping = 0.5 * m_min / (eta * worst)
        return self.spec.integrator.safety * min(damping, spring)

    def _explicit_damping_time(self, sizes: list[float]) -> float:
        """Shortest damping time of what stays explicit when the squeeze is implicit.

        The sliding of two surfaces (through translation and rotation, levers ~ a), the
        rolling modes and their coupling at h_min, times :attr:`NEIGHBOUR_FACTOR` for a
        sphere's other neighbours, plus the one-body drag; a wall particle or plane
        partner is not integrated (no inverse mass).
        """
        spheres = (float(self.radii.min()), float(self.radii.max()))
        eta = self.lub.viscosity
        pairs = 0.0
        for ai in spheres:
            inv_mi, inv_ii = 1.0 / self._mass_of(ai), 1.0 / (0.4 * self._mass_of(ai) * ai**2)
            for aj in sizes:
                res = pair_resistance(ai, aj, self.lub.h_min * self.lub.gap_scale_length(ai, aj))
                inv_mj = 1.0 / self._mass_of(aj) if aj in spheres else 0.0
                inv_ij = 1.0 / (0.4 * self._mass_of(aj) * aj**2) if aj in spheres else 0.0
                inv_sliding = inv_mi + inv_mj + ai**2 * inv_ii + aj**2 * inv_ij
                sliding = res.shear * inv_sliding
                rolling = (res.pump + abs(res.coupling) * (ai + aj)) * (inv_ii + inv_ij)
                coupling = abs(res.coupling) * inv_sliding / (ai + aj)
                pairs = max(pairs, eta * (sliding + rolling + coupling))
        return 1.0 / (self.NEIGHBOUR_FACTOR * pairs + self._drag_rate())

    def _drag_rate(self) -> float:
        """Largest rate of the one-body drag, drag / mass or drag / moment of inertia."""
        return max(float(np.max(self.drag_t / self.mass)),
                   float(np.max(self.drag_r / self.inertia)))  # fmt: skip

    def _mass_of(self, radius: float) -> float:
        """Mass of a suspension sphere of this radius (St = rho gammadot_0 a^2 / eta_f)."""
        rho = self.spec.integrator.stokes_number * self.lub.viscosity
        return rho * 4.0 / 3.0 * math.pi * radius**3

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
        if isinstance(integ, Inertial) and self.use_native and self._native_geometry():
            self._advance_native(t_target, max_steps)
            return
        self._check_implicit_squeeze(native=False)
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

    def _native_geometry(self) -> bool:
        """Whether the C++ loop applies: bulk or particle walls, shear along x."""
        along_x = self.direction[2] == 0.0 and self.direction[0] > 0.0
        return bool(along_x and (self.spec.bulk or self.cell.walls))

    def _check_implicit_squeeze(self, native: bool) -> None:
        """Refuse the implicit squeeze where the C++ loop (its only implementation) cannot run."""
        integ = self.spec.integrator
        if isinstance(integ, Inertial) and integ.squeeze == "implicit" and not native:
            raise ValueError(
                "integrator.squeeze='implicit' needs a bulk cell or walls of particles sheared "
                "along x (the C++ loop); use squeeze='explicit' for smooth walls or other "
                "shear directions"
            )

    def _advance_native(self, t_target: float, max_steps: int | None) -> None:
        """Velocity-Verlet steps in C++ (bulk and rough walls); same scheme as _verlet_step."""
        implicit = self.spec.integrator.squeeze == "implicit"
        all_implicit = self.spec.integrator.lubrication == "implicit"
        first = self.step
        while self.time < t_target - 1e-12:
            left = None if max_steps is None else max_steps - (self.step - first)
            if left is not None and left <= 0:
                return
            dt = self.dt_inertial
            n_full = int(np.floor((t_target - self.time) / dt + 1e-9))
            if n_full == 0:  # the remainder to land on t_target exactly
                if not implicit:
                    self._verlet_step(t_target - self.time)
                    self.step += 1
                    continue
                dt, n_full = t_target - self.time, 1  # an implicit step in C++ as well
            if left is not None:
                n_full = min(n_full, left)
            if implicit:  # the C++ loop evaluates the forces of the entry state itself
                self._force = (np.zeros_like(self.positions), np.zeros_like(self.positions))
            elif not hasattr(self, "_force"):
                self._force = self._total_force(self.velocities, self.omegas, self.time)
            self.refresh_neighbors()
            t0 = self.time
            box = self.box_at(t0)
            ss_i, ss_j = self._suspension_pairs(box)
            ppos, prad, pside, sp_i, sp_k = [np.zeros((0, 3))], [np.zeros(0)], [], [], []
            offset = 0
            lattice = self._lattice_rows()
            if not self.spec.bulk and len(lattice) == 0:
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
            steps, cg_iterations, cg_max = _core.verlet_run(
                *state, self.radii, 1.0 / self.mass, 1.0 / self.inertia, self.drag_t, self.drag_r,
                np.ascontiguousarray(np.vstack(ppos)), np.concatenate(prad), as_i32(pside),
                ss_i, ss_j, as_i32(sp_i), as_i32(sp_k), *self.lub.core_args(),
                self.lub.enabled, self.wall_lub.enabled, *self.con.core_args(),
                box.kind_code, box.Lx, box.Ly, box.Lz, self.spec.bulk,
                p.moving == "both", self.cell.H, y0, y1, isinstance(p, OscillatoryShear),
                getattr(p, "gamma0", 1.0), getattr(p, "omega", 1.0), t0, dt, n_full, self.skin,
                implicit, self.LUBRICATION_RTOL if all_implicit else self.SQUEEZE_RTOL, lattice,
                all_implicit,
            )  # fmt: skip
            self.positions, self.velocities, self.omegas = state[0], state[1], state[2]
            self._force = (state[3], state[4])
            if implicit:
                del self._force  # not velocity Verlet's F(n): never reused by the Python step
                self.squeeze_iterations += int(cg_iterations)
                self.squeeze_max_iterations = max(self.squeeze_max_iterations, int(cg_max))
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
