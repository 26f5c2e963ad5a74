"""What a shear run records: the stress samples, the GSD frames, the checkpoints, the logs.

:class:`Sampling` gives a shear cell its logged scalars (:meth:`Sampling.sample`), its GSD
frame in the HOOMD schema (:meth:`Sampling.frame`) and its checkpoint state
(:meth:`Sampling.state`, :meth:`Sampling.restore`). The functions below write and read
the log-only frames of ``log.gsd`` and trim GSD files to a checkpoint.

``LOG_PREFIX``: the ``Frame.log`` keys of both files (GSD stores them as
``log/confsusp/<name>``). :func:`drag_stress_xy`: the stress of the one-body drags.
"""

from __future__ import annotations

import math
import os
import pathlib

import gsd.hoomd
import numpy as np

from hoomd_confsusp.models import Inertial

# Frame.log keys; GSD stores them as "log/confsusp/<name>".
LOG_PREFIX = "confsusp/"


class Sampling:
    """Samples, frames and checkpoints of a shear cell.

    Reads the cell's state, its forces, and for overdamped runs the split of the stress
    by cause (``OverdampedSolve._sample_velocities`` in :mod:`hoomd_confsusp.shear.solve`).
    """

    def sample(self) -> dict[str, float]:
        """The logged scalars at the current state."""
        t = self.time
        overdamped = not isinstance(self.spec.integrator, Inertial)
        if overdamped:
            # velocities of the current configuration (the last solve was a step ago)
            self.velocities, self.omegas, w_driven = self._sample_velocities(t)
        ev = self.evaluate(self.velocities, self.omegas, t, gap_rate=self.gap_rate)
        V = self.cell.stress_volume
        area = self.spec.Lx * self.spec.Lz
        y_mid = None if self.spec.bulk else 0.5 * sum(self.cell.y_surfaces)
        drag_xy, drag_zy = (drag_stress_xy(self.positions[:, 1], ev.force_drag[:, k], V, y_mid,
                                           self.cell.box.Ly) for k in (0, 2))  # fmt: skip
        s_h = -ev.virial_hydro / V
        s_c = -ev.virial_contact / V
        out = {
            "time": t,
            "step": float(self.step),
            "strain": self.strain(t),
            "strain_rate": self.strain_rate(t),
            "wall_displacement": self.wall_displacements(t)[1] - self.wall_displacements(t)[0],
            "stress_xy_hydro": float(s_h[1, 0]),
            "stress_xy_contact": float(s_c[1, 0]),
            "stress_xy_drag": drag_xy,
            "normal_stress_yy_hydro": float(s_h[1, 1]),
            "normal_stress_yy_contact": float(s_c[1, 1]),
            "pressure_hydro": -float(np.trace(s_h)) / 3.0,
            "pressure_contact": -float(np.trace(s_c)) / 3.0,
            "wall_force_bottom_x": float(ev.wall_force_bottom[0]) / area,
            "wall_force_bottom_y": float(ev.wall_force_bottom[1]) / area,
            "wall_force_top_x": float(ev.wall_force_top[0]) / area,
            "wall_force_top_y": float(ev.wall_force_top[1]) / area,
            "drag_force_x": float(ev.force_drag[:, 0].sum()) / area,
            # the transverse components (z, y): the response across an x drive, and the
            # second column of the in-plane viscosity tensor for other directions
            "stress_zy_hydro": float(s_h[1, 2]),
            "stress_zy_contact": float(s_c[1, 2]),
            "stress_zy_drag": drag_zy,
            "wall_force_bottom_z": float(ev.wall_force_bottom[2]) / area,
            "wall_force_top_z": float(ev.wall_force_top[2]) / area,
            "drag_force_z": float(ev.force_drag[:, 2].sum()) / area,
            "overlap_mean": ev.overlap_sum / ev.n_contacts if ev.n_contacts else 0.0,
            "overlap_max": ev.overlap_max,
            "contacts": float(ev.n_contacts),
        }
        # the seed's particle stress: the volume-averaged pair virial, hydrodynamic + contact
        out["stress_xy"] = out["stress_xy_hydro"] + out["stress_xy_contact"]
        if overdamped:
            # the other split (LF_DEM's): contacts with the lubrication stress of the motion
            # they drive, and the lubrication stress of the motion the imposed flow drives
            for c, k in (("x", 0), ("z", 2)):
                driven = float(-w_driven[1, k] / V)
                out[f"stress_{c}y_hydro_contact_driven"] = driven
                out[f"stress_{c}y_contact_total"] = out[f"stress_{c}y_contact"] + driven
                out[f"stress_{c}y_hydro_flow_driven"] = out[f"stress_{c}y_hydro"] - driven
        out["stress_xy_wall"] = 0.5 * (out["wall_force_top_x"] - out["wall_force_bottom_x"])
        out["stress_zy"] = out["stress_zy_hydro"] + out["stress_zy_contact"]
        if not self.spec.bulk:
            # the mean outward push of the suspension on the walls per area, Q / A (the
            # normal stress a load must balance), and the gap
            out["normal_stress_walls"] = 0.5 * (out["wall_force_bottom_y"]
                                                - out["wall_force_top_y"])  # fmt: skip
            out["gap_H"] = float(self.cell.H)
        if self.load is not None:
            out["normal_load"] = self.load.at(t)
            out["gap_rate"] = self.gap_rate
        out["stress_zy_wall"] = 0.5 * (out["wall_force_top_z"] - out["wall_force_bottom_z"])
        return out

    def frame(self, log: dict[str, float]) -> gsd.hoomd.Frame:
        """A GSD frame (HOOMD schema) of the current state with the given log entries."""
        c = self.cell
        box = self.box_at(self.time)
        pos = [self.positions]
        typeid = [c.typeid]
        diam = [2 * self.radii]
        vel = [self.velocities]
        # HOOMD schema: angmom = 2 q x (0, I w) with q the identity orientation here
        inertia = 0.4 * self._frame_mass() * self.radii**2
        moment = [np.repeat(inertia[:, None], 3, 1)]
        angmom = [np.column_stack([np.zeros(self.n), 2.0 * inertia[:, None] * self.omegas])]
        offsets = self.wall_offsets(self.time)
        wv = self.wall_velocities(self.time)
        for side, wall in enumerate(c.walls):
            pos.append(wall.positions(offsets[side]))
            typeid.append(np.full(wall.n, c.types.index(wall.type_name), dtype=np.int32))
            diam.append(np.full(wall.n, 2 * wall.radius))
            vel.append(np.tile(wv[side] * self.direction
                               + np.array([0.0, (side - 0.5) * self.gap_rate, 0.0]),
                               (wall.n, 1)))  # fmt: skip
            angmom.append(np.zeros((wall.n, 4)))
            moment.append(np.zeros((wall.n, 3)))
        pos = np.vstack(pos)
        L = np.array([box.Lx, box.Ly + (0 if box.kind == "lees_edwards" else 2.0), box.Lz])
        image = np.zeros_like(pos, dtype=np.int32)
        # a Lees-Edwards frame is a tilted box (xy = x_offset / Ly): wrap x along it
        tilt = box.x_offset / box.Ly if box.kind == "lees_edwards" else 0.0
        for ax in (0, 2):
            shear = tilt * pos[:, 1] if ax == 0 else 0.0
            image[:, ax] = np.floor((pos[:, ax] - shear) / L[ax] + 0.5).astype(np.int32)
            pos[:, ax] -= image[:, ax] * L[ax]
        f = gsd.hoomd.Frame()
        f.configuration.step = self.step
        f.configuration.box = [L[0], L[1], L[2], box.x_offset / box.Ly if box.kind ==
                               "lees_edwards" else 0.0, 0.0, 0.0]  # fmt: skip
        f.particles.N = len(pos)
        f.particles.types = list(c.types)
        f.particles.typeid = np.concatenate(typeid)
        f.particles.position = pos.astype(np.float32)
        f.particles.diameter = np.concatenate(diam).astype(np.float32)
        f.particles.velocity = np.vstack(vel).astype(np.float32)
        f.particles.image = image
        f.particles.orientation = np.tile([1.0, 0, 0, 0], (len(pos), 1)).astype(np.float32)
        f.particles.angmom = np.vstack(angmom).astype(np.float32)
        f.particles.moment_inertia = np.vstack(moment).astype(np.float32)
        f.particles.mass = np.concatenate(
            [self._frame_mass()] + [np.zeros(w.n) for w in c.walls]
        ).astype(np.float32)
        y0, y1 = c.y_surfaces if not self.spec.bulk else (-box.Ly / 2, box.Ly / 2)
        f.log = {LOG_PREFIX + k: np.array([v], dtype=np.float64) for k, v in log.items()}
        f.log[LOG_PREFIX + "wall_bottom_y"] = np.array([y0])
        f.log[LOG_PREFIX + "wall_top_y"] = np.array([y1])
        return f

    def _frame_mass(self) -> np.ndarray:
        """Masses written to GSD: the inertial ones, else those of unit density."""
        if hasattr(self, "mass"):
            return self.mass
        return 4.0 / 3.0 * math.pi * self.radii**3

    def state(self) -> dict[str, np.ndarray]:
        """Everything needed to continue the integration exactly."""
        return {
            "time": np.array(self.time), "step": np.array(self.step),
            "positions": self.positions, "velocities": self.velocities,
            "omegas": self.omegas, "nonaffine": self.nonaffine,
            "gap_H": np.array(self.cell.H), "gap_rate": np.array(self.gap_rate),
        }  # fmt: skip

    def restore(self, st) -> None:
        """Inverse of :meth:`state`."""
        self.time = float(st["time"])
        self.step = int(st["step"])
        if not math.isfinite(self.time) or self.step < 0:
            raise ValueError("checkpoint: time or step is not valid")
        for name in ("positions", "velocities", "omegas", "nonaffine"):
            arr = np.array(st[name], dtype=np.float64)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"checkpoint: {name} contains NaN or infinity")
            if arr.shape != getattr(self, name).shape:
                raise ValueError(f"checkpoint: {name} has shape {arr.shape}, expected "
                                 f"{getattr(self, name).shape}; the run folder belongs to "
                                 "another state point")  # fmt: skip
            setattr(self, name, arr)
        if self.load is not None:
            if "gap_H" not in st:
                raise ValueError("checkpoint: no gap_H for a load-controlled gap")
            self.set_gap(float(st["gap_H"]))
            self.gap_rate = float(st["gap_rate"])
        self.refresh_neighbors()
        self._factor.reset()
        if hasattr(self, "_force"):
            del self._force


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
