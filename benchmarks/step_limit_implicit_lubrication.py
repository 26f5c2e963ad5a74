"""How long a step the inertial model could take with all of its lubrication implicit.

A measurement for the next speed-up, not a feature: the engine's
``Inertial(squeeze="implicit")`` takes only the squeeze backward-Euler, so its step is set
by the sliding and rolling lubrication at h_min (22 times the explicit step). This
script integrates the same bulk cell (Lees-Edwards, steady shear, phi = 0.50,
monodisperse, St = 0.01, no one-body drag, the seed's lubrication and contacts) with a
prototype in Python that takes *every* pair lubrication mode (squeeze, shear, rolling,
their couplings) backward-Euler after each half kick of velocity Verlet,

    (M + tau R) U' = M U* + tau b,    tau = dt / 2,

with M the masses and moments of inertia, R the lubrication resistance matrix
(:func:`hoomd_confsusp.forces.resistance_matrix`, the overdamped engine's) and b the
lubrication force at U = 0 (the Lees-Edwards images' flow); the contact forces stay
explicit. Its step is a multiple (``--factors``) of ``0.5 sqrt(m / k)``, the contact
spring's limit, which is what would set the step once the lubrication is implicit.
From the engine's start it prints, per scheme, the step, steps per unit strain, CPU
time, the mean hydrodynamic and contact shear stresses over strains 1 to ``--strain``
(standard errors from 6 blocks) and the first samples (a common start, so they agree
while the trajectories have not diverged).

The prototype solves with ``scipy.sparse.linalg.spsolve``, so its CPU time says nothing
about what a compiled solver would cost; what it measures is stability and accuracy.

Run:  OMP_NUM_THREADS=1 python benchmarks/step_limit_implicit_lubrication.py --n 200 \
          --strain 4 --factors 1 2 4
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from _common import machine, print_table

from hoomd_confsusp.forces import compute_forces, resistance_matrix
from hoomd_confsusp.models import Inertial, ShearCellSpec, Species, SteadyShear
from hoomd_confsusp.neighbors import neighbor_pairs
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell

SAMPLE_STRAIN = 0.02


def make_cell(n: int, strain: float) -> ShearCell:
    box = box_for_volume_fraction(np.ones(n), 0.5)
    spec = ShearCellSpec(
        gap=None, phi=0.5, Lx=box.Lx, Lz=box.Lz, species=(Species("A", 1.0, 1.0),),
        protocol=SteadyShear(strain_total=strain, analysed_strain=strain),
        integrator=Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit"),
    )  # fmt: skip
    return ShearCell(spec)


def run_engine(n: int, strain: float):
    """The engine's implicit-squeeze scheme: samples (strain, hydro, contact)."""
    cell = make_cell(n, strain)
    rows = []
    while cell.time < strain - 1e-12:
        cell.advance(min(cell.time + SAMPLE_STRAIN, strain))
        s = cell.sample()
        rows.append((cell.time, s["stress_xy_hydro"], s["stress_xy_contact"]))
    return cell.dt_inertial, np.array(rows)


