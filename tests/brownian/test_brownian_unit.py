"""Fast tests of the Heyes-Melrose Brownian engine: single steps, walls, I/O, bad input."""

import dataclasses
import json
import math

import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp import _core
from hoomd_confsusp.box import Box
from hoomd_confsusp.brownian import (
    REDUCED,
    BrownianProtocol,
    BrownianSimulation,
    BrownianWalls,
    OverlapError,
    Reservoir,
    run_protocol,
)
from hoomd_confsusp.cli import main
from hoomd_confsusp.contact import WallLJ

LE = Box(12.0, 12.0, 12.0, "lees_edwards")


def test_pair_separated_by_heyes_melrose_and_virial():
    # two unequal spheres overlapping by 0.1 along x, no noise (kT tiny)
    pos = np.array([[0.0, 0.0, 0.0], [1.4, 0.0, 0.0]])
    rad = np.array([1.0, 0.5])
    sim = BrownianSimulation(pos, rad, LE, kT=1e-30, drag=2.0)
    sim.run(1, 1e-3)
    d = np.diff(sim.positions[:, 0])[0]
    assert d == pytest.approx(1.5, abs=1e-12)
    # mobility-weighted: the small sphere (zeta = 1) moves twice as far as the large one
    assert sim.positions[0, 0] == pytest.approx(-0.1 / 3, abs=1e-12)
    a = sim.averages()
    f = 0.1 / (1e-3 * (1 / 2.0 + 1 / 1.0))  # equivalent pair force
    assert a.stress_hard_sphere[0, 0] == pytest.approx(-1.4 * f / LE.volume, rel=1e-12)
    assert a.pressure_hard_sphere == pytest.approx(1.4 * f / (3 * LE.volume), rel=1e-12)
    assert abs(a.stress_hard_sphere[0, 1]) < 1e-12


def _jacobi_sweeps(pos, rad, zeta, dt, sweeps):
    """Independent numpy Heyes-Melrose: ``sweeps`` Jacobi sweeps of an open (non-periodic)
    cluster; returns positions and the virial sum r (x) F over all sweeps."""
    pos = pos.copy()
    virial = np.zeros((3, 3))
    for _ in range(sweeps):
        corr = np.zeros_like(pos)
        for i in range(len(pos)):
            for j in range(i + 1, len(pos)):
                r = pos[i] - pos[j]
                dist = np.linalg.norm(r)
                delta = rad[i] + rad[j] - dist
                if delta <= 0:
                    continue
                n = r / dist
                mi, mj = 1 / zeta[i], 1 / zeta[j]
                corr[i] += delta * mi / (mi + mj) * n
                corr[j] -= delta * mj / (mi + mj) * n
                virial += np.outer(r, delta / (dt * (mi + mj)) * n)
        pos += corr
    return pos, virial


def _largest_overlap(pos, rad):
    r = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    s = rad[:, None] + rad[None]
    np.fill_diagonal(r, np.inf)
    return max(((s - r) / s).max(), 0.0)


# a sphere squeezed between two neighbours on a bent chain: one Jacobi sweep pushes the
# middle sphere into the third one's overlap and leaves overlaps behind
CHAIN = np.array([[0.0, 0.0, 0.0], [1.8, 0.3, 0.0], [3.5, -0.2, 0.1], [2.0, 1.9, 0.0]])


@pytest.mark.parametrize("max_sweeps", [1, 2, 5])
def test_heyes_melrose_sweeps_match_brute_force(max_sweeps):
    rad = np.array([1.0, 1.0, 0.9, 1.0])
    dt, drag = 1e-3, 1.0
    sim = BrownianSimulation(CHAIN, rad, LE, kT=1e-30, drag=drag, max_overlap=0.99,
                             max_sweeps=max_sweeps, overlap_tolerance=0.0)  # fmt: skip
    sim.run(1, dt)
    pos, virial = _jacobi_sweeps(CHAIN, rad, drag * rad, dt, max_sweeps)
    assert np.allclose(sim.positions, pos, atol=1e-12)
    a = sim.averages()
    assert np.allclose(a.stress_hard_sphere, -virial / LE.volume, rtol=1e-10, atol=1e-12)
    assert a.sweeps_max == max_sweeps
    assert sim.largest_overlap() == pytest.approx(_largest_overlap(pos, rad), abs=1e-12)


