"""Step, cost and accuracy of the inertial model with all of its lubrication implicit.

``Inertial(squeeze="implicit")`` takes only the squeeze backward-Euler, so its step is set
by the sliding and rolling lubrication at h_min (22 times the explicit step);
``Inertial(squeeze="implicit", lubrication="implicit")`` takes every mode (squeeze,
sliding, rolling, their couplings) backward-Euler after each half kick of velocity
Verlet (``plugin_src/core/implicit_lubrication.hpp``),

    (M + tau R) U' = M U* + tau b,    tau = dt / 2,

and its step is half the contact spring's period. This script integrates the same bulk
cell (Lees-Edwards, steady shear, phi = 0.50, monodisperse, St = 0.01, no one-body drag,
the seed's lubrication and contacts) with the implicit squeeze and with the whole
lubrication implicit at each residual of ``--rtols`` (its kicks' conjugate gradients)
and each ``--safeties`` (the step in units of the contact period sqrt(m / k); above the
model's cap of 0.5 on purpose, to find the stability limit). From the same start
(``--seed``) it prints, per scheme, the step, steps per unit strain, CPU time, CG
iterations per kick, the mean hydrodynamic and contact shear stresses over strains 1 to
``--strain`` (standard errors from 6 blocks) and the first samples (a common start, so
they agree while the trajectories have not diverged).

Run:  OMP_NUM_THREADS=1 python benchmarks/step_limit_implicit_lubrication.py --n 200 \
          --strain 40 --rtols 1e-6 1e-4 1e-3 [--safeties 1 2] [--seed 1]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _common import machine, print_table

from hoomd_confsusp.models import Inertial, ShearCellSpec, Species, SteadyShear
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell
from hoomd_confsusp.shear.integrate import Integration

SAMPLE_STRAIN = 0.02


def make_cell(n: int, strain: float, lubrication: str = "explicit", safety: float = 0.5,
              seed: int = 0) -> ShearCell:  # fmt: skip
    box = box_for_volume_fraction(np.ones(n), 0.5)
    integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit",
                     lubrication=lubrication)  # fmt: skip
    object.__setattr__(integ, "safety", safety)  # past the model's cap where asked
    spec = ShearCellSpec(
        gap=None, phi=0.5, Lx=box.Lx, Lz=box.Lz, species=(Species("A", 1.0, 1.0),),
        protocol=SteadyShear(strain_total=strain, analysed_strain=strain), integrator=integ,
        seed=seed,
    )  # fmt: skip
    return ShearCell(spec)


def run_engine(cell: ShearCell, strain: float, rtol: float | None = None):
    """Samples (strain, hydro, contact) to ``strain`` and the CG iterations per kick.

    ``rtol``: the whole lubrication's kicks solved to this relative residual.
    """
    if rtol is not None:
        Integration.LUBRICATION_RTOL = rtol
    rows = []
    while cell.time < strain - 1e-12:
        cell.advance(min(cell.time + SAMPLE_STRAIN, strain))
        s = cell.sample()
        rows.append((cell.time, s["stress_xy_hydro"], s["stress_xy_contact"]))
        if not np.all(np.isfinite(rows[-1])) or abs(rows[-1][1]) > 1e6:
            break  # unstable
    return np.array(rows), cell.squeeze_iterations / (2 * max(cell.step, 1))


def block_mean(x: np.ndarray, blocks: int = 6) -> tuple[float, float]:
    means = [b.mean() for b in np.array_split(x, blocks)]
    return float(np.mean(x)), float(np.std(means, ddof=1) / np.sqrt(blocks))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--strain", type=float, default=4.0)
    parser.add_argument("--seed", type=int, default=0, help="the packing's random seed")
    parser.add_argument("--rtols", type=float, nargs="*", default=[1e-4],
                        help="whole lubrication implicit: CG residuals")  # fmt: skip
    parser.add_argument("--safeties", type=float, nargs="*", default=[],
                        help="whole lubrication implicit: steps in units of sqrt(m / k) "
                             "(at the default residual)")  # fmt: skip
    args = parser.parse_args()
    default_rtol = Integration.LUBRICATION_RTOL
    cases = ([("squeeze implicit", "explicit", 0.5, None)]
             + [(f"all implicit, rtol {r:g}", "implicit", 0.5, r) for r in args.rtols]
             + [(f"all implicit, safety {f:g}", "implicit", f, default_rtol)
                for f in args.safeties])  # fmt: skip
    table, dt_squeeze = [], None
    for name, lubrication, safety, rtol in cases:
        cell = make_cell(args.n, args.strain, lubrication, safety, args.seed)
        t0 = time.process_time()
        rows, its = run_engine(cell, args.strain, rtol)
        cpu = time.process_time() - t0
        dt = cell.dt_inertial
        dt_squeeze = dt_squeeze or dt
        late = rows[:, 0] > 1.0
        stable = rows[-1, 0] >= args.strain - 1e-9
        h, eh = block_mean(rows[late, 1]) if stable else (np.nan, np.nan)
        c, ec = block_mean(rows[late, 2]) if stable else (np.nan, np.nan)
        table.append([name, f"{dt:.3g}", f"{dt / dt_squeeze:.1f}", f"{1 / dt:.0f}", f"{cpu:.0f}",
                      f"{its:.1f}", "yes" if stable else f"no (strain {rows[-1, 0]:.2f})",
                      f"{h:.3f} +- {eh:.3f}", f"{c:.3f} +- {ec:.3f}",
                      " ".join(f"{s:.2f}" for s in rows[:3, 1])])  # fmt: skip
    print_table(
        ["scheme", "dt", "x squeeze dt", "steps/strain", "CPU s", "CG its/kick", "stable",
         "sigma_xy hydro", "sigma_xy contact", "first 3 samples, hydro"],
        table,
        f"N = {args.n}, bulk phi = 0.50, St = 0.01, seed {args.seed}, strains 1-{args.strain:g}; "
        f"{machine()}; load {os.getloadavg()[0]:.2f}",
    )  # fmt: skip


if __name__ == "__main__":
    main()
