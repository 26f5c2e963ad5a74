"""The forces on a shear cell's suspension, and their stresses, for given velocities.

:meth:`Forces.evaluate` sums pair lubrication and contacts between the spheres
(:func:`hoomd_confsusp.forces.compute_forces`), the same with the walls' partners
(:mod:`hoomd_confsusp.shear.neighbours`), and the one-body drags relative to the imposed
flow; :class:`Evaluation` holds the result.
"""

from __future__ import annotations

import dataclasses

import numpy as np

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
        ``wall_partners``: ``self._wall_partners(t, gap_rate)`` if the caller has it.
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
        if wall_partners is None:
            wall_partners = self._wall_partners(t, gap_rate)
        for side, partners in enumerate(wall_partners):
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
