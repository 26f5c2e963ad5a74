"""``confsusp stokesian``: Stokesian-dynamics viscosity of the frames of a GSD trajectory.

Each frame is evaluated as what it is (``--geometry auto``, see
:func:`hoomd_confsusp.analysis.frames.frame_geometry`): a slab between walls (wall
particles of the frame, or generated lattices at the logged wall planes), by
:func:`hoomd_confsusp.stokesian.evaluate.evaluate_configuration`, or a bulk periodic
cell (Lees-Edwards when the box is tilted), by
:func:`hoomd_confsusp.stokesian.evaluate.evaluate_bulk`; the per-frame line and the
JSON (``geometry``, ``geometry_reason``) say which.

Writes ``DIR/stokesian.json`` atomically: per frame ``eta_wall`` (slabs) and
``eta_stresslet``, the per-particle stresslets ``S_xy`` and, with
``--compare-lubrication-repulsion``, the lubrication-repulsion model's hydrodynamic
viscosity of the same frame; then the mean over frames and its standard error
``std / sqrt(n_frames)``. The file is rewritten after every frame, so an interrupted
run keeps what it finished. Solver failures (GMRES not converging, a refused
configuration) end the run with a one-line message and exit status 1.
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

from hoomd_confsusp.io import atomic_write_json

KEYS = ("eta_wall", "eta_stresslet", "eta_lubrication_repulsion")


def add_parser(subparsers) -> None:
    """Register the ``stokesian`` subcommand."""
    p = subparsers.add_parser(
        "stokesian",
        help="Stokesian-dynamics high-frequency viscosity of GSD frames (walls as particles)",
        description="High-frequency (hydrodynamic) viscosity of confined frames by Stokesian "
        "dynamics: RPY far field (Ewald) + exact two-body lubrication, walls as immobile "
        "particle layers.",
    )
    p.add_argument("trajectory", help="GSD file (HOOMD schema)")
    p.add_argument("--out", required=True, help="output directory (created if missing)")
    p.add_argument(
        "--frames",
        default="-1",
        help="frames: 'start:stop:step', 'last:N' or an index (default: last)",
    )
    p.add_argument(
        "--wall-radius",
        type=float,
        default=None,
        help="radius of generated wall particles for smooth walls "
        "(default: the largest suspension radius)",
    )
    p.add_argument(
        "--wall-spacing",
        type=float,
        default=None,
        help="lattice spacing of generated wall particles (default 2 * radius)",
    )
    p.add_argument("--wall-layers", type=int, default=1, help="layers per generated wall")
    p.add_argument(
        "--no-lubrication",
        action="store_true",
        help="far field only (no two-body lubrication correction)",
    )
    p.add_argument(
        "--compare-lubrication-repulsion",
        action="store_true",
        help="also the lubrication-repulsion model's hydrodynamic viscosity",
    )
    p.add_argument(
        "--method",
        choices=("auto", "dense", "matrix_free", "matrix_free_direct"),
        default="auto",
        help="solver: dense (exact inverse), matrix_free (spectral-Ewald far field + "
        "GMRES), matrix_free_direct (direct reciprocal sum); auto (default): the faster by "
        "a cost model fitted to measured CPU times (dense ~ N^2-N^3, matrix-free ~ N, N "
        "counting suspension and wall spheres): dense up to "
        "stokesian.evaluate.MATRIX_FREE_ABOVE (87) particles when its memory fits",
    )
    p.add_argument(
        "--max-dense-memory",
        type=float,
        default=None,
        metavar="GIB",
        help="refuse the dense solver when its memory estimate (suspension + wall "
        "particles) exceeds this many GiB or the available memory (default 4: "
        "stokesian.evaluate.DENSE_MEMORY_LIMIT_GIB)",
    )
    p.add_argument(
        "--zero-net-wall-force",
        action="store_true",
        help="let both walls translate together so that the net wall force vanishes "
        "(no periodic pressure gradient; three more right-hand sides per frame)",
    )
    p.add_argument(
        "--tol",
        type=float,
        default=None,
        help=(
            "Ewald accuracy (default: the method's own, 1e-10 dense, 1e-4 matrix-free: "
            "eta within 1e-4 of the dense path)"
        ),
    )
    p.add_argument(
        "--xi-min",
        type=float,
        default=1e-5,
        metavar="XI",
        help="contact regularisation: pairs closer than the reduced gap 2h/(a_i+a_j) = XI "
        "(touching and overlapping ones included) have their lubrication evaluated at XI "
        "(default 1e-5, the two-sphere table's innermost gap). The lubrication of such a "
        "pair grows like 1/XI, so frames with touching pairs depend on it: eta rises as XI "
        "falls, by 0.1-0.4 %% per decade (1e-6 to 1e-3) on equilibrated hard-sphere "
        "frames with ~0.15 regularised pairs per sphere and 8-9 %% per decade with ~2 per "
        "sphere (measured, bulk N = 100, phi 0.45-0.55); the count is in the JSON "
        "(regularised_pairs)",
    )
    p.add_argument(
        "--geometry",
        choices=("auto", "slab", "bulk"),
        default="auto",
        help="slab (walls) or bulk (periodic, Lees-Edwards when the box is tilted); auto "
        "(default): bulk for a tilted box or a frame without wall particles or logged "
        "wall planes, slab otherwise (analysis.frames.frame_geometry)",
    )
    p.set_defaults(func=run)


def summarise(frames: list[dict]) -> dict:
    """Mean and standard error over frames of each viscosity present."""
    out = {}
    for k in KEYS:
        v = np.array([f[k] for f in frames if f.get(k) is not None], float)
        if v.size:
            err = float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else None
            out[k] = {"mean": float(v.mean()), "stderr": err, "n_frames": int(v.size)}
    return out


def _read(path, index):
    """Frame ``index`` of the GSD file (a clear ValueError when unreadable)."""
    from hoomd_confsusp.analysis.frames import open_trajectory

    traj = open_trajectory(path)
    try:
        return traj[index]
    except Exception as err:
        raise ValueError(f"frame {index} of {path!r} cannot be read ({err})") from err
    finally:
        traj.close()


def _bulk_inputs(frame):
    """Positions, radii and Lees-Edwards box of a bulk frame (tilt xy = strain)."""
    from hoomd_confsusp import _validate
    from hoomd_confsusp.box import Box as ProjectBox

    b = np.asarray(frame.configuration.box, float).ravel()
    lx, ly, lz = b[:3]
    xy = b[3] if b.size > 3 else 0.0
    box = ProjectBox(lx, ly, lz, kind="lees_edwards", strain=xy)
    p = frame.particles
    if p.N == 0 or p.position is None:
        raise ValueError("the GSD frame has no particles (particles/position is empty)")
    if p.diameter is None:
        raise ValueError("no particle diameters: write particles/diameter in every GSD frame")
    x = _validate.as_vectors("particles/position", p.position)
    d = _validate.as_radii("particles/diameter", np.asarray(p.diameter, float), x.shape[0])
    return x, 0.5 * d, box


def _evaluate_frame(frame, geometry, args, max_dense):
    from hoomd_confsusp.analysis.frames import from_frame
    from hoomd_confsusp.stokesian.evaluate import evaluate_bulk, evaluate_configuration

    common = dict(
        lubrication=not args.no_lubrication,
        tol=args.tol,
        method=args.method,
        compare_lubrication_repulsion=args.compare_lubrication_repulsion,
        max_dense_gib=max_dense,
        xi_min=args.xi_min,
    )
    if geometry == "bulk":
        x, a, box = _bulk_inputs(frame)
        return evaluate_bulk(x, a, box, **common)
    return evaluate_configuration(
        from_frame(frame),
        wall_radius=args.wall_radius,
        wall_spacing=args.wall_spacing,
        wall_layers_per_side=args.wall_layers,
        zero_net_wall_force=args.zero_net_wall_force,
        **common,
    )


def _frame_line(i, res):
    """The per-frame summary line (says whether the frame was a slab or bulk)."""
    extra = (
        f" eta_LR={res['eta_lubrication_repulsion']:.4f}"
        if "eta_lubrication_repulsion" in res
        else ""
    )
    where = f"{res['geometry']}: {res['geometry_reason']}"
    if res["geometry"] == "bulk":
        eta = f"eta_stresslet={res['eta_stresslet']:.4f}"
    else:
        where += f"; walls {res['wall_source']}"
        eta = f"eta_wall={res['eta_wall']:.4f} eta_stresslet={res['eta_stresslet']:.4f}"
    return f"frame {i} ({where}): {eta}{extra} ({res['wall_time_s']:.1f} s)"


def run(args) -> int:
    """Evaluate the selected frames; return the exit status."""
    from hoomd_confsusp.analysis.frames import frame_geometry, open_trajectory
    from hoomd_confsusp.analysis.trajectory import select_frames
    from hoomd_confsusp.stokesian.evaluate import DENSE_MEMORY_LIMIT_GIB
    from hoomd_confsusp.stokesian.matrixfree import GMRESNotConverged

    # a frame without diameters is an error here, not a warning: radii set the physics
    warnings.filterwarnings("error", message=".*particles/diameter.*")
    try:
        traj = open_trajectory(args.trajectory)
        n_frames = len(traj)
        traj.close()
        idx = select_frames(args.frames, n_frames)
    except (OSError, ValueError, UserWarning) as err:
        print(f"confsusp stokesian: {err}", file=sys.stderr)
        return 2
    if not idx:
        print("confsusp stokesian: the frame selection is empty", file=sys.stderr)
        return 2
    max_dense = DENSE_MEMORY_LIMIT_GIB if args.max_dense_memory is None else args.max_dense_memory
    if not max_dense > 0:
        print("confsusp stokesian: --max-dense-memory must be positive (GiB)", file=sys.stderr)
        return 2
    if not 0 < args.xi_min < 1:
        print(
            f"confsusp stokesian: --xi-min must lie in (0, 1), got {args.xi_min!r}",
            file=sys.stderr,
        )
        return 2
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "stokesian.json")
    doc = {
        "trajectory": os.path.abspath(args.trajectory),
        "frames": [],
        "options": {
            "geometry": args.geometry,
            "wall_radius": args.wall_radius,
            "wall_spacing": args.wall_spacing,
            "wall_layers": args.wall_layers,
            "lubrication": not args.no_lubrication,
            "tol": args.tol,
            "xi_min": args.xi_min,
            "method": args.method,
            "zero_net_wall_force": args.zero_net_wall_force,
            "max_dense_memory_gib": max_dense,
        },
    }
    for i in idx:
        t0 = time.perf_counter()
        try:
            frame = _read(args.trajectory, i)
            geometry, reason = frame_geometry(frame)
            if args.geometry != "auto":
                if args.geometry == "bulk" and reason == "wall particles in the frame":
                    raise ValueError("--geometry bulk: the frame has wall particles (a slab)")
                geometry, reason = args.geometry, f"--geometry {args.geometry}"
            res = _evaluate_frame(frame, geometry, args, max_dense)
        except GMRESNotConverged as err:
            print(f"confsusp stokesian: frame {i}: {err}", file=sys.stderr)
            return 1
        except (ValueError, UserWarning, np.linalg.LinAlgError) as err:
            print(f"confsusp stokesian: frame {i}: {err}", file=sys.stderr)
            return 1
        except MemoryError as err:
            print(
                f"confsusp stokesian: frame {i}: out of memory ({err}); use --method matrix_free",
                file=sys.stderr,
            )
            return 1
        res["frame"] = int(i)
        res["geometry_reason"] = reason
        res["wall_time_s"] = time.perf_counter() - t0
        doc["frames"].append(res)
        doc["summary"] = summarise(doc["frames"])
        atomic_write_json(path, doc)
        if res.get("regularised_pairs"):
            # overlapping or touching pairs (e.g. raw Heyes-Melrose frames): the
            # lubrication is evaluated at the regularised gap, which raises eta
            print(
                f"confsusp stokesian: frame {i}: {res['regularised_pairs']} overlapping or "
                "touching pairs had their lubrication evaluated at the regularised gap "
                f"xi_min = {res['xi_min']:g} (raises eta; --xi-min; relax the frame to "
                "remove overlaps)",
                file=sys.stderr,
            )
        print(_frame_line(i, res))
    print(f"wrote {path}")
    return 0
