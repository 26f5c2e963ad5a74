"""``confsusp import-tracks`` and ``confsusp strain``: experimental tracks and the effective strain.

``confsusp import-tracks tracks.csv --pixel-size 0.2 0.2 0.135 --frame-interval 0.05
--diameter 2 --out traj.gsd`` reads tracked coordinates (trackpy's columns ``x``, ``y``,
``z`` in pixels, ``frame`` and optionally ``particle``), finds the walls from the
histogram of the gradient coordinate unless ``--walls`` gives them, and writes a GSD
trajectory that ``confsusp analyze`` and ``confsusp strain`` read unchanged
(:mod:`hoomd_confsusp.experiment`). ``--out`` is replaced atomically, and only when the
input is accepted.

``confsusp strain traj.gsd`` prints the effective strain amplitude and phase of the whole
gap, the imposed strain, the slip at each wall and the effective strain rate
(:mod:`hoomd_confsusp.analysis.strain`); ``--out strain.json`` also writes the per-layer
values and the velocity profile; ``--update-summary`` adds the result to the
``summary.json`` of a shear-engine run beside the trajectory.

Errors (missing columns, NaN, non-positive units, a file that is not CSV, walls that do
not bracket the particles, frame times that do not increase, too few frames) exit with
status 2 and one line saying what to change.
"""

from __future__ import annotations

import math
import os
import sys


def _column_map(items) -> dict:
    out = {}
    for item in items or []:
        old, sep, new = item.partition("=")
        if not sep or not old or not new:
            raise ValueError(f"--column expects NAME=STANDARD (e.g. xc=x), got {item!r}")
        out[old] = new
    return out


def add_parser(subparsers) -> None:
    """Register the ``import-tracks`` and ``strain`` subcommands."""
    p = subparsers.add_parser(
        "import-tracks",
        help="tracked confocal coordinates (trackpy DataFrame saved as CSV) to a GSD trajectory",
        description="Read tracked particle coordinates (columns x, y, z [pixels], frame, "
        "optional particle) with the units given, find or take the walls, and write a "
        "HOOMD-schema GSD trajectory for confsusp analyze / confsusp strain.",
    )
    p.add_argument("tracks", help="CSV file with a header row: x,y,z,frame[,particle]")
    p.add_argument("--out", required=True, help="GSD file to write (replaced atomically)")
    p.add_argument("--pixel-size", type=float, nargs="+", required=True, metavar="UM",
                   help="micrometres per pixel: one value, or three for x y z")  # fmt: skip
    p.add_argument("--frame-interval", type=float, required=True, help="time between frames [s]")
    p.add_argument("--diameter", type=float, required=True, help="particle diameter [um]")
    p.add_argument("--walls", type=float, nargs=2, metavar=("BOTTOM", "TOP"), default=None,
                   help="plate positions along the gradient column [um] (default: found from "
                   "the histogram)")  # fmt: skip
    p.add_argument("--flow", default="x", choices=("x", "y", "z"),
                   help="column along the flow (default x)")  # fmt: skip
    p.add_argument("--gradient", default="z", choices=("x", "y", "z"),
                   help="column normal to the plates (default z, the optical axis)")  # fmt: skip
    p.add_argument("--column", action="append", metavar="NAME=STANDARD",
                   help="rename a column of the file (repeatable), e.g. --column xc=x")  # fmt: skip
    p.add_argument("--strain-amplitude", type=float, default=None,
                   help="imposed (plate) strain amplitude gamma0, for the slip")  # fmt: skip
    p.add_argument("--frequency", type=float, default=None, help="drive frequency [Hz]")
    p.add_argument("--phase", type=float, default=0.0,
                   help="phase of the plate displacement at t = 0 [rad] (default 0)")  # fmt: skip
    p.add_argument("--moving", default="top", choices=("top", "bottom", "both"),
                   help="which plate moves (default top)")  # fmt: skip
    p.add_argument("--field-of-view", type=float, nargs=2, metavar=("L_FLOW", "L_VORT"),
                   default=None, help="field of view [um] (default: the centres' range plus "
                   "a diameter)")  # fmt: skip
    p.add_argument("--search-range", type=float, default=None,
                   help="trackpy.link search range [um] for tables without a particle "
                   "column (default half a diameter)")  # fmt: skip
    p.add_argument("--memory", type=int, default=0, help="trackpy.link memory [frames]")
    p.set_defaults(func=run_import)

    s = subparsers.add_parser(
        "strain",
        help="effective strain, velocity profile and wall slip of a GSD trajectory",
        description="Effective strain amplitude and phase (whole gap and per layer), the "
        "slip at each wall and the effective strain rate, from particle displacements "
        "between frames.",
    )
    s.add_argument("trajectory", help="GSD file (from the shear engine or import-tracks)")
    s.add_argument(
        "--frames",
        default=None,
        help="frames: 'start:stop:step', 'last:N' or an index (default all)",
    )
    s.add_argument("--frequency", type=float, default=None,
                   help="drive frequency in cycles per time unit of the trajectory "
                   "(default: from the file or the run's spec.json)")  # fmt: skip
    s.add_argument("--strain-amplitude", type=float, default=None,
                   help="imposed strain amplitude, where the file does not give the walls' "
                   "motion")  # fmt: skip
    s.add_argument(
        "--bin-width",
        type=float,
        default=None,
        help="velocity-profile bin width [length unit] (default d/4)",
    )
    s.add_argument("--out", default=None, help="write the full result as JSON here")
    s.add_argument("--update-summary", action="store_true",
                   help="add the result to the summary.json beside the trajectory (a shear "
                   "run's analysed cycles unless --frames)")  # fmt: skip
    s.set_defaults(func=run_strain)


