"""Oscillatory shear of a confined suspension in HOOMD-blue, with the ``hoomd.confsusp`` forces.

A starting point for HOOMD-blue users. The script

1. builds the seed's confined cell at a small size (spheres at phi = 0.52 between two
   rough walls of small fixed particles, the gap H/2a = 2) with the project's model
   objects (``hoomd_confsusp.models.ShearCellSpec``);
2. makes a ``hoomd.Simulation`` with the component's lubrication and contact forces and
   the oscillating-wall method (``hoomd_confsusp.hoomd_engine.build_simulation``): the top
   wall moves by u(t) = gamma0 H sin(omega t), the spheres follow velocity Verlet with
   inertia (the seed's integration, without a one-body drag);
3. logs the stresses with HOOMD-blue's own logger (``hoomd.logging.Logger``) to GSD: a
   trajectory every frame and a log-only file every sample, both with the project's log
   names (``log/confsusp/stress_xy``, ``stress_xy_hydro``, ``stress_xy_contact``, ...);
4. analyses the output with the same API as a run of the embedded engine:
   ``hoomd_confsusp.rheology.complex_viscosity`` and
   ``hoomd_confsusp.analysis.trajectory.analyze_trajectory``.

Usage (with HOOMD-blue and the component installed, see the README, "Running inside
HOOMD-blue")::

    python examples/hoomd_confined_shear.py --out hoomd_run            # about a minute on one core
    python examples/hoomd_confined_shear.py --out hoomd_run --cycles 2 --stokes-number 0.1

Units: lengths in the sphere radius a, viscosity eta_f, time in 1/gammadot_0. The seed's
Stokes number is 0.01, which needs about 3 million steps per cycle (the time step follows
the lubrication damping time m / (eta R_sq(h_min))); the default here, St = 1, needs about
30 000.

HOOMD-blue is not on PyPI: install it from conda-forge (``conda install -c conda-forge
hoomd``) and build ``plugin_src/hoomd`` against it. Without it the script says so and
exits with status 1.
"""

import argparse
import math
import pathlib
import sys

import numpy as np

INSTALL = (
    "HOOMD-blue with the hoomd.confsusp component is needed for this example.\n"
    "HOOMD-blue is not on PyPI; install it from conda-forge and build the component:\n"
    '  conda create -n confsusp -c conda-forge python=3.11 "hoomd=4.8" cmake '
    '"pybind11<3" eigen gsd\n'
    "  conda activate confsusp && pip install .\n"
    "  cmake -S plugin_src/hoomd -B build/hoomd -DCMAKE_PREFIX_PATH=$CONDA_PREFIX\n"
    "  cmake --build build/hoomd && cmake --install build/hoomd\n"
    "(see docs/installation.md, section 'HOOMD-blue (optional)', also for a HOOMD-blue "
    "built from source)."
)


def import_hoomd():
    """Return the ``hoomd`` module with the component, or exit with the install hint."""
    try:
        import hoomd
        import hoomd.confsusp  # noqa: F401 (registers hoomd.confsusp.force and .methods)
    except ImportError as err:
        name = pathlib.Path(__file__).name
        sys.exit(f"{name}: cannot import {err.name or 'hoomd'} ({err}).\n{INSTALL}")
    return hoomd


def parse_args(argv=None):
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="hoomd_run", help="output folder (default: hoomd_run)")
    p.add_argument("--gap", type=float, default=2.0, help="H / 2a (default 2)")
    p.add_argument("--phi", type=float, default=0.52, help="volume fraction (default 0.52)")
    p.add_argument("--L", type=float, default=8.0, help="wall size Lx = Lz [a] (default 8)")
    p.add_argument("--cycles", type=float, default=1.0, help="shear cycles (default 1)")
    p.add_argument("--gamma0", type=float, default=1.0, help="strain amplitude (default 1)")
    p.add_argument(
        "--stokes-number", type=float, default=1.0, help="St (default 1; the seed: 0.01)"
    )
    p.add_argument("--frames-per-cycle", type=int, default=10, help="GSD frames per cycle")
    p.add_argument("--samples-per-cycle", type=int, default=100, help="stress samples per cycle")
    p.add_argument("--seed", type=int, default=1, help="random seed of the packing")
    return p.parse_args(argv)


def make_spec(args):
    """The run as the project's engine-independent model objects."""
    from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec, Wall

    return ShearCellSpec(
        gap=args.gap,
        phi=args.phi,
        Lx=args.L,
        Lz=args.L,
        # the seed's rough walls; particle diameter 0.2 (the seed's: 0.1) keeps the
        # number of wall particles small; lubricating walls pass the shear to the spheres
        wall=Wall("rough", particle_diameter=0.2, lubrication=True),
        protocol=OscillatoryShear(gamma0=args.gamma0, cycles=args.cycles, analysed_cycles=1),
        # HOOMD-blue integrates the seed's model: inertia, pair forces only, no drag
        integrator=Inertial(stokes_number=args.stokes_number, self_drag=0.0),
        frames_per_cycle=args.frames_per_cycle,
        samples_per_cycle=args.samples_per_cycle,
        seed=args.seed,
    )


