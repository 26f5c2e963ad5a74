"""The seed's inertial model with the squeeze lubrication taken implicitly.

A dense suspension (phi = 0.50 by default) between the seed's walls of fixed 0.1-diameter particles,
St = 0.01, pair forces only, oscillatory shear at gamma0 = 1: the complex viscosity of
the last cycle, integrated with ``Inertial(squeeze="implicit")`` (velocity Verlet with
the squeeze backward-Euler in each half kick: about 20 times the explicit step). With
``--compare`` the script also times the seed's explicit velocity Verlet on the same
cell over a short stretch and prints the cost per unit strain of both; ``--squeeze
explicit`` runs the whole protocol with it (the reference for the implicit viscosity).

Run:  python examples/inertial_implicit_squeeze.py --out /tmp/implicit_demo [--compare]
The two-cycle check of the closing note (48 spheres, seed walls, H/2a = 3):
      python examples/inertial_implicit_squeeze.py --out A --L 8 --gap 3 --phi 0.52
      python examples/inertial_implicit_squeeze.py --out B --L 8 --gap 3 --phi 0.52 \
          --squeeze explicit        # about 25 CPU minutes
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec
from hoomd_confsusp.shear import ShearCell, run_shear
from hoomd_confsusp.workflow.presets import SEED_WALL


def spec_for(squeeze: str, L: float, gap: float, cycles: float,
             phi: float = 0.50) -> ShearCellSpec:  # fmt: skip
    """The example's state point with the given squeeze scheme ("explicit", "implicit")."""
    return ShearCellSpec(
        gap=gap, phi=phi, Lx=L, Lz=L, wall=SEED_WALL,
        integrator=Inertial(stokes_number=0.01, self_drag=0.0, squeeze=squeeze),
        protocol=OscillatoryShear(gamma0=1.0, cycles=cycles, analysed_cycles=1),
        samples_per_cycle=100, frames_per_cycle=10,
    )  # fmt: skip


def main() -> None:
    """Run (or resume) the implicit cycle; with --compare, time the explicit scheme too."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="run folder (resumed if it exists)")
    ap.add_argument("--L", type=float, default=6.0, help="wall edge Lx = Lz [a]")
    ap.add_argument("--gap", type=float, default=2.5, help="H/2a")
    ap.add_argument("--cycles", type=float, default=2.0)
    ap.add_argument("--phi", type=float, default=0.50, help="volume fraction")
    ap.add_argument("--squeeze", choices=["implicit", "explicit"], default="implicit")
    ap.add_argument("--compare", action="store_true", help="also time the explicit scheme")
    args = ap.parse_args()

    spec = spec_for(args.squeeze, args.L, args.gap, args.cycles, args.phi)
    summary = run_shear(spec, args.out, progress=False)
    strain = 4.0 * args.cycles  # gamma0 = 1: a cycle covers a strain of 4
    print(f"{args.squeeze}: {summary['n_particles']} spheres, dt = {summary['time_step']:.3g}, "
          f"{summary['steps']} steps, {summary['cpu_time_s']:.1f} CPU s "
          f"({summary['cpu_time_s'] / strain:.2f} s per unit strain)")  # fmt: skip
    print(
        f"|eta*| = {summary['eta_star']:.3f}  eta' = {summary['eta_prime']:.3f}  "
        f"eta'' = {summary['eta_double_prime']:.3f}  (walls: {summary['eta_star_wall']:.3f})"
    )
    if args.compare and args.squeeze == "implicit":
        sim = ShearCell(dataclasses.replace(spec, integrator=Inertial(
            stokes_number=0.01, self_drag=0.0)))  # fmt: skip
        t_end = 0.02  # a short stretch: the explicit scheme needs 20 times the steps
        c0 = time.process_time()
        sim.advance(t_end)
        per_strain = (time.process_time() - c0) / t_end
        print(
            f"explicit: dt = {sim.dt_inertial:.3g}, {per_strain:.2f} s per unit strain "
            f"(implicit {summary['cpu_time_s'] / strain:.2f})"
        )


if __name__ == "__main__":
    main()
