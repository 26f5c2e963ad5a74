import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp.analysis import synthetic
from hoomd_confsusp.analysis.frames import (
    as_configuration,
    from_arrays,
    from_frame,
    open_trajectory,
    padded_freud_box,
    read_frame,
)

BOX = (20.0, 10.0, 20.0)


def pos(n=5, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [rng.uniform(-10, 10, n), rng.uniform(-3, 3, n), rng.uniform(-10, 10, n)]
    )


def test_explicit_walls_and_properties():
    c = from_arrays(pos(), BOX, 2.0, wall_bottom_y=-5, wall_top_y=5)
    assert c.gap == 10 and c.area == 400 and c.n_suspension == 5
    assert c.reference_diameter == 2.0 and c.wall_source == "argument"
    assert np.allclose(c.heights(), pos()[:, 1] + 5)


def test_walls_from_box_warns():
    with pytest.warns(UserWarning, match="box faces"):
        c = from_arrays(pos(), BOX, 2.0)
    assert (c.wall_bottom_y, c.wall_top_y) == (-5, 5) and c.wall_source == "box"


def test_walls_from_wall_particles():
    p = np.vstack([pos(), [[0, -4.5, 0], [1, -4.6, 0], [0, 4.5, 0]]])
    d = np.array([2.0] * 5 + [0.2, 0.2, 0.2])
    tid = np.array([0] * 5 + [1, 1, 2])
    c = from_arrays(p, BOX, d, typeid=tid, types=("A", "wall_bottom", "wall_top"))
    assert c.wall_source == "wall particles"
    assert c.wall_bottom_y == pytest.approx(-4.4) and c.wall_top_y == pytest.approx(4.4)
    assert c.n_suspension == 5 and c.wall_mask.sum() == 3


def test_walls_from_log_in_frame():
    c0 = synthetic.layered_crystal(2, nx=6, nz=6)
    f = synthetic.to_frame(c0)
    c = from_frame(f)
    assert c.wall_source == "log"
    assert c.wall_bottom_y == pytest.approx(c0.wall_bottom_y)
    assert as_configuration(f).gap == pytest.approx(c0.gap)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(positions=np.zeros((3, 2))), "shape"),
        (dict(positions=np.array([[0, 0, np.nan]])), "NaN"),
        (dict(box=(20, 10, 20, 0.5, 0, 0)), "tilt"),
        (dict(box=(20, 10, 0)), "positive"),
        (dict(diameters=None), "diameter"),
        (dict(diameters=np.ones(4)), "entries"),
        (dict(diameters=-1.0), "positive"),
        (dict(typeid=np.zeros(5, int), types=("wall",)), "no suspension"),
        (dict(wall_bottom_y=-1.0, wall_top_y=1.0), "outside the walls"),
        (dict(wall_bottom_y=2.0, wall_top_y=1.0), "wall_bottom_y < wall_top_y"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    args = dict(positions=pos(), box=BOX, diameters=2.0, wall_bottom_y=-5, wall_top_y=5)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        from_arrays(**args)


def test_as_configuration_rejects_unknown():
    with pytest.raises(ValueError, match="cannot analyse"):
        as_configuration([1, 2, 3])


def test_gsd_missing_and_corrupt(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        open_trajectory(tmp_path / "nope.gsd")
    bad = tmp_path / "bad.gsd"
    bad.write_bytes(b"this is not a gsd file" * 10)
    with pytest.raises(ValueError, match="GSD"):
        open_trajectory(bad)


def test_gsd_without_diameters_warns(tmp_path):
    f = gsd.hoomd.Frame()
    f.configuration.box = [20, 10, 20, 0, 0, 0]
    f.particles.N = 5
    f.particles.position = pos().astype(np.float32)
    path = tmp_path / "nodiam.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(f)
    with pytest.warns(UserWarning, match="particles/diameter"):
        traj = open_trajectory(path)
    traj.close()
    with pytest.warns(UserWarning):
        c = read_frame(path, 0, diameters=2.0, wall_bottom_y=-5, wall_top_y=5)
    assert np.all(c.diameters == 2.0)


def test_read_frame_roundtrip(tmp_path):
    confs = [synthetic.layered_crystal(2, nx=6, nz=6, noise=0.05, seed=s) for s in range(2)]
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, confs)
    c = read_frame(path, -1)
    assert c.step == 1 and c.n_suspension == 72
    assert np.allclose(c.positions, confs[1].positions, atol=1e-5)
    with pytest.raises(ValueError, match="does not exist"):
        read_frame(path, 5)


def test_padded_box_keeps_y_images_out_of_range():
    p = pos(50)
    box, pts = padded_freud_box(p, BOX, 3.0)
    assert box.Ly >= (p[:, 1].max() - p[:, 1].min()) + 6.0
    assert box.periodic.all()
    with pytest.raises(ValueError, match="half the periodic box"):
        padded_freud_box(p, BOX, 10.0)


def test_frames_before_a_log_quantity_appeared_read_as_nan(tmp_path):
    # a run resumed by a newer version that logs one more quantity: frames 0-1 lack it,
    # frame 2 has it (plain gsd raises KeyError on frame 1)
    path = tmp_path / "mixed.gsd"
    with gsd.hoomd.open(str(path), "w") as f:
        for k in range(3):
            fr = gsd.hoomd.Frame()
            fr.configuration.step = k
            fr.configuration.box = [10, 10, 10, 0, 0, 0]
            fr.particles.N = 1
            fr.particles.position = [[0.0, 0.0, 0.0]]
            fr.particles.diameter = [2.0]
            fr.log["confsusp/stress_xy"] = np.array([float(k)])
            if k == 2:
                fr.log["confsusp/stress_zy_hydro"] = np.array([5.0])
            f.append(fr)
    traj = open_trajectory(path)
    try:
        assert np.isnan(traj[1].log["confsusp/stress_zy_hydro"][0])
        assert traj[2].log["confsusp/stress_zy_hydro"][0] == 5.0
        assert traj[1].log["confsusp/stress_xy"][0] == 1.0
    finally:
        traj.close()