def test_repeated_sweeps_remove_many_body_overlaps():
    rad = np.array([1.0, 1.0, 0.9, 1.0])
    one = BrownianSimulation(CHAIN, rad, LE, kT=1e-30, max_overlap=0.99, max_sweeps=1)
    one.run(1, 1e-3)
    assert one.largest_overlap() > 0.01  # the seed's single pass leaves overlaps
    many = BrownianSimulation(CHAIN, rad, LE, kT=1e-30, max_overlap=0.99, max_sweeps=200,
                              overlap_tolerance=1e-6)  # fmt: skip
    many.run(1, 1e-3)
    assert many.largest_overlap() < 1e-5
    a = many.averages()
    assert 1 < a.sweeps_per_step <= 200 and a.unconverged_steps == 0


def test_sheared_slab_frames_keep_overlaps_small(tmp_path):
    # the README recipe (REDUCED at H/2a = 5, phi = 0.52): the single pass left 0.088 (a_i +
    # a_j) in the frames; checked here from the written configurations, not the log
    p = dataclasses.replace(REDUCED, cycles=2)
    summary = run_protocol(p, str(tmp_path), progress=False)
    worst = 0.0
    with gsd.hoomd.open(str(tmp_path / "trajectory.gsd")) as t:
        for f in t[1:]:
            pos = f.particles.position.astype(float)
            d = f.particles.diameter.astype(float)
            L = f.configuration.box
            dx = pos[:, None] - pos[None]
            for c in (0, 2):
                dx[..., c] -= L[c] * np.round(dx[..., c] / L[c])
            r = np.linalg.norm(dx, axis=-1)
            s = 0.5 * (d[:, None] + d[None])
            np.fill_diagonal(r, np.inf)
            worst = max(worst, ((s - r) / s).max())
    assert worst < 0.02, worst
    # float32 frames: the logged residual agrees with what the frames hold
    assert summary["overlap_residual_max"] == pytest.approx(worst, abs=2e-3)
    assert summary["unconverged_steps"] == 0


def test_pair_across_lees_edwards_boundary():
    # offset = strain * Ly = 3: the image of sphere 1 across the top sits at x + 3
    box = Box(12.0, 12.0, 12.0, "lees_edwards", strain=0.25)
    pos = np.array([[0.0, 5.95, 0.0], [-3.0, -5.95, 0.0]])  # image at (0, 6.05): overlap 1.9
    sim = BrownianSimulation(pos, np.ones(2), box, kT=1e-30, max_overlap=0.99)
    sim.run(1, 1e-3)
    d = box.minimum_image(sim.positions[0] - sim.positions[1])
    assert np.linalg.norm(d) == pytest.approx(2.0, abs=1e-9)
    assert d[1] < 0  # pushed apart along y across the boundary


def test_implicit_wall_step_solves_backward_euler():
    eps, dt, zeta = 1700.0, 1e-5, 1.0
    w = WallLJ(epsilon=eps)
    for r_free in (0.99, 0.95, 0.5, -0.2):
        r, f = _core.wall_implicit_step(eps, 1.0, 0.0, 1.0, r_free, zeta, dt)
        assert 0 < r < 1.0
        assert f == pytest.approx(w.force(r), rel=1e-9)
        assert r == pytest.approx(r_free + dt * f / zeta, abs=1e-12)
    # soft limit: matches the explicit step
    r, f = _core.wall_implicit_step(1e-3, 1.0, 0.0, 1.0, 0.9, 1.0, 1e-6)
    assert f == pytest.approx(WallLJ(epsilon=1e-3).force(0.9), rel=1e-5)
    assert _core.wall_implicit_step(eps, 1.0, 0.0, 1.0, 1.2, zeta, dt) == (1.2, 0.0)


