"""Time per step and per unit strain of the shear-cell engine.

Steady shear of a random packing (the cost per step does not depend on the protocol),
one thread. Cases (``--case``):

* ``reference``: the issue's comparison case: bulk Lees-Edwards box, phi = 0.50,
  bidisperse 1 : 1.4 (equal numbers), Hookean contacts, h_max = 0.5 (a_i + a_j)/2,
  at most 1e-3 a non-affine displacement per step (and 1e-3 strain), full Stokes drag;
* ``seed``: the same with the seed's h_max = 0.1 a_ij;
* ``confined``: H/2a = 5 between rough walls, monodisperse, the seed's lubrication;
* ``inertial``: bulk, monodisperse, St = 0.01, h_min = 0.002 a_ij (0.001 a for equal
  spheres), h_max = 0.1 a_ij, no one-body drag (the seed's model; the LAMMPS
  comparison case);
* ``inertial_confined``: the same at H/2a = 5 between the seed's walls of fixed
  0.1-diameter particles.

``--spec FILE`` times the cell of a state point instead (a job's ``spec.json``, for
instance the seed study's 60a cell), with each ``--squeeze`` scheme where its integrator
is inertial.

``--squeeze explicit implicit all`` times the inertial cases with the schemes of
:class:`~hoomd_confsusp.models.Inertial`: the seed's velocity Verlet, the squeeze
implicit (``squeeze="implicit"``) and every lubrication mode implicit
(``squeeze="implicit", lubrication="implicit"``). The inertial rows also give the
conjugate-gradient iterations per implicit kick.

Per size the script runs ``--steps`` steps after a warm-up and reports ms per step,
steps per unit strain (from the strain covered) and seconds per unit strain.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_shear.py \
          --case reference --sizes 500 1000 2000
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

from _common import machine, peak_memory_mib, print_table

from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.models import Inertial, Overdamped, ShearCellSpec, Species, SteadyShear
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell


def with_scheme(spec: ShearCellSpec, squeeze: str) -> ShearCellSpec:
    """``spec`` with an inertial integrator's scheme set (explicit, implicit or all)."""
    if not isinstance(spec.integrator, Inertial):
        return spec
    integ = dataclasses.replace(
        spec.integrator,
        squeeze="explicit" if squeeze == "explicit" else "implicit",
        lubrication="implicit" if squeeze == "all" else "explicit",
    )
    return dataclasses.replace(spec, integrator=integ)


def spec_for(case: str, n: int, phi: float, solver: str, tolerance: float = 1e-8,
             squeeze: str = "explicit") -> ShearCellSpec:  # fmt: skip
    bidisperse = (Species("A", 1.0, 1.0), Species("B", 1.0 / 1.4, 1.0))
    mono = (Species("A", 1.0, 1.0),)
    protocol = SteadyShear(strain_total=1e6, analysed_strain=1.0)
    od = Overdamped(
        max_displacement=1e-3,
        max_strain_step=1e-3,
        self_drag=1.0,
        solver=solver,
        tolerance=tolerance,
    )
    if case in ("reference", "seed"):
        import numpy as np

        radii = np.where(np.arange(n) < n // 2, 1.0, 1.0 / 1.4)
        box = box_for_volume_fraction(radii, phi)
        lub = (LubricationModel(h_max=0.5, gap_scale="mean_radius") if case == "reference"
               else LubricationModel())  # fmt: skip
        return ShearCellSpec(gap=None, phi=phi, Lx=box.Lx, Lz=box.Lz, species=bidisperse,
                             lubrication=lub, protocol=protocol, integrator=od)  # fmt: skip
    if case == "confined":
        import numpy as np

        box = box_for_volume_fraction(np.ones(n), phi, gap=10.0)
        return ShearCellSpec(gap=5.0, phi=phi, Lx=box.Lx, Lz=box.Lz, species=mono,
                             protocol=protocol, integrator=od)  # fmt: skip
    if case in ("inertial", "inertial_confined"):
        import numpy as np

        from hoomd_confsusp.workflow.presets import SEED_WALL

        integ = Inertial(stokes_number=0.01, self_drag=0.0,
                         squeeze="explicit" if squeeze == "explicit" else "implicit",
                         lubrication="implicit" if squeeze == "all" else "explicit")  # fmt: skip
        if case == "inertial":
            box = box_for_volume_fraction(np.ones(n), phi)
            return ShearCellSpec(gap=None, phi=phi, Lx=box.Lx, Lz=box.Lz, species=mono,
                                 protocol=protocol, integrator=integ)  # fmt: skip
        box = box_for_volume_fraction(np.ones(n), phi, gap=10.0)
        return ShearCellSpec(gap=5.0, phi=phi, Lx=box.Lx, Lz=box.Lz, species=mono,
                             wall=SEED_WALL, protocol=protocol, integrator=integ)  # fmt: skip
    raise SystemExit(f"unknown case {case!r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="reference",
                        choices=["reference", "seed", "confined", "inertial",
                                 "inertial_confined"])  # fmt: skip
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--spec", default=None,
                        help="time the cell of this spec.json (a job's) instead")  # fmt: skip
    parser.add_argument("--phi", type=float, default=0.50)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument(
        "--solver",
        default="auto",
        choices=["auto", "cholesky", "reused_cholesky", "cg", "block_jacobi_cg"],
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=1e-8,
        help="relative residual of the overdamped solves (the model's default, 1e-8)",
    )
    parser.add_argument(
        "--squeeze",
        nargs="+",
        default=["explicit"],
        choices=["explicit", "implicit", "all"],
        help="inertial cases: the schemes (all: every lubrication mode implicit)",
    )
    args = parser.parse_args()
    rows = []
    schemes = args.squeeze if args.case.startswith("inertial") or args.spec else ["-"]
    sizes = [None] if args.spec else args.sizes
    for n, squeeze in [(n, q) for n in sizes for q in schemes]:
        if args.spec:
            with open(args.spec) as f:
                spec = with_scheme(ShearCellSpec.from_dict(json.load(f)), squeeze)
        else:
            spec = spec_for(args.case, n, args.phi, args.solver, args.tolerance,
                            squeeze if squeeze != "-" else "explicit")  # fmt: skip
        sim = ShearCell(spec)
        sim.advance(1e6, max_steps=5)  # warm up: leave the initial packing, fill caches
        step0, t0_sim = sim.step, sim.time
        iters0 = getattr(sim, "squeeze_iterations", 0)
        t0 = time.perf_counter()
        sim.advance(1e6, max_steps=args.steps)
        wall = time.perf_counter() - t0
        steps = sim.step - step0
        strain = sim.time - t0_sim
        ms = wall / steps * 1e3
        per_strain = steps / strain if strain > 0 else float("nan")
        kicks = (getattr(sim, "squeeze_iterations", 0) - iters0) / (2 * steps)
        rows.append([sim.n, "spec" if args.spec else args.case, squeeze, f"{ms:.3g}",
                     f"{per_strain:.0f}",
                     f"{ms * per_strain / 1e3:.3g}", f"{kicks:.1f}" if kicks else "-",
                     f"{peak_memory_mib():.0f}"])  # fmt: skip
    print_table(["N", "case", "squeeze", "ms/step", "steps/strain", "s/strain",
                 "CG its/kick", "peak MiB"], rows,
                f"shear-cell engine, phi = {args.phi}, solver {args.solver}, "
        f"tolerance {args.tolerance:g}\n"
                f"machine: {machine()}")  # fmt: skip


if __name__ == "__main__":
    main()
