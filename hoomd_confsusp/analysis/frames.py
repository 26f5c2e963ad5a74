"""Reading confined-suspension configurations from GSD frames or numpy arrays.

Every analysis function in :mod:`hoomd_confsusp.analysis` accepts a
:class:`Configuration`, a ``gsd.hoomd.Frame``, or anything
:func:`as_configuration` understands. This module is the single place where
the project's GSD conventions (``docs/design.md`` section 5) are interpreted:

* the box is periodic in x (flow) and z (vorticity); the walls are normal to y
  (gradient). A box with tilt factors or a 2D box is not a slab and is refused;
* particle types name species; types whose name starts with ``"wall"`` are wall
  particles (``"wall_bottom"``, ``"wall_top"``, ...); every other type is a
  suspension species;
* diameters are read from the frame (``particles/diameter``);
* the wall surfaces are, in order of preference, the logged scalars
  ``log/confsusp/wall_bottom_y`` and ``log/confsusp/wall_top_y``, the wall
  particles (the surface is the outer face of the wall-particle layer:
  ``max(y + d/2)`` of the bottom wall, ``min(y - d/2)`` of the top wall), and
  last the box faces ``-Ly/2`` and ``+Ly/2`` (with a warning, because the box may
  be padded in y beyond the gap).

Lengths are in whatever unit the frame uses (the project's unit is the reference
radius ``a``). Heights ``h`` are measured from the bottom wall surface, so the
gap is ``H = wall_top_y - wall_bottom_y``.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field

import numpy as np

WALL_PREFIX = "wall"
LOG_WALL_BOTTOM = "confsusp/wall_bottom_y"
LOG_WALL_TOP = "confsusp/wall_top_y"


@dataclass
class Configuration:
    """One confined configuration: particles, box and wall planes.

    Attributes:
        positions: ``(N, 3)`` particle centres, suspension and wall particles.
        diameters: ``(N,)`` diameters (same length unit as positions).
        typeid: ``(N,)`` index into ``types``.
        types: particle type names.
        box: ``(Lx, Ly, Lz)``; x and z are periodic, y is bounded by the walls.
        wall_bottom_y: y of the bottom wall surface.
        wall_top_y: y of the top wall surface.
        wall_source: where the wall planes came from (``"log"``,
            ``"wall particles"``, ``"box"`` or ``"argument"``).
        step: the simulation step of the frame, if known.
        contact_pairs: optional ``(M, 2)`` suspension-particle index pairs
            whose interaction is dominated by repulsion (read from
            ``log/confsusp/contact_pairs`` when present).
    """

    positions: np.ndarray
    diameters: np.ndarray
    typeid: np.ndarray
    types: tuple[str, ...]
    box: tuple[float, float, float]
    wall_bottom_y: float
    wall_top_y: float
    wall_source: str = "argument"
    step: int | None = None
    contact_pairs: np.ndarray | None = None
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def is_wall_type(self) -> np.ndarray:
        """Boolean per type: True for wall types (name starts with ``wall``)."""
        return np.array([t.lower().startswith(WALL_PREFIX) for t in self.types], dtype=bool)

    @property
    def wall_mask(self) -> np.ndarray:
        """Boolean per particle: True for wall particles."""
        return self.is_wall_type[self.typeid]

    @property
    def suspension_mask(self) -> np.ndarray:
        """Boolean per particle: True for suspension (non-wall) particles."""
        return ~self.wall_mask

    @property
    def suspension_index(self) -> np.ndarray:
        """Indices (into the full frame) of the suspension particles."""
        if "sidx" not in self._cache:
            self._cache["sidx"] = np.flatnonzero(self.suspension_mask)
        return self._cache["sidx"]

    @property
    def n_suspension(self) -> int:
        """Number of suspension particles."""
        return int(self.suspension_index.size)

    @property
    def species(self) -> tuple[str, ...]:
        """Names of the suspension species present in the frame."""
        present = np.unique(self.typeid[self.suspension_index])
        return tuple(self.types[i] for i in present)

    @property
    def gap(self) -> float:
        """Wall-to-wall gap ``H = wall_top_y - wall_bottom_y``."""
        return float(self.wall_top_y - self.wall_bottom_y)

    @property
    def area(self) -> float:
        """Wall area ``Lx * Lz``."""
        return float(self.box[0] * self.box[2])

    @property
    def reference_diameter(self) -> float:
        """Diameter of the largest suspension species, the analysis length scale."""
        return float(self.diameters[self.suspension_index].max())

    def suspension_positions(self) -> np.ndarray:
        """``(n, 3)`` suspension positions with x, z wrapped into ``[-L/2, L/2)``."""
        if "spos" not in self._cache:
            p = self.positions[self.suspension_index].astype(np.float64, copy=True)
            for axis in (0, 2):
                L = self.box[axis]
                p[:, axis] = p[:, axis] - L * np.floor(p[:, axis] / L + 0.5)
            self._cache["spos"] = p
        return self._cache["spos"]

    def heights(self) -> np.ndarray:
        """Heights of suspension centres above the bottom wall surface."""
        return self.suspension_positions()[:, 1] - self.wall_bottom_y

    def suspension_diameters(self) -> np.ndarray:
        """Diameters of the suspension particles."""
        return self.diameters[self.suspension_index]

    def suspension_types(self) -> np.ndarray:
        """Type names (numpy array of str) of the suspension particles."""
        return np.asarray(self.types, dtype=object)[self.typeid[self.suspension_index]]


def _check_array(name: str, value, shape_tail: tuple[int, ...], n: int | None, dtype=float):
    arr = np.asarray(value, dtype=dtype)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(N" + "".join(f", {s}" for s in shape_tail) + ")"
        raise ValueError(
            f"{name} must have shape {want}, got {arr.shape}; pass one row per particle"
        )
    if n is not None and arr.shape[0] != n:
        raise ValueError(
            f"{name} has {arr.shape[0]} entries but there are {n} particles; "
            "give one value per particle"
        )
    if np.issubdtype(arr.dtype, np.floating) and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values; remove or fix those particles")
    return arr


def _walls_from_particles(pos, diam, wall_mask, types, typeid):
    wy = pos[wall_mask, 1]
    wd = diam[wall_mask]
    names = np.asarray(types, dtype=object)[typeid[wall_mask]]
    lower = np.array([str(t).lower() for t in names])
    bottom = np.char.find(lower.astype(str), "bottom") >= 0
    top = np.char.find(lower.astype(str), "top") >= 0
    if not (bottom.any() and top.any()):
        mid = 0.5 * (wy.min() + wy.max())
        bottom = wy < mid
        top = ~bottom
    if not (bottom.any() and top.any()):
        raise ValueError(
            "wall particles were found at only one height, so the two walls cannot be told "
            "apart; name the types 'wall_bottom' and 'wall_top' or pass wall_bottom_y/wall_top_y"
        )
    return float(np.max(wy[bottom] + 0.5 * wd[bottom])), float(np.min(wy[top] - 0.5 * wd[top]))


def from_arrays(
    positions,
    box,
    diameters=None,
    typeid=None,
    types=None,
    wall_bottom_y: float | None = None,
    wall_top_y: float | None = None,
    step: int | None = None,
    contact_pairs=None,
) -> Configuration:
    """Build a :class:`Configuration` from numpy arrays.

    Args:
        positions: ``(N, 3)`` centres (x flow, y gradient, z vorticity).
        box: ``(Lx, Ly, Lz)`` or a GSD box ``(Lx, Ly, Lz, xy, xz, yz)`` whose tilts
            must be zero.
        diameters: ``(N,)`` diameters, or a scalar for all particles. Required
            (there is no silent default).
        typeid: ``(N,)`` type indices; default all zero.
        types: type names; default ``("A",)``. Names starting with ``wall``
            mark wall particles.
        wall_bottom_y: bottom wall surface; inferred if None (see module doc).
        wall_top_y: top wall surface; inferred if None.
        step: optional step number.
        contact_pairs: optional ``(M, 2)`` pairs of *suspension* indices that count
            as repulsion-dominated contacts (overrides the gap criterion).

    Returns:
        The validated configuration.

    Raises:
        ValueError: for wrong shapes, NaN, non-slab boxes, missing diameters,
            no suspension particles or walls that do not enclose the particles.
    """
    pos = _check_array("positions", positions, (3,), None)
    n = pos.shape[0]
    if n == 0:
        raise ValueError(
            "the configuration has no particles; give at least one suspension particle"
        )
    b = np.asarray(box, dtype=float).ravel()
    if b.size not in (3, 6) or not np.all(np.isfinite(b)):
        raise ValueError(f"box must be (Lx, Ly, Lz) or (Lx, Ly, Lz, xy, xz, yz), got {box!r}")
    if b.size == 6 and np.any(np.abs(b[3:]) > 1e-12):
        raise ValueError(
            "the box has nonzero tilt factors (a Lees-Edwards or triclinic box), so it is not a "
            "wall-bounded slab; analyse a confined frame (walls normal to y) instead"
        )
    if np.any(b[:3] <= 0):
        raise ValueError(
            f"box lengths must all be positive (a 3D slab), got {tuple(b[:3])}; a 2D box is "
            "not a confined cell"
        )
    if diameters is None:
        raise ValueError(
            "no particle diameters were given; write particles/diameter in every GSD frame "
            "(HOOMD 4+ does not by default) or pass diameters="
        )
    d = np.asarray(diameters, dtype=float)
    if d.ndim == 0:
        d = np.full(n, float(d))
    d = _check_array("diameters", d, (), n)
    if np.any(d <= 0):
        raise ValueError("diameters must be positive; check particles/diameter")
    if types is None:
        types = ("A",)
    types = tuple(str(t) for t in types)
    if typeid is None:
        tid = np.zeros(n, dtype=np.int64)
    else:
        tid = _check_array("typeid", typeid, (), n, np.int64)
    if tid.size and (tid.min() < 0 or tid.max() >= len(types)):
        raise ValueError(f"typeid values must lie in [0, {len(types)}); check typeid and types")
    is_wall_type = np.array([t.lower().startswith(WALL_PREFIX) for t in types], dtype=bool)
    wall_mask = is_wall_type[tid]
    if wall_mask.all():
        raise ValueError(
            "no suspension particles: every particle has a wall type (name starting with "
            f"'wall'); types are {types}"
        )
    source = "argument"
    if wall_bottom_y is None or wall_top_y is None:
        if wall_mask.any():
            wb, wt = _walls_from_particles(pos, d, wall_mask, types, tid)
            source = "wall particles"
        else:
            wb, wt = -0.5 * b[1], 0.5 * b[1]
            source = "box"
            warnings.warn(
                "no wall positions logged and no wall particles: taking the walls at the box "
                "faces y = -Ly/2, +Ly/2; if the box is padded in y pass wall_bottom_y/wall_top_y "
                "(or log confsusp/wall_bottom_y and confsusp/wall_top_y)",
                stacklevel=3,
            )
        wall_bottom_y = wb if wall_bottom_y is None else wall_bottom_y
        wall_top_y = wt if wall_top_y is None else wall_top_y
    wall_bottom_y, wall_top_y = float(wall_bottom_y), float(wall_top_y)
    if not (np.isfinite(wall_bottom_y) and np.isfinite(wall_top_y)) or wall_top_y <= wall_bottom_y:
        raise ValueError(
            "wall planes must satisfy wall_bottom_y < wall_top_y, got "
            f"{wall_bottom_y}, {wall_top_y}"
        )
    sy = pos[~wall_mask, 1]
    sr = 0.5 * d[~wall_mask]
    slack = 0.5 * sr.max()
    if sy.min() < wall_bottom_y - slack or sy.max() > wall_top_y + slack:
        raise ValueError(
            f"suspension particles lie outside the walls (y from {sy.min():.4g} to {sy.max():.4g}, "
            f"walls at {wall_bottom_y:.4g} and {wall_top_y:.4g}, from {source}); pass the correct "
            "wall_bottom_y/wall_top_y"
        )
    if contact_pairs is not None:
        cp = np.asarray(contact_pairs, dtype=np.int64)
        if cp.ndim != 2 or cp.shape[1] != 2:
            raise ValueError("contact_pairs must have shape (M, 2)")
        ns = int((~wall_mask).sum())
        if cp.size and (cp.min() < 0 or cp.max() >= ns):
            raise ValueError(
                "contact_pairs must index suspension particles (0 <= i < n_suspension)"
            )
        contact_pairs = cp
    return Configuration(
        positions=pos,
        diameters=d,
        typeid=tid,
        types=types,
        box=(float(b[0]), float(b[1]), float(b[2])),
        wall_bottom_y=wall_bottom_y,
        wall_top_y=wall_top_y,
        wall_source=source,
        step=step,
        contact_pairs=contact_pairs,
    )


def _log_scalar(log: dict, key: str) -> float | None:
    if key not in log:
        return None
    v = np.asarray(log[key], dtype=float).ravel()
    if v.size == 0 or not np.isfinite(v[0]):
        return None
    return float(v[0])


def from_frame(frame, **overrides) -> Configuration:
    """Build a :class:`Configuration` from a ``gsd.hoomd.Frame``.

    Args:
        frame: a HOOMD-schema GSD frame.
        **overrides: keyword arguments of :func:`from_arrays` that replace what
            the frame holds (for example ``wall_bottom_y``).

    Returns:
        The validated configuration.
    """
    p = frame.particles
    if p.position is None or p.N == 0:
        raise ValueError("the GSD frame has no particles (particles/position is empty)")
    log = getattr(frame, "log", None) or {}
    kw = dict(
        positions=p.position,
        box=frame.configuration.box if frame.configuration.box is not None else None,
        diameters=p.diameter,
        typeid=p.typeid if p.typeid is not None else None,
        types=p.types if p.types is not None else None,
        wall_bottom_y=_log_scalar(log, LOG_WALL_BOTTOM),
        wall_top_y=_log_scalar(log, LOG_WALL_TOP),
        step=int(frame.configuration.step) if frame.configuration.step is not None else None,
        contact_pairs=log.get("confsusp/contact_pairs"),
    )
    if kw["box"] is None:
        raise ValueError("the GSD frame has no configuration/box")
    kw.update(overrides)
    logged = kw["wall_bottom_y"] is not None and kw["wall_top_y"] is not None
    conf = from_arrays(**kw)
    if logged and "wall_bottom_y" not in overrides:
        conf.wall_source = "log"
    return conf


def frame_geometry(frame) -> tuple[str, str]:
    """Whether a GSD frame holds a wall-bounded slab or a bulk (triply periodic) cell.

    The project's conventions (module notes): slabs have untilted boxes and walls made
    of particles (types ``wall*``) or logged wall planes; bulk frames, from the shear
    engine or the Brownian engine, are written as HOOMD's sheared box (tilt
    ``xy = x_offset / Ly``, the Lees-Edwards offset) and have no wall particles. In
    order:

    1. a box tilt ``xy != 0``: bulk (Lees-Edwards);
    2. wall particles: slab;
    3. logged wall planes: slab, unless they are the box faces ``-Ly/2, +Ly/2`` and a
       suspension sphere reaches through one by more than half its radius (centre
       within ``a_i / 2`` of the face): the shear engine logs a bulk frame's box faces
       as its wall planes, and a sphere cannot overlap a wall that far;
    4. neither wall particles nor logged planes: bulk (periodic), not a slab with walls
       at the box faces.

    Args:
        frame: a HOOMD-schema ``gsd.hoomd.Frame``.

    Returns:
        ``(geometry, reason)``: ``"slab"`` or ``"bulk"`` and a short phrase saying why.

    Raises:
        ValueError: tilts ``xz`` or ``yz`` (neither a slab nor a Lees-Edwards cell), or
            a frame without a box.
    """
    box = frame.configuration.box
    if box is None:
        raise ValueError("the GSD frame has no configuration/box")
    b = np.asarray(box, dtype=float).ravel()
    if b.size < 6:
        b = np.concatenate([b, np.zeros(6 - b.size)])
    if np.any(np.abs(b[4:6]) > 1e-12):
        raise ValueError(
            f"box: tilts xz = {b[4]:g}, yz = {b[5]:g} are neither a slab nor a Lees-Edwards "
            "cell (only xy may be non-zero)"
        )
    if abs(b[3]) > 1e-12:
        return "bulk", f"tilted box (Lees-Edwards, xy = {b[3]:.6g})"
    p = frame.particles
    types = tuple(str(t) for t in (p.types if p.types is not None else ("A",)))
    tid = np.zeros(p.N, int) if p.typeid is None else np.asarray(p.typeid, int)
    is_wall = np.array([t.lower().startswith(WALL_PREFIX) for t in types], bool)
    if p.N and np.any(is_wall[tid]):
        return "slab", "wall particles in the frame"
    log = getattr(frame, "log", None) or {}
    wb, wt = _log_scalar(log, LOG_WALL_BOTTOM), _log_scalar(log, LOG_WALL_TOP)
    if wb is None or wt is None:
        return "bulk", "periodic box without wall particles or logged wall planes"
    ly = b[1]
    at_faces = abs(wb + 0.5 * ly) <= 1e-6 * ly and abs(wt - 0.5 * ly) <= 1e-6 * ly
    if at_faces and p.N and p.diameter is not None and p.position is not None:
        y = np.asarray(p.position, float)[:, 1]
        r = 0.5 * np.broadcast_to(np.asarray(p.diameter, float), (p.N,))
        through = np.minimum(y - wb, wt - y) < 0.5 * r
        if np.any(through):
            return "bulk", (
                f"logged wall planes at the box faces, crossed by {int(through.sum())} "
                "spheres (a bulk frame's box faces)"
            )
    return "slab", "logged wall planes"


def as_configuration(system, **overrides) -> Configuration:
    """Return a :class:`Configuration` for ``system``.

    Args:
        system: a :class:`Configuration` (returned as is), a ``gsd.hoomd.Frame``,
            or a tuple ``(positions, box)`` / ``(positions, box, diameters)``.
        **overrides: passed to :func:`from_frame` / :func:`from_arrays`.
    """
    if isinstance(system, Configuration):
        return system
    if hasattr(system, "particles") and hasattr(system, "configuration"):
        return from_frame(system, **overrides)
    if isinstance(system, tuple) and len(system) in (2, 3):
        args = dict(zip(("positions", "box", "diameters"), system, strict=False))
        args.update(overrides)
        return from_arrays(**args)
    raise ValueError(
        f"cannot analyse an object of type {type(system).__name__}; pass a gsd.hoomd.Frame, a "
        "Configuration, or (positions, box, diameters)"
    )


def open_trajectory(path):
    """Open a GSD file for reading and check it holds frames with diameters.

    Args:
        path: GSD file name.

    Returns:
        The open ``gsd.hoomd.HOOMDTrajectory`` (close it when done).

    Raises:
        ValueError: if the file is missing, not GSD, corrupt or empty.

    Warns:
        UserWarning: if frame 0 stores no diameters (GSD omits chunks equal to
            the default, diameter 1.0, so such a file is valid but ambiguous).
    """
    import gsd.hoomd

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ValueError(f"trajectory file {path!r} does not exist; give the path of a .gsd file")
    try:
        traj = gsd.hoomd.open(path, mode="r")
    except Exception as err:  # gsd raises RuntimeError / OSError for bad files
        raise ValueError(f"{path!r} is not a readable GSD file ({err}); check the file") from err
    try:
        n = len(traj)
    except Exception as err:
        traj.close()
        raise ValueError(f"{path!r} is corrupt ({err}); re-write the trajectory") from err
    if n == 0:
        traj.close()
        raise ValueError(f"{path!r} holds no frames; write at least one frame")
    if not traj.file.chunk_exists(frame=0, name="particles/diameter"):
        warnings.warn(
            f"{path!r} stores no particles/diameter, so GSD's default diameter 1.0 applies to "
            "every particle; that is right only if all spheres have diameter 1 in the frame's "
            "unit (the project's unit is the radius a, where d = 2): write the diameters or pass "
            "diameters= to the reader",
            stacklevel=2,
        )
    _fill_late_log_keys(traj)
    return traj


def _fill_late_log_keys(traj) -> None:
    """Let frames read that lack a log quantity which only later frames hold.

    gsd gives a frame without a log chunk the value of frame 0, and raises KeyError where
    frame 0 lacks it too: a run resumed by a newer version that logs one more quantity
    (e.g. ``stress_zy_hydro``) leaves such a file. Those frames get NaN for it (not
    logged then) instead.
    """
    import numpy as np

    try:
        first = traj[0]
        initial = traj._initial_frame  # gsd's cache of frame 0, which it falls back to
    except (AttributeError, KeyError, IndexError):
        return
    if initial is None:
        return
    for name in traj.file.find_matching_chunk_names("log/"):
        key = name[4:]
        if key not in initial.log:
            initial.log[key] = np.array([np.nan])
    del first


def read_frame(path, index: int = -1, **overrides) -> Configuration:
    """Read one frame of a GSD file as a :class:`Configuration`.

    Args:
        path: GSD file name.
        index: frame index (negative counts from the end).
        **overrides: passed to :func:`from_frame`.
    """
    traj = open_trajectory(path)
    try:
        n = len(traj)
        if not -n <= index < n:
            raise ValueError(f"frame {index} does not exist; the file has {n} frames")
        try:
            frame = traj[index]
        except Exception as err:
            raise ValueError(f"frame {index} of {path!r} cannot be read ({err})") from err
        return from_frame(frame, **overrides)
    finally:
        traj.close()


def padded_freud_box(positions: np.ndarray, box, r_max: float):
    """Return a fully periodic freud box and shifted points for a slab query.

    freud's neighbour queries need every axis periodic. The slab is periodic in
    x and z only, so the box is padded in y to ``Ly' = (y_max - y_min) + 2 r_max
    + 1`` (in the frame's length unit) and the points are centred in it; no pair
    closer than ``r_max`` can then form through the artificial y image.

    Args:
        positions: ``(n, 3)`` points.
        box: ``(Lx, Ly, Lz)``.
        r_max: the largest query distance that will be used.

    Returns:
        ``(freud.box.Box, points)`` with points as float32-safe float64 copies.
    """
    import freud

    pts = np.array(positions, dtype=np.float64, copy=True)
    lx, lz = float(box[0]), float(box[2])
    if r_max >= 0.5 * min(lx, lz):
        raise ValueError(
            f"query range {r_max:.4g} is not below half the periodic box (Lx={lx:.4g}, "
            f"Lz={lz:.4g}); lower r_max or analyse a larger box"
        )
    ymin, ymax = float(pts[:, 1].min()), float(pts[:, 1].max())
    ly = (ymax - ymin) + 2.0 * r_max + 1.0
    pts[:, 1] -= 0.5 * (ymin + ymax)
    pts[:, 0] -= lx * np.floor(pts[:, 0] / lx + 0.5)
    pts[:, 2] -= lz * np.floor(pts[:, 2] / lz + 0.5)
    return freud.box.Box(Lx=lx, Ly=ly, Lz=lz), pts


def layer_freud_box(positions: np.ndarray, box):
    """Return a 2D freud box of the x-z plane and the in-plane points.

    The layer's (x, z) coordinates become freud's (x, y) with a zero third
    coordinate, in a 2D box ``Lx * Lz`` periodic in both directions.
    """
    import freud

    lx, lz = float(box[0]), float(box[2])
    pts = np.zeros((len(positions), 3))
    pts[:, 0] = positions[:, 0] - lx * np.floor(positions[:, 0] / lx + 0.5)
    pts[:, 1] = positions[:, 2] - lz * np.floor(positions[:, 2] / lz + 0.5)
    return freud.box.Box(Lx=lx, Ly=lz, is2D=True), pts