def test_wall_force_logged_and_sphere_pushed_back():
    box = Box(10.0, 6.0, 10.0, "slab")
    pos = np.array([[0.0, -2.05, 0.0]])  # 0.95 a from the bottom plane
    sim = BrownianSimulation(pos, np.ones(1), box, BrownianWalls.seed(1.0, 1700.0), kT=1e-30)
    sim.run(1, 1e-5)
    y = sim.positions[0, 1]
    a = sim.averages()
    r = y + 3.0
    assert 0.95 < r < 1.0
    assert a.wall_force_bottom == pytest.approx((r - 0.95) / 1e-5 / 100.0, rel=1e-9)
    assert a.wall_force_top == 0.0


def test_bad_input():
    with pytest.raises(ValueError, match="kT"):
        BrownianSimulation(np.zeros((1, 3)), np.ones(1), LE, kT=0.0)
    with pytest.raises(ValueError, match="Pe"):
        BrownianWalls.seed(1.0, -5.0)
    with pytest.raises(ValueError, match="walls"):
        BrownianSimulation(np.zeros((1, 3)), np.ones(1), Box(8, 6, 8, "slab"))
    with pytest.raises(ValueError, match="gap"):
        BrownianProtocol(gap=0.9)
    with pytest.raises(ValueError, match="phi"):
        BrownianProtocol(phi=0.66)
    with pytest.raises(ValueError, match="Pe"):
        BrownianProtocol(Pe=0.0)
    with pytest.raises(ValueError, match="kT"):
        BrownianProtocol(kT=-1.0)
    with pytest.raises(ValueError, match="phi_initial"):
        BrownianProtocol(phi_initial=0.6, phi=0.5)
    with pytest.raises(ValueError, match="max_sweeps"):
        BrownianProtocol(max_sweeps=0)
    with pytest.raises(ValueError, match="overlap_tolerance"):
        BrownianSimulation(np.zeros((1, 3)), np.ones(1), LE, overlap_tolerance=float("nan"))
    with pytest.raises(ValueError, match="max_sweeps"):
        BrownianSimulation(np.zeros((1, 3)), np.ones(1), LE, max_sweeps=2.5)


def test_too_large_time_step_is_reported():
    from hoomd_confsusp.packing import box_for_volume_fraction, random_packing

    rad = np.ones(200)
    box = box_for_volume_fraction(rad, 0.45)
    pk = random_packing(rad, box, seed=0)
    sim = BrownianSimulation(pk.positions, rad, box, seed=1)
    with pytest.raises(OverlapError, match="too large"):
        sim.run(200, 0.05)


def _small(**kw):
    return dataclasses.replace(
        REDUCED, n_particles=120, gap=2.5, phi=0.4, compression_time=0.1, compression_frames=3,
        cycles=2, frames_per_cycle=4, steps_per_cycle=200, samples_per_frame=5, **kw,
    )  # fmt: skip


def test_gsd_schema_and_summary(tmp_path):
    p = _small(number_ratio=1.0, size_ratio=0.65)
    s = run_protocol(p, str(tmp_path), progress=False)
    assert s["status"] == "complete"
    with gsd.hoomd.open(str(tmp_path / "trajectory.gsd")) as t:
        assert len(t) == 1 + 3 + 8
        for f in t:
            assert f.particles.types == ["A", "B"]
            assert sorted(set(f.particles.diameter.tolist())) == pytest.approx([1.3, 2.0])
            assert "confsusp/wall_force_bottom" in f.log
            assert f.log["confsusp/wall_top_y"][0] == pytest.approx(2.5)
        last = t[-1]
        assert last.log["confsusp/phi"][0] == pytest.approx(0.4)
        assert last.particles.image.dtype == np.int32
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["shear"]["cycles_analysed"] == 1
    assert doc["phi_final"] == pytest.approx(0.4)


