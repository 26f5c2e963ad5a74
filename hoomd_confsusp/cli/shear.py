"""``confsusp shear``: lubrication-repulsion dynamics of a confined (or bulk) cell."""

from __future__ import annotations

import argparse
import json
import sys

from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.lubrication import FORMS, GAP_SCALES, OVERLAPPING, LubricationModel
from hoomd_confsusp.models import (
    DEFAULT_SELF_DRAG,
    Inertial,
    NormalLoad,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Species,
    SteadyShear,
    Wall,
)
from hoomd_confsusp.shear import run_shear


def _species_flag(text: str) -> Species:
    """``NAME:RADIUS:NUMBER_FRACTION[:POLYDISPERSITY]`` -> :class:`Species`."""
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(
            f"--species {text!r}: expected NAME:RADIUS:NUMBER_FRACTION[:POLYDISPERSITY], "
            "e.g. A:1:1 or B:0.714:2.744"
        )
    try:
        values = [float(x) for x in parts[1:]]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--species {text!r}: radius and fractions are numbers"
        ) from None
    try:
        return Species(parts[0], *values)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"--species {text!r}: {err}") from None


def add_parser(subparsers) -> None:
    """Register the ``shear`` subcommand."""
    p = subparsers.add_parser(
        "shear",
        help="shear a confined suspension (lubrication + repulsion) and measure eta*",
        description=(
            "Build a cell of spheres at volume fraction --phi between two walls a gap "
            "H = 2a * --gap apart (or a bulk Lees-Edwards box with --bulk), shear it by "
            "moving the walls, and write trajectory.gsd, log.gsd and summary.json to --out. "
            "Units (docs/physics.md): radius a of the large spheres, viscosity eta_f, time "
            "1/(gamma0 omega), forces eta_f a^2 gammadot_0. Every model parameter has a flag; "
            "--print-spec prints the full model and exits. Re-running on the same --out "
            "resumes an interrupted run."
        ),
    )
    g = p.add_argument_group("cell")
    g.add_argument("--gap", type=float, default=4.0, help="H/2a (default 4)")
    g.add_argument("--bulk", action="store_true", help="no walls: Lees-Edwards box")
    g.add_argument("--phi", type=float, default=0.52, help="volume fraction (default 0.52)")
    g.add_argument("--Lx", type=float, default=20.0, help="box length along flow [a] (seed 60)")
    g.add_argument("--Lz", type=float, default=20.0, help="box length, vorticity [a] (seed 60)")
    g.add_argument("--seed", type=int, default=0, help="random seed of the packing")
    g.add_argument("--replica", type=int, default=0, help="replica index (state point only)")
    g = p.add_argument_group(
        "species",
        "Default: the seed's spheres, radius 1 (A) and, with --ratio > 0, 0.65 (B, the "
        "1.3 um of 2 um). --size-ratio replaces 0.65 by 1/R; --volume-ratio gives the "
        "small:large solid volume instead of the number ratio. --species lists every "
        "species explicitly and excludes the others.",
    )
    g.add_argument(
        "--ratio",
        type=float,
        default=None,
        help="number ratio N_small/N_large (seed 0, 1, 3; default 0)",
    )
    g.add_argument(
        "--size-ratio",
        type=float,
        default=None,
        help="a_large/a_small of the small spheres B (default 1/0.65, the seed's)",
    )
    g.add_argument(
        "--volume-ratio",
        type=float,
        default=None,
        help="solid volume small:large (1 with --size-ratio 1.4: the usual "
        "LF_DEM / Mari et al. bidisperse system)",
    )
    g.add_argument(
        "--polydispersity",
        type=float,
        default=0.0,
        help="relative std of every species' radius (default 0)",
    )
    g.add_argument(
        "--species",
        type=_species_flag,
        action="append",
        default=None,
        metavar="NAME:RADIUS:FRACTION[:POLY]",
        help="a species (repeat for each): radius [a], number fraction, polydispersity",
    )
    g = p.add_argument_group("walls")
    g.add_argument("--wall", choices=["rough", "smooth"], default="rough")
    g.add_argument(
        "--wall-diameter",
        type=float,
        default=0.1,
        help="wall particle diameter / suspension diameter (seed 0.1)",
    )
    g.add_argument(
        "--wall-lattice",
        choices=["square", "triangular"],
        default="square",
        help="arrangement of the wall particles (default square)",
    )
    g.add_argument(
        "--wall-lubrication",
        action="store_true",
        help="wall particles also lubricate (seed: repulsion only)",
    )
    g = p.add_argument_group("lubrication and contact")
    g.add_argument(
        "--viscosity", type=float, default=1.0, help="solvent viscosity [eta_f] (default 1)"
    )
    g.add_argument(
        "--h-min",
        type=float,
        default=0.002,
        help="gap regularisation, in units of --gap-scale (seed 0.002 a_ij)",
    )
    g.add_argument(
        "--h-max",
        type=float,
        default=0.1,
        help="lubrication range, in units of --gap-scale (seed 0.1 a_ij)",
    )
    g.add_argument(
        "--gap-scale",
        choices=sorted(GAP_SCALES),
        default="reduced_radius",
        help="length of h_min, h_max: a_i a_j/(a_i+a_j) (default, the seed's) or (a_i+a_j)/2",
    )
    g.add_argument(
        "--no-lubrication", action="store_true", help="contact forces only (and the one-body drag)"
    )
    g.add_argument(
        "--lubrication-form",
        choices=sorted(FORMS),
        default="jeffrey_onishi",
        help="jeffrey_onishi (default, the seed's) or leading_order (squeeze and shear "
        "only, 1/(xi + delta) as in LF_DEM)",
    )
    g.add_argument(
        "--overlapping-lubrication",
        choices=list(OVERLAPPING),
        default="regularised",
        help="overlapping pairs lubricate at the regularised gap (default) or not at all (off)",
    )
    g.add_argument("--law", choices=["hookean", "hertzian"], default="hookean")
    g.add_argument(
        "--stiffness",
        type=float,
        default=1e4,
        help="contact stiffness k [eta_f a gammadot_0] (default 1e4)",
    )
    g = p.add_argument_group("protocol")
    g.add_argument("--steady", action="store_true", help="steady shear instead of oscillatory")
    g.add_argument("--gamma0", type=float, default=1.0, help="strain amplitude (seed 1)")
    g.add_argument("--cycles", type=float, default=10.0, help="cycles (seed 10)")
    g.add_argument("--analysed-cycles", type=int, default=1, help="last cycles analysed")
    g.add_argument(
        "--frequency",
        type=float,
        default=1.0,
        help="physical frequency [Hz], informational (seed 1)",
    )
    g.add_argument("--strain", type=float, default=10.0, help="steady: total strain")
    g.add_argument(
        "--analysed-strain",
        type=float,
        default=None,
        help="steady: strain averaged at the end (default half of --strain)",
    )
    g.add_argument("--moving", choices=["top", "both"], default="top")
    g.add_argument("--shear-direction", type=float, default=0.0, metavar="DEG",
                   help="direction of the wall motion in the wall plane, degrees from x "
                   "towards z (confined cells; default 0, the seed's); eta_star is then the "
                   "viscosity along it and the summary adds eta_star_xy, eta_star_zy and "
                   "eta_star_transverse")  # fmt: skip
    g.add_argument("--frames-per-cycle", type=int, default=10)
    g.add_argument("--samples-per-cycle", type=int, default=200)
    g = p.add_argument_group("normal load (a gap that follows the load; overdamped)")
    g.add_argument("--normal-load", type=float, default=None, metavar="P",
                   help="load per wall area P_N [eta_f gammadot_0]; --gap is then the "
                   "initial gap")  # fmt: skip
    g.add_argument("--normal-load-from-bulk", default=None, metavar="RUN",
                   help="set P_N to the normal stress -sigma_yy of a finished bulk run's "
                   "analysed cycles (the reservoir at the same phi)")  # fmt: skip
    g.add_argument("--load-drag", type=float, default=1.0, metavar="ZETA",
                   help="the walls' own drag per area [eta_f / a] (default 1)")  # fmt: skip
    g = p.add_argument_group("integrator")
    g.add_argument("--integrator", choices=["overdamped", "inertial"], default="overdamped")
    g.add_argument(
        "--max-displacement",
        type=float,
        default=1e-3,
        help="overdamped: non-affine displacement per step [a]",
    )
    g.add_argument(
        "--max-strain-step", type=float, default=1e-3, help="overdamped: strain per step"
    )
    g.add_argument(
        "--tolerance",
        type=float,
        default=1e-8,
        help=(
            "overdamped: relative residual of the iterative solve (1e-6 runs 1.8x faster "
            "with the full drag and 13 %% faster with the default weak drag, for the same "
            "stress to 1e-6; measured)"
        ),
    )
    g.add_argument(
        "--solver", choices=["auto", "cholesky", "cg", "block_jacobi_cg"], default="auto"
    )
    g.add_argument("--stokes", type=float, default=0.01, help="inertial: Stokes number")
    g.add_argument(
        "--safety",
        type=float,
        default=0.5,
        help="inertial: fraction of the stable time step (at most 0.5)",
    )
    g.add_argument(
        "--squeeze",
        choices=["explicit", "implicit", "all"],
        default="explicit",
        help="inertial: the squeeze lubrication in the velocity-Verlet forces (explicit, the "
        "seed's) or backward-Euler in each half kick (implicit: about 20 times longer steps "
        "at St = 0.01; bulk and particle walls); all: every lubrication mode backward-Euler "
        "(about 20 times longer again; Inertial(lubrication='implicit'))",
    )
    g.add_argument(
        "--self-drag",
        type=float,
        default=DEFAULT_SELF_DRAG,
        help="fraction of the isolated-sphere Stokes drag 6 pi eta_f a "
        f"(default {DEFAULT_SELF_DRAG:g}, as in the Python API)",
    )
    p.add_argument("--out", help="output folder (required unless --print-spec)")
    p.add_argument(
        "--print-spec",
        action="store_true",
        help="print the full model (the state point, JSON) and exit",
    )
    p.add_argument("--no-progress", action="store_true")
    p.add_argument(
        "--max-wall-time",
        type=float,
        default=None,
        help="stop cleanly after this many seconds (resume later)",
    )
    p.add_argument(
        "--threads",
        type=int,
        default=None,
        metavar="N",
        help="threads of the compiled loops (default: OMP_NUM_THREADS, else every core); "
        "the results do not depend on it",
    )
    p.set_defaults(func=run)


