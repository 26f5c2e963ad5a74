"""The forces on a shear cell's suspension, and their stresses, for given velocities.

:meth:`Forces.evaluate` sums pair lubrication and contacts between the spheres
(:func:`hoomd_confsusp.forces.compute_forces`), the same with the walls' partners
(:mod:`hoomd_confsusp.shear.neighbours`), and the one-body drags relative to the imposed
flow; :class:`Evaluation` holds the result.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hoomd_confsusp import _core
from hoomd_confsusp.forces import compute_forces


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


class Forces:
    """Force evaluation of a shear cell.

    Reads the cell's state (``positions``, ``radii``, ``n``, ``cell``), its models
    (``lub``, ``wall_lub``, ``con``), the drag coefficients ``drag_t`` and ``drag_r``,
    and the geometry and neighbour lists of its other parts.
    """

    def evaluate(self, vel: np.ndarray, omg: np.ndarray, t: float,
                 gap_rate: float = 0.0, wall_partners=None) -> Evaluation:  # fmt: skip
        """All forces on the suspension for velocities (vel, omg) at time t.

        ``gap_rate``: the walls moving apart at dH/dt (a load-controlled gap).
        ``wall_partners``: ``self._wall_partners(t, gap_rate)`` if the caller has it
        (unused where the walls are lattices: the compiled loop finds each sphere's wall
        particles by index arithmetic, :meth:`_lattice_walls`).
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
        lattice = None if self.spec.bulk else self._lattice_walls()
        if lattice is not None:  # lattice walls: the compiled loop finds the partners
            wall_partners = [None, None]
            disp, wv = self.wall_displacements(t), self.wall_velocities(t)
            for side in (0, 1):
                v_wall = np.array([wv[side], (side - 0.5) * gap_rate, 0.0])
                sw = _core.lattice_wall_forces(
                    pos, vel, omg, rad, *box.core_args(), box.velocity_jump, lattice[side],
                    disp[side], v_wall, *self.wall_lub.core_args(), *self.con.core_args(),
                    self.wall_lub.enabled,
                )  # fmt: skip
                f_h += sw["force_hydro"]
                f_c += sw["force_contact"]
                torque += sw["torque"]
                w_h += sw["virial_hydro"]
                w_c += sw["virial_contact"]
                walls_force[side] = sw["wall_force"]
                walls_contact_y[side] = float(sw["wall_contact_y"])
                ov_sum += float(sw["overlap_sum"])
                ov_max = max(ov_max, float(sw["overlap_max"]))
                n_c += int(sw["n_contacts"])
        elif wall_partners is None:
            wall_partners = self._wall_partners(t, gap_rate)
        for side, wp in enumerate(wall_partners):
            if wp is None:
                continue
            # only the spheres near the wall take part: their arrays, then the partners'
            s, k = wp.spheres, len(wp.spheres)
            cpos = np.concatenate([pos[s], wp.positions])
            crad = np.concatenate([rad[s], wp.radii])
            cvel = np.concatenate([vel[s], wp.velocities])
            comg = np.concatenate([omg[s], np.zeros((len(wp.radii), 3))])
            sw = compute_forces(cpos, crad, box, cvel, comg, self.wall_lub, self.con,
                                pairs=wp.local_pairs, volume=V)  # fmt: skip
            f_h[s] += sw.force_hydro[:k]
            f_c[s] += sw.force_contact[:k]
            torque[s] += sw.torque[:k]
            # measure the virial from the wall plane (not a virtual sphere's centre)
            w_h += sw.virial_hydro - np.outer(wp.lever, sw.force_hydro[:k].sum(axis=0))
            w_c += sw.virial_contact - np.outer(wp.lever, sw.force_contact[:k].sum(axis=0))
            walls_force[side] = -sw.force[k:].sum(axis=0)
            walls_contact_y[side] = -float(sw.force_contact[k:, 1].sum())
            ov_sum += sw.overlap_mean * sw.n_contacts
            ov_max = max(ov_max, sw.overlap_max)
            n_c += sw.n_contacts
        u_inf, w_inf = self.imposed_flow(pos, t)
        f_d = -self.drag_t[:, None] * (vel - u_inf)
        t_d = -self.drag_r[:, None] * (omg - w_inf)
        return Evaluation(f_h, f_c, torque, f_d, t_d, w_h, w_c, walls_force[0], walls_force[1],
                          ov_sum, ov_max, n_c, *walls_contact_y)  # fmt: skip
