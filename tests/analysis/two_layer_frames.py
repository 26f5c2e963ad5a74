"""Small frames of two sharp layers: too few spheres for one frame's peak test."""

import numpy as np

from hoomd_confsusp.analysis.frames import from_arrays


def two_layer_frames(n_frames: int = 8, seed: int = 3) -> list:
    """``n_frames`` configurations of 30 spheres (diameter 2) in two layers at y = -1, +1.

    Walls at y = -2 and +2, a 12 x 12 wall; the layers' spread is 0.02.
    """
    rng = np.random.default_rng(seed)
    confs = []
    for _ in range(n_frames):
        y = np.concatenate([np.full(15, -1.0), np.full(15, 1.0)]) + rng.normal(0, 0.02, 30)
        pos = np.column_stack([rng.uniform(-6, 6, 30), y, rng.uniform(-6, 6, 30)])
        confs.append(from_arrays(pos, (12.0, 4.0, 12.0), diameters=2.0,
                                 wall_bottom_y=-2.0, wall_top_y=2.0))  # fmt: skip
    return confs
