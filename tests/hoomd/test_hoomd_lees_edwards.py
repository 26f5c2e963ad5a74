"""Lees-Edwards shear inside HOOMD-blue (``hoomd.confsusp.methods.LeesEdwards``).

HOOMD-blue's own wrap through a tilted box moves a crossing particle's position by
``xy Ly`` but not its velocity; the method gives it the velocity of its new frame, as the
embedded engine does (``v_x -= n gammadot Ly`` for a crossing of ``n`` y faces). Checked:

* two spheres lubricating across the top face, one of them crossing it in one step: its
  velocity after the step is the half-kicked velocity minus ``gammadot Ly``, and the
  forces HOOMD-blue then evaluates equal ``hoomd_confsusp.forces.compute_forces`` on that
  state (without the shift the pair's relative velocity is off by ``gammadot Ly`` and its
  force changes sign, as found in issue 20);
* a 1000-step sheared bulk run (steady and oscillatory; 70 spheres, phi = 0.40, St = 10)
  against the embedded inertial engine from the same start: positions and velocities
  agree to 1e-10 (measured 3e-12 and 5e-11 after 1000 steps, 5 to 9 crossings of the y
  faces) and the stresses evaluated at the same state to 1e-8;
* the tilt stays within |xy Ly| <= Lx/2 under steady shear (the lattice of images is the
  strain's).

Skipped, with the reason shown, where HOOMD-blue or the component is not importable.
"""

import math

import numpy as np
import pytest
from hoomd_support import require_hoomd  # noqa: E402

hoomd = require_hoomd()

from hoomd_confsusp import hoomd_engine  # noqa: E402
from hoomd_confsusp.box import Box  # noqa: E402
from hoomd_confsusp.contact import ContactModel  # noqa: E402
from hoomd_confsusp.forces import compute_forces  # noqa: E402
from hoomd_confsusp.lubrication import LubricationModel  # noqa: E402
from hoomd_confsusp.models import (  # noqa: E402
    Inertial,
    OscillatoryShear,
    ShearCellSpec,
    SteadyShear,
)
from hoomd_confsusp.shear import ShearCell  # noqa: E402

SAME = 1e-10
# round-off differences grow along a chaotic 1000-step run (positions 3e-12 apart at its
# end, measured) and the lubrication stress, ~ 1/h, amplifies them by a/h_min ~ 1000
STRESS_SAME = 1e-8


def snapshot_state(sim):
    snap = sim.state.get_snapshot()
    p = snap.particles
    inertia = p.moment_inertia[:, 0]
    q = p.orientation
    # space-frame spin from HOOMD's conjugate quaternion p = 2 q (0, L_body)
    omega = np.array([_space_spin(q[i], p.angmom[i], inertia[i]) for i in range(p.N)])
    return np.array(p.position), np.array(p.velocity), omega, np.array(p.image)


def _qmul(a, b):
    s1, v1, s2, v2 = a[0], a[1:], b[0], b[1:]
    return np.r_[s1 * s2 - v1 @ v2, s1 * v2 + s2 * v1 + np.cross(v1, v2)]


def _space_spin(q, p, inertia):
    qc = q * np.array([1, -1, -1, -1])
    body = 0.5 * _qmul(qc, p)[1:]
    rotated = _qmul(_qmul(q, np.r_[0.0, body]), qc)[1:]
    return rotated / inertia