def species_from_args(args) -> tuple[Species, ...]:
    """The species that the species flags describe.

    ``--species`` lists them; else sphere A (radius 1) and, with a number ratio
    ``--ratio`` or a volume ratio ``--volume-ratio`` above 0, sphere B of radius 0.65 (the
    seed's) or ``1 / --size-ratio``, both with ``--polydispersity``.
    """
    mixed = [f for f, v in (("--ratio", args.ratio), ("--size-ratio", args.size_ratio),
                            ("--volume-ratio", args.volume_ratio)) if v is not None]  # fmt: skip
    if args.species:
        if mixed or args.polydispersity:
            raise ValueError(
                f"--species lists the species; drop {', '.join(mixed or ['--polydispersity'])}"
            )
        return tuple(args.species)
    if args.ratio is not None and args.volume_ratio is not None:
        raise ValueError("--ratio and --volume-ratio both set the amount of small spheres; "
                         "give one")  # fmt: skip
    small = 0.65 if args.size_ratio is None else 1.0 / args.size_ratio
    if args.size_ratio is not None and args.size_ratio <= 1.0:
        raise ValueError(f"--size-ratio: a_large/a_small must exceed 1, got {args.size_ratio}")
    if args.volume_ratio is not None:
        number_ratio = args.volume_ratio / small**3  # N_s a_s^3 / (N_l a_l^3) = volume ratio
    else:
        number_ratio = args.ratio or 0.0
    if number_ratio == 0 and args.size_ratio is not None:
        raise ValueError("--size-ratio: give --ratio or --volume-ratio for the small spheres")
    if number_ratio < 0:
        raise ValueError("--ratio/--volume-ratio: must not be negative")
    species = [Species("A", 1.0, 1.0, args.polydispersity)]
    if number_ratio > 0:
        species.append(Species("B", small, float(number_ratio), args.polydispersity))
    return tuple(species)


