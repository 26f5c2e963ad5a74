"""The implicit squeeze in HOOMD-blue (``hoomd.confsusp.methods.Verlet``, ``LeesEdwards``).

With ``squeeze="implicit"`` the component takes the squeeze lubrication backward-Euler
after each half kick, with the embedded engine's solver (``core/implicit_squeeze.hpp``).
Checked against the embedded engine's ``Inertial(squeeze="implicit")`` from the same
start (St = 0.01, no drag, both solvers at rtol 1e-12):

* between walls of lubricating particles (the partners of prescribed velocity) and in a
  sheared Lees-Edwards bulk (image velocities across the y faces): positions and
  velocities agree to round-off over one uninterrupted run (measured 1e-15 after 30
  steps), and the two solvers take the same number of conjugate-gradient iterations;
* the logged stress: HOOMD-blue's lubrication stress is the non-squeeze part at the
  half-step velocities plus the squeeze at the velocities of the last kick (its impulse
  rate); by linearity in the velocities that is S(v_half) + SQ(v - v_half), with S the
  full lubrication evaluated by ``hoomd_confsusp`` and SQ the squeeze summed here pair
  by pair (pairs within range, gap regularised at h_min): equal to round-off. The same
  for the wall traction;
* the refusals: no Lubrication force, a bad tolerance.

(Why one uninterrupted run: the embedded engine re-evaluates the forces at the full-step
velocities at the start of each C++ call, HOOMD-blue keeps its last evaluation; the two
then differ at O(dt), as documented for the embedded engine's own splits.)

Skipped, with the reason shown, where HOOMD-blue or the component is not importable.
"""

import numpy as np
import pytest
from hoomd_support import require_hoomd  # noqa: E402

hoomd = require_hoomd()

from hoomd_confsusp import hoomd_engine  # noqa: E402
from hoomd_confsusp.models import (  # noqa: E402
    Inertial,
    OscillatoryShear,
    ShearCellSpec,
    Wall,
)
from hoomd_confsusp.resistance import pair_resistance  # noqa: E402
from hoomd_confsusp.shear import ShearCell  # noqa: E402

SAME = 1e-10
RTOL = 1e-12
STEPS = 40


def make_spec(bulk):
    integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit")
    if bulk:
        return ShearCellSpec(gap=None, phi=0.45, Lx=6.0, Lz=6.0, seed=3, integrator=integ,
                             protocol=OscillatoryShear(gamma0=0.5, cycles=1.0))  # fmt: skip
    return ShearCellSpec(gap=2.0, phi=0.35, Lx=7.0, Lz=7.0, seed=2, integrator=integ,
                         wall=Wall(particle_diameter=0.2, lubrication=True),
                         protocol=OscillatoryShear(gamma0=0.1, cycles=1.0))  # fmt: skip


def start_both(sp, seed=5):
    """The embedded cell and the same particles in HOOMD-blue, random velocities and spins."""
    emb = ShearCell(sp)
    emb.SQUEEZE_RTOL = RTOL
    c = emb.cell
    rng = np.random.default_rng(seed)
    emb.velocities = emb.velocities + 0.3 * rng.normal(size=(emb.n, 3))
    emb.omegas = 0.3 * rng.normal(size=(emb.n, 3))
    pos, rad, tid, vel = hoomd_engine.cell_particles(emb, sp)
    spins = np.vstack([emb.omegas, np.zeros((len(pos) - emb.n, 3))])
    p = sp.protocol
    if sp.bulk:
        box = emb.box_at(0.0)
        kw = dict(lees_edwards=hoomd_engine.LeesEdwardsDrive(
            strain_amplitude=p.gamma0, omega=p.omega, shear_rate=0.0))  # fmt: skip
    else:
        box = c.box
        kw = dict(wall_drive=hoomd_engine.WallDrive(gap=c.H, strain_amplitude=p.gamma0,
                                                    omega=p.omega),
                  wall_lubrication=True)  # fmt: skip
    run = hoomd_engine.build_simulation(
        pos, rad, box, lubrication=sp.lubrication, contact=sp.contact, velocities=vel,
        angular_velocities=spins, typeid=tid, type_names=c.types, dt=emb.dt_inertial,
        density=sp.integrator.stokes_number, volume=c.stress_volume, squeeze="implicit",
        squeeze_rtol=RTOL, **kw,
    )  # fmt: skip
    return emb, run


def hoomd_spheres(run, n):
    snap = run.simulation.state.get_snapshot()
    L = np.array(snap.configuration.box[:3])
    return snap, L


