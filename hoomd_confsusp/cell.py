"""Building the confined shear cell (or a bulk box) from a :class:`ShearCellSpec`.

Geometry (all lengths in the radius ``a`` of the largest species):

* walls normal to y; the gap ``H = 2 a * spec.gap`` is measured between the planes that
  bound the fluid: for smooth walls the planes themselves, at ``y = -H/2`` and ``+H/2``;
  for rough walls the planes tangent to the wall particles on the fluid side, so the
  wall-particle centres sit at ``y = -(H/2 + r_w)`` and ``+(H/2 + r_w)``;
* rough walls are lattices of fixed spheres of radius ``r_w`` (the seed: diameter 0.1 of
  the suspension diameter), touching their neighbours, periodic in x and z;
* the volume fraction counts the spheres in the gap volume ``Lx Lz H``; the stress
  volume V (the volume the suspension reaches, used in sigma = -W/V) is
  ``Lx Lz H_c`` with H_c the distance between the planes of the wall-particle centres
  (smooth walls: H), which makes the volume-averaged pair stress equal to the wall shear
  force per area in a force-balanced cell.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hoomd_confsusp.box import Box
from hoomd_confsusp.models import ShearCellSpec
from hoomd_confsusp.packing import random_packing

#: Random close packing in the bulk and its approximate reduction in a slab of gap H.
PHI_RCP = 0.64


def jamming_limit(gap: float | None) -> float:
    """A conservative upper bound of the random-packing volume fraction in a slab.

    ``0.64 - 0.08 / gap`` (gap = H/2a): 0.64 in the bulk, 0.56 for a monolayer, where the
    random jamming of disks (area fraction ~0.84) gives phi = 0.84 * 2/3.
    """
    return PHI_RCP if gap is None else PHI_RCP - 0.08 / gap


def _in_plane(displacement) -> tuple[float, float]:
    """(dx, dz) from an x displacement or an in-plane pair."""
    d = np.atleast_1d(np.asarray(displacement, dtype=float))
    return (float(d[0]), float(d[1]) if d.size > 1 else 0.0)


@dataclasses.dataclass
class WallLattice:
    """One rough wall: a periodic lattice of fixed spheres.

    Attributes:
        side: -1 for the bottom wall, +1 for the top wall.
        y: y of the particle centres.
        radius: particle radius r_w.
        spacing_x: lattice spacing along x.
        spacing_z: row spacing along z.
        nx: particles per row; nz: rows.
        row_shift: x shift of odd rows (triangular lattice: spacing_x / 2).
        type_name: GSD type ("wall_bottom" or "wall_top").
    """

    side: int
    y: float
    radius: float
    spacing_x: float
    spacing_z: float
    nx: int
    nz: int
    row_shift: float
    type_name: str

    @property
    def n(self) -> int:
        """Number of wall particles."""
        return self.nx * self.nz

    def positions(self, displacement=0.0, index=None) -> np.ndarray:
        """Centres of the wall particles (all, or those of ``index``), displaced.

        Args:
            displacement: the wall's displacement along x, or ``(dx, dz)`` in the plane.
            index: the particles to return (default all).
        """
        dx, dz = _in_plane(displacement)
        iz, ix = np.divmod(np.arange(self.n) if index is None else np.asarray(index), self.nx)
        x = (ix + 0.5) * self.spacing_x + (iz % 2) * self.row_shift + dx
        z = (iz + 0.5) * self.spacing_z + dz
        return np.column_stack([x, np.full(len(x), self.y), z])

    def candidates(self, points: np.ndarray, reach: float, displacement: float) -> np.ndarray:
        """Indices (M, 2) of (point, wall particle) pairs with xz-distance below reach.

        Args:
            points: (P, 3) positions (only x and z are used).
            reach: largest centre-to-centre distance of interest.
            displacement: current displacement of the wall along x, or ``(dx, dz)``.
        """
        if len(points) == 0:
            return np.zeros((0, 2), dtype=np.int64)
        displacement, dz = _in_plane(displacement)
        kz = int(np.ceil(reach / self.spacing_z)) + 1
        kx = int(np.ceil(reach / self.spacing_x)) + 1
        # (P, 1): broadcast against the offsets; z measured in the displaced lattice
        px, pz = points[:, 0:1], points[:, 2:3] - dz
        rows = np.floor(pz / self.spacing_z - 0.5).astype(np.int64) + np.arange(-kz, kz + 1)
        shift = np.mod(rows, 2) * self.row_shift + displacement  # (P, rows)
        cols0 = np.floor((px - shift) / self.spacing_x - 0.5).astype(np.int64)
        cols = cols0[:, :, None] + np.arange(-kx, kx + 1)  # (P, rows, cols)
        xw = (cols + 0.5) * self.spacing_x + shift[:, :, None]
        zw = ((rows + 0.5) * self.spacing_z)[:, :, None]
        d2 = (px[:, :, None] - xw) ** 2 + (pz[:, :, None] - zw) ** 2
        hit, r, c = np.nonzero(d2 < reach * reach)
        idx = np.mod(rows[hit, r], self.nz) * self.nx + np.mod(cols[hit, r, c], self.nx)
        # a lattice site reached twice (through the periodic images of a small wall) counts once
        key = np.unique(hit * self.n + idx)
        return np.column_stack(np.divmod(key, self.n))


@dataclasses.dataclass
class Cell:
    """An initial configuration with its geometry.

    Attributes:
        spec: the specification it was built from.
        positions: (N, 3) suspension centres [a].
        radii: (N,) suspension radii [a].
        typeid: (N,) index into ``types`` of each suspension sphere.
        types: type names: the species, then "wall_bottom", "wall_top" for rough walls.
        box: the box (slab: Ly is the full extent between wall-particle surfaces).
        H: the gap [a] (bulk: Ly).
        walls: the two rough-wall lattices (empty for smooth walls and bulk).
        phi: the realised volume fraction in the gap.
        stress_volume: V of sigma = -W/V.
    """

    spec: ShearCellSpec
    positions: np.ndarray
    radii: np.ndarray
    typeid: np.ndarray
    types: list[str]
    box: Box
    H: float
    walls: list[WallLattice]
    phi: float
    stress_volume: float

    @property
    def y_surfaces(self) -> tuple[float, float]:
        """The planes bounding the fluid (y of the bottom and top surfaces)."""
        return (-self.H / 2, self.H / 2)


def _species_radii(spec: ShearCellSpec, volume: float, rng) -> tuple[np.ndarray, np.ndarray]:
    frac = np.array([s.number_fraction for s in spec.species], float)
    frac /= frac.sum()
    mean_v = sum(
        f * 4.0 / 3.0 * np.pi * s.radius**3 * (1 + 3 * s.polydispersity**2)
        for f, s in zip(frac, spec.species, strict=True)
    )
    n_total = int(round(spec.phi * volume / mean_v))
    if n_total < 2:
        raise ValueError(
            f"phi/Lx/Lz: only {n_total} sphere(s) fit at phi = {spec.phi} in this box; "
            "enlarge Lx, Lz or the gap"
        )
    counts = np.floor(frac * n_total).astype(int)
    counts[np.argmax(frac)] += n_total - counts.sum()
    radii, typeid = [], []
    for k, (s, c) in enumerate(zip(spec.species, counts, strict=True)):
        r = np.full(c, s.radius)
        if s.polydispersity > 0:
            dev = np.clip(rng.normal(size=c), -3, 3)
            r = s.radius * (1 + s.polydispersity * dev)
        radii.append(r)
        typeid.append(np.full(c, k, dtype=np.int32))
    radii = np.concatenate(radii)
    # rescale so that phi is met exactly
    radii *= (spec.phi * volume / np.sum(4.0 / 3.0 * np.pi * radii**3)) ** (1.0 / 3.0)
    return radii, np.concatenate(typeid)


def _wall(side: int, H: float, spec: ShearCellSpec, a_max: float) -> WallLattice:
    r_w = spec.wall.particle_diameter * a_max
    nx = max(1, int(round(spec.Lx / (2 * r_w))))
    sx = spec.Lx / nx
    if spec.wall.lattice == "square":
        nz = max(1, int(round(spec.Lz / (2 * r_w))))
        shift = 0.0
    else:
        nz = max(2, 2 * int(round(spec.Lz / (2 * r_w * np.sqrt(3.0)))))
        shift = 0.5 * sx
    return WallLattice(side, side * (H / 2 + r_w), r_w, sx, spec.Lz / nz, nx, nz, shift,
                       "wall_bottom" if side < 0 else "wall_top")  # fmt: skip


def build_cell(spec: ShearCellSpec) -> Cell:
    """Place the spheres of ``spec`` at random without overlaps.

    Raises:
        ValueError: before any work, if the request is impossible (phi above the
            jamming limit of the gap, a gap narrower than the largest sphere, a box
            too small for the spheres); or if the packing cannot be relaxed.
    """
    rng = np.random.default_rng(spec.seed)
    a_max = max(s.radius * (1 + 3 * s.polydispersity) for s in spec.species)
    if a_max > 1.0 + 1e-12 and all(s.polydispersity == 0 for s in spec.species):
        raise ValueError("species: the largest radius must be 1 (lengths are in its units)")
    limit = jamming_limit(spec.gap)
    if spec.phi >= limit:
        raise ValueError(
            f"phi: {spec.phi} is above what the gap H/2a = {spec.gap} can hold at random "
            f"(about {limit:.3f}); lower phi or widen the gap"
        )
    lub = spec.lubrication
    r_cut = 2 * a_max + lub.h_max * float(lub.gap_scale_length(a_max, a_max)) + 0.2 * a_max
    if min(spec.Lx, spec.Lz) < 2 * r_cut:
        raise ValueError(
            f"Lx/Lz: the box must be at least {2 * r_cut:.3f} wide in x and z (twice the "
            "pair cut-off incl. the neighbour skin); enlarge it"
        )
    if spec.bulk:
        side = (spec.Lx * spec.Lz) ** 0.5
        volume = spec.Lx * side * spec.Lz
        radii, typeid = _species_radii(spec, volume, rng)
        box = Box(spec.Lx, side, spec.Lz, "lees_edwards")
        pack = random_packing(radii, box, seed=spec.seed)
        return Cell(spec, pack.positions, radii, typeid, [s.name for s in spec.species], box,
                    side, [], pack.phi, box.volume)  # fmt: skip
    H = 2.0 * spec.gap
    if H < 2.0 * a_max:
        raise ValueError(f"gap: H = {H} is narrower than the largest sphere diameter")
    radii, typeid = _species_radii(spec, spec.Lx * spec.Lz * H, rng)
    pack = random_packing(radii, Box(spec.Lx, H, spec.Lz, "slab"), seed=spec.seed)
    types = [s.name for s in spec.species]
    if spec.wall.kind == "rough":
        walls = [_wall(-1, H, spec, a_max), _wall(+1, H, spec, a_max)]
        types += ["wall_bottom", "wall_top"]
        extent = H + 4 * walls[0].radius
        stress_volume = spec.Lx * spec.Lz * (H + 2 * walls[0].radius)
    else:
        walls = []
        extent = H
        stress_volume = spec.Lx * spec.Lz * H
    box = Box(spec.Lx, extent, spec.Lz, "slab")
    return Cell(spec, pack.positions, radii, typeid, types, box, H, walls, pack.phi,
                stress_volume)  # fmt: skip