def spec_from_args(args) -> ShearCellSpec:
    """The state point that the command-line arguments describe."""
    if args.steady:
        analysed = args.strain / 2 if args.analysed_strain is None else args.analysed_strain
        protocol = SteadyShear(strain_total=args.strain, analysed_strain=analysed,
                               moving=args.moving, direction=args.shear_direction)  # fmt: skip
    else:
        protocol = OscillatoryShear(gamma0=args.gamma0, cycles=args.cycles,
                                    analysed_cycles=args.analysed_cycles,
                                    moving=args.moving, frequency=args.frequency,
                                    direction=args.shear_direction)  # fmt: skip
    if args.integrator == "overdamped" and args.squeeze != "explicit":
        raise ValueError("--squeeze: only for --integrator inertial")
    if args.integrator == "overdamped":
        integrator = Overdamped(args.max_displacement, args.max_strain_step, args.self_drag,
                                tolerance=args.tolerance, solver=args.solver)  # fmt: skip
    else:
        squeeze = "explicit" if args.squeeze == "explicit" else "implicit"
        lubrication_scheme = "implicit" if args.squeeze == "all" else "explicit"
        integrator = Inertial(stokes_number=args.stokes, safety=args.safety,
                              self_drag=args.self_drag, squeeze=squeeze,
                              lubrication=lubrication_scheme)  # fmt: skip
    lubrication = LubricationModel(viscosity=args.viscosity, h_min=args.h_min, h_max=args.h_max,
                                   gap_scale=args.gap_scale,
                                   enabled=not args.no_lubrication, form=args.lubrication_form,
                                   overlapping=args.overlapping_lubrication)  # fmt: skip
    return ShearCellSpec(
        gap=None if args.bulk else args.gap,
        phi=args.phi,
        Lx=args.Lx,
        Lz=args.Lz,
        species=species_from_args(args),
        wall=Wall(args.wall, args.wall_diameter, args.wall_lattice, args.wall_lubrication),
        lubrication=lubrication,
        contact=ContactModel(args.law, args.stiffness),
        protocol=protocol,
        integrator=integrator,
        seed=args.seed,
        replica=args.replica,
        frames_per_cycle=args.frames_per_cycle,
        samples_per_cycle=args.samples_per_cycle,
        normal_load=_normal_load(args),
    )


