"""Random non-overlapping sphere packings in a slab or a periodic box.

Spheres are inserted at uniformly random positions (overlaps allowed) and pushed apart
by steepest descent on the Hookean overlap energy ``sum k delta^2 / 2`` until the
largest overlap is below a tolerance. Above phi = 0.4 they are grown from phi = 0.35 to
their final size in 25 stages, relaxing at each (a compression, as in the
Lubachevsky-Stillinger protocol, without its dynamics). Below jamming (phi_J ~ 0.64 for
monodisperse spheres, less in narrow slabs) the minimum has zero energy. The last stage
relaxes spheres inflated by the factor ``1 + tolerance`` until their largest overlap is
below ``tolerance * a_min``, so that at the true radii every surface gap is positive:

    h_ij = |r_ij| - a_i - a_j >= tolerance (a_i + a_j) - tolerance a_min
         >= tolerance a_min > 0

(and each sphere lies at least ``tolerance a_i`` from a slab's walls). The result is an
overlap-free random packing at exactly the requested phi.
In a slab the centres are kept inside ``[y_bottom + a_i, y_top - a_i]`` (hard planar
walls); the volume fraction counts the full gap ``H = y_top - y_bottom``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hoomd_confsusp import _validate
from hoomd_confsusp.box import Box
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.forces import compute_forces
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.neighbors import neighbor_pairs

_NO_LUBRICATION = LubricationModel(enabled=False)
_UNIT_SPRING = ContactModel("hookean", 1.0)


@dataclasses.dataclass
class Packing:
    """A packing and how it was made.

    Attributes:
        positions: (N, 3) centres [a].
        radii: (N,) radii [a].
        box: the box (a slab's Ly is the gap H).
        phi: volume fraction of the spheres in the box (slab: in the gap).
        overlap_max: largest remaining overlap of the spheres at their radii [a] (0: none).
        iterations: steepest-descent steps taken.
        gap_min: smallest surface gap between two spheres, or between a sphere and a
            slab's wall [a] (at least ``tolerance * a_min``; infinite when no two
            surfaces are closer than ``0.3 a_min``, the relaxation's neighbour skin).
        attempt: which random insertion succeeded (0: the one drawn from ``seed``).
    """

    positions: np.ndarray
    radii: np.ndarray
    box: Box
    phi: float
    overlap_max: float
    iterations: int
    gap_min: float = float("inf")
    attempt: int = 0


def _clip_to_walls(pos: np.ndarray, rad: np.ndarray, box: Box) -> None:
    if box.kind == "slab":
        lo, hi = -box.Ly / 2 + rad, box.Ly / 2 - rad
        np.clip(pos[:, 1], lo, hi, out=pos[:, 1])


def _relax(pos, rad, box: Box, tol: float, max_iterations: int):
    """Steepest descent of the Hookean overlap energy; returns (pos, overlap_max, steps)."""
    pos = pos.copy()
    _clip_to_walls(pos, rad, box)
    skin = 0.3 * rad.min()
    step = 0.5  # of the overlap, per iteration (unit stiffness)
    ref = pos.copy()
    pairs = neighbor_pairs(pos, rad, box, _NO_LUBRICATION, skin=skin)
    overlap_max = np.inf
    for it in range(1, max_iterations + 1):
        if np.max(np.linalg.norm(box.minimum_image(pos - ref), axis=1)) > 0.5 * skin:
            ref = pos.copy()
            pairs = neighbor_pairs(pos, rad, box, _NO_LUBRICATION, skin=skin)
        res = compute_forces(pos, rad, box, lubrication=_NO_LUBRICATION, contact=_UNIT_SPRING,
                             pairs=pairs)  # fmt: skip
        overlap_max = res.overlap_max
        if overlap_max < tol:
            return pos, overlap_max, it
        move = step * res.force_contact
        # never move more than a tenth of the skin in one step
        longest = np.max(np.linalg.norm(move, axis=1))
        if longest > 0.1 * skin:
            move *= 0.1 * skin / longest
        pos += move
        _clip_to_walls(pos, rad, box)
    return pos, overlap_max, max_iterations


def random_packing(
    radii,
    box: Box,
    seed: int = 0,
    tolerance: float = 1e-4,
    max_iterations: int = 20000,
    attempts: int = 4,
) -> Packing:
    """Place spheres of the given radii at random in ``box`` without overlaps.

    Every surface gap of the result (between spheres, and to a slab's walls) is at least
    ``tolerance * a_min``: the last relaxation stage works on spheres inflated by
    ``1 + tolerance`` (see the module docstring).

    Args:
        radii: (N,) radii [a]; their total volume over the box (slab: gap) volume is phi.
        box: a ``"slab"`` box (walls at y = -Ly/2 and +Ly/2, gap H = Ly) or a
            ``"lees_edwards"`` periodic box.
        seed: random seed.
        tolerance: relative inflation of the radii in the last stage and the largest
            overlap it accepts, in units of the smallest radius; the smallest surface gap
            of the result is ``tolerance * a_min`` or more.
        max_iterations: give up on a stage after this many relaxation steps.
        attempts: random insertions tried before giving up: near jamming (phi = 0.52 at
            H/2a = 2.25, for example) one insertion in a few jams; the first uses
            ``seed`` itself, the k-th the seed sequence ``[seed, k]``
            (:attr:`Packing.attempt` says which succeeded).

    Returns:
        A :class:`Packing`.

    Raises:
        ValueError: if phi is impossible (above 0.64, or the gap is narrower than a
            sphere) or the relaxation does not converge.
    """
    rad = _validate.as_radii("radii", radii)
    phi = float(np.sum(4.0 / 3.0 * np.pi * rad**3) / box.volume)
    if phi >= 0.64:
        raise ValueError(
            f"radii/box: volume fraction {phi:.3f} is at or above random close packing "
            "(0.64); use fewer or smaller spheres or a larger box"
        )
    if box.kind == "slab" and box.Ly < 2.0 * rad.max():
        raise ValueError(
            f"box.Ly: the gap {box.Ly} is smaller than the largest diameter "
            f"{2 * rad.max()}; widen the gap"
        )
    tol = tolerance * rad.min()
    failure = None
    for attempt in range(max(1, int(attempts))):
        # attempt 0 keeps the packings of earlier versions; later ones redraw the insertion
        rng = np.random.default_rng(seed if attempt == 0 else [seed, attempt])
        try:
            pos, iterations = _grow(rng, rad, box, phi, tolerance, tol, max_iterations)
            break
        except _Jammed as err:
            failure = err
    else:
        raise ValueError(
            f"random_packing: {failure} (in each of {max(1, int(attempts))} random "
            f"insertions); phi = {phi:.3f} is too close to jamming for this geometry "
            "(narrow gaps between whole numbers of layers hold less): lower phi, change "
            "the gap, or enlarge the box"
        )
    for ax, L in ((0, box.Lx), (2, box.Lz)):
        pos[:, ax] -= L * np.floor(pos[:, ax] / L + 0.5)
    if box.kind == "lees_edwards":
        pos[:, 1] -= box.Ly * np.floor(pos[:, 1] / box.Ly + 0.5)
    overlap_true, gap_min = _overlap_and_gap(pos, rad, box, skin=0.3 * float(rad.min()))
    return Packing(pos, rad, box, phi, overlap_true, iterations, gap_min, attempt)


class _Jammed(Exception):
    """One random insertion jammed before reaching the final size."""


def _grow(rng, rad, box: Box, phi: float, tolerance: float, tol: float, max_iterations: int):
    """Insert at random, then grow and relax to the final size; (positions, iterations)."""
    pos = rng.uniform(-0.5, 0.5, (rad.size, 3)) * np.array([box.Lx, box.Ly, box.Lz])
    iterations = 0
    # Grow the spheres from a lower volume fraction, relaxing at every size: this finds
    # overlap-free states much closer to jamming (and in narrow gaps) than relaxing the
    # full-size random insertion at once.
    scales = [1.0] if phi < 0.4 else list(np.linspace((0.35 / phi) ** (1 / 3), 1.0, 25))
    # the last stage inflates the spheres so that none overlaps at its true radius
    scales[-1] = 1.0 + tolerance
    for k, scale in enumerate(scales):
        last = k == len(scales) - 1
        pos, overlap_max, its = _relax(pos, scale * rad, box, tol if last else 10 * tol,
                                       max_iterations)  # fmt: skip
        iterations += its
        if overlap_max >= (tol if last else 10 * tol):
            raise _Jammed(
                f"overlaps did not relax below {tol:g} after {max_iterations} steps at "
                f"{scale:.3f} of the final size (largest {overlap_max:.3g})"
            )
    return pos, iterations


def _overlap_and_gap(pos, rad, box: Box, skin: float) -> tuple[float, float]:
    """Largest overlap (0 if none) and smallest surface gap of spheres and walls [a]."""
    pi, pj = neighbor_pairs(pos, rad, box, _NO_LUBRICATION, skin=skin)
    d = np.linalg.norm(box.minimum_image(pos[pi] - pos[pj]), axis=1)
    gaps = [d - rad[pi] - rad[pj]]
    if box.kind == "slab":
        gaps += [pos[:, 1] - rad + box.Ly / 2, box.Ly / 2 - pos[:, 1] - rad]
    gaps = np.concatenate(gaps)
    gap_min = float(gaps.min()) if gaps.size else float("inf")
    return max(0.0, -gap_min), gap_min


def box_for_volume_fraction(
    radii, phi: float, gap: float | None = None, aspect: tuple[float, float] = (1.0, 1.0)
) -> Box:
    """A box holding spheres of the given radii at volume fraction phi.

    Args:
        radii: (N,) radii [a].
        phi: target volume fraction (0 < phi < 0.64).
        gap: wall-to-wall gap H for a slab (the box is then a slab with Ly = H and
            Lx : Lz = aspect); without it, a cubic-by-aspect Lees-Edwards box.
        aspect: relative lengths (Lx, Lz) of the periodic directions.
    """
    rad = _validate.as_radii("radii", radii)
    phi = _validate.positive("phi", phi)
    if phi >= 0.64:
        raise ValueError(f"phi: {phi} is at or above random close packing (0.64)")
    volume = np.sum(4.0 / 3.0 * np.pi * rad**3) / phi
    ax, az = aspect
    if gap is None:
        L = (volume / (ax * az)) ** (1.0 / 3.0)
        return Box(ax * L, L, az * L, "lees_edwards")
    gap = _validate.positive("gap", gap)
    L = np.sqrt(volume / (gap * ax * az))
    return Box(ax * L, gap, az * L, "slab")
