"""Run a small cell in HOOMD-blue with the component, serially or under mpirun, and save the
final state (by particle tag) and the logged stresses: the helper of test_hoomd_mpi.py.

Usage: [mpirun -n R] python mpi_run.py CASE STEPS OUT.npz [NX NY NZ]

CASE: confined, bulk, brownian, or confined_implicit, bulk_implicit (the squeeze taken
implicitly, with spheres 100 times lighter, so that the explicit step would be unstable).
"""

import sys

import numpy as np


def build(case, decomposition):
    import hoomd

    from hoomd_confsusp import hoomd_engine
    from hoomd_confsusp.box import Box
    from hoomd_confsusp.contact import ContactModel
    from hoomd_confsusp.lubrication import LubricationModel
    from hoomd_confsusp.packing import random_packing

    rng = np.random.default_rng(3)
    implicit = case.endswith("_implicit")
    case = case.removesuffix("_implicit")
    if case == "brownian":
        return build_brownian(rng, decomposition)
    lub = LubricationModel(h_max=0.5)
    con = ContactModel(stiffness=1e3)
    if case == "bulk":
        n = 120
        radii = np.where(rng.random(n) < 0.5, 1.0, 0.7)
        box = Box(12.0, 12.0, 12.0, kind="lees_edwards", strain=0.1, shear_rate=0.5)
        p = random_packing(radii, box, seed=5)
        pos, rad, typeid, types = p.positions, p.radii, np.zeros(n, int), ("A",)
        vel = rng.normal(size=(n, 3))
        drive, lees = None, hoomd_engine.LeesEdwardsDrive(shear_rate=0.5)
    else:
        n = 80
        radii = np.where(rng.random(n) < 0.5, 1.0, 0.7)
        box = Box(12.0, 5.0, 12.0)
        p = random_packing(radii, box, seed=5)
        # two square lattices of wall spheres (radius 0.5) touching the slab faces
        g = np.arange(-6.0, 6.0, 1.0) + 0.5
        gx, gz = np.meshgrid(g, g, indexing="ij")
        n_w = gx.size
        bottom = np.c_[gx.ravel(), np.full(n_w, -2.5 - 0.5), gz.ravel()]
        top = np.c_[gx.ravel(), np.full(n_w, 2.5 + 0.5), gz.ravel()]
        pos = np.vstack([p.positions, bottom, top])
        rad = np.concatenate([p.radii, np.full(2 * n_w, 0.5)])
        typeid = np.concatenate([np.zeros(n, int), np.ones(n_w, int), np.full(n_w, 2)])
        types = ("A", "wall_bottom", "wall_top")
        vel = np.vstack([rng.normal(size=(n, 3)), np.zeros((2 * n_w, 3))])
        drive = hoomd_engine.WallDrive(gap=6.0, strain_amplitude=0.3, omega=2.0)
        lees = None
    omega = np.vstack([rng.normal(size=(n, 3)), np.zeros((len(pos) - n, 3))])
    device = hoomd.device.CPU()
    run = hoomd_engine.build_simulation(
        pos, rad, box, lubrication=lub, contact=con, velocities=vel, angular_velocities=omega,
        typeid=typeid, type_names=types, wall_drive=drive, lees_edwards=lees, dt=2e-4,
        density=0.05 if implicit else 5.0, wall_lubrication=True, device=device,
        domain_decomposition=decomposition, squeeze="implicit" if implicit else "explicit",
        squeeze_rtol=1e-12,
    )  # fmt: skip
    return run


class _BrownianRun:
    """What main() reads of a run: the simulation and a stress() of the hard-sphere part."""

    def __init__(self, sim, hm):
        self.simulation, self.hm = sim, hm


def build_brownian(rng, decomposition):
    """Overlapping bidisperse spheres: Brownian steps and the Heyes-Melrose rule."""
    import hoomd

    from hoomd_confsusp import hoomd_engine
    from hoomd_confsusp.box import Box
    from hoomd_confsusp.packing import random_packing

    n, L, eta, dt = 150, 11.0, 1.0, 1e-4
    radii = np.where(rng.random(n) < 0.5, 1.0, 0.65)
    box = Box(L, L, L, kind="lees_edwards")  # periodic, no strain
    p = random_packing(radii, box, seed=4)
    snap = hoomd_engine.make_snapshot(p.positions, p.radii * 1.03, box)
    sim = hoomd.Simulation(device=hoomd.device.CPU(), seed=7)
    if decomposition is None:
        sim.create_state_from_snapshot(snap)
    else:
        sim.create_state_from_snapshot(snap, domain_decomposition=tuple(decomposition))
    bd = hoomd.md.methods.Brownian(filter=hoomd.filter.All(), kT=1.0)
    bd.gamma["A"] = 6 * np.pi * eta * 1.0  # one type: the drag of the larger sphere
    sim.operations.integrator = hoomd.md.Integrator(dt=dt, methods=[bd])
    hm = hoomd.confsusp.update.HeyesMelrose(trigger=1, nlist=hoomd.md.nlist.Cell(buffer=0.2),
                                            viscosity=eta, dt=dt, volume=box.volume)  # fmt: skip
    sim.operations.updaters.append(hm)
    return _BrownianRun(sim, hm)


def main():
    case, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    decomposition = tuple(int(v) for v in sys.argv[4:7]) if len(sys.argv) > 4 else None
    run = build(case, decomposition)
    sim = run.simulation
    import hoomd

    from hoomd_confsusp import hoomd_engine

    # one run() call: each call re-evaluates the forces under MPI (HOOMD-blue migrates the
    # particles in prepRun), which a serial run does not; the stresses come from a log
    # writer inside the run
    log_path = out + ".log.gsd"
    if isinstance(run, _BrownianRun):
        logger = hoomd.logging.Logger(categories=["scalar", "sequence"])
        logger[("confsusp", "hs_stress")] = (lambda: list(run.hm.stress), "sequence")
        logger[("confsusp", "overlap_max")] = (lambda: run.hm.overlap_max, "scalar")
    else:
        logger = hoomd_engine.make_logger(run)
    writer = hoomd.write.GSD(trigger=hoomd.trigger.Periodic(max(1, steps // 10)),
                             filename=log_path, filter=hoomd.filter.Null(), mode="wb",
                             logger=logger)  # fmt: skip
    sim.operations.writers.append(writer)
    sim.run(steps)
    writer.flush()
    snap = sim.state.get_snapshot()
    if snap.communicator.rank == 0:
        import gsd.hoomd

        log = gsd.hoomd.read_log(log_path)
        names = sorted(k for k in log if k.startswith("log/confsusp/"))
        stresses = np.column_stack([np.asarray(log[k], float).reshape(len(log[names[0]]), -1)
                                    for k in names])  # fmt: skip
        p = snap.particles
        np.savez(out, position=p.position, image=p.image, velocity=p.velocity,
                 angmom=p.angmom, orientation=p.orientation, stresses=stresses,
                 box=np.array(snap.configuration.box))  # fmt: skip


if __name__ == "__main__":
    main()
