"""Known-answer tests of the effective strain, the velocity profile and the wall slip.

The tracks (``synthetic_tracks.affine_tracks``) carry a prescribed oscillatory linear
profile ``U(h) = s_b + g h`` with slip at both plates, a steady drift and localisation
noise, in pixel units and with a frame interval; the analysis must return ``g``, its
phase, both slips, the layer heights and the plates.
"""

import numpy as np
import pytest
from synthetic_tracks import UNITS, affine_tracks

from hoomd_confsusp import experiment
from hoomd_confsusp.analysis import strain

pd = pytest.importorskip("pandas", reason="pip install 'hoomd-confsusp[experiment]'")


def read(table, truth, **kw):
    return experiment.read_tracks(table, frame_interval=truth["frame_interval"],
                                  frequency=truth["frequency"],
                                  strain_amplitude=truth["gamma0"], **UNITS, **kw)  # fmt: skip


@pytest.fixture(scope="module")
def case():
    table, truth = affine_tracks()
    tracks = read(table, truth)
    return tracks, strain.effective_strain(tracks), truth


def test_walls_and_layers_are_found_from_the_histogram(case):
    tracks, res, truth = case
    a = tracks.length_unit_um
    assert a == pytest.approx(1.0)  # d = 2 um
    assert tracks.wall_source == "histogram"
    bottom = tracks.origin_um[1] - 0.5 * tracks.gap * a
    assert bottom == pytest.approx(truth["walls"][0], abs=0.03)
    assert bottom + tracks.gap * a == pytest.approx(truth["walls"][1], abs=0.03)
    heights = np.array([layer["height"] for layer in res.layers]) * a
    np.testing.assert_allclose(heights, truth["layers"], atol=0.03)
    # the pooled layering's peaks (bins of 0.135 um)
    np.testing.assert_allclose(res.layering.peak_heights * a, truth["layers"], atol=0.1)


def test_effective_strain_amplitude_phase_and_slip(case):
    tracks, res, truth = case
    a = tracks.length_unit_um
    g = truth["gamma"]
    assert res.amplitude == pytest.approx(abs(g), abs=0.005)
    assert res.phase == pytest.approx(np.angle(g), abs=0.005)
    assert res.gamma_imposed == pytest.approx(truth["gamma0"], abs=1e-9)
    assert abs(res.slip_bottom * a - truth["slip_bottom"]) < 0.03
    assert abs(res.slip_top * a - truth["slip_top"]) < 0.03
    # the slips and the strain add up to the plates' displacement, by definition
    total = res.gamma_eff * res.gap + res.slip_bottom + res.slip_top
    assert abs(total - res.gamma_imposed * res.gap) < 1e-9 * res.gap
    s = res.summary()
    assert s["gamma_ratio"] == pytest.approx(abs(g) / truth["gamma0"], abs=0.005)
    assert s["slip_bottom_fraction"] == pytest.approx(abs(truth["slip_bottom"]) / 8.0, abs=0.005)
    assert s["slip_top_length"] == pytest.approx(abs(truth["slip_top"]) / abs(g), rel=0.02)
    assert s["strain_rate_eff"] == pytest.approx(truth["omega"] * abs(g), rel=0.01)
    assert res.gamma_eff_err < 0.01


def test_per_layer_strain_and_velocity_profile(case):
    tracks, res, truth = case
    g = truth["gamma"]
    for layer in res.layers:
        assert layer["strain"]["amplitude"] == pytest.approx(abs(g), abs=0.01)
        assert layer["strain"]["phase"] == pytest.approx(np.angle(g), abs=0.01)
        U = truth["slip_bottom"] + g * layer["height"]
        assert layer["displacement"]["amplitude"] == pytest.approx(abs(U), abs=0.02)
        assert layer["velocity_amplitude"] == pytest.approx(truth["omega"] * abs(U), rel=0.01)
        assert layer["drift"] == pytest.approx(0.05, abs=0.01)  # um/s, a = 1 um
    for pair in res.interlayer:
        assert pair["strain"]["amplitude"] == pytest.approx(abs(g), abs=0.01)
    prof = res.to_dict()["profile"]
    full = np.array(prof["counts"]) > 1000
    U = truth["slip_bottom"] + g * np.array(prof["heights"])[full]
    np.testing.assert_allclose(np.array(prof["velocity_amplitude"])[full],
                               truth["omega"] * np.abs(U), rtol=0.03)  # fmt: skip
    v = np.array(prof["velocity"])
    assert v.shape == (len(res.frames) - 1, len(prof["centers"]))


def test_the_gsd_trajectory_gives_the_same_strain(case, tmp_path):
    tracks, res, _ = case
    path = tracks.write_gsd(tmp_path / "t.gsd")
    again = strain.effective_strain(path)
    assert again.gamma_eff == pytest.approx(res.gamma_eff, abs=1e-5)
    assert again.slip_top == pytest.approx(res.slip_top, abs=1e-4)
    assert again.wall_source.startswith("logged wall motion")
    # a frame subset: increments over two frame intervals, the same answer
    sub = strain.effective_strain(path, frames="0:41:2")
    assert sub.amplitude == pytest.approx(res.amplitude, abs=0.01)


def test_unlinked_coordinates_are_linked_with_trackpy():
    pytest.importorskip("trackpy", reason="pip install 'hoomd-confsusp[experiment]'")
    g, sb = 0.15 * np.exp(0.4j), 0.1 + 0.0j
    table, truth = affine_tracks(gamma=g, slip_bottom=sb, gamma0=0.3, frames_per_cycle=30,
                                 cycles=1, n_per_layer=60, drift=0.0, seed=5)  # fmt: skip
    res = strain.effective_strain(read(table.drop(columns="particle"), truth))
    assert res.amplitude == pytest.approx(abs(g), abs=0.01)
    assert res.phase == pytest.approx(np.angle(g), abs=0.05)
    assert abs(res.slip_bottom - sb) < 0.05