# with a reservoir N changes during compression: the checkpoint carries the particle set
@pytest.mark.parametrize("reservoir", [None, Reservoir(phi=0.3, interval=5, attempts=200)])
def test_resume_reproduces_uninterrupted_run(tmp_path, reservoir):
    p = _small(reservoir=reservoir)
    run_protocol(p, str(tmp_path / "a"), progress=False)
    s = run_protocol(p, str(tmp_path / "b"), progress=False, max_intervals=5)
    assert s["status"] == "interrupted"
    s = run_protocol(p, str(tmp_path / "b"), progress=False)
    assert s["status"] == "complete"
    with (
        gsd.hoomd.open(str(tmp_path / "a/trajectory.gsd")) as ta,
        gsd.hoomd.open(str(tmp_path / "b/trajectory.gsd")) as tb,
    ):
        assert len(ta) == len(tb)
        for fa, fb in zip(ta, tb, strict=True):
            np.testing.assert_array_equal(fa.particles.position, fb.particles.position)
        if reservoir is not None:
            assert len({f.particles.N for f in ta}) > 1
            np.testing.assert_array_equal(ta[-1].log["particles/confsusp/tag"],
                                          tb[-1].log["particles/confsusp/tag"])  # fmt: skip
        assert (
            ta[-1].log["confsusp/stress_xy_hard_sphere"][0]
            == tb[-1].log["confsusp/stress_xy_hard_sphere"][0]
        )
    with pytest.raises(ValueError, match="different protocol"):
        run_protocol(dataclasses.replace(p, seed=9), str(tmp_path / "b"), progress=False)


def test_cli_runs_and_reports_bad_input(tmp_path, capsys):
    out = str(tmp_path / "cli")
    rc = main(["brownian", "--out", out, "--n", "100", "--gap", "2.5", "--phi", "0.35",
               "--compression-time", "0.05", "--compression-frames", "2", "--cycles", "1",
               "--steps-per-cycle", "100", "--no-progress"])  # fmt: skip
    assert rc == 0
    assert "wrote" in capsys.readouterr().out
    assert main(["brownian", "--out", out, "--pe", "0"]) == 2
    assert "Pe" in capsys.readouterr().err
    assert main(["brownian", "--out", out, "--gap", "0.5"]) == 2


def test_strain_follows_protocol():
    p = _small()
    assert p.omega == pytest.approx(p.Pe)
    assert p.period == pytest.approx(2 * math.pi / p.Pe)
    assert sum(s["steps"] for s in p.schedule() if s["stage"] == "shear") == 400


def test_bulk_compression_reaches_phi(tmp_path):
    # bulk boxes are compressed in x and z only (as between walls), so Ly must already be
    # the final edge: the run has to end at the requested phi, in the final box
    p = dataclasses.replace(_small(), gap=None, phi_initial=0.1, phi=0.4)
    lx, ly, lz = p.lengths(p.phi)
    lx0, ly0, lz0 = p.lengths(p.phi_initial)
    assert ly0 == pytest.approx(ly) and lx0 / lx == pytest.approx(2.0)
    solid = np.sum(4 / 3 * np.pi * p.radii() ** 3)
    assert solid / (lx0 * ly0 * lz0) == pytest.approx(0.1)
    s = run_protocol(p, str(tmp_path), progress=False)
    assert s["status"] == "complete"
    with gsd.hoomd.open(str(tmp_path / "trajectory.gsd")) as t:
        box = t[-1].configuration.box
        assert box[:3] == pytest.approx([lx, ly, lz], rel=1e-6)
        assert t[-1].log["confsusp/phi"][0] == pytest.approx(0.4)
        pos = t[-1].particles.position
        assert np.all(np.abs(pos) <= 0.5 * np.array([lx, ly, lz]) + 1e-4)