def squeeze_sum(emb, velocities, frames=True):
    """The squeeze summed pair by pair at these sphere velocities: forces on the spheres,
    the virial sum r (x) F and the force on the top wall. frames: the walls move with the
    drive and Lees-Edwards images with the box's velocity jump (False: both at rest, the
    linear part, for a difference of two velocity fields)."""
    lub = emb.spec.lubrication
    t = emb.time
    box = emb.box_at(t)
    x, a = emb.positions, emb.radii
    force, W, wall_top = np.zeros((emb.n, 3)), np.zeros((3, 3)), np.zeros(3)

    def pair(ai, aj, r_ij, v_rel):
        scale = ai * aj / (ai + aj)
        r = np.linalg.norm(r_ij)
        h = r - ai - aj
        if h > lub.h_max * scale:
            return np.zeros(3)
        c = lub.viscosity * pair_resistance(ai, aj, max(h, lub.h_min * scale)).squeeze
        n = r_ij / r
        f = -c * (n @ v_rel) * n
        W[:] += np.outer(r_ij, f)
        return f

    jump = emb.strain_rate(t) * box.Ly if (frames and box.kind == "lees_edwards") else 0.0
    for i in range(emb.n):
        for j in range(i + 1, emb.n):
            r_ij = box.minimum_image(x[i] - x[j])
            crossings = np.round((x[i] - x[j] - r_ij)[1] / box.Ly)
            v_j = velocities[j] + np.array([crossings * jump, 0.0, 0.0])
            f = pair(a[i], a[j], r_ij, velocities[i] - v_j)
            force[i] += f
            force[j] -= f
    if not emb.spec.bulk:
        disp = emb.wall_displacements(t)
        wall_v = emb.wall_velocities(t) if frames else (0.0, 0.0)
        for side, wall in enumerate(emb.cell.walls):
            wp = wall.positions(disp[side])
            vw = np.array([wall_v[side], 0.0, 0.0])
            for i in range(emb.n):
                d = box.minimum_image(x[i] - wp)
                for k in np.nonzero(np.linalg.norm(d, axis=1) < a[i] + 2 * wall.radius)[0]:
                    f = pair(a[i], wall.radius, d[k], velocities[i] - vw)
                    force[i] += f
                    if wall.type_name == "wall_top":
                        wall_top -= f
    return force, W, wall_top


@pytest.fixture(scope="module", params=[False, True], ids=["particle-walls", "lees-edwards"])
def after_steps(request):
    """(bulk, embedded cell, HOOMD run) after STEPS uninterrupted steps of each engine."""
    emb, run = start_both(make_spec(request.param))
    run.simulation.run(STEPS)
    emb.advance(STEPS * emb.dt_inertial)
    return request.param, emb, run


def test_the_trajectory_is_the_embedded_engines(after_steps):
    bulk, emb, run = after_steps
    assert emb.step == STEPS
    snap, L = hoomd_spheres(run, emb.n)
    x = snap.particles.position[: emb.n] + snap.particles.image[: emb.n] * L
    box = emb.box_at(emb.time)
    d = box.minimum_image(x - emb.positions) if bulk else x - emb.positions
    if not bulk:
        d -= np.round(d / L) * L
    v = snap.particles.velocity[: emb.n]
    vmax = np.abs(emb.velocities).max()
    assert np.abs(d).max() < SAME
    assert np.abs(v - emb.velocities).max() < SAME * max(1.0, vmax)
    # the same linear systems: the same conjugate-gradient iterations, kick by kick
    assert run.spheres.squeeze_iterations == emb.squeeze_iterations > 2 * STEPS
    assert run.lubrication._cpp_obj.getNSqueezeRecords() > 0


def test_the_logged_stress_is_the_squeeze_at_the_last_kick(after_steps):
    bulk, emb, run = after_steps
    dt = emb.dt_inertial
    # HOOMD-blue evaluated the non-squeeze forces F at x(n) with the half-step velocities
    # v_half; the last kick then solved M v = M (v_half + tau F/m) + tau F_sq(v). Its
    # logged stress is NS(v_half) + SQ(v) = S(v_half) + SQ(v - v_half) (SQ affine in v,
    # its frame part cancels), S the full lubrication that hoomd_confsusp evaluates.
    snap, _ = hoomd_spheres(run, emb.n)
    n = emb.n
    f_net = np.array(run.lubrication.forces)[:n] + np.array(run.contact.forces)[:n]
    v = np.array(snap.particles.velocity[:n], dtype=float)
    tau = 0.5 * dt
    f_sq, _, _ = squeeze_sum(emb, v)
    v_half = v - tau * (f_net + f_sq) / emb.mass[:, None]
    w_half = emb.omegas - tau * np.array(run.lubrication.torques)[:n] / emb.inertia[:, None]
    ev = emb.evaluate(v_half, w_half, emb.time)
    _, W_sq, top_sq = squeeze_sum(emb, v - v_half, frames=False)
    expected = -(ev.virial_hydro + W_sq) / emb.cell.stress_volume
    logged = np.reshape(run.lubrication.stress, (3, 3))
    scale = np.abs(expected).max()
    assert scale > 0.01
    assert np.abs(W_sq).max() > 1e-3 * np.abs(ev.virial_hydro).max()  # the term matters
    assert logged == pytest.approx(expected, abs=1e-8 * scale)
    if not bulk:
        # the force on the top wall's particles; ev holds the wall's force on the spheres
        top = np.array(run.lubrication.type_force("wall_top")) + np.array(
            run.contact.type_force("wall_top")
        )
        want = -ev.wall_force_top + top_sq
        assert np.abs(top_sq).max() > 1e-4 * np.abs(want).max()
        assert top == pytest.approx(want, abs=1e-8 * np.abs(want).max())


