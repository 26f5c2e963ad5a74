"""Neighbour lists of a shear cell: sphere pairs, and the spheres' partners on the walls.

:class:`NeighbourLists` keeps the suspension's pair list and, per rough wall, the (sphere,
wall particle) pairs within reach, each with a skin: a list is rebuilt when the spheres
(or the walls) have moved by more than the skin allows. Per wall it gives the suspension's
partners there: the wall particles of a rough wall, or, for a smooth wall, one virtual
sphere per nearby sphere whose contact and lubrication are those of the plane.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hoomd_confsusp.box import Box
from hoomd_confsusp.neighbors import neighbor_pairs


class WallPartners(NamedTuple):
    """The suspension spheres near one wall and their partners on it.

    ``pairs`` index the suspension (0..n-1) then the partners (n + k); ``spheres`` are the
    suspension spheres that appear in a pair (sorted, distinct) and ``local_pairs`` the same
    pairs indexing ``spheres`` then the partners (len(spheres) + k), so that a force
    evaluation or assembly of the wall's pairs needs only those spheres' arrays.
    ``lever`` is the shift (3,) from a partner's centre to the wall plane (the virial is
    measured from the plane).
    """

    pairs: tuple
    positions: np.ndarray
    radii: np.ndarray
    velocities: np.ndarray
    lever: np.ndarray
    spheres: np.ndarray
    local_pairs: tuple


def _local(i: np.ndarray, k: np.ndarray, n: int):
    """``WallPartners``' pairs, spheres and local pairs for sphere i and partner k."""
    spheres, local = np.unique(i, return_inverse=True)
    pairs = (i.astype(np.int32), (n + k).astype(np.int32))
    return pairs, spheres, (local.astype(np.int32), (len(spheres) + k).astype(np.int32))


class NeighbourLists:
    """Cached pair lists of a shear cell and the walls' partners of its spheres.

    Reads the cell's ``positions``, ``radii``, ``n``, ``cell``, ``spec``, ``lub`` and
    ``skin``, and the wall kinematics of :class:`~hoomd_confsusp.shear.geometry.CellGeometry`.
    """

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
            self._wall_index.append((uniq, *_local(pairs[:, 0], local, self.n)))
        return out

    def refresh_neighbors(self) -> None:
        """Forget the cached lists (they are rebuilt at the next evaluation)."""
        self._pairs = None
        self._wall_pairs = None

    def _lattice_rows(self) -> np.ndarray:
        """The walls as lattices for the C++ loop (empty where it takes candidate lists).

        Returns (2, 7) rows (y, radius, spacing_x, spacing_z, row_shift, nx, nz) of the
        bottom and top wall, or (0, 7) for a bulk cell or a lattice that does not tile the
        box. With the rows the loop finds each sphere's partners by index arithmetic: at
        the seed's 0.1a wall particles a candidate list holds about 80 wall particles per
        sphere near a wall, of which 1 or 2 are within reach. The overdamped engine and
        the samples use them too (:meth:`_lattice_walls`).
        """
        none = np.zeros((0, 7))
        walls = self.cell.walls
        if self.spec.bulk or len(walls) != 2:
            return none
        box = self.cell.box
        rows = {}
        a_max = float(self.radii.max())
        for w in walls:
            tiles = (abs(w.nx * w.spacing_x - box.Lx) <= 1e-9 * box.Lx
                     and abs(w.nz * w.spacing_z - box.Lz) <= 1e-9 * box.Lz)  # fmt: skip
            # the loop visits each site once only while a sphere's reach is below L/2
            reach = a_max + w.radius + self.wall_lub.h_max * a_max
            if not tiles or 2.0 * reach >= min(box.Lx, box.Lz):
                return none
            rows[0 if w.side < 0 else 1] = [w.y, w.radius, w.spacing_x, w.spacing_z,
                                           w.row_shift, w.nx, w.nz]  # fmt: skip
        if sorted(rows) != [0, 1]:
            return none
        return np.ascontiguousarray([rows[0], rows[1]], dtype=np.float64)

    def _lattice_walls(self) -> np.ndarray | None:
        """The walls as lattice rows for the compiled wall forces, or None (partner lists).

        The compiled evaluation moves the walls along x: other shear directions take the
        partner lists.
        """
        d = self.direction
        if not (d[0] > 0.0 and d[1] == 0.0 and d[2] == 0.0):
            return None
        rows = self._lattice_rows()
        return rows if len(rows) == 2 else None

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
            per side (bottom, top) ``None`` or a :class:`WallPartners`.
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
            for side, (wall, pairs, (uniq, cp, spheres, local)) in enumerate(
                zip(self.cell.walls, lists, self._wall_index, strict=True)
            ):
                if len(pairs) == 0:
                    out.append(None)
                    continue
                m = len(uniq)
                out.append(WallPartners(cp, wall.positions(offsets[side], uniq),
                                        np.full(m, wall.radius), np.tile(wvel[side], (m, 1)),
                                        np.zeros(3), spheres, local))  # fmt: skip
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
            cp, spheres, local = _local(near, np.arange(m), self.n)
            lever = np.array([0.0, sign * big, 0.0])
            out.append(WallPartners(cp, ppos, np.full(m, big), np.tile(wvel[side], (m, 1)),
                                    lever, spheres, local))  # fmt: skip
        return out