def build(hoomd, spec):
    """The ``HoomdRun`` of ``spec``: the embedded engine's packing and time step, in HOOMD."""
    from hoomd_confsusp import hoomd_engine
    from hoomd_confsusp.shear import ShearCell

    # ShearCell places the spheres (random, overlap-free) and the wall lattices and
    # computes the stable time step; HOOMD-blue then integrates the same cell
    embedded = ShearCell(spec)
    cell = embedded.cell
    wall_velocity = embedded.wall_velocities(0.0)  # (bottom, top) at t = 0
    positions, radii, typeid = [cell.positions], [cell.radii], [cell.typeid]
    velocities = [np.zeros_like(cell.positions)]
    for side, wall in enumerate(cell.walls):
        positions.append(wall.positions(0.0))
        radii.append(np.full(wall.n, wall.radius))
        typeid.append(np.full(wall.n, cell.types.index(wall.type_name)))
        velocities.append(np.tile([wall_velocity[side], 0.0, 0.0], (wall.n, 1)))
    protocol = spec.protocol
    drive = hoomd_engine.WallDrive(
        gap=cell.H, strain_amplitude=protocol.gamma0, omega=protocol.omega
    )  # top wall moves, bottom wall at rest
    run = hoomd_engine.build_simulation(
        np.vstack(positions),
        np.concatenate(radii),
        cell.box,
        lubrication=spec.lubrication,
        contact=spec.contact,
        velocities=np.vstack(velocities),
        typeid=np.concatenate(typeid),
        type_names=cell.types,
        wall_drive=drive,
        dt=embedded.dt_inertial,
        density=spec.integrator.stokes_number,  # rho = St in reduced units
        volume=cell.stress_volume,
        wall_lubrication=spec.wall.lubrication,
    )
    return run, cell


def simulate(hoomd, spec, out: pathlib.Path):
    """Run the protocol and write ``trajectory.gsd`` and ``log.gsd`` to ``out``."""
    from hoomd_confsusp import hoomd_engine

    run, cell = build(hoomd, spec)
    sim = run.simulation
    dt = sim.operations.integrator.dt
    protocol = spec.protocol
    steps_per_cycle = protocol.period / dt
    frame_period = max(1, round(steps_per_cycle / spec.frames_per_cycle))
    sample_period = max(1, round(steps_per_cycle / spec.samples_per_cycle))
    # HOOMD-blue's writers run after a step and never write the initial state, so the
    # log starts one sample late: run two samples past the protocol's end, so that the
    # last whole cycle of the log is covered
    total_steps = math.ceil(protocol.duration / dt) + 2 * sample_period
    print(
        f"{len(cell.radii)} spheres, {sum(w.n for w in cell.walls)} wall particles, "
        f"dt = {dt:.3g}, {total_steps} steps"
    )

    # HOOMD-blue's logger with the project's names (log/confsusp/...); the wall planes
    # tell the analysis where the fluid ends
    y_bottom, y_top = cell.y_surfaces
    logger = hoomd_engine.make_logger(run, wall_bottom_y=y_bottom, wall_top_y=y_top)
    out.mkdir(parents=True, exist_ok=True)
    trajectory = hoomd_engine.add_gsd_writer(
        run, out / "trajectory.gsd", period=frame_period, logger=logger
    )
    # log-only frames: no particles (filter Null), every stress sample
    log_writer = hoomd.write.GSD(
        trigger=hoomd.trigger.Periodic(sample_period),
        filename=str(out / "log.gsd"),
        filter=hoomd.filter.Null(),
        mode="wb",
        logger=logger,
    )
    sim.operations.writers.append(log_writer)
    sim.run(total_steps)
    trajectory.flush()
    log_writer.flush()


def analyse(spec, out: pathlib.Path):
    """Complex viscosity of the last cycle and the structure of the last frames."""
    import gsd.hoomd

    from hoomd_confsusp.analysis.trajectory import analyze_trajectory
    from hoomd_confsusp.rheology import complex_viscosity

    log = gsd.hoomd.read_log(out / "log.gsd")
    t = log["log/confsusp/time"]
    p = spec.protocol
    print("part        |eta*|    eta'     eta''   [eta_f, without the solvent's own]")
    for part in ("stress_xy", "stress_xy_hydro", "stress_xy_contact", "stress_xy_wall"):
        # the last whole cycle of the log (it runs a little past the protocol's end)
        cv = complex_viscosity(
            t, log[f"log/confsusp/{part}"], p.gamma0, p.omega, cycles=1, t_end=float(t[-1])
        )
        name = part[len("stress_xy_") :] or "total"
        print(f"{name:10s} {cv.eta_star:7.3f}  {cv.eta_prime:7.3f}  {cv.eta_double_prime:7.3f}")

    ta = analyze_trajectory(out / "trajectory.gsd", frames=f"last:{spec.frames_per_cycle}")
    print("layering:", ta.layering_summary())
    print("bridges per frame:", list(ta.series["n_bridges"]))


def main(argv=None):
    """Run the example."""
    args = parse_args(argv)
    hoomd = import_hoomd()
    spec = make_spec(args)
    out = pathlib.Path(args.out)
    simulate(hoomd, spec, out)
    analyse(spec, out)
    print(f"wrote {out / 'trajectory.gsd'} and {out / 'log.gsd'}")


if __name__ == "__main__":
    main()
