"""Inertial lubrication-repulsion dynamics per step and per unit strain, side by side with
LAMMPS (issue 13, items 1 and 7).

Both codes shear the same bulk configuration: N monodisperse spheres of radius a = 1 at
phi = 0.50 (random packing) in a Lees-Edwards box at unit shear rate, with rotations,
St = rho gammadot a^2 / eta_f = 0.01 (the engine's and the seed's definition; eta =
gammadot = 1, so every sphere has the mass 4 pi/3 x 0.01), pair forces only (no
one-body drag), the same gap regularisation and lubrication range:

=================  ===============================================  ==========================
model part         LAMMPS                                           engine
=================  ===============================================  ==========================
lubrication        ``pair lubricate eta 1 0 2.001 2.05 1 0``        the seed's model:
                   (Ball-Melrose squeeze and log terms, no FLD,      ``h_min = 0.002``,
                   gap regularised at h = 0.001, range h < 0.05)    ``h_max = 0.1`` (a_ij = a/2)
contact            ``pair gran/hooke 1e4 0 0 0 0 0``                Hookean, k = 1e4
shear              ``fix deform xy erate 1 remap v``                Lees-Edwards
integration        ``fix nve/sphere`` (velocity Verlet)             velocity Verlet, the
                                                                    squeeze explicit or
                                                                    implicit
=================  ===============================================  ==========================

(Before issue 13's implicit squeeze this script gave LAMMPS 4.5 times heavier spheres,
St defined as m gammadot / (6 pi eta a), a regularisation at twice the engine's gap and
four times its range, and ran it at 2e-5; its per-strain ratios of 4.5 compared two
different models.) Velocity Verlet of both codes is limited by the same squeeze damping
time, so LAMMPS runs at the engine's explicit step unless ``--lammps-dt`` says
otherwise. Per size and engine scheme: ms per step (after a warm-up; LAMMPS's own loop
time), seconds per unit strain, the engine's over LAMMPS's cost per step and per unit
strain, CPU seconds of the engine's segment, and the load average.

LAMMPS (built separately; never part of this package) is found through the environment
variable ``LAMMPS`` or as ``lmp`` on the PATH (Debian's ``lammps`` package has both pair
styles); without it the LAMMPS columns are skipped with a note.

Run: OMP_NUM_THREADS=1 python benchmarks/compare_lammps.py --sizes 500 1000 2000
"""

from __future__ import annotations

import argparse
import dataclasses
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


def embedded(n: int, phi: float, steps: int, squeeze: str = "explicit"):
    """The engine's run; ``squeeze``: explicit, implicit, or all (every lubrication mode
    implicit, ``Inertial(squeeze="implicit", lubrication="implicit")``)."""
    box = box_for_volume_fraction(np.ones(n), phi)
    integ = Inertial(stokes_number=ST, self_drag=0.0,
                     squeeze="explicit" if squeeze == "explicit" else "implicit",
                     lubrication="implicit" if squeeze == "all" else "explicit")  # fmt: skip
    spec = ShearCellSpec(gap=None, phi=phi, Lx=box.Lx, Lz=box.Lz,
                         protocol=SteadyShear(strain_total=1e6), integrator=integ)  # fmt: skip
    sim = ShearCell(spec)
    sim.advance(1e6, max_steps=50)
    w0, c0 = time.perf_counter(), time.process_time()
    sim.advance(1e6, max_steps=steps)
    return sim, (time.perf_counter() - w0) / steps * 1e3, time.process_time() - c0


