"""Thread scaling of the shear-cell engine: time per step at 1 and 2 threads.

Cases (steady shear of a random packing, phi = 0.50):

* ``bulk``: Lees-Edwards box, bidisperse 1 : 1.4 (equal numbers), h_max = 0.5 (a_i + a_j)/2;
* ``confined``: H/2a = 5 between rough walls, monodisperse, the seed's lubrication.

Integrators (``--integrator``): ``overdamped`` with the full one-body drag, so that the
solve takes the conjugate-gradient path whose products are threaded (CHOLMOD's own
threads are not this project's), and ``inertial`` (St = 0.01, the C++ velocity Verlet).

Per case, size and integrator one packing is built; each thread count starts from it,
takes ``--warmup`` steps, then times ``--steps`` steps (wall clock and process CPU time).
``--repeats`` alternates the thread counts that many times and keeps each one's fastest
run. The table gives ms per step, the speed-up over the first thread count, the CPU time
per step (CPU / wall near the thread count means the threads ran), the process's peak
memory so far, the 1-minute load average when the row was measured, and whether the
run's positions equal those of the first thread count to the bit (they should).

BLAS threads are pinned to one (``OPENBLAS_NUM_THREADS`` and friends, unless set), so
that only the engine's threads vary. On a quiet machine:

    python benchmarks/bench_threads.py                     # N = 500, 2000, 4000; 1, 2 threads
    python benchmarks/bench_threads.py --sizes 2000 --threads 1 2 4 --repeats 3
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from _common import machine, peak_memory_mib, print_table  # noqa: E402

import hoomd_confsusp  # noqa: E402
from hoomd_confsusp.cell import build_cell  # noqa: E402
from hoomd_confsusp.lubrication import LubricationModel  # noqa: E402
from hoomd_confsusp.models import (  # noqa: E402
    Inertial,
    Overdamped,
    ShearCellSpec,
    Species,
    SteadyShear,
)
from hoomd_confsusp.packing import box_for_volume_fraction  # noqa: E402
from hoomd_confsusp.shear import ShearCell  # noqa: E402


def spec_for(case: str, n: int, integrator: str) -> ShearCellSpec:
    protocol = SteadyShear(strain_total=1e6, analysed_strain=1.0)
    integ = (Overdamped(max_displacement=1e-3, max_strain_step=1e-3, self_drag=1.0)
             if integrator == "overdamped" else Inertial(stokes_number=0.01))  # fmt: skip
    if case == "bulk":
        radii = np.where(np.arange(n) < n // 2, 1.0, 1.0 / 1.4)
        box = box_for_volume_fraction(radii, 0.50)
        return ShearCellSpec(gap=None, phi=0.50, Lx=box.Lx, Lz=box.Lz,
                             species=(Species("A", 1.0, 1.0), Species("B", 1 / 1.4, 1.0)),
                             lubrication=LubricationModel(h_max=0.5, gap_scale="mean_radius"),
                             protocol=protocol, integrator=integ)  # fmt: skip
    box = box_for_volume_fraction(np.ones(n), 0.50, gap=10.0)
    return ShearCellSpec(gap=5.0, phi=0.50, Lx=box.Lx, Lz=box.Lz, protocol=protocol,
                         integrator=integ)  # fmt: skip


def timed_run(spec, cell, threads: int, warmup: int, steps: int):
    """(wall s/step, CPU s/step, final positions) of ``steps`` steps after ``warmup``."""
    hoomd_confsusp.set_num_threads(threads)
    sim = ShearCell(spec, cell=dataclasses.replace(cell))
    sim.advance(1e6, max_steps=warmup)
    first = sim.step
    w0, c0 = time.perf_counter(), time.process_time()
    sim.advance(1e6, max_steps=steps)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    taken = max(sim.step - first, 1)
    return wall / taken, cpu / taken, sim.positions.copy(), sim.n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=["bulk", "confined"],
                        choices=["bulk", "confined"])  # fmt: skip
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 4000])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--integrator", nargs="+", default=["overdamped", "inertial"],
                        choices=["overdamped", "inertial"])  # fmt: skip
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    load_start = os.getloadavg()
    rows = []
    for integrator in args.integrator:
        for case in args.cases:
            for n in args.sizes:
                spec = spec_for(case, n, integrator)
                cell = build_cell(spec)
                best = {}
                for _ in range(args.repeats):
                    for t in args.threads:
                        run = timed_run(spec, cell, t, args.warmup, args.steps)
                        if t not in best or run[0] < best[t][0]:
                            best[t] = (*run, os.getloadavg()[0])
                base_wall, _, base_pos, _, _ = best[args.threads[0]]
                for t in args.threads:
                    wall, cpu, pos, n_sim, load = best[t]
                    rows.append([integrator, case, n_sim, t, f"{wall * 1e3:.3g}",
                                 f"{base_wall / wall:.2f}", f"{cpu * 1e3:.3g}",
                                 f"{peak_memory_mib():.0f}", f"{load:.2f}",
                                 "yes" if np.array_equal(pos, base_pos) else "NO"])  # fmt: skip
    header = ["integrator", "case", "N", "threads", "ms/step", "speed-up", "CPU ms/step",
              "peak MiB", "load 1m", "same result"]  # fmt: skip
    title = (f"shear-cell engine, thread scaling ({args.steps} steps after {args.warmup}, "
             f"best of {args.repeats})\nmachine: {machine()}\n"
             f"load average at the start: {load_start[0]:.2f} {load_start[1]:.2f} "
             f"{load_start[2]:.2f}; at the end: "
             + " ".join(f"{x:.2f}" for x in os.getloadavg()))  # fmt: skip
    print_table(header, rows, title)


if __name__ == "__main__":
    main()
