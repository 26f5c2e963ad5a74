"""Time per step of the HOOMD-blue component against the embedded engine, same cell.

Both engines integrate the seed's inertial model (velocity Verlet, St = 0.01, no one-body
drag) on the same cell and time step (``ShearCell.dt_inertial``), one thread:

* ``bulk``: a Lees-Edwards box at phi = 0.50, monodisperse, steady shear
  (``hoomd.confsusp.methods.LeesEdwards`` in HOOMD-blue);
* ``confined``: H/2a = 5 between walls of 0.2-diameter particles (the seed's 0.1 a is
  costlier), top wall oscillating (``OscillatoryWall``), wall particles not lubricating;
* ``--squeeze implicit``: both engines take the squeeze backward-Euler
  (``Inertial(squeeze="implicit")``, ``hoomd.confsusp.methods.Verlet(squeeze="implicit")``)
  at their common, 20 times longer step;
* ``seed`` (not in the default ``--cases``): the seed's cell, 60a x 60a walls of
  0.1-diameter particles that lubricate, H/2a = 3, phi = 0.52 (2,681 spheres, 180,000
  wall particles; ``--sizes`` does not apply); with the steps per cycle it gives the
  cost of a cycle (use ``--steps 20 --repeats 1``).

Each case runs ``--warmup`` steps, then ``--steps`` steps timed (wall clock and process
CPU time), best of ``--repeats``. Requires HOOMD-blue with the component; prints a note
and exits otherwise.

Under ``mpirun -n R`` HOOMD-blue runs on R ranks (its default domain decomposition) and
the table gives the wall time per step across them and rank 0's CPU time; the embedded
engine, which is serial, is timed on rank 0 before the ranks start together, and its
columns give the serial reference of the same window.

Run:  OMP_NUM_THREADS=1 python benchmarks/bench_hoomd.py --sizes 1000 4000
      OMP_NUM_THREADS=1 mpirun -n 2 python benchmarks/bench_hoomd.py --cases seed \
          --squeeze implicit --steps 100 --warmup 20 --repeats 1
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


def spec_for(case: str, n: int, squeeze: str = "explicit") -> ShearCellSpec:
    integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze=squeeze)
    if case == "bulk":
        box = box_for_volume_fraction(np.ones(n), 0.50)
        return ShearCellSpec(gap=None, phi=0.50, Lx=box.Lx, Lz=box.Lz,
                             protocol=SteadyShear(strain_total=1e6), integrator=integ)  # fmt: skip
    if case == "seed":  # the seed's cell: the size is set by the geometry, not by n
        return ShearCellSpec(gap=3.0, phi=0.52, Lx=60.0, Lz=60.0,
                             wall=Wall("rough", 0.1, lubrication=True),
                             protocol=OscillatoryShear(gamma0=1.0, cycles=1e6),
                             integrator=integ)  # fmt: skip
    box = box_for_volume_fraction(np.ones(n), 0.52, gap=10.0)
    return ShearCellSpec(gap=5.0, phi=0.52, Lx=box.Lx, Lz=box.Lz,
                         wall=Wall(particle_diameter=0.2, lubrication=False),
                         protocol=OscillatoryShear(gamma0=1.0, cycles=1e6),
                         integrator=integ)  # fmt: skip


def hoomd_run(emb: ShearCell, sp: ShearCellSpec):
    """The embedded cell's start in HOOMD-blue."""
    c = emb.cell
    pos, rad, tid, vel = hoomd_engine.cell_particles(emb, sp)
    drive = lees = None
    if sp.bulk:
        lees = hoomd_engine.LeesEdwardsDrive(shear_rate=emb.strain_rate(0.0))
    else:
        p = sp.protocol
        drive = hoomd_engine.WallDrive(gap=c.H, strain_amplitude=p.gamma0, omega=p.omega)
    box = emb.box_at(0.0) if sp.bulk else c.box
    run = hoomd_engine.build_simulation(
        pos, rad, box, lubrication=sp.lubrication,
        contact=sp.contact, velocities=vel, typeid=tid,
        type_names=c.types, wall_drive=drive, lees_edwards=lees, dt=emb.dt_inertial,
        density=sp.integrator.stokes_number, volume=c.stress_volume,
        wall_lubrication=sp.wall.lubrication, squeeze=sp.integrator.squeeze,
        squeeze_rtol=emb.SQUEEZE_RTOL,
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
    parser.add_argument("--squeeze", nargs="+", default=["explicit"],
                        choices=["explicit", "implicit"],
                        help="the squeeze explicit and/or implicit (both engines)")  # fmt: skip
    args = parser.parse_args()
    if not hoomd_engine.available():
        print("HOOMD-blue with the hoomd.confsusp component is not importable: nothing to time")
        return
    set_num_threads(1)
    rows = []
    cases = [(c, n, q) for c in args.cases for n in ([None] if c == "seed" else args.sizes)
             for q in args.squeeze]  # fmt: skip
    for case, n, squeeze in cases:
        sp = spec_for(case, n, squeeze)
        emb = ShearCell(sp)
        run = hoomd_run(emb, sp)
        sim = run.simulation
        comm = sim.device.communicator
        n_wall = sum(w.n for w in emb.cell.walls)
        e_wall = e_cpu = np.nan
        if comm.rank == 0:  # the serial reference, while the other ranks wait
            emb.advance(1e6, max_steps=args.warmup)

            def emb_steps(k, emb=emb):
                emb.advance(1e6, max_steps=k)

            e_wall, e_cpu = timed(emb_steps, args.steps, args.repeats)
        comm.barrier()
        sim.run(args.warmup)
        h_wall, h_cpu = timed(sim.run, args.steps, args.repeats)
        # a cycle of the oscillatory cases, a unit strain of the steady one
        period = getattr(sp.protocol, "period", 1.0)
        hours = h_wall * period / emb.dt_inertial / 3.6e6
        rows.append([case, squeeze, comm.num_ranks, emb.n, n_wall, f"{emb.dt_inertial:.3g}",
                     f"{e_wall:.3g}",
                     f"{h_wall:.3g}", f"{h_wall / e_wall:.2f}", f"{e_cpu:.3g}",
                     f"{h_cpu:.3g}", f"{hours:.3g}", f"{peak_memory_mib():.0f}",
                     f"{os.getloadavg()[0]:.2f}"])  # fmt: skip
    if comm.rank != 0:
        return
    version = hoomd_engine._import_hoomd().version.version
    print_table(["case", "squeeze", "ranks", "N", "walls", "dt", "embedded ms", "HOOMD ms",
                 "ratio",
                 "emb CPU ms", "HOOMD CPU ms", "HOOMD h/cycle", "peak MiB", "load"], rows,
                f"ms per step, one thread; HOOMD-blue {version}\nmachine: {machine()}")  # fmt: skip


if __name__ == "__main__":
    main()