def lammps(exe: str, sim: ShearCell, dt: float, steps: int, workdir: str):
    """ms per step of LAMMPS on the engine's configuration (its current state)."""
    box = sim.box_at(sim.time)
    n = sim.n
    density = ST  # St = rho gammadot a^2 / eta, a = eta = gammadot = 1 (the engine's mass)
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
pair_style hybrid/overlay lubricate 1.0 1 0 2.001 2.05 1 0 gran/hooke 1e4 0 0 0 0 0
pair_coeff * * lubricate
pair_coeff * * gran/hooke
neighbor 0.2 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all deform 1 xy erate 1.0 remap v flip yes
timestep {dt}
thermo_style custom step temp pxy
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
    # the thermo lines of the timed run: a step that outruns its stability leaves NaN or
    # a temperature far above the shear-driven one
    temps = [float(m) for m in re.findall(r"^\s*\d+\s+(\S+)\s+\S+\s*$", out, re.M)
             if m.replace(".", "", 1).replace("e", "").replace("-", "").replace("+", "").isdigit()
             or m.lower() in ("nan", "inf", "-nan")]  # fmt: skip
    stable = bool(temps) and all(np.isfinite(temps)) and temps[-1] < 1e3 * max(temps[0], 1e-12)
    return float(t) / int(k) * 1e3, stable


def lammps_stable(exe: str, sim: ShearCell, candidates, steps: int):
    """(dt, ms per step, stable) of LAMMPS at the first of `candidates` it runs stably."""
    for dt in candidates:
        with tempfile.TemporaryDirectory() as tmp:
            try:
                ms, stable = lammps(exe, sim, dt, steps, tmp)
            except RuntimeError as err:  # "Lost atoms": the step outran its stability
                print(f"LAMMPS at dt = {dt:.3g}: {str(err).splitlines()[-2:]}")
                continue
        if stable or dt == candidates[-1]:
            return dt, ms, stable
    return candidates[-1], float("nan"), False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--phi", type=float, default=0.50)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument(
        "--lammps-dt",
        type=float,
        default=None,
        help="LAMMPS's step (default: the engine's explicit step)",
    )
    parser.add_argument(
        "--squeeze",
        nargs="+",
        default=["explicit", "implicit", "all"],
        choices=["explicit", "implicit", "all"],
        help="engine schemes to time (all: every lubrication mode implicit)",
    )
    args = parser.parse_args()
    set_num_threads(1)
    exe = lammps_executable()
    if exe is None:
        print("LAMMPS not found ($LAMMPS or lmp on the PATH): engine columns only")
    rows = []
    for n in args.sizes:
        lammps_row = None
        for squeeze in args.squeeze:
            sim, ms, cpu = embedded(n, args.phi, args.steps, squeeze)
            dt = sim.dt_inertial
            row = [n, squeeze, f"{dt:.3g}", f"{ms:.3g}", f"{ms / dt / 1e3:.3g}", f"{cpu:.3g}"]
            if exe is not None:
                if lammps_row is None:  # once per size, on the first scheme's state
                    if args.lammps_dt is not None:
                        candidates = [args.lammps_dt]
                    else:  # the longest of 4, 2, 1 times the engine's explicit step
                        explicit = ShearCell(dataclasses.replace(
                            sim.spec, integrator=Inertial(stokes_number=ST, self_drag=0.0)),
                            cell=sim.cell)  # fmt: skip
                        candidates = [f * explicit.dt_inertial for f in (4, 2, 1)]
                    lammps_row = lammps_stable(exe, sim, candidates, args.steps)
                dt_l, ms_l, stable = lammps_row
                cost, cost_l = ms / dt, ms_l / dt_l
                row += [f"{dt_l:.3g}" + ("" if stable else " (unstable)"), f"{ms_l:.3g}",
                        f"{cost_l / 1e3:.3g}",
                        f"{ms / ms_l:.2f}", f"{cost / cost_l:.2f}"]  # fmt: skip
            rows.append(row + [f"{os.getloadavg()[0]:.2f}"])
    header = ["N", "squeeze", "dt", "ms/step", "s/strain", "CPU s"]
    if exe is not None:
        header += ["LAMMPS dt", "LAMMPS ms/step", "LAMMPS s/strain", "per step", "per strain"]
    print_table(header + ["load"], rows,
                f"inertial, St = {ST}, bulk phi = {args.phi}, one thread; engine vs LAMMPS "
                f"({exe or 'absent'})\nmachine: {machine()}")  # fmt: skip


if __name__ == "__main__":
    main()