def run_all_implicit(n: int, strain: float, factor: float):
    """The prototype: every lubrication mode backward-Euler in each half kick."""
    cell = make_cell(n, strain)  # the same start as the engine's run
    lub, con, rad = cell.lub, cell.con, cell.radii
    mass = 4.0 / 3.0 * np.pi * rad**3 * cell.spec.integrator.stokes_number
    inertia = 0.4 * mass * rad**2
    m6 = np.column_stack([mass, mass, mass, inertia, inertia, inertia]).reshape(-1)
    dt = factor * 0.5 * np.sqrt(mass.min() / con.stiffness)
    x, v, w = cell.positions.copy(), cell.velocities.copy(), cell.omegas.copy()

    def lubrication_kick(t, v, w, tau):
        box = cell.box_at(t)
        pairs = neighbor_pairs(x, rad, box, lub)
        at_rest = compute_forces(x, rad, box, None, None, lub, con, pairs)
        b = np.column_stack([at_rest.force_hydro, at_rest.torque]).reshape(-1)
        A = scipy.sparse.diags(m6) + tau * resistance_matrix(x, rad, box, lub, pairs)
        u = np.column_stack([v, w]).reshape(-1)
        u = scipy.sparse.linalg.spsolve(A.tocsc(), m6 * u + tau * b).reshape(n, 6)
        return u[:, :3], u[:, 3:], pairs

    t, rows, next_sample = 0.0, [], SAMPLE_STRAIN
    f_contact = compute_forces(x, rad, cell.box_at(0.0), v, w, lub, con).force_contact
    while t < strain - 1e-12:
        v = v + 0.5 * dt * f_contact / mass[:, None]
        v, w, _ = lubrication_kick(t, v, w, 0.5 * dt)
        x = x + dt * v
        t += dt
        box = cell.box_at(t)
        k = np.floor(x[:, 1] / box.Ly + 0.5)  # keep centres in the primary Lees-Edwards box
        x[:, 1] -= k * box.Ly
        x[:, 0] -= k * cell.strain(t) * box.Ly
        v[:, 0] -= k * box.velocity_jump
        f_contact = compute_forces(x, rad, box, v, w, lub, con).force_contact
        v = v + 0.5 * dt * f_contact / mass[:, None]
        v, w, pairs = lubrication_kick(t, v, w, 0.5 * dt)
        if t >= next_sample - 1e-12:
            f = compute_forces(x, rad, box, v, w, lub, con, pairs)
            rows.append((t, f.shear_stress_hydro, f.shear_stress_contact))
            next_sample += SAMPLE_STRAIN
            if not np.all(np.isfinite(rows[-1])) or abs(rows[-1][1]) > 1e6:
                break  # unstable
    return dt, np.array(rows)


def block_mean(x: np.ndarray, blocks: int = 6) -> tuple[float, float]:
    means = [b.mean() for b in np.array_split(x, blocks)]
    return float(np.mean(x)), float(np.std(means, ddof=1) / np.sqrt(blocks))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--strain", type=float, default=4.0)
    parser.add_argument("--factors", type=float, nargs="+", default=[1.0, 2.0, 4.0],
                        help="steps in units of 0.5 sqrt(m / k)")  # fmt: skip
    args = parser.parse_args()
    cases = [("engine (squeeze implicit)", None)] + [
        (f"all lubrication implicit, {f:g} x 0.5 sqrt(m/k)", f) for f in args.factors
    ]
    table, dt_engine = [], None
    for name, factor in cases:
        t0 = time.process_time()
        if factor is None:
            dt, rows = run_engine(args.n, args.strain)
            dt_engine = dt
        else:
            dt, rows = run_all_implicit(args.n, args.strain, factor)
        cpu = time.process_time() - t0
        late = rows[:, 0] > 1.0
        stable = rows[-1, 0] >= args.strain - 1e-9
        h, eh = block_mean(rows[late, 1]) if stable else (np.nan, np.nan)
        c, ec = block_mean(rows[late, 2]) if stable else (np.nan, np.nan)
        table.append([name, f"{dt:.3g}", f"{dt / dt_engine:.1f}", f"{1 / dt:.0f}", f"{cpu:.0f}",
                      "yes" if stable else f"no (strain {rows[-1, 0]:.2f})",
                      f"{h:.2f} +- {eh:.2f}", f"{c:.2f} +- {ec:.2f}",
                      " ".join(f"{s:.2f}" for s in rows[:3, 1])])  # fmt: skip
    print_table(
        ["scheme", "dt", "x engine dt", "steps/strain", "CPU s", "stable",
         "sigma_xy hydro", "sigma_xy contact", "first 3 samples, hydro"],
        table,
        f"N = {args.n}, bulk phi = 0.50, St = 0.01, strains 1-{args.strain:g}; {machine()}; "
        f"load {os.getloadavg()[0]:.2f}",
    )  # fmt: skip


if __name__ == "__main__":
    main()