def run_import(args) -> int:
    """Run ``confsusp import-tracks``."""
    from hoomd_confsusp.experiment import read_tracks

    if args.gradient == args.flow:
        raise ValueError("--flow and --gradient must name different columns")
    tracks = read_tracks(
        args.tracks,
        pixel_size=args.pixel_size,
        frame_interval=args.frame_interval,
        diameter=args.diameter,
        walls=args.walls,
        flow=args.flow,
        gradient=args.gradient,
        columns=_column_map(args.column),
        strain_amplitude=args.strain_amplitude,
        frequency=args.frequency,
        phase=args.phase,
        moving=args.moving,
        field_of_view=args.field_of_view,
        search_range=args.search_range,
        memory=args.memory,
    )
    tracks.write_gsd(args.out)
    a = tracks.length_unit_um
    n = [len(p) for p in tracks.positions]
    lo = tracks.origin_um[1] - 0.5 * tracks.gap * a
    print(
        f"wrote {args.out}: {tracks.n_frames} frames, {min(n)} to {max(n)} particles per frame, "
        f"gap H = {tracks.gap * a:.4g} um (H/2a = {tracks.gap / 2:.3g}), walls "
        f"{'found from the histogram' if tracks.wall_source == 'histogram' else 'given'} at "
        f"{lo:.4g} and {lo + tracks.gap * a:.4g} um; length unit a = {a:g} um"
    )
    return 0


def run_strain(args) -> int:
    """Run ``confsusp strain``."""
    from hoomd_confsusp.analysis import strain
    from hoomd_confsusp.io import atomic_write_json

    omega = None
    if args.frequency is not None:
        if not (math.isfinite(args.frequency) and args.frequency > 0):
            raise ValueError(f"--frequency must be a positive number, got {args.frequency}")
        omega = 2 * math.pi * args.frequency
    if args.bin_width is not None and not (math.isfinite(args.bin_width) and args.bin_width > 0):
        raise ValueError(f"--bin-width must be a positive length, got {args.bin_width}")
    frames = args.frames
    if frames is None and args.update_summary:
        frames = strain.run_frames(args.trajectory)
    result = strain.effective_strain(args.trajectory, frames=frames, omega=omega,
                                     gamma0=args.strain_amplitude,
                                     bin_width=args.bin_width)  # fmt: skip
    print(strain.strain_report(result))
    if args.out:
        atomic_write_json(args.out, {"schema": "hoomd_confsusp.strain/1",
                                     "trajectory": os.path.abspath(args.trajectory),
                                     **result.to_dict()})  # fmt: skip
        print(f"wrote {args.out}")
    if args.update_summary:
        path = strain.update_run_summary(args.trajectory, result)
        print(f"updated {path}")
    sys.stdout.flush()
    return 0
