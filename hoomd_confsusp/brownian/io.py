"""Output of Brownian runs: GSD frames (HOOMD schema), checkpoints and ``summary.json``.

Layout of an output directory:

* ``trajectory.gsd``: one frame per output interval (frame 0 = the start). Types name
  the species (``"A"`` = large, ``"B"`` = small); diameters are written in every frame
  (the box and hence nothing else changes them, but readers need them explicitly);
  positions are wrapped, ``particles/image`` counts the periodic crossings, and
  ``particles/velocity`` is the mean velocity over the interval that ended at the frame
  (displacement / interval; the instantaneous Brownian velocity does not exist). Logged
  scalars live under ``log/confsusp/`` (see :data:`LOG_KEYS`); they are averages over
  the interval unless the name says otherwise. With a reservoir, N changes from frame to
  frame (the GSD schema allows it); ``log/particles/confsusp/tag`` holds each sphere's
  identity, unique over the run, and the :data:`RESERVOIR_LOG_KEYS` are logged.
* ``checkpoint.npz``: the float64 state after the last completed interval (positions,
  images, unwrapped displacement, time, strain, box lengths, interval index), replaced
  atomically; a resumed run continues from it and draws the same noise.
* ``summary.json``: the protocol, the run status and the averaged results.

Every file is written to a temporary name and moved into place with ``os.replace``; GSD
frames are appended and flushed one at a time.
"""

from __future__ import annotations

import json
import os

import numpy as np

from hoomd_confsusp.io import atomic_write_text, json_safe

#: Names logged in every frame under ``log/confsusp/`` and their meaning (units of
#: :mod:`hoomd_confsusp.brownian.integrator`).
LOG_KEYS = {
    "time": "time at the frame [tau_D]",
    "strain": "imposed strain gamma at the frame",
    "shear_rate": "imposed shear rate dgamma/dt at the frame [1/tau_D]",
    "stage": "0 compress, 1 equilibrate, 2 shear (-1: initial frame)",
    "phi": "volume fraction at the frame",
    "stress_hard_sphere": "interval mean sigma^HS (xx, xy, xz, yy, yz, zz) [kT/a^3]",
    "stress_xy_hard_sphere": "interval mean sigma^HS_xy [kT/a^3]",
    "stress_xy_hard_sphere_samples": "sub-interval means of sigma^HS_xy [kT/a^3]",
    "sample_time": "mid times of those sub-intervals [tau_D]",
    "pressure_hard_sphere": "interval mean virial pressure -tr(sigma^HS)/3 [kT/a^3]",
    "pressure_osmotic": "n kT + pressure_hard_sphere [kT/a^3]",
    "wall_force_bottom": "interval mean normal force per area on the bottom wall [kT/a^3]",
    "wall_force_top": "interval mean normal force per area on the top wall [kT/a^3]",
    "wall_bottom_y": "y of the bottom wall plane [a]",
    "wall_top_y": "y of the top wall plane [a]",
    "wall_displacement": "x displacement of the top wall relative to the bottom, gamma H [a]",
    "overlap_mean": "mean overlap corrected by the Heyes-Melrose rule [a]",
    "overlap_max": "largest overlap over a_i + a_j a free step created in the interval "
    "(before the Heyes-Melrose sweeps)",
    "overlaps_per_step": "pairs corrected per step",
    "overlap_residual": "largest overlap over a_i + a_j left in the frame's configuration",
    "sweeps_per_step": "mean Heyes-Melrose sweeps per step in the interval",
    "unconverged_steps": "steps of the interval whose last Heyes-Melrose sweep still found an "
    "overlap above overlap_tolerance (max_sweeps reached)",
}

#: Logged in addition with a reservoir (exchange counts are per interval).
RESERVOIR_LOG_KEYS = {
    "n_particles": "number of spheres at the frame",
    "n_mean": "interval mean number of spheres",
    "phi_mean": "interval mean volume fraction (solid volume / Lx H Lz)",
    "insert_attempts": "grand-canonical insertion attempts in the interval",
    "insert_accepted": "accepted insertions in the interval",
    "delete_attempts": "deletion attempts in the interval",
    "delete_accepted": "accepted deletions in the interval",
}

#: The exchange counters of :data:`RESERVOIR_LOG_KEYS`.
EXCHANGE_COUNTS = ("insert_attempts", "insert_accepted", "delete_attempts", "delete_accepted")

STAGE_CODES = {"initial": -1, "compress": 0, "equilibrate": 1, "shear": 2}


def write_json(path: str, doc: dict) -> None:
    """Atomically write a JSON document (NaN and inf become null)."""
    atomic_write_text(path, json.dumps(json_safe(doc), indent=1, allow_nan=False) + "\n")


def save_checkpoint(path: str, **arrays) -> None:
    """Atomically write a ``.npz`` checkpoint."""
    tmp = f"{path}.tmp{os.getpid()}.npz"
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def load_checkpoint(path: str) -> dict | None:
    """Read a checkpoint written by :func:`save_checkpoint`, or None if absent."""
    if not os.path.exists(path):
        return None
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def make_frame(step: int, lengths, x_offset: float, positions, images, velocities, radii,
               type_names, typeid, log: dict, tags=None):  # fmt: skip
    """A ``gsd.hoomd.Frame`` in the HOOMD schema.

    A Lees-Edwards box is written as HOOMD's sheared box (tilt xy = x_offset / Ly); a
    slab is an orthorhombic box with Ly = H and the wall planes logged. ``tags``: the
    spheres' identities, logged per particle as ``particles/confsusp/tag``.
    """
    import gsd.hoomd

    f = gsd.hoomd.Frame()
    Lx, Ly, Lz = lengths
    f.configuration.step = int(step)
    f.configuration.dimensions = 3
    f.configuration.box = [Lx, Ly, Lz, x_offset / Ly, 0.0, 0.0]
    n = len(radii)
    f.particles.N = n
    f.particles.types = list(type_names)
    f.particles.typeid = np.asarray(typeid, dtype=np.uint32)
    f.particles.diameter = (2.0 * np.asarray(radii)).astype(np.float32)
    f.particles.position = np.asarray(positions, dtype=np.float32)
    f.particles.image = np.asarray(images, dtype=np.int32)
    f.particles.velocity = np.asarray(velocities, dtype=np.float32)
    f.log = {
        f"confsusp/{k}": np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in log.items()
    }
    if tags is not None:
        f.log["particles/confsusp/tag"] = np.asarray(tags, dtype=np.int64)
    return f


def gsd_frame_count(path: str) -> int:
    """Number of readable frames in a GSD file (0 if absent)."""
    if not os.path.exists(path):
        return 0
    import gsd.hoomd

    with gsd.hoomd.open(path, "r") as t:
        return len(t)


def truncate_gsd(path: str, n_frames: int) -> None:
    """Keep the first ``n_frames`` frames of a GSD file (rewritten atomically)."""
    import gsd.hoomd

    tmp = f"{path}.tmp{os.getpid()}.gsd"
    with gsd.hoomd.open(path, "r") as src, gsd.hoomd.open(tmp, "w") as dst:
        for k in range(min(n_frames, len(src))):
            dst.append(src[k])
    os.replace(tmp, path)
