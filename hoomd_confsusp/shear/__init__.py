"""The embedded engine: lubrication-repulsion dynamics of a sheared cell.

``run_shear(spec, out_dir)`` builds the cell of a :class:`~hoomd_confsusp.models.ShearCellSpec`,
shears it with the chosen protocol and integrator, and writes

* ``trajectory.gsd``: frames in the HOOMD schema (types for species and walls, diameters
  in every frame, velocities, angular momenta, images, and the logged scalars of the frame
  under ``log/confsusp/``),
* ``log.gsd``: log-only frames, one per stress sample (same ``log/confsusp/`` names),
* ``checkpoint.npz``: the full double-precision state at the last frame (resume point),
* ``summary.json``: the run's parameters and its rheology.

All writes are atomic (temporary file + rename, or appended GSD frames that are flushed
before the checkpoint that records them). Calling ``run_shear`` again on the same folder
resumes from the checkpoint; the overdamped integrator then gives the same result as an
uninterrupted run.

Forces (units: a, eta_f, time 1/gammadot_0). Suspension spheres interact pairwise by
lubrication and contact repulsion; with rough walls also by contact (and optionally
lubrication) with the wall particles; with smooth walls by contact with the planes. Each
sphere also feels the isolated-sphere Stokes drag ``-self_drag (6 pi a (U - U_inf),
8 pi a^3 (w - w_inf))`` relative to the linear profile ``U_inf`` between the walls (bulk:
the imposed flow), which keeps the overdamped problem non-singular.

Stresses (each the ``[y, x]`` component of ``-W/V``): ``stress_xy_hydro`` (pair
lubrication, including pairs with wall particles), ``stress_xy_contact`` (pair and wall
contacts), their sum ``stress_xy`` (the seed's particle stress, from which ``eta_star``
follows), ``stress_xy_drag`` (the virial of the one-body drags D, see
:func:`drag_stress_xy`: the stress the model's mean-field solvent carries), and
``stress_xy_wall = (F_top - F_bottom)_x / (2 A)`` from the forces the walls exert on the
suspension. For a force-balanced (overdamped) cell, ``stress_xy_wall = stress_xy +
stress_xy_drag`` at every instant; the wall traction equals the pair stress when the
one-body drag is negligible. All of them are invariant under a rigid translation of the
cell (walls included; in a Lees-Edwards box, of the spheres). Overdamped runs also log the
split by cause (``stress_xy_hydro_contact_driven``, ``stress_xy_contact_total``,
``stress_xy_hydro_flow_driven``; see ``ShearCell._sample_velocities`` and
``docs/physics.md``).

Modules:
    cell: :class:`~hoomd_confsusp.shear.cell.ShearCell`, the state of a run, built from
        the classes of the modules below.
    geometry: the walls' motion, the gap, the box at time t, the imposed flow.
    neighbours: pair lists with a skin, and the walls' partners of the spheres.
    forces: the forces and stresses of one velocity field (``Evaluation``).
    solve: the overdamped problem A U' = F and the SPD solvers (``ReusedCholesky``).
    integrate: overdamped steps and inertial velocity Verlet (``ShearCell.advance``).
    sampling: logged scalars, GSD frames, checkpoints, the log files.
    run: ``run_shear`` (the output folder, resuming), the summary and its rheology.
"""

from hoomd_confsusp.shear.cell import ShearCell
from hoomd_confsusp.shear.forces import Evaluation
from hoomd_confsusp.shear.run import (
    bulk_normal_stress,
    rheology_summary,
    run_shear,
    step_warnings,
)
from hoomd_confsusp.shear.sampling import LOG_PREFIX, drag_stress_xy
from hoomd_confsusp.shear.sampling import _read_log as _read_log  # used by scripts and tests
from hoomd_confsusp.shear.solve import ReusedCholesky, solve_spd, solve_spd_many

__all__ = [
    "LOG_PREFIX",
    "Evaluation",
    "ReusedCholesky",
    "ShearCell",
    "bulk_normal_stress",
    "drag_stress_xy",
    "rheology_summary",
    "run_shear",
    "solve_spd",
    "solve_spd_many",
    "step_warnings",
]
