"""Time per step of the HOOMD-blue component against the embedded engine, same cell.

Both engines integrate the seed's inertial model (velocity Verlet, St = 0.01, no one-body
drag) on the same cell and time step (``ShearCell.dt_inertial``), one thread:

* ``bulk``: a Lees-Edwards box at phi = 0.50, monodisperse, steady shear
  (``hoomd.confsusp.methods.LeesEdwards`` in HOOMD-blue);
* ``confined``: H/2a = 5 between walls of 0.2-diameter particles (the seed's 0.1 a is
  costlier), top wall oscillating (``OscillatoryWall``), wall particles not lubricating.

Each case runs ``--warmup`` steps, then ``--steps`` steps timed (wall clock and process
CPU time), best of ``--repeats``. Requires HOOMD-blue with the component; prints a note
and exits otherwise.

Run:  OMP_NUM_THREADS=1 python benchmarks/bench_hoomd.py --sizes 1000 4000
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _common import machine, peak_memory_mib, print_table

from hoomd_confsusp import hoomd_engine, set_num_threads
from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec, SteadyShear, Wall
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell


def spec_for(case: str, n: int) -> ShearCellSpec:
    integ = Inertial(stokes_number=0.01, self_drag=0.0)
    if case == "bulk":
        box = box_for_volume_fraction(np.ones(n), 0.50)
        return ShearCellSpec(gap=None, phi=0.50, Lx=box.Lx, Lz=box.Lz,
                             protocol=SteadyShear(strain_total=1e6), integrator=integ)  # fmt: skip
    box = box_for_volume_fraction(np.ones(n), 0.52, gap=10.0)
    return ShearCellSpec(gap=5.0, phi=0.52, Lx=box.Lx, Lz=box.Lz,
                         wall=Wall(particle_diameter=0.2, lubrication=False),
                         protocol=OscillatoryShear(gamma0=1.0, cycles=1e6),
                         integrator=integ)  # fmt: skip


def hoomd_run(emb: ShearCell, sp: ShearCellSpec):
    """The embedded cell's start in HOOMD-blue."""
    c = emb.cell
    pos, rad, tid, vel = [c.positions], [c.radii], [c.typeid], [emb.velocities]
    drive = lees = None
    if sp.bulk:
        lees = hoomd_engine.LeesEdwardsDrive(shear_rate=emb.strain_rate(0.0))
    else:
        wall_v = emb.wall_velocities(0.0)
        for side, w in enumerate(c.walls):
            pos.append(w.positions(0.0))
            rad.append(np.full(w.n, w.radius))
            tid.append(np.full(w.n, c.types.index(w.type_name)))
            vel.append(np.tile([wall_v[side], 0.0, 0.0], (w.n, 1)))
        p = sp.protocol
        drive = hoomd_engine.WallDrive(gap=c.H, strain_amplitude=p.gamma0, omega=p.omega)
    box = emb.box_at(0.0) if sp.bulk else c.box
    run = hoomd_engine.build_simulation(
        np.vstack(pos), np.concatenate(rad), box, lubrication=sp.lubrication,
        contact=sp.contact, velocities=np.vstack(vel), typeid=np.concatenate(tid),
        type_names=c.types, wall_drive=drive, lees_edwards=lees, dt=emb.dt_inertial,
        density=sp.integrator.stokes_number, volume=c.stress_volume,
        wall_lubrication=sp.wall.lubrication,
    )  # fmt: skip
    return run


def timed(fn, steps, repeats):
    best = (np.inf, np.inf)
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        fn(steps)
        best = min(best, (time.perf_counter() - w0, time.process_time() - c0))
    return best[0] / steps * 1e3, best[1] / steps * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=["bulk", "confined"])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 4000])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if not hoomd_engine.available():
        print("HOOMD-blue with the hoomd.confsusp component is not importable: nothing to time")
        return
    set_num_threads(1)
    rows = []
    for case in args.cases:
        for n in args.sizes:
            sp = spec_for(case, n)
            emb = ShearCell(sp)
            run = hoomd_run(emb, sp)
            sim = run.simulation
            n_wall = sum(w.n for w in emb.cell.walls)
            emb.advance(1e6, max_steps=args.warmup)
            sim.run(args.warmup)

            def emb_steps(k, emb=emb):
                emb.advance(1e6, max_steps=k)

            e_wall, e_cpu = timed(emb_steps, args.steps, args.repeats)
            h_wall, h_cpu = timed(sim.run, args.steps, args.repeats)
            rows.append([case, emb.n, n_wall, f"{emb.dt_inertial:.3g}", f"{e_wall:.3g}",
                         f"{h_wall:.3g}", f"{h_wall / e_wall:.2f}", f"{e_cpu:.3g}",
                         f"{h_cpu:.3g}", f"{peak_memory_mib():.0f}",
                         f"{os.getloadavg()[0]:.2f}"])  # fmt: skip
    version = hoomd_engine._import_hoomd().version.version
    print_table(["case", "N", "walls", "dt", "embedded ms", "HOOMD ms", "ratio",
                 "emb CPU ms", "HOOMD CPU ms", "peak MiB", "load"], rows,
                f"ms per step, one thread; HOOMD-blue {version}\nmachine: {machine()}")  # fmt: skip


if __name__ == "__main__":
    main()
