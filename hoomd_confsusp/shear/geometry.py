"""Geometry and walls of a shear cell: the walls' motion, the gap, the box, the flow.

:class:`CellGeometry` gives :class:`~hoomd_confsusp.shear.cell.ShearCell` the kinematics
of its walls (the imposed strain, the walls' displacements and velocities along the shear
direction), the gap of a load-controlled cell, the box at time t (Lees-Edwards images
follow the strain) and the imposed flow between the walls. The initial geometry (the
spheres, the wall lattices, the stress volume) comes from
:func:`hoomd_confsusp.cell.build_cell`.
"""

from __future__ import annotations

import numpy as np

from hoomd_confsusp.box import Box


class CellGeometry:
    """Wall kinematics, gap, box and imposed flow of a shear cell.

    Reads the cell's ``spec``, ``cell``, ``radii``, ``direction`` and ``H_drive``;
    :meth:`set_gap` moves the walls of ``cell``.
    """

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
