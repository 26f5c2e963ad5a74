"""``confsusp brownian``: Brownian dynamics of confined hard spheres (the seed's protocol).

Places spheres at random at ``--phi-initial``, compresses x and z to ``--phi`` over
``--compression-time`` diffusion times with the walls in place, then shears
oscillatorily (gamma0 sin(omega t), omega = Pe / tau_D). Writes ``trajectory.gsd``,
``checkpoint.npz`` and ``summary.json`` to ``--out``; a rerun with the same arguments
resumes from the checkpoint (``--restart`` starts afresh). Units: a = 1 (radius of the
large spheres), kT, tau_D = drag a^2 / kT.
"""

from __future__ import annotations

import dataclasses

_FLAGS = [
    # (flag, field, type, help)
    ("--n", "n_particles", int, "number of spheres"),
    ("--phi", "phi", float, "final volume fraction in the gap"),
    ("--phi-initial", "phi_initial", float, "volume fraction of the initial placement"),
    ("--gap", "gap", float, "normalised gap H/2a, wall plane to wall plane"),
    ("--aspect", "aspect", float, "Lx : Lz (two numbers)"),
    ("--size-ratio", "size_ratio", float, "small/large diameter ratio (seed 0.65)"),
    ("--number-ratio", "number_ratio", float, "small per large sphere r (seed 0, 1, 3)"),
    ("--kT", "kT", float, "thermal energy"),
    ("--drag", "drag", float, "Stokes drag 6 pi eta_f a of a large sphere"),
    ("--pe", "Pe", float, "Peclet number omega tau_D (seed ~1700)"),
    ("--strain-amplitude", "strain_amplitude", float, "gamma0 (seed 1.3)"),
    ("--cycles", "cycles", int, "shear cycles (seed 100)"),
    ("--frames-per-cycle", "frames_per_cycle", int, "frames per cycle (seed 10)"),
    ("--steps-per-cycle", "steps_per_cycle", int, "time steps per cycle"),
    ("--samples-per-frame", "samples_per_frame", int, "stress samples per frame"),
    ("--compression-time", "compression_time", float, "compression duration [tau_D] (seed 100)"),
    ("--compression-frames", "compression_frames", int, "frames during compression"),
    ("--equilibration-time", "equilibration_time", float, "hold at phi before shear [tau_D]"),
    ("--equilibration-frames", "equilibration_frames", int, "frames during the hold"),
    ("--dt", "dt", float, "time step of compression and hold [tau_D]"),
    ("--transient-cycles", "transient_cycles", int, "cycles discarded before analysis"),
    ("--max-overlap", "max_overlap", float, "accepted overlap per step / (a_i + a_j)"),
    ("--max-sweeps", "max_sweeps", int, "Heyes-Melrose sweeps per step (1: the seed's)"),
    ("--overlap-tolerance", "overlap_tolerance", float, "sweeps stop below overlap/(a_i+a_j)"),
    ("--seed", "seed", int, "random seed"),
]


def add_parser(subparsers) -> None:
    """Register the ``brownian`` subcommand."""
    from hoomd_confsusp.brownian.protocol import PRESETS

    p = subparsers.add_parser(
        "brownian",
        help="Brownian dynamics of confined hard spheres (Heyes-Melrose, LJ walls, shear)",
        description=__doc__,
    )
    p.add_argument("--out", required=True, help="output directory (created if missing)")
    p.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default="reduced",
        help="start from this parameter set; flags override it (default: reduced; "
        "'seed' is the paper's full-size protocol)",
    )
    for flag, field, typ, text in _FLAGS:
        default = getattr(PRESETS["seed"], field)
        kw = {"nargs": 2} if field == "aspect" else {}
        p.add_argument(flag, dest=field, type=typ, default=None, help=f"{text} (seed: {default})",
                       **kw)  # fmt: skip
    p.add_argument("--bulk", action="store_true", help="no walls: a Lees-Edwards periodic box")
    p.add_argument("--explicit-wall", action="store_true",
                   help="forward-Euler wall force (needs a tiny dt at the seed's Pe)")  # fmt: skip
    p.add_argument("--reservoir-phi", type=float, help="exchange spheres with a reservoir at "
                   "this volume fraction (grand-canonical moves; Carnahan-Starling)")  # fmt: skip
    p.add_argument("--exchange-every", type=int, nargs=2, metavar=("K", "M"), default=(10, 100),
                   help="M insertion/deletion attempts every K steps (default 10 100)")  # fmt: skip
    p.add_argument("--restart", action="store_true", help="ignore a checkpoint; start afresh")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=run)


def protocol_from_args(args):
    """The :class:`BrownianProtocol` described by the parsed arguments."""
    from hoomd_confsusp.brownian.protocol import PRESETS
    from hoomd_confsusp.brownian.reservoir import Reservoir

    changes = {}
    for _, field, _, _ in _FLAGS:
        v = getattr(args, field)
        if v is not None:
            changes[field] = tuple(v) if field == "aspect" else v
    if args.bulk:
        changes["gap"] = None
    if args.explicit_wall:
        changes["implicit_wall"] = False
    if args.reservoir_phi is not None:
        k, m = args.exchange_every
        changes["reservoir"] = Reservoir(phi=args.reservoir_phi, interval=k, attempts=m)
    return dataclasses.replace(PRESETS[args.preset], **changes)


def run(args) -> int:
    """Run the protocol described by the parsed arguments."""
    import os

    from hoomd_confsusp.brownian.runner import run_protocol

    protocol = protocol_from_args(args)
    summary = run_protocol(protocol, args.out, resume=not args.restart,
                           progress=not args.no_progress)  # fmt: skip
    sh = summary.get("shear") or {}
    print(
        f"{summary['status']}: {summary['intervals_done']}/{summary['intervals_total']} frames, "
        f"phi = {summary['phi_final']:.3f}, largest overlap per step = "
        f"{summary['overlap_max']:.3f} (a_i+a_j), left in the frames = "
        f"{summary['overlap_residual_max']:.4f}"
    )
    if summary.get("unconverged_steps"):
        print(f"warning: {summary['unconverged_steps']} steps reached --max-sweeps with an "
              "overlap above --overlap-tolerance; raise --max-sweeps or lower --dt")  # fmt: skip
    if sh:
        print(
            f"|eta*_HS| = {sh['eta_star_hard_sphere']:.4g} kT tau_D/a^3 "
            f"({sh['eta_star_hard_sphere_over_eta_f']:.4g} eta_f), "
            f"osmotic pressure = {sh['pressure_osmotic']['mean']:.4g} kT/a^3"
        )
    res = summary.get("reservoir") or {}
    for stage in ("compress", "equilibrate", "shear"):
        if stage in res:
            r = res[stage]
            print(f"{stage}: <N> = {r['n_mean']['mean']:.1f}, <phi> = {r['phi_mean']['mean']:.4f} "
                  f"(reservoir {res['phi_reservoir']:.4f}), insertions accepted "
                  f"{r['insert_acceptance'] or 0:.2e}")  # fmt: skip
    for name in ("trajectory.gsd", "summary.json"):
        print(f"wrote {os.path.join(args.out, name)}")
    return 0 if summary["status"] == "complete" else 130
