r"""Tracked confocal coordinates in, the project's frames and analysis out.

An experiment featured with the Crocker-Grier algorithm (``trackpy.locate``) and linked
(``trackpy.link``) gives a table of particle centres per frame. :func:`read_tracks` reads
such a table (a ``pandas.DataFrame`` or a CSV file with columns ``x``, ``y``, ``z``,
``frame`` and optionally ``particle``), converts it with the units the caller states
(pixel sizes in micrometres per pixel, the frame interval in seconds, the particle
diameter in micrometres) into the project's frame, and finds the walls from the
histogram of the gradient coordinate unless they are given. :meth:`Tracks.write_gsd`
writes a HOOMD-schema GSD trajectory, so that ``confsusp analyze`` and
``confsusp strain`` run on experimental data unchanged; ``confsusp import-tracks`` does
both from the command line.

Conventions (``docs/experiment.md``):

* *Axes.* The caller names the column along the flow (default ``x``) and the one along the
  velocity gradient, i.e. normal to the plates (default ``z``, the optical axis of a
  confocal stack taken through the gap). The project's frame has x along the flow, y along
  the gradient (walls normal to y) and z along the vorticity; the vorticity column's sign
  is chosen so that the frame stays right-handed.
* *Lengths* are written in units of the particle radius ``a = diameter / 2`` (the project's
  unit, so ``d = 2``; ``log/confsusp/length_unit_um`` holds ``a`` in micrometres), with the
  origin at the middle of the gap (y) and of the field of view (x, z).
* *Times* are ``frame * frame_interval`` seconds (``log/confsusp/time``); the drive
  frequency ``f`` [Hz] gives ``omega = 2 pi f`` [rad/s] (``log/confsusp/omega``).
* *Walls.* Given as ``(bottom, top)`` gradient coordinates in micrometres (the column's
  pixel coordinate times its pixel size), or found from the histogram: the plates lie one
  radius beyond the outermost significant peaks (the contact layers), found with the
  layering peak test of :func:`~hoomd_confsusp.analysis.layering.find_layer_peaks` on the
  histogram of all frames in bins of ``0.0675 d`` (the seed's 0.135 um for 2 um spheres);
  each peak's position is refined to the vertex of the parabola through its bin and the
  two neighbours (the mode: a contact layer is one-sided, sharp at the plate and with a
  tail into the gap, so its mean would lie off the contact position).
* *Box.* The field of view along x and z (default: the range of the centres over all frames
  plus one diameter, since trackpy finds no centre closer than a radius to an image edge)
  and ``Ly = H + d``. The analysis treats x and z as periodic, which a field of view is
  not: neighbour-based measures (psi_6, contacts, g(r)) see spurious neighbours across its
  edges; the density profile, xi and the layers do not depend on it.
* *Identities.* trackpy's ``particle`` column (``log/confsusp/particle_id``); a table
  without it is linked with ``trackpy.link`` (search range default half a diameter).
* *The plates' motion* (for the slip): either the strain amplitude ``gamma0``, frequency,
  phase and which plate moves (plate displacement ``gamma0 H sin(omega t + phase)``), or
  per-frame plate displacements; written as ``log/confsusp/wall_bottom_x`` and
  ``log/confsusp/wall_top_x``.

Every error is a ``ValueError`` that says what to change; a GSD file is written to a
temporary file and moved into place, so an existing file is never left half written.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass

import numpy as np

from hoomd_confsusp.analysis import strain as _strain
from hoomd_confsusp.analysis.frames import (
    LOG_WALL_BOTTOM,
    LOG_WALL_TOP,
    Configuration,
    from_arrays,
)
from hoomd_confsusp.analysis.layering import find_layer_peaks
from hoomd_confsusp.analysis.profiles import SEED_BIN_WIDTH

#: Columns every table must have (after ``columns=`` renaming).
REQUIRED_COLUMNS = ("x", "y", "z", "frame")
#: The identity column trackpy's linking writes.
ID_COLUMN = "particle"
#: Log key of the length unit (the radius a) in micrometres.
LOG_LENGTH_UNIT = "confsusp/length_unit_um"
#: Log key of the source's frame number.
LOG_FRAME = "confsusp/frame"
MOVING = ("top", "bottom", "both")


@dataclass
class Tracks:
    """Tracked coordinates in the project's frame (lengths in units of the radius a).

    Attributes:
        times: ``(n_frames,)`` frame times [s].
        frame_numbers: the source's frame numbers.
        ids: per frame, particle identities.
        positions: per frame, ``(n, 3)`` centres (x flow, y gradient, z vorticity) [a].
        box: ``(Lx, Ly, Lz)`` [a].
        wall_bottom_y: bottom wall plane [a] (``-H/2``).
        wall_top_y: top wall plane [a] (``+H/2``).
        wall_source: ``"given"`` or ``"histogram"``.
        length_unit_um: the radius a [um].
        omega: angular frequency of the drive [rad/s], or None.
        gamma0: imposed (plate) strain amplitude, or None.
        wall_x: ``(n_frames, 2)`` plate displacements along the flow [a], or None.
        wall_motion: how ``wall_x`` was given.
        axes: the source columns of the project's x, y, z and the sign of z.
        origin_um: the source coordinates [um] of the project's origin.
    """

    times: np.ndarray
    frame_numbers: np.ndarray
    ids: list
    positions: list
    box: tuple
    wall_bottom_y: float
    wall_top_y: float
    wall_source: str
    length_unit_um: float
    omega: float | None = None
    gamma0: float | None = None
    wall_x: np.ndarray | None = None
    wall_motion: str = "unknown"
    axes: tuple = ("x", "z", "y", -1)
    origin_um: tuple = (0.0, 0.0, 0.0)

    #: sphere diameter in the length unit a
    diameter: float = 2.0

    @property
    def gap(self) -> float:
        """Wall-to-wall gap H [a]."""
        return float(self.wall_top_y - self.wall_bottom_y)

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(len(self.times))

    def configurations(self) -> list[Configuration]:
        """Every frame as a :class:`~hoomd_confsusp.analysis.frames.Configuration`."""
        return [
            from_arrays(
                p,
                self.box,
                diameters=self.diameter,
                wall_bottom_y=self.wall_bottom_y,
                wall_top_y=self.wall_top_y,
                step=int(f),
            )  # fmt: skip
            for p, f in zip(self.positions, self.frame_numbers, strict=True)
        ]

    def tracked_frames(self) -> _strain.TrackedFrames:
        """The input of :func:`~hoomd_confsusp.analysis.strain.effective_strain`."""
        return _strain.TrackedFrames(
            times=self.times, configurations=self.configurations(), ids=list(self.ids),
            x=[p[:, 0] for p in self.positions], periodic=False, wall_x=self.wall_x,
            omega=self.omega, gamma0=self.gamma0,
            wall_source=self.wall_motion if self.wall_x is not None else "unknown",
        )  # fmt: skip

    def to_frames(self) -> list:
        """The frames as ``gsd.hoomd.Frame`` objects (HOOMD schema, one type ``A``)."""
        import gsd.hoomd

        out = []
        for k, (p, pid) in enumerate(zip(self.positions, self.ids, strict=True)):
            f = gsd.hoomd.Frame()
            f.configuration.step = int(self.frame_numbers[k])
            f.configuration.box = [float(self.box[0]), float(self.box[1]), float(self.box[2]),
                                   0.0, 0.0, 0.0]  # fmt: skip
            f.particles.N = int(len(p))
            f.particles.types = ["A"]
            f.particles.typeid = np.zeros(len(p), dtype=np.uint32)
            f.particles.position = np.asarray(p, dtype=np.float32)
            f.particles.diameter = np.full(len(p), self.diameter, dtype=np.float32)
            log = {
                LOG_WALL_BOTTOM: [self.wall_bottom_y],
                LOG_WALL_TOP: [self.wall_top_y],
                _strain.LOG_TIME: [float(self.times[k])],
                _strain.LOG_OPEN: [1.0],
                LOG_LENGTH_UNIT: [self.length_unit_um],
                LOG_FRAME: [float(self.frame_numbers[k])],
            }
            if self.omega is not None:
                log[_strain.LOG_OMEGA] = [self.omega]
            if self.gamma0 is not None:
                log[_strain.LOG_STRAIN_AMPLITUDE] = [self.gamma0]
            if self.wall_x is not None:
                log[_strain.LOG_WALL_BOTTOM_X] = [float(self.wall_x[k, 0])]
                log[_strain.LOG_WALL_TOP_X] = [float(self.wall_x[k, 1])]
            f.log = {key: np.asarray(v, dtype=np.float64) for key, v in log.items()}
            f.log[_strain.LOG_PARTICLE_ID] = np.asarray(pid, dtype=np.int64)
            out.append(f)
        return out

    def write_gsd(self, path) -> str:
        """Write the trajectory to ``path`` atomically (temporary file, then rename).

        Returns:
            The path written.

        Raises:
            ValueError: if the folder does not exist.
        """
        import gsd.hoomd

        path = os.fspath(path)
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ValueError(f"the folder {folder!r} does not exist; create it or choose --out")
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.", suffix=".gsd")
        os.close(fd)
        try:
            with gsd.hoomd.open(tmp, mode="w") as traj:
                for f in self.to_frames():
                    traj.append(f)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path


# ----------------------------------------------------------------------------------------
# input checks


def _three(name: str, value, columns=("x", "y", "z")) -> dict:
    """A positive length per coordinate column from a scalar, a triple or a dict."""
    if isinstance(value, dict):
        missing = [c for c in columns if c not in value]
        if missing:
            raise ValueError(f"{name}: give a value for the columns {missing} as well")
        vals = [value[c] for c in columns]
    else:
        arr = np.atleast_1d(np.asarray(value, dtype=object))
        if arr.size == 1:
            vals = [arr[0]] * 3
        elif arr.size == 3:
            vals = list(arr)
        else:
            raise ValueError(
                f"{name}: give one value or three (for x, y, z), got {arr.size}; e.g. "
                "--pixel-size 0.2 0.2 0.135"
            )
    out = {}
    for c, v in zip(columns, vals, strict=True):
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: the value for {c} is {v!r}, not a number") from None
        if not (np.isfinite(f) and f > 0):
            raise ValueError(
                f"{name}: the value for {c} is {v!r}; it must be a positive number of "
                "micrometres per pixel"
            )
        out[c] = f
    return out


def _positive(name: str, value, unit: str) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number [{unit}], got {value!r}") from None
    if not (np.isfinite(f) and f > 0):
        raise ValueError(f"{name} must be a positive number [{unit}], got {value!r}")
    return f


def read_table(source, columns: dict | None = None):
    """The tracks as a DataFrame: from a DataFrame or a CSV file, with columns renamed.

    Args:
        source: a ``pandas.DataFrame`` (e.g. trackpy's output) or a CSV file name.
        columns: renaming ``{name in the table: standard name}`` (e.g. ``{"xc": "x"}``).

    Raises:
        ValueError: if pandas is missing, the file does not exist or is not a CSV table.
    """
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover (pandas comes with trackpy)
        raise ValueError(
            "reading tracks needs pandas: pip install 'hoomd-confsusp[experiment]'"
        ) from None
    if isinstance(source, pd.DataFrame):
        df = source.copy()
    elif isinstance(source, (str, bytes)) or hasattr(source, "__fspath__"):
        path = os.fspath(source)
        if not os.path.isfile(path):
            raise ValueError(f"the tracks file {path!r} does not exist; give a CSV file")
        try:
            df = pd.read_csv(path)
        except (UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
            raise ValueError(
                f"{path!r} is not a CSV table ({type(err).__name__}: {str(err).splitlines()[0]}); "
                "give a comma-separated file with a header row x,y,z,frame[,particle]"
            ) from None
    else:
        raise ValueError(
            f"tracks must be a pandas DataFrame or a CSV file name, got {type(source).__name__}"
        )
    if columns:
        unknown = [k for k in columns if k not in df.columns]
        if unknown:
            raise ValueError(
                f"columns to rename {unknown} are not in the table (it has "
                f"{list(map(str, df.columns))})"
            )
        df = df.rename(columns=dict(columns))
    # trackpy may keep 'frame' as the index, beside or instead of the column
    keep = df.index.name is not None and df.index.name not in df.columns
    df = df.reset_index(drop=not keep)
    return df


def _check_table(df, need_id: bool):
    have = [str(c) for c in df.columns]
    missing = [c for c in REQUIRED_COLUMNS if c not in have]
    if missing:
        raise ValueError(
            f"the tracks lack the column(s) {', '.join(missing)} (they have "
            f"{', '.join(have) or 'none'}); rename yours with columns={{'yours': 'x', ...}} "
            "(confsusp import-tracks --column yours=x)"
        )
    cols = list(REQUIRED_COLUMNS) + ([ID_COLUMN] if need_id and ID_COLUMN in have else [])
    vals = {}
    for c in cols:
        try:
            v = np.asarray(df[c], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"column {c!r} holds values that are not numbers") from None
        bad = ~np.isfinite(v)
        if bad.any():
            rows = np.flatnonzero(bad)
            raise ValueError(
                f"column {c!r} has {rows.size} NaN or infinite value(s) (first at row "
                f"{int(rows[0])}); drop those rows (df.dropna(subset=[{c!r}])) or fill them"
            )
        vals[c] = v
    if len(df) == 0:
        raise ValueError("the tracks table has no rows")
    fr = vals["frame"]
    if np.any(fr != np.round(fr)) or np.any(fr < 0):
        raise ValueError(
            "column 'frame' must hold non-negative whole frame numbers; renumber the frames"
        )
    if ID_COLUMN in vals:
        pid = vals[ID_COLUMN]
        if np.any(pid != np.round(pid)):
            raise ValueError(f"column {ID_COLUMN!r} must hold whole particle identities")
    return vals


def find_walls(gradient, diameter: float, bin_width: float | None = None, n_sigma: float = 5.0):
    """Wall planes from the histogram of gradient coordinates (module conventions).

    Args:
        gradient: gradient coordinates of the centres, all frames [any length unit].
        diameter: particle diameter (same unit).
        bin_width: histogram bin (default ``0.0675 diameter``).
        n_sigma: significance of a peak (Poisson sigmas).

    Returns:
        ``(bottom, top, peaks)``: the planes one radius beyond the outermost significant
        peaks, and the refined peak positions.

    Raises:
        ValueError: if no significant peak stands out (the gap cannot be found).
    """
    g = np.asarray(gradient, dtype=float)
    bw = SEED_BIN_WIDTH * diameter if bin_width is None else bin_width
    lo, hi = g.min() - 0.5 * diameter, g.max() + 0.5 * diameter
    n = max(1, int(np.ceil((hi - lo) / bw)))
    counts, edges = np.histogram(g, bins=n, range=(lo, lo + n * bw))
    idx, _, _ = find_layer_peaks(counts, bw, diameter, n_sigma=n_sigma)
    if idx.size == 0:
        raise ValueError(
            f"cannot find the walls from the histogram of the {g.size} gradient coordinates: "
            "no layer peak stands out (too few particles, or no contact layer); give the "
            "walls (walls=(bottom, top) in um, confsusp import-tracks --walls BOTTOM TOP)"
        )
    refined = []
    for k in idx:
        # the vertex of the parabola through the peak bin and its neighbours (the mode:
        # a contact layer is one-sided, so its mean lies off the contact position)
        c = counts[max(k - 1, 0) : k + 2].astype(float)
        shift = 0.0
        if k > 0 and k < counts.size - 1:
            curv = c[0] - 2 * c[1] + c[2]
            shift = float(np.clip(0.5 * (c[0] - c[2]) / curv, -0.5, 0.5)) if curv < 0 else 0.0
        refined.append(0.5 * (edges[k] + edges[k + 1]) + shift * bw)
    refined = np.array(refined)
    return float(refined[0] - 0.5 * diameter), float(refined[-1] + 0.5 * diameter), refined


def _link(df_um, search_range_um: float, memory: int):
    try:
        import trackpy as tp
    except ImportError:
        raise ValueError(
            "the tracks have no 'particle' column and trackpy is not installed to link "
            "them: pip install 'hoomd-confsusp[experiment]' (or link them yourself with "
            "trackpy.link and keep its 'particle' column)"
        ) from None
    tp.quiet()
    try:
        with warnings.catch_warnings():
            # trackpy 0.7 calls pandas APIs that pandas 3 deprecates
            warnings.simplefilter("ignore", DeprecationWarning)
            warnings.simplefilter("ignore", FutureWarning)
            linked = tp.link(df_um, search_range_um, pos_columns=["x", "y", "z"],
                             t_column="frame", memory=int(memory))  # fmt: skip
    except Exception as err:  # noqa: BLE001 (trackpy's subnet errors and others)
        raise ValueError(
            f"trackpy.link failed ({type(err).__name__}: {err}); lower --search-range or "
            "link the tracks yourself"
        ) from None
    return np.asarray(linked[ID_COLUMN], dtype=np.int64), linked


def read_tracks(
    source,
    pixel_size,
    frame_interval: float,
    diameter: float,
    *,
    walls=None,
    flow: str = "x",
    gradient: str = "z",
    columns: dict | None = None,
    strain_amplitude: float | None = None,
    frequency: float | None = None,
    phase: float = 0.0,
    moving: str = "top",
    wall_displacement=None,
    field_of_view=None,
    search_range: float | None = None,
    memory: int = 0,
) -> Tracks:
    """Read tracked coordinates (trackpy DataFrame or CSV) into the project's frame.

    Args:
        source: a ``pandas.DataFrame`` or a CSV file with columns ``x``, ``y``, ``z``
            [pixels], ``frame`` (whole numbers) and optionally ``particle`` (identity).
            Rows need not be sorted.
        pixel_size: micrometres per pixel: one number, three (for x, y, z), or a dict.
        frame_interval: time between frames [s].
        diameter: particle diameter [um].
        walls: ``(bottom, top)`` gradient coordinates of the plates [um]; default found
            from the histogram (:func:`find_walls`).
        flow: the column along the flow.
        gradient: the column along the velocity gradient (normal to the plates).
        columns: renaming of the table's columns to the standard names.
        strain_amplitude: imposed (plate) strain amplitude gamma0 (for the slip).
        frequency: drive frequency [Hz]; sets omega = 2 pi f.
        phase: phase of the plate displacement at t = 0 [rad]: ``gamma0 H sin(omega t +
            phase)``.
        moving: which plate moves, ``"top"``, ``"bottom"`` or ``"both"`` (each by half).
        wall_displacement: per-frame plate displacements along the flow [um], shape
            ``(n_frames, 2)`` (bottom, top), in frame order; overrides the imposed motion.
        field_of_view: ``(L_flow, L_vorticity)`` [um]; default the centres' range plus a
            diameter.
        search_range: trackpy.link search range [um] when the table has no ``particle``
            column (default half a diameter).
        memory: trackpy.link memory [frames].

    Returns:
        :class:`Tracks`.

    Raises:
        ValueError: for a file that is not a CSV table, missing columns, NaN, non-integer
            frames, a particle twice in one frame, non-positive units, walls that do not
            bracket the particles, or a gap that cannot be found.
    """
    px = _three("pixel_size", pixel_size)
    dt = _positive("frame_interval", frame_interval, "s")
    d_um = _positive("diameter", diameter, "um")
    cols = ("x", "y", "z")
    if flow not in cols or gradient not in cols or flow == gradient:
        raise ValueError(
            f"flow and gradient must be two different columns of x, y, z, got {flow!r} and "
            f"{gradient!r}"
        )
    if moving not in MOVING:
        raise ValueError(f"moving must be one of {', '.join(MOVING)}, got {moving!r}")
    omega = None if frequency is None else 2 * np.pi * _positive("frequency", frequency, "Hz")
    gamma0 = (
        None if strain_amplitude is None else _positive("strain_amplitude", strain_amplitude, "")
    )
    phase = float(phase)
    if not np.isfinite(phase):
        raise ValueError(f"phase must be a finite angle [rad], got {phase}")
    df = read_table(source, columns)
    vals = _check_table(df, need_id=True)
    um = {c: vals[c] * px[c] for c in cols}
    frame = vals["frame"].astype(np.int64)
    if ID_COLUMN in vals:
        pid = vals[ID_COLUMN].astype(np.int64)
    elif np.unique(frame).size == 1:
        pid = np.arange(frame.size, dtype=np.int64)
    else:
        import pandas as pd

        sr = 0.5 * d_um if search_range is None else _positive("search_range", search_range, "um")
        tab = pd.DataFrame({"x": um["x"], "y": um["y"], "z": um["z"], "frame": frame,
                            "row": np.arange(frame.size)})  # fmt: skip
        ids, linked = _link(tab, sr, memory)
        order = np.asarray(linked["row"], dtype=np.int64)
        pid = np.empty(frame.size, dtype=np.int64)
        pid[order] = ids
    key = frame * (int(pid.max()) - int(pid.min()) + 1) + (pid - pid.min())
    uniq, counts = np.unique(key, return_counts=True)
    if np.any(counts > 1):
        k = uniq[counts > 1][0]
        i = int(np.flatnonzero(key == k)[0])
        raise ValueError(
            f"particle {int(pid[i])} appears {int(counts[counts > 1][0])} times in frame "
            f"{int(frame[i])}; each identity may occur once per frame (re-link the tracks)"
        )
    vort = [c for c in cols if c not in (flow, gradient)][0]
    e = {c: np.eye(3)[i] for i, c in enumerate(cols)}
    sign = int(np.sign(np.dot(np.cross(e[flow], e[gradient]), e[vort])))
    a_um = 0.5 * d_um
    g = um[gradient]
    if walls is None:
        wb, wt, _ = find_walls(g, d_um)
        source_walls = "histogram"
    else:
        w = np.asarray(walls, dtype=float).ravel()
        if w.size != 2 or not np.all(np.isfinite(w)):
            raise ValueError(f"walls must be two finite numbers (bottom, top) [um], got {walls!r}")
        wb, wt = float(w[0]), float(w[1])
        if wt <= wb:
            raise ValueError(f"walls: the top ({wt:g} um) must lie above the bottom ({wb:g} um)")
        source_walls = "given"
    # a sphere may overlap a plate by at most half its radius (featuring noise)
    slack = 0.5 * a_um
    below, above = g < wb + slack, g > wt - slack
    if below.any() or above.any():
        what = "the given walls" if source_walls == "given" else "the walls found"
        fix = (
            "give walls that enclose them"
            if source_walls == "given"
            else "remove the stray features or give the walls"
        )
        raise ValueError(
            f"{what} at {wb:.4g} and {wt:.4g} um do not bracket the particles: "
            f"{int(below.sum())} centre(s) lie closer than half a radius to (or beyond) the "
            f"bottom wall and {int(above.sum())} to the top one (gradient coordinates "
            f"{g.min():.4g} to {g.max():.4g} um); {fix} (walls=(bottom, top) in um, "
            "confsusp import-tracks --walls BOTTOM TOP)"
        )
    H_um = wt - wb
    if H_um < d_um * 0.5:
        raise ValueError(
            f"the gap found ({H_um:.3g} um) is narrower than half a diameter; give the walls"
        )
    fx, fz = um[flow], um[vort] * sign
    if field_of_view is None:
        Lx_um = np.ptp(fx) + d_um
        Lz_um = np.ptp(fz) + d_um
    else:
        fov = np.asarray(field_of_view, dtype=float).ravel()
        if fov.size != 2 or not np.all(np.isfinite(fov)) or np.any(fov <= 0):
            raise ValueError(
                f"field_of_view must be two positive lengths (flow, vorticity) [um], got "
                f"{field_of_view!r}"
            )
        Lx_um, Lz_um = float(fov[0]), float(fov[1])
        if np.ptp(fx) > Lx_um or np.ptp(fz) > Lz_um:
            raise ValueError(
                f"the centres span {np.ptp(fx):.4g} x {np.ptp(fz):.4g} um, more than the "
                f"field of view {Lx_um:.4g} x {Lz_um:.4g} um; give a larger one"
            )
    origin = (0.5 * (fx.min() + fx.max()), 0.5 * (wb + wt), 0.5 * (fz.min() + fz.max()))
    P = np.column_stack([fx - origin[0], g - origin[1], fz - origin[2]]) / a_um
    frames = np.unique(frame)
    times = frames * dt
    order = np.argsort(frame, kind="stable")
    bounds = np.searchsorted(frame[order], frames)
    split = np.split(order, bounds[1:])
    positions = [P[s] for s in split]
    ids = [pid[s] for s in split]
    H = H_um / a_um
    wall_x, motion = None, "unknown"
    if wall_displacement is not None:
        wd = np.asarray(wall_displacement, dtype=float)
        if wd.shape != (frames.size, 2) or not np.all(np.isfinite(wd)):
            raise ValueError(
                f"wall_displacement must be finite with one (bottom, top) row per frame, shape "
                f"({frames.size}, 2) [um], got {wd.shape}"
            )
        wall_x, motion = wd / a_um, "given per frame"
    elif gamma0 is not None and omega is not None:
        u = gamma0 * H * np.sin(omega * times + phase)
        share = {"top": (0.0, 1.0), "bottom": (-1.0, 0.0), "both": (-0.5, 0.5)}[moving]
        wall_x = np.column_stack([share[0] * u, share[1] * u])
        motion = f"imposed: gamma0 = {gamma0:g}, {moving} plate moving, phase {phase:g} rad"
    pad = 2.0
    return Tracks(
        times=times.astype(float), frame_numbers=frames, ids=ids, positions=positions,
        box=(Lx_um / a_um, H + pad, Lz_um / a_um), wall_bottom_y=-0.5 * H, wall_top_y=0.5 * H,
        wall_source=source_walls, length_unit_um=a_um, omega=omega, gamma0=gamma0,
        wall_x=wall_x, wall_motion=motion, axes=(flow, gradient, vort, sign),
        origin_um=(float(origin[0]), float(origin[1]), float(origin[2])),
    )  # fmt: skip


def import_tracks(source, out, **kwargs) -> Tracks:
    """:func:`read_tracks` and :meth:`Tracks.write_gsd` in one call.

    Args:
        source: DataFrame or CSV file.
        out: GSD file to write (replaced atomically; untouched if the input is refused).
        **kwargs: the arguments of :func:`read_tracks`.
    """
    tracks = read_tracks(source, **kwargs)
    tracks.write_gsd(out)
    return tracks


# ----------------------------------------------------------------------------------------
# synthetic confocal stacks (for validating a featuring pipeline)


def render_stack(
    centres_px,
    shape,
    sigma_px,
    amplitude: float = 1.0,
    background: float = 0.05,
    noise: float = 0.02,
    rng=None,
) -> np.ndarray:
    """A synthetic confocal stack: a Gaussian spot per particle, background and noise.

    Each particle's image is the Gaussian point-spread function ``amplitude exp(-sum_k
    (r_k - c_k)^2 / (2 sigma_k^2))`` (a fluorescent core small against the PSF), on a
    uniform ``background`` with Gaussian noise of standard deviation ``noise``.

    Args:
        centres_px: ``(n, 3)`` centres in pixel coordinates ``(x, y, z)`` (trackpy's
            column order; the array axes are ``(z, y, x)``).
        shape: ``(nz, ny, nx)`` of the stack.
        sigma_px: PSF standard deviations ``(sx, sy, sz)`` [pixels].
        amplitude: peak intensity of a spot.
        background: uniform background.
        noise: standard deviation of the additive noise.
        rng: ``numpy.random.Generator`` (default seeded 0).

    Returns:
        ``float32`` array of ``shape``.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    c = np.asarray(centres_px, dtype=float)
    s = np.asarray(sigma_px, dtype=float).ravel()
    if s.size == 1:
        s = np.repeat(s, 3)
    img = np.full(tuple(int(v) for v in shape), float(background), dtype=np.float64)
    nz, ny, nx = img.shape
    half = np.ceil(4 * s).astype(int)
    for x, y, z in c:
        lo = [int(np.floor(v)) - h for v, h in zip((x, y, z), half, strict=True)]
        hi = [int(np.floor(v)) + h + 2 for v, h in zip((x, y, z), half, strict=True)]
        xs = np.arange(max(lo[0], 0), min(hi[0], nx))
        ys = np.arange(max(lo[1], 0), min(hi[1], ny))
        zs = np.arange(max(lo[2], 0), min(hi[2], nz))
        if not (xs.size and ys.size and zs.size):
            continue
        gx = np.exp(-0.5 * ((xs - x) / s[0]) ** 2)
        gy = np.exp(-0.5 * ((ys - y) / s[1]) ** 2)
        gz = np.exp(-0.5 * ((zs - z) / s[2]) ** 2)
        img[zs[0] : zs[-1] + 1, ys[0] : ys[-1] + 1, xs[0] : xs[-1] + 1] += (
            amplitude * gz[:, None, None] * gy[None, :, None] * gx[None, None, :]
        )
    if noise > 0:
        img += rng.normal(0.0, noise, img.shape)
    return img.astype(np.float32)