def test_a_sphere_crossing_the_top_face_gets_its_new_frames_velocity():
    Lx = Ly = Lz = 6.0
    gammadot = 0.7
    box = Box(Lx, Ly, Lz, kind="lees_edwards", strain=0.0, shear_rate=gammadot)
    # sphere 0 just below the top face moving up, sphere 1 just above the bottom face:
    # they lubricate through the y boundary (gap 0.05 across it)
    pos = np.array([[0.3, 2.9995, 0.0], [0.3, 2.9995 - Ly + 2.05, 0.0]])  # 2.05 apart
    vel = np.array([[0.2, 1.5, 0.0], [-0.1, 0.3, 0.0]])
    spins = np.array([[0.0, 0.0, 0.4], [0.1, 0.0, -0.2]])
    lub = LubricationModel(h_max=0.5)
    con = ContactModel()
    dt = 1e-3
    run = hoomd_engine.build_simulation(pos, np.ones(2), box, lubrication=lub, contact=con,
                                        velocities=vel, angular_velocities=spins, dt=dt,
                                        density=2.0)  # fmt: skip
    sim = run.simulation
    sim.run(0)
    # the embedded engine's velocity-Verlet step, by hand: half kick, drift, wrap with the
    # shift of the crossing sphere, forces at the half-step velocities, second half kick
    mass = 2.0 * 4.0 / 3.0 * math.pi
    inertia = 0.4 * mass
    ev0 = compute_forces(pos, np.ones(2), box, vel, spins, lubrication=lub, contact=con)
    f0, t0 = ev0.force_hydro + ev0.force_contact, ev0.torque
    assert np.array(run.lubrication.forces) + np.array(run.contact.forces) == pytest.approx(
        f0, abs=1e-10 * np.abs(f0).max()
    )
    v_half = vel + 0.5 * dt * f0 / mass
    w_half = spins + 0.5 * dt * t0 / inertia
    x1 = pos + dt * v_half
    assert x1[0, 1] > 0.5 * Ly  # sphere 0 leaves through the top face ...
    x1[0, 1] -= Ly  # ... and comes back at the bottom, behind the image's offset
    x1[0, 0] -= gammadot * dt * Ly
    shifted = v_half.copy()
    shifted[0, 0] -= gammadot * Ly
    box1 = Box(Lx, Ly, Lz, kind="lees_edwards", strain=gammadot * dt, shear_rate=gammadot)
    ev1 = compute_forces(x1, np.ones(2), box1, shifted, w_half, lubrication=lub, contact=con)
    v1 = shifted + 0.5 * dt * (ev1.force_hydro + ev1.force_contact) / mass
    w1 = w_half + 0.5 * dt * ev1.torque / inertia

    sim.run(1)
    x, v, w, img = snapshot_state(sim)
    assert img[0, 1] == 1 and img[1, 1] == 0  # it crossed the top face
    assert box1.minimum_image(x - x1) == pytest.approx(np.zeros((2, 3)), abs=1e-12)
    assert v == pytest.approx(v1, abs=1e-11)
    assert w == pytest.approx(w1, abs=1e-11)
    assert run.lees_edwards.strain == pytest.approx(gammadot * dt, rel=1e-12)
    assert np.abs(ev1.force_hydro).max() > 1.0  # the pair lubricates through the face
    # without the shift the sphere would move relative to its partner by gammadot Ly
    # more, and the lubrication would be another force altogether (issue 20: it turned
    # (28.2, 44.0) into (-112, -175) for such a pair)
    bad = compute_forces(x1, np.ones(2), box1, v_half, w_half, lubrication=lub, contact=con)
    # (the pair's normal is along y: the sliding, x, part of the force flips sign here)
    fx, bad_fx = ev1.force_hydro[0, 0], bad.force_hydro[0, 0]
    assert abs(fx) > 10.0 and abs(bad_fx - fx) > 0.5 * abs(fx)


def bulk_spec(protocol):
    return ShearCellSpec(gap=None, phi=0.40, Lx=9.0, Lz=9.0, protocol=protocol,
                         integrator=Inertial(stokes_number=10.0, self_drag=0.0),
                         seed=3)  # fmt: skip


@pytest.mark.parametrize(
    "protocol",
    [SteadyShear(strain_total=10.0),
     OscillatoryShear(gamma0=0.5, cycles=1.0)],
    ids=["steady", "oscillatory"],
)  # fmt: skip
def test_a_sheared_bulk_run_follows_the_embedded_engine(protocol):
    sp = bulk_spec(protocol)
    emb = ShearCell(sp)
    c = emb.cell
    dt = emb.dt_inertial
    rng = np.random.default_rng(8)
    v0 = emb.velocities + 2.0 * rng.normal(size=(emb.n, 3))
    w0 = 0.5 * rng.normal(size=(emb.n, 3))
    emb.velocities, emb.omegas = v0.copy(), w0.copy()
    box0 = emb.box_at(0.0)
    if isinstance(protocol, OscillatoryShear):
        drive = hoomd_engine.LeesEdwardsDrive(strain_amplitude=protocol.gamma0,
                                              omega=protocol.omega, shear_rate=0.0)  # fmt: skip
    else:
        drive = hoomd_engine.LeesEdwardsDrive(shear_rate=emb.strain_rate(0.0))
    run = hoomd_engine.build_simulation(
        c.positions, c.radii, box0, lubrication=sp.lubrication, contact=sp.contact,
        velocities=v0, angular_velocities=w0, dt=dt, density=sp.integrator.stokes_number,
        volume=box0.volume, lees_edwards=drive,
    )  # fmt: skip
    sim = run.simulation
    crossings = 0
    img_prev = None
    for k in range(1, 11):
        sim.run(100)
        emb.advance(k * 100 * dt)
        assert emb.step == k * 100
        x, v, w, img = snapshot_state(sim)
        if img_prev is not None:
            crossings += int(np.abs(img[:, 1] - img_prev[:, 1]).sum())
        img_prev = img
        box = emb.box_at(emb.time)
        d = box.minimum_image(x - emb.positions)
        assert np.abs(d).max() < SAME
        assert np.abs(v - emb.velocities).max() < SAME * max(1.0, np.abs(v).max())
        assert np.abs(w - emb.omegas).max() < SAME * max(1.0, np.abs(w).max())
        # the stresses HOOMD evaluated, at x(n) and the half-step velocities
        f, tq = emb._force
        ev = emb.evaluate(emb.velocities - 0.5 * dt * f / emb.mass[:, None],
                          emb.omegas - 0.5 * dt * tq / emb.inertia[:, None], emb.time)  # fmt: skip
        sig_h = np.reshape(run.lubrication.stress, (3, 3))
        scale = max(np.abs(sig_h).max(), 1e-3)
        assert sig_h == pytest.approx(-ev.virial_hydro / box0.volume, abs=STRESS_SAME * scale)
        assert run.lees_edwards.strain == pytest.approx(emb.strain(emb.time), abs=1e-12)
        xy = sim.state.box.xy
        assert abs(xy * box0.Ly) <= 0.5 * box0.Lx + 1e-12
    assert crossings >= 5  # spheres went through the y faces during the comparison
