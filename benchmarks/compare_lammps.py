"""Inertial lubrication-repulsion dynamics per step and per unit strain, side by side with
LAMMPS (issue 13, items 1 and 7).

Both codes shear the same bulk configuration: N monodisperse spheres of radius a = 1 at
phi = 0.50 (random packing) in a Lees-Edwards box at unit shear rate, velocity Verlet
with rotations, St = m gammadot / (6 pi eta a) = 0.01 (eta = gammadot = 1), pair forces
only (no one-body drag):

=================  ===============================================  ==========================
model part         LAMMPS                                           engine
=================  ===============================================  ==========================
lubrication        ``pair lubricate eta 1 0 2.002 2.2 1 0``         the seed's model:
                   (Ball-Melrose squeeze and log terms, no FLD,      ``h_min = 0.002``,
                   gap regularised at h = 0.002, range h < 0.2)     ``h_max = 0.1`` (a_ij)
contact            ``pair gran/hooke 1e4 0 0 0 0 0``                Hookean, k = 1e4
shear              ``fix deform xy erate 1 remap v``                Lees-Edwards
integration        ``fix nve/sphere``                               velocity Verlet
=================  ===============================================  ==========================

The step of each code is what it runs stably: the engine's ``dt_inertial`` (the
stiffest pair damping and contact spring), LAMMPS at ``--lammps-dt`` (default 2e-5,
the step it was measured to run at). Per size: ms per step (after a warm-up; LAMMPS's
own loop time), steps and seconds per unit strain, the engine's over LAMMPS's cost per
unit strain, CPU seconds of the engine's segment, and the load average.

LAMMPS (built separately; never part of this package) is found through the environment
variable ``LAMMPS`` or as ``lmp`` on the PATH (Debian's ``lammps`` package has both pair
styles); without it the LAMMPS columns are skipped with a note.

Run: OMP_NUM_THREADS=1 python benchmarks/compare_lammps.py --sizes 500 1000 2000
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import tempfile
import time

import numpy as np
from _common import machine, print_table

from hoomd_confsusp import set_num_threads
from hoomd_confsusp.models import Inertial, ShearCellSpec, SteadyShear
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell

ST = 0.01


def lammps_executable():
    """LAMMPS from $LAMMPS or `lmp` on the PATH, or None."""
    exe = os.environ.get("LAMMPS") or shutil.which("lmp")
    return exe if exe and shutil.which(exe) else None


def embedded(n: int, phi: float, steps: int):
    box = box_for_volume_fraction(np.ones(n), phi)
    spec = ShearCellSpec(gap=None, phi=phi, Lx=box.Lx, Lz=box.Lz,
                         protocol=SteadyShear(strain_total=1e6),
                         integrator=Inertial(stokes_number=ST, self_drag=0.0))  # fmt: skip
    sim = ShearCell(spec)
    sim.advance(1e6, max_steps=50)
    w0, c0 = time.perf_counter(), time.process_time()
    sim.advance(1e6, max_steps=steps)
    return sim, (time.perf_counter() - w0) / steps * 1e3, time.process_time() - c0


def lammps(exe: str, sim: ShearCell, dt: float, steps: int, workdir: str):
    """ms per step of LAMMPS on the engine's configuration (its current state)."""
    box = sim.box_at(sim.time)
    n = sim.n
    mass = ST * 6 * math.pi  # St = m / (6 pi eta a gammadot), a = eta = gammadot = 1
    density = mass / (4.0 / 3.0 * math.pi)
    pos = sim.positions.copy()
    lines = ["confsusp configuration", "", f"{n} atoms", "1 atom types", "",
             f"{-box.Lx / 2} {box.Lx / 2} xlo xhi", f"{-box.Ly / 2} {box.Ly / 2} ylo yhi",
             f"{-box.Lz / 2} {box.Lz / 2} zlo zhi", f"{box.x_offset} 0 0 xy xz yz", "",
             "Atoms # sphere", ""]  # fmt: skip
    for i in range(n):
        x, y, z = pos[i]
        lines.append(f"{i + 1} 1 2.0 {density:.12g} {x:.12g} {y:.12g} {z:.12g}")
    lines += ["", "Velocities", ""]
    for i in range(n):
        v, w = sim.velocities[i], sim.omegas[i]
        lines.append(f"{i + 1} {v[0]:.12g} {v[1]:.12g} {v[2]:.12g} {w[0]:.12g} {w[1]:.12g} "
                     f"{w[2]:.12g}")  # fmt: skip
    with open(os.path.join(workdir, "data.conf"), "w") as f:
        f.write("\n".join(lines) + "\n")
    script = f"""units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data data.conf
pair_style hybrid/overlay lubricate 1.0 1 0 2.002 2.2 1 0 gran/hooke 1e4 0 0 0 0 0
pair_coeff * * lubricate
pair_coeff * * gran/hooke
neighbor 0.2 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all deform 1 xy erate 1.0 remap v flip yes
timestep {dt}
thermo {steps}
run 100
run {steps}
"""
    with open(os.path.join(workdir, "in.shear"), "w") as f:
        f.write(script)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    cmd = [exe, "-in", "in.shear", "-log", "none", "-screen", "lmp.out"]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, env=env,
                         timeout=3600)  # fmt: skip
    out = open(os.path.join(workdir, "lmp.out")).read()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", out)
    if res.returncode != 0 or len(loops) < 2:
        raise RuntimeError(f"LAMMPS failed:\n{out[-2000:]}{res.stderr[-1000:]}")
    t, k = loops[-1]
    return float(t) / int(k) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--phi", type=float, default=0.50)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--lammps-dt", type=float, default=2e-5)
    args = parser.parse_args()
    set_num_threads(1)
    exe = lammps_executable()
    if exe is None:
        print("LAMMPS not found ($LAMMPS or lmp on the PATH): engine columns only")
    rows = []
    for n in args.sizes:
        sim, ms, cpu = embedded(n, args.phi, args.steps)
        dt = sim.dt_inertial
        row = [n, f"{dt:.3g}", f"{ms:.3g}", f"{ms / dt / 1e3:.3g}", f"{cpu:.3g}"]
        if exe is not None:
            with tempfile.TemporaryDirectory() as tmp:
                ms_l = lammps(exe, sim, args.lammps_dt, args.steps, tmp)
            cost, cost_l = ms / dt, ms_l / args.lammps_dt
            row += [f"{args.lammps_dt:.3g}", f"{ms_l:.3g}", f"{cost_l / 1e3:.3g}",
                    f"{ms / ms_l:.2f}", f"{cost / cost_l:.2f}"]  # fmt: skip
        rows.append(row + [f"{os.getloadavg()[0]:.2f}"])
    header = ["N", "dt", "ms/step", "s/strain", "CPU s"]
    if exe is not None:
        header += ["LAMMPS dt", "LAMMPS ms/step", "LAMMPS s/strain", "per step", "per strain"]
    print_table(header + ["load"], rows,
                f"inertial, St = {ST}, bulk phi = {args.phi}, one thread; engine vs LAMMPS "
                f"({exe or 'absent'})\nmachine: {machine()}")  # fmt: skip


if __name__ == "__main__":
    main()