def test_implicit_needs_a_lubrication_force_and_a_sane_tolerance():
    with pytest.raises(ValueError, match="squeeze_rtol"):
        hoomd.confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit",
                                      squeeze_rtol=2.0)  # fmt: skip
    sim = hoomd.Simulation(device=hoomd.device.CPU(), seed=1)
    snap = hoomd.Snapshot()
    snap.configuration.box = [10, 10, 10, 0, 0, 0]
    snap.particles.N = 2
    snap.particles.types = ["A"]
    snap.particles.position[:] = [[0, 0, 0], [2.05, 0, 0]]
    snap.particles.diameter[:] = 2.0
    snap.particles.moment_inertia[:] = [0.4, 0.4, 0.4]
    sim.create_state_from_snapshot(snap)
    nlist = hoomd.md.nlist.Cell(buffer=0.1)
    method = hoomd.confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit")
    sim.operations.integrator = hoomd.md.Integrator(
        dt=1e-4, methods=[method], forces=[hoomd.confsusp.force.Contact(nlist)]
    )
    with pytest.raises(RuntimeError, match="exactly one hoomd.confsusp.force.Lubrication"):
        sim.run(1)


def test_an_approaching_pair_is_damped_by_backward_euler():
    """Two spheres approaching head-on, no other force: one step by hand."""
    sim = hoomd.Simulation(device=hoomd.device.CPU(), seed=1)
    snap = hoomd.Snapshot()
    snap.configuration.box = [10, 10, 10, 0, 0, 0]
    snap.particles.N = 2
    snap.particles.types = ["A"]
    gap = 0.01
    snap.particles.position[:] = [[-(1 + gap / 2), 0, 0], [1 + gap / 2, 0, 0]]
    snap.particles.velocity[:] = [[1.0, 0, 0], [-1.0, 0, 0]]
    m = 0.05
    snap.particles.mass[:] = m
    snap.particles.diameter[:] = 2.0
    snap.particles.moment_inertia[:] = [0.4 * m] * 3
    sim.create_state_from_snapshot(snap)
    nlist = hoomd.md.nlist.Cell(buffer=0.1)
    lub = hoomd.confsusp.force.Lubrication(nlist, viscosity=1.0)
    method = hoomd.confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit",
                                           squeeze_rtol=1e-13)  # fmt: skip
    dt = 1e-3
    sim.operations.integrator = hoomd.md.Integrator(dt=dt, methods=[method], forces=[lub],
                                                    integrate_rotational_dof=True)  # fmt: skip
    sim.run(1)
    # head-on: the squeeze is the only force (no sliding, no spin); the relative velocity
    # w = v_0 - v_1 obeys w' = w / (1 + tau 2 c / m) at each kick, c at that kick's gap
    tau = 0.5 * dt
    w = 2.0
    c0 = pair_resistance(1.0, 1.0, gap).squeeze
    w = w / (1 + tau * 2 * c0 / m)
    gap1 = gap - dt * w
    c1 = pair_resistance(1.0, 1.0, max(gap1, 0.002 * 0.5)).squeeze
    w = w / (1 + tau * 2 * c1 / m)
    v = sim.state.get_snapshot().particles.velocity
    assert v[0, 0] - v[1, 0] == pytest.approx(w, rel=1e-10)
    assert v[0, 0] + v[1, 0] == pytest.approx(0.0, abs=1e-12)  # momentum
    # explicitly this step would reverse the approach (dt 2 c / m >> 2)
    assert 2 * dt * c0 / m > 10
    assert method.squeeze_iterations >= 2


@pytest.mark.parametrize("bulk", [False, True], ids=["particle-walls", "lees-edwards"])
def test_the_first_logged_stress_has_the_squeeze_of_the_start(bulk):
    # before any kick the force reports the squeeze at the evaluation's velocities, so a
    # run's first logged frame (t = 0) is the embedded engine's sample of the start
    sp = make_spec(bulk)
    emb, run = start_both(sp)
    run.simulation.run(0)
    ev = emb.evaluate(emb.velocities, emb.omegas, 0.0)
    expected = -ev.virial_hydro / emb.cell.stress_volume
    logged = np.reshape(run.lubrication.stress, (3, 3))
    _, W_sq, _ = squeeze_sum(emb, emb.velocities)
    assert np.abs(W_sq).max() > 1e-3 * np.abs(ev.virial_hydro).max()  # the squeeze matters
    assert logged == pytest.approx(expected, abs=1e-9 * np.abs(expected).max())
