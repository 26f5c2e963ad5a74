"""random_packing does what its docstring says: no overlaps, exactly the requested phi."""

import numpy as np
import pytest

from hoomd_confsusp.box import Box
from hoomd_confsusp.packing import box_for_volume_fraction, random_packing

TOLERANCE = 1e-4


def surface_gaps(positions, radii, box):
    """All pair surface gaps (brute force, minimum image) and the gaps to a slab's walls."""
    d = box.minimum_image(positions[:, None, :] - positions[None, :, :])
    iu = np.triu_indices(len(radii), 1)
    pair = np.linalg.norm(d, axis=-1)[iu] - (radii[:, None] + radii[None, :])[iu]
    walls = np.zeros(0)
    if box.kind == "slab":
        y = positions[:, 1]
        walls = np.concatenate([y - radii + box.Ly / 2, box.Ly / 2 - y - radii])
    return pair, walls


@pytest.mark.parametrize(
    "radii, phi, gap",
    [
        (np.ones(400), 0.5, None),  # bulk, dense
        (np.ones(400), 0.5, 6.0),  # slab H = 6 a
        (np.r_[np.ones(200), np.full(200, 0.65)], 0.45, None),  # the seed's bidisperse
        (np.r_[np.ones(150), np.full(150, 0.7)], 0.5, 4.0),  # 1:1.4 in a slab
        (np.ones(300), 0.2, None),  # dilute: one relaxation stage
    ],
)
def test_random_packing_is_overlap_free_at_the_requested_phi(radii, phi, gap):
    box = box_for_volume_fraction(radii, phi, gap)
    pack = random_packing(radii, box, seed=3, tolerance=TOLERANCE)
    pair, walls = surface_gaps(pack.positions, pack.radii, box)
    floor = TOLERANCE * radii.min() * (1 - 1e-9)
    assert pair.min() >= floor  # every sphere clear of every other, by tolerance a_min
    if gap is not None:
        assert walls.min() >= floor  # and of the walls
    assert pack.overlap_max == 0.0
    assert pack.gap_min == pytest.approx(min(pair.min(), walls.min(initial=np.inf)), rel=1e-9)
    # the radii are untouched, so phi is the requested one
    np.testing.assert_array_equal(pack.radii, radii)
    assert pack.phi == pytest.approx(phi, rel=1e-12)
    assert np.sum(4 / 3 * np.pi * radii**3) / box.volume == pytest.approx(phi, rel=1e-12)
    # the packing is dense: many near contacts, as a relaxation from random insertion gives
    if phi >= 0.45:
        assert np.sum(pair < 0.01) > len(radii) / 2


def test_a_jammed_insertion_is_redrawn():
    # phi = 0.52 at H/2a = 2.25 on 16a walls: the insertion drawn from seed 1 jams
    # (largest overlap 7e-3 a after the last stage); the next draw packs
    radii = np.ones(143)
    box = Box(16.0, 4.5, 16.0, "slab")
    with pytest.raises(ValueError, match="in each of 1 random insertions"):
        random_packing(radii, box, seed=1, attempts=1)
    pack = random_packing(radii, box, seed=1)
    assert pack.attempt >= 1
    assert pack.overlap_max == 0.0 and pack.gap_min > 0.0
    # the first draw is unchanged where it packs
    assert random_packing(radii, box, seed=0).attempt == 0
