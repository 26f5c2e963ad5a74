"""``confsusp stokesian``: Stokesian-dynamics viscosity of the frames of a GSD trajectory.

Writes ``DIR/stokesian.json`` atomically: per frame ``eta_wall`` and
``eta_stresslet`` (:func:`hoomd_confsusp.stokesian.evaluate.evaluate_configuration`),
the per-particle stresslets ``S_xy`` and, with ``--compare-lubrication-repulsion``,
the lubrication-repulsion model's hydrodynamic viscosity of the same frame; then
the mean over frames and its standard error ``std / sqrt(n_frames)``. The file is
rewritten after every frame, so an interrupted run keeps what it finished.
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
        "GMRES), matrix_free_direct (direct reciprocal sum); auto: dense up to 500 "
        "particles in all (suspension + wall spheres), matrix_free above (default)",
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
        help="Ewald accuracy (default: the method's own, 1e-10 dense, 1e-6 matrix-free)",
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


def run(args) -> int:
    """Evaluate the selected frames; return the exit status."""
    from hoomd_confsusp.analysis.frames import open_trajectory, read_frame
    from hoomd_confsusp.analysis.trajectory import select_frames
    from hoomd_confsusp.stokesian.evaluate import DENSE_MEMORY_LIMIT_GIB, evaluate_configuration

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
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "stokesian.json")
    doc = {
        "trajectory": os.path.abspath(args.trajectory),
        "frames": [],
        "options": {
            "wall_radius": args.wall_radius,
            "wall_spacing": args.wall_spacing,
            "wall_layers": args.wall_layers,
            "lubrication": not args.no_lubrication,
            "tol": args.tol,
            "method": args.method,
            "zero_net_wall_force": args.zero_net_wall_force,
            "max_dense_memory_gib": max_dense,
        },
    }
    for i in idx:
        t0 = time.perf_counter()
        try:
            conf = read_frame(args.trajectory, i)
            res = evaluate_configuration(
                conf,
                lubrication=not args.no_lubrication,
                wall_radius=args.wall_radius,
                wall_spacing=args.wall_spacing,
                wall_layers_per_side=args.wall_layers,
                tol=args.tol,
                method=args.method,
                zero_net_wall_force=args.zero_net_wall_force,
                compare_lubrication_repulsion=args.compare_lubrication_repulsion,
                max_dense_gib=max_dense,
            )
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
        res["wall_time_s"] = time.perf_counter() - t0
        doc["frames"].append(res)
        doc["summary"] = summarise(doc["frames"])
        atomic_write_json(path, doc)
        extra = (
            f" eta_LR={res['eta_lubrication_repulsion']:.4f}"
            if "eta_lubrication_repulsion" in res
            else ""
        )
        if res.get("regularised_pairs"):
            # overlapping or touching pairs (e.g. raw Heyes-Melrose frames): the
            # lubrication is evaluated at the regularised gap, which raises eta
            print(
                f"confsusp stokesian: frame {i}: {res['regularised_pairs']} overlapping or "
                "touching pairs had their lubrication evaluated at the regularised gap "
                "xi_min = 1e-5 (raises eta; relax the frame to remove overlaps)",
                file=sys.stderr,
            )
        print(
            f"frame {i}: eta_wall={res['eta_wall']:.4f} eta_stresslet="
            f"{res['eta_stresslet']:.4f}{extra} ({res['wall_time_s']:.1f} s)"
        )
    print(f"wrote {path}")
    return 0