def _normal_load(args):
    """The NormalLoad that --normal-load / --normal-load-from-bulk describe, or None."""
    if args.normal_load is not None and args.normal_load_from_bulk is not None:
        raise ValueError("--normal-load and --normal-load-from-bulk both set the load; "
                         "give one")  # fmt: skip
    if args.normal_load_from_bulk is not None:
        from hoomd_confsusp.shear import bulk_normal_stress

        return NormalLoad(bulk_normal_stress(args.normal_load_from_bulk), args.load_drag)
    if args.normal_load is not None:
        return NormalLoad(args.normal_load, args.load_drag)
    return None


def run(args) -> int:
    """Execute ``confsusp shear``."""
    spec = spec_from_args(args)
    if args.print_spec:
        print(json.dumps(spec.to_dict(), indent=2))
        return 0
    if not args.out:
        raise ValueError("--out: give the output folder (or --print-spec to see the model)")
    try:
        summary = run_shear(spec, args.out, progress=not args.no_progress,
                            max_wall_time=args.max_wall_time, threads=args.threads)  # fmt: skip
    except KeyboardInterrupt:
        print(f"interrupted; run the same command again to resume from {args.out}",
              file=sys.stderr)  # fmt: skip
        return 130
    keys = ["completed", "n_particles", "phi", "steps", "wall_time_s", "threads", "eta_star",
            "eta_prime", "eta_double_prime", "eta_star_hydro", "eta_star_contact",
            "eta_star_wall", "harmonic_ratio_3", "overlap_mean", "overlap_max"]  # fmt: skip
    print(json.dumps({k: summary[k] for k in keys if k in summary}, indent=2))
    return 0 if summary["completed"] else 3
