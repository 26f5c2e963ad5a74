"""What a shear run records: the stress samples, the GSD frames and the log files.

``LOG_PREFIX``: the ``Frame.log`` keys of both files (GSD stores them as
``log/confsusp/<name>``). :func:`drag_stress_xy`: the stress of the one-body drags.
"""

from __future__ import annotations

import os
import pathlib

import gsd.hoomd
import numpy as np

# Frame.log keys; GSD stores them as "log/confsusp/<name>".
LOG_PREFIX = "confsusp/"


def drag_stress_xy(y, drag_x, volume: float, y_mid: float | None, Ly: float) -> float:
    r"""Shear stress of the one-body drags D (the virial of the mean-field solvent's forces).

    Confined cell (walls normal to y), with y measured from the mid-plane between the
    planes the wall virial refers to:

    .. math::

        \sigma^{drag}_{xy} = -\frac{1}{V} \sum_i (y_i - y_{mid})\, D_{i,x}

    so that force balance of every sphere gives ``stress_xy_wall = stress_xy +
    stress_xy_drag`` exactly (the walls then carry ``sum_i D_i``, which makes the origin
    matter: it must be the mid-plane). Bulk Lees-Edwards box: the virial about the
    boundary plane ``Y0``, ``-(1/V) sum_i ((y_i - Y0) mod Ly) D_i,x``, depends on where
    that plane lies, because a sphere that crosses it changes the sum by ``Ly D_i,x``; a
    rigid translation only moves the plane. Averaged over ``Y0`` in ``[0, Ly)`` (each
    ``(y_i - Y0) mod Ly`` averages to ``Ly/2``) it is translation invariant:

    .. math::

        \sigma^{drag}_{xy} = -\frac{L_y}{2V} \sum_i D_{i,x}
                            = -\frac{1}{2 L_x L_z} \sum_i D_{i,x},

    which vanishes where the drags balance (overdamped: ``sum_i D_i = -sum`` of the pair
    forces ``= 0``): in a periodic box the pair virial already carries the work the drags
    dissipate.

    Args:
        y: (N,) y of the sphere centres [a].
        drag_x: (N,) x components of the one-body drags D_i [eta_f a^2 gammadot_0].
        volume: the stress volume V [a^3].
        y_mid: y of the mid-plane between the walls [a]; ``None`` for a Lees-Edwards box.
        Ly: the box length along y [a] (used for the Lees-Edwards box).

    Returns:
        sigma_xy of the drags [eta_f gammadot_0].
    """
    drag_x = np.asarray(drag_x, float)
    if y_mid is None:
        return float(-Ly * np.sum(drag_x) / (2.0 * volume))
    return float(-np.sum((np.asarray(y, float) - y_mid) * drag_x) / volume)


def _read_log(path: pathlib.Path, count: int | None = None) -> dict[str, np.ndarray]:
    if not path.exists():
        return {}
    data = gsd.hoomd.read_log(str(path))
    prefix = "log/" + LOG_PREFIX
    out = {k[len(prefix) :]: np.asarray(v).ravel() for k, v in data.items()
           if k.startswith(prefix)}  # fmt: skip
    if count is not None:
        out = {k: v[:count] for k, v in out.items()}
    return out


def _gsd_length(path: pathlib.Path) -> int:
    """Number of frames in a GSD file (0 if it does not exist)."""
    if not path.exists():
        return 0
    try:
        with gsd.hoomd.open(str(path), "r") as f:
            return len(f)
    except Exception as err:  # gsd raises several types for a damaged file
        raise ValueError(f"{path}: unreadable GSD file ({err}); move the folder aside") from None


def _truncate_gsd(path: pathlib.Path, count: int) -> None:
    """Keep the first ``count`` frames of a GSD file (atomically)."""
    if not path.exists():
        return
    with gsd.hoomd.open(str(path), "r") as f:
        if len(f) <= count:
            return
        frames = [f[k] for k in range(count)]
    tmp = path.with_name(f".{path.name}.truncate")
    with gsd.hoomd.open(str(tmp), "w") as out:
        for fr in frames:
            out.append(fr)
    os.replace(tmp, path)


def _log_frame(step: int, log: dict[str, float]) -> gsd.hoomd.Frame:
    f = gsd.hoomd.Frame()
    f.configuration.step = step
    f.log = {LOG_PREFIX + k: np.array([v], dtype=np.float64) for k, v in log.items()}
    return f