def test_times_must_increase():
    table, truth = affine_tracks(cycles=1, n_per_layer=20)
    tf = read(table, truth).tracked_frames()
    with pytest.raises(ValueError, match="increase strictly"):
        strain.TrackedFrames(times=tf.times[::-1], configurations=tf.configurations,
                             ids=tf.ids, x=tf.x)  # fmt: skip


def test_too_short_a_selection_says_what_to_select(case):
    tracks, _, _ = case
    with pytest.raises(ValueError, match="at least one whole cycle"):
        strain.effective_strain(tracks, frames="0:10")
    with pytest.raises(ValueError, match="at least 5 frames"):
        strain.effective_strain(tracks, frames="0:3")


def test_without_the_plates_motion_there_is_no_slip():
    table, truth = affine_tracks(cycles=1, n_per_layer=50)
    tracks = experiment.read_tracks(table, frame_interval=truth["frame_interval"],
                                    frequency=truth["frequency"], **UNITS)  # fmt: skip
    res = strain.effective_strain(tracks)
    assert res.slip_bottom is None and res.gamma_imposed is None
    assert res.amplitude == pytest.approx(0.7, abs=0.01)
    assert any("unknown" in n for n in res.notes)
    with pytest.raises(ValueError, match="angular frequency"):
        strain.effective_strain(
            experiment.read_tracks(table, frame_interval=truth["frame_interval"], **UNITS)
        )


def rough_wall_frames(path, theta_deg, gamma, slip_bottom, gamma0=1.0, fpc=16):
    """A GSD file like the engine's: wall particles, wrapped positions, no image flags.

    Three layers (h = 1, 3, 5) between walls 6 apart moving by -+u/2 along (cos, 0, sin)
    of ``theta_deg``, u = gamma0 H sin(t); the spheres move as Im[(s_b + g h) e^{it}].
    """
    import gsd.hoomd

    rng = np.random.default_rng(0)
    L, H = 12.0, 6.0
    h = np.repeat([1.0, 3.0, 5.0], 40)
    x0, z0 = rng.uniform(-6, 6, h.size), rng.uniform(-6, 6, h.size)
    gx, gz = np.meshgrid(np.arange(-6, 6, 0.2) + 0.1, np.arange(-6, 6, 0.2) + 0.1)
    wx, wz = gx.ravel(), gz.ravel()
    d = np.array([np.cos(np.radians(theta_deg)), np.sin(np.radians(theta_deg))])
    U = slip_bottom + gamma * h
    with gsd.hoomd.open(str(path), "w") as traj:
        for k in range(fpc + 1):
            t = 2 * np.pi * k / fpc
            u_s = (U * np.exp(1j * t)).imag
            u_w = gamma0 * H * np.sin(t)
            pos = [np.column_stack([x0 + u_s * d[0], h - 3.0, z0 + u_s * d[1]])]
            for sign, y in ((-0.5, -3.1), (0.5, 3.1)):
                pos.append(np.column_stack([wx + sign * u_w * d[0], np.full(wx.size, y),
                                            wz + sign * u_w * d[1]]))  # fmt: skip
            pos = np.vstack(pos)
            pos[:, [0, 2]] -= L * np.floor(pos[:, [0, 2]] / L + 0.5)
            f = gsd.hoomd.Frame()
            f.configuration.box = [L, H + 2, L, 0, 0, 0]
            f.particles.N = len(pos)
            f.particles.types = ["A", "wall_bottom", "wall_top"]
            f.particles.typeid = np.repeat([0, 1, 2], [h.size, wx.size, wx.size]).astype(np.uint32)
            f.particles.position = pos.astype(np.float32)
            f.particles.diameter = np.repeat([2.0, 0.2, 0.2], [h.size, wx.size, wx.size]).astype(
                np.float32
            )
            f.log = {"confsusp/time": np.array([t]), "confsusp/omega": np.array([1.0]),
                     "confsusp/wall_bottom_y": np.array([-3.0]),
                     "confsusp/wall_top_y": np.array([3.0])}  # fmt: skip
            traj.append(f)
    return path


def test_wall_particles_and_an_oblique_shear_direction(tmp_path):
    g, sb = 0.6 * np.exp(0.25j), 0.5 * np.exp(-0.1j)
    path = rough_wall_frames(tmp_path / "w.gsd", 30.0, g, sb)
    res = strain.effective_strain(path, direction=30.0)
    assert res.wall_source == "wall particles"
    assert res.gamma_imposed == pytest.approx(1.0, abs=1e-5)
    assert res.wall_bottom == pytest.approx(-3.0, abs=1e-4)  # the walls move by -+u/2
    assert res.amplitude == pytest.approx(abs(g), abs=1e-4)
    assert res.phase == pytest.approx(np.angle(g), abs=1e-4)
    assert res.slip_bottom == pytest.approx(sb + 3.0, abs=1e-4)  # U(0) - W_b
    assert res.slip_top == pytest.approx(3.0 - (sb + 6.0 * g), abs=1e-4)
    # along x the same motion shows cos(30 deg) of it
    along_x = strain.effective_strain(path)
    assert along_x.amplitude == pytest.approx(abs(g) * np.cos(np.radians(30)), abs=1e-4)
    assert along_x.gamma_imposed == pytest.approx(np.cos(np.radians(30)), abs=1e-5)
