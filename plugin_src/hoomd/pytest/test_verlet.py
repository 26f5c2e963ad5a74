# ruff: noqa: D103
"""Velocity Verlet with the squeeze implicit (hoomd.confsusp.methods.Verlet).

Head-on pairs carry no sliding and no spin, so the squeeze is their only force and one
step can be written by hand: each kick of length tau = dt/2 is backward Euler,
w' = (w + tau u c / m_red) / (1 + tau c / m_red), with c = eta R_sq at that kick's gap
(measured here from the explicit force, F = -c w n) and u the partner frame's approach.
"""

import numpy as np
import pytest

hoomd = pytest.importorskip("hoomd", reason="the hoomd.confsusp tests need HOOMD-blue")
confsusp = pytest.importorskip(
    "hoomd.confsusp", reason="the hoomd.confsusp component is not installed"
)

DT = 1e-3


def squeeze_coefficient(make_sim, gap):
    """Squeeze coefficient c = -F_x / w of the explicit force on sphere 0 (head-on pair)."""
    sim = make_sim([[-(1 + gap / 2), 0, 0], [1 + gap / 2, 0, 0]], 2.0,
                   velocities=[[0.5, 0, 0], [-0.5, 0, 0]])  # fmt: skip
    lub = confsusp.force.Lubrication(hoomd.md.nlist.Cell(buffer=0.2))
    sim.operations.integrator = hoomd.md.Integrator(dt=DT, forces=[lub])
    sim.run(0)
    return -lub.forces[0][0] / 1.0


def pair_sim(make_sim, gap, v0, v1, mass, implicit_group="all", rtol=1e-13):
    sim = make_sim([[-(1 + gap / 2), 0, 0], [1 + gap / 2, 0, 0]], 2.0, types=("A", "B"),
                   velocities=[[v0, 0, 0], [v1, 0, 0]], typeid=[0, 1])  # fmt: skip
    snap = sim.state.get_snapshot()
    snap.particles.mass[:] = mass
    snap.particles.moment_inertia[:] = 0.4 * mass
    sim.state.set_snapshot(snap)
    lub = confsusp.force.Lubrication(hoomd.md.nlist.Cell(buffer=0.2))
    flt = hoomd.filter.All() if implicit_group == "all" else hoomd.filter.Type(["A"])
    method = confsusp.methods.Verlet(filter=flt, squeeze="implicit", squeeze_rtol=rtol)
    sim.operations.integrator = hoomd.md.Integrator(dt=DT, methods=[method], forces=[lub],
                                                    integrate_rotational_dof=True)  # fmt: skip
    return sim, method, lub


def test_a_head_on_pair_relaxes_by_backward_euler(make_sim):
    gap, m = 0.01, 0.05
    sim, method, _ = pair_sim(make_sim, gap, 1.0, -1.0, m)
    sim.run(1)
    tau, m_red = 0.5 * DT, 0.5 * m
    c0 = squeeze_coefficient(make_sim, gap)
    w = 2.0 / (1 + tau * c0 / m_red)
    c1 = squeeze_coefficient(make_sim, gap - DT * w)
    w = w / (1 + tau * c1 / m_red)
    v = sim.state.get_snapshot().particles.velocity
    assert v[0, 0] - v[1, 0] == pytest.approx(w, rel=1e-9)
    assert v[0, 0] + v[1, 0] == pytest.approx(0.0, abs=1e-13)  # momentum
    assert DT * c0 / m_red > 10  # an explicit step this long would overshoot
    assert method.squeeze_iterations >= 2


def test_a_particle_outside_the_group_is_a_prescribed_partner(make_sim):
    # sphere B is not integrated (a wall particle): it keeps its velocity, and sphere A
    # relaxes to it, w' = w / (1 + tau c / m_A) for the relative velocity w = v_A - v_B
    gap, m = 0.02, 0.05
    sim, _, _ = pair_sim(make_sim, gap, 1.0, 0.3, m, implicit_group="A")
    sim.run(1)
    tau = 0.5 * DT
    c0 = squeeze_coefficient(make_sim, gap)
    w = 0.7 / (1 + tau * c0 / m)
    # A drifts with v_A = w + 0.3; B keeps its velocity but no method moves it
    c1 = squeeze_coefficient(make_sim, gap - DT * (w + 0.3))
    w = w / (1 + tau * c1 / m)
    v = sim.state.get_snapshot().particles.velocity
    assert v[1, 0] == 0.3
    assert v[0, 0] - 0.3 == pytest.approx(w, rel=1e-9)


def test_the_stress_carries_the_squeeze_of_the_last_kick(make_sim):
    gap, m = 0.01, 0.05
    sim, _, lub = pair_sim(make_sim, gap, 1.0, -1.0, m)
    sim.run(1)
    v = sim.state.get_snapshot().particles.velocity
    w = v[0, 0] - v[1, 0]
    x = sim.state.get_snapshot().particles.position
    r = x[0, 0] - x[1, 0]
    c1 = squeeze_coefficient(make_sim, -r - 2.0)
    # W_xx = r_x F_x with F_0 = -c (n . (v_0 - v_1)) n = -c w x (n = r / |r| = -x): the
    # pair's only force, at the velocities after the last kick
    assert lub.virial_tensor[0] == pytest.approx(r * (-c1 * w), rel=1e-9)
    assert np.asarray(lub.forces)[0] == pytest.approx([0, 0, 0], abs=1e-12)  # not in F


def test_implicit_needs_one_lubrication_force(make_sim):
    with pytest.raises(ValueError, match="squeeze_rtol"):
        confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit", squeeze_rtol=0)
    sim = make_sim([[0, 0, 0], [2.05, 0, 0]], 2.0)
    method = confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit")
    contact = confsusp.force.Contact(hoomd.md.nlist.Cell(buffer=0.2))
    sim.operations.integrator = hoomd.md.Integrator(dt=DT, methods=[method], forces=[contact])
    with pytest.raises(RuntimeError, match="exactly one"):
        sim.run(1)


def test_switching_to_implicit_evaluates_the_step_again(make_sim):
    # a force evaluated with the squeeze at this step is evaluated again without it when
    # an implicit method takes the squeeze (HOOMD-blue skips a step it has evaluated)
    sim = make_sim([[-1.005, 0, 0], [1.005, 0, 0]], 2.0, velocities=[[1.0, 0, 0], [-1.0, 0, 0]])
    lub = confsusp.force.Lubrication(hoomd.md.nlist.Cell(buffer=0.2))
    explicit = confsusp.methods.Verlet(filter=hoomd.filter.All())
    sim.operations.integrator = hoomd.md.Integrator(dt=DT, methods=[explicit], forces=[lub],
                                                    integrate_rotational_dof=True)  # fmt: skip
    sim.run(0)
    assert abs(lub.forces[0][0]) > 1.0  # the squeeze of the approaching pair
    sim.operations.integrator.methods = [
        confsusp.methods.Verlet(filter=hoomd.filter.All(), squeeze="implicit")
    ]
    sim.run(0)
    assert lub.forces[0] == pytest.approx([0, 0, 0], abs=1e-12)  # head-on: only the squeeze
