# ruff: noqa: D103
"""Lees-Edwards shear of a periodic box (hoomd.confsusp.methods.LeesEdwards)."""

import math

import numpy as np
import pytest

hoomd = pytest.importorskip("hoomd", reason="the hoomd.confsusp tests need HOOMD-blue")
confsusp = pytest.importorskip(
    "hoomd.confsusp", reason="the hoomd.confsusp component is not installed"
)


def wrapped_tilt(strain, Lx, Ly):
    offset = strain * Ly
    return (offset - Lx * math.floor(offset / Lx + 0.5)) / Ly


def test_crossing_shifts_the_velocity_and_the_tilt_follows_the_strain(make_sim):
    # free spheres (no forces): one leaves through the top face, one through the bottom,
    # one stays; steady shear to a strain of 2.6, so the tilt wraps twice
    L, gammadot, dt = 10.0, 0.5, 0.01
    pos = [[0.0, 4.95, 0.0], [1.0, -4.95, 1.0], [2.0, 0.0, 2.0]]
    vel = [[0.3, 1.0, 0.0], [-0.2, -1.0, 0.0], [0.1, 0.0, 0.0]]
    sim = make_sim(pos, 1.0, velocities=vel, box=(L, L, L))
    le = confsusp.methods.LeesEdwards(filter=hoomd.filter.All(), shear_rate=gammadot)
    sim.operations.integrator = hoomd.md.Integrator(dt=dt, methods=[le])
    sim.run(10)  # both moving spheres cross in this time (0.05 / 1.0 = 5 steps)
    snap = sim.state.get_snapshot()
    v = snap.particles.velocity
    assert list(snap.particles.image[:, 1]) == [1, -1, 0]
    assert v[0] == pytest.approx([0.3 - gammadot * L, 1.0, 0.0], abs=1e-14)
    assert v[1] == pytest.approx([-0.2 + gammadot * L, -1.0, 0.0], abs=1e-14)
    assert v[2] == pytest.approx(vel[2], abs=1e-14)
    for steps in (1, 200, 320):
        sim.run(steps)
        strain = gammadot * sim.timestep * dt
        assert le.strain == pytest.approx(strain, rel=1e-12)
        assert sim.state.box.xy == pytest.approx(wrapped_tilt(strain, L, L), abs=1e-12)
        assert abs(sim.state.box.xy) <= 0.5 + 1e-12
    # the unwrapped x of the spheres that crossed includes the images' offset: sphere 2,
    # which never crossed, moved by v t only
    snap = sim.state.get_snapshot()
    t = sim.timestep * dt
    x2 = snap.particles.position[2, 0] + L * snap.particles.image[2, 0]
    assert x2 - 2.0 == pytest.approx(0.1 * t, abs=1e-10)


def test_without_shear_it_integrates_as_constant_volume(make_sim):
    # lubricating spheres in a box at rest: the same trajectory as HOOMD-blue's own
    # velocity Verlet with rotations (its NO_SQUISH free rotor is exact for spheres)
    rng = np.random.default_rng(4)
    n = 12
    pos = rng.uniform(-2.5, 2.5, size=(n, 3))
    while True:  # no overlaps at the start
        d = pos[:, None] - pos[None]
        d -= 6.0 * np.round(d / 6.0)
        r = np.linalg.norm(d, axis=-1) + 10 * np.eye(n)
        if r.min() > 1.05:
            break
        pos = rng.uniform(-2.5, 2.5, size=(n, 3))
    vel, om = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    out = []
    for method in ("constant_volume", "lees_edwards"):
        sim = make_sim(pos, 1.0, velocities=vel, omegas=om, box=(6.0, 6.0, 6.0))
        lub = confsusp.force.Lubrication(hoomd.md.nlist.Cell(buffer=0.2), h_max=0.5)
        if method == "lees_edwards":
            m = confsusp.methods.LeesEdwards(filter=hoomd.filter.All())
        else:
            m = hoomd.md.methods.ConstantVolume(filter=hoomd.filter.All())
        sim.operations.integrator = hoomd.md.Integrator(
            dt=2e-4, forces=[lub], methods=[m], integrate_rotational_dof=True
        )
        sim.run(300)
        snap = sim.state.get_snapshot()
        p = snap.particles
        out.append((np.array(p.position), np.array(p.velocity), np.array(p.angmom),
                    np.array(p.orientation), lub.n_pairs))  # fmt: skip
    (x0, v0, a0, q0, n0), (x1, v1, a1, q1, n1) = out
    assert n0 > 0
    np.testing.assert_allclose(x1, x0, atol=1e-12)
    np.testing.assert_allclose(v1, v0, atol=1e-11)
    # the angular-momentum quaternion depends on the orientation; compare both (up to
    # the sign of the quaternion)
    sign = np.sign(np.sum(q0 * q1, axis=1))[:, None]
    np.testing.assert_allclose(q1 * sign, q0, atol=1e-10)
    np.testing.assert_allclose(a1 * sign, a0, atol=1e-10)


def test_it_refuses_anisotropic_particles(make_sim):
    sim = make_sim([[0.0, 0.0, 0.0]], 1.0, omegas=[[0.0, 0.0, 1.0]])
    snap = sim.state.get_snapshot()
    snap.particles.moment_inertia[:] = [[0.1, 0.2, 0.1]]
    sim.state.set_snapshot(snap)
    le = confsusp.methods.LeesEdwards(filter=hoomd.filter.All(), shear_rate=1.0)
    sim.operations.integrator = hoomd.md.Integrator(
        dt=1e-3, methods=[le], integrate_rotational_dof=True
    )
    with pytest.raises(RuntimeError, match="isotropic moment of inertia"):
        sim.run(1)
