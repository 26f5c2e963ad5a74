"""``confsusp stokesian`` on a small GSD trajectory; box conversion; like-for-like option."""

import json

import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp.box import Box as ProjectBox
from hoomd_confsusp.cli import main
from hoomd_confsusp.stokesian import evaluate
from hoomd_confsusp.stokesian.evaluate import lubrication_repulsion_viscosity
from hoomd_confsusp.stokesian.rpy import Box, RPYMobility, as_cell
from hoomd_confsusp.stokesian.viscosity import high_frequency_viscosity, wall_layers


def _frame(x, d, box, step):
    f = gsd.hoomd.Frame()
    f.configuration.box = [*box, 0, 0, 0]
    f.configuration.step = step
    f.particles.N = len(x)
    f.particles.position = np.asarray(x, np.float32)
    f.particles.diameter = np.asarray(d, np.float32)
    f.particles.types = ["A"]
    f.particles.typeid = np.zeros(len(x), np.uint32)
    f.log["confsusp/wall_bottom_y"] = np.array([-2.0])
    f.log["confsusp/wall_top_y"] = np.array([2.0])
    return f


def test_stokesian_cli_writes_viscosities(tmp_path):
    L = 5.0
    frames = [
        _frame([[-1.0, 0.0, -1.0], [1.02, 0.05, 1.0]], [2.0, 1.3], (L, 4.0, L), 0),
        _frame([[-1.0, 0.3, 0.0], [1.0, -0.3, 0.0]], [2.0, 1.3], (L, 4.0, L), 1),
    ]
    path = tmp_path / "t.gsd"
    with gsd.hoomd.open(path, "w") as t:
        for f in frames:
            t.append(f)
    out = tmp_path / "sd"
    rc = main(
        [
            "stokesian",
            str(path),
            "--out",
            str(out),
            "--frames",
            "0:2",
            "--wall-radius",
            "0.5",
            "--compare-lubrication-repulsion",
        ]
    )
    assert rc == 0
    doc = json.loads((out / "stokesian.json").read_text())
    assert [f["frame"] for f in doc["frames"]] == [0, 1]
    for f in doc["frames"]:
        assert f["eta_wall"] > 1 and f["eta_stresslet"] > 1
        assert abs(f["eta_wall"] - f["eta_stresslet"]) < 0.03 * f["eta_wall"]
        assert f["eta_lubrication_repulsion"] >= 1.0
        assert len(f["S_xy"]) == 2 and f["wall_source"] == "generated"
    s = doc["summary"]["eta_wall"]
    assert s["n_frames"] == 2 and s["stderr"] is not None


def test_stokesian_cli_bad_input(tmp_path):
    f = gsd.hoomd.Frame()
    f.configuration.box = [4, 4, 4, 0, 0, 0]
    f.particles.N = 1
    f.particles.position = np.zeros((1, 3), np.float32)
    path = tmp_path / "nodiam.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(f)
    assert main(["stokesian", str(path), "--out", str(tmp_path / "o")]) != 0
    assert main(["stokesian", str(tmp_path / "missing.gsd"), "--out", str(tmp_path / "o")]) != 0


def test_stokesian_project_box_is_accepted():
    pb = ProjectBox(6.0, 7.0, 6.5, kind="lees_edwards", strain=0.3)
    cell = as_cell(pb)
    ref = Box.orthorhombic(6.0, 7.0, 6.5, xy_shift=0.3 * 7.0)
    assert np.allclose(cell.matrix, ref.matrix)
    x = np.array([[0.5, 0.2, 0.1], [2.7, 1.0, -1.5]])
    m1 = RPYMobility(x, [1.0, 0.8], cell).dense()
    m2 = RPYMobility(x, [1.0, 0.8], ref).dense()
    assert np.allclose(m1, m2, rtol=0, atol=1e-14)
    e1 = high_frequency_viscosity(x, [1.0, 0.8], pb).eta
    e2 = high_frequency_viscosity(x, [1.0, 0.8], ref).eta
    assert e1 == pytest.approx(e2, rel=1e-12)
    with pytest.raises(ValueError, match="slab"):
        high_frequency_viscosity(x, [1.0, 0.8], ProjectBox(6.0, 7.0, 6.5))


def test_stokesian_lubrication_repulsion_like_for_like_pair():
    # a pair in the compressional quadrant, 0.01 apart: the lubrication-repulsion model's
    # hydrodynamic stress is positive (eta > 1); far apart it vanishes (eta = 1)
    L, H = 8.0, 6.0
    xw = np.array([[0.0, -4.0, 0.0]])
    for sep, expect_more in ((2.01, True), (3.0, False)):
        d = sep / np.sqrt(2)
        x = np.array([[-d / 2, d / 2, 0.0], [d / 2, -d / 2, 0.0]])
        r = lubrication_repulsion_viscosity(x, [1.0, 1.0], xw, [0.5], (L, H, L), H)
        assert (r["eta"] > 1.0) == expect_more, r


def test_stokesian_cli_methods_agree_and_report_regularised_pairs(tmp_path, capsys):
    # two touching spheres (gap 0): the lubrication is regularised and the CLI says so;
    # the dense and matrix-free solvers give the same viscosity on the same frame
    L = 5.0
    path = tmp_path / "touch.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(_frame([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [2.0, 2.0], (L, 4.0, L), 0))
    eta = {}
    for method in ("dense", "matrix_free"):
        out = tmp_path / method
        args = ["stokesian", str(path), "--out", str(out), "--wall-radius", "0.5"]
        assert main([*args, "--method", method, "--tol", "1e-8"]) == 0
        doc = json.loads((out / "stokesian.json").read_text())
        assert doc["options"]["method"] == method and doc["frames"][0]["method"] == method
        assert doc["frames"][0]["regularised_pairs"] >= 1
        eta[method] = doc["frames"][0]["eta_stresslet"]
        assert "regularised gap" in capsys.readouterr().err
    assert eta["matrix_free"] == pytest.approx(eta["dense"], rel=1e-5)


def test_near_contact_pairs_equals_brute_force():
    from hoomd_confsusp.stokesian.evaluate import near_contact_pairs

    rng = np.random.default_rng(3)
    lx, ly, lz = 6.0, 4.0, 5.0
    x = rng.uniform([-3, -1.5, -2.5], [3, 1.5, 2.5], size=(40, 3))
    a = rng.uniform(0.4, 0.6, 40)
    # a few pairs placed at contact, overlapping and across the periodic x boundary
    x[1] = x[0] + [a[0] + a[1], 0, 0]
    x[3] = x[2] + [0, 0, 0.9 * (a[2] + a[3])]
    x[4] = [2.9, 0.0, 0.0]
    x[5] = [2.9 + a[4] + a[5] - lx, 0.0, 0.0]
    xw, aw, _ = wall_layers(lx, lz, -2.5, 2.5, 0.5)
    xw[0, 1] = x[6, 1] = -1.6  # one sphere pressed onto a wall sphere
    x[6, [0, 2]] = xw[0, [0, 2]] + [0.1, 0.0]
    n_ss, n_sw, min_xi = near_contact_pairs(x, a, xw, aw, (lx, ly, lz))
    pts, rad = np.concatenate([x, xw]), np.concatenate([a, aw])
    ss = sw = 0
    for i in range(len(x)):
        for j in range(i + 1, len(pts)):
            d = pts[j] - pts[i]
            d[0] -= lx * np.round(d[0] / lx)
            d[2] -= lz * np.round(d[2] / lz)
            if 2 * np.linalg.norm(d) / (rad[i] + rad[j]) - 2 < 1e-5:
                if j < len(x):
                    ss += 1
                else:
                    sw += 1
    assert (n_ss, n_sw) == (ss, sw) and ss >= 3 and sw >= 1 and min_xi < 0


def test_stokesian_cli_zero_net_wall_force(tmp_path):
    L = 5.0
    path = tmp_path / "asym.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(_frame([[-1.0, -0.6, -1.0], [1.0, -0.5, 1.0]], [2.0, 1.3], (L, 4.0, L), 0))
    out = tmp_path / "sd"
    args = ["stokesian", str(path), "--out", str(out), "--wall-radius", "0.5"]
    assert main([*args, "--zero-net-wall-force"]) == 0
    doc = json.loads((out / "stokesian.json").read_text())
    assert doc["options"]["zero_net_wall_force"] is True
    net = np.asarray(doc["frames"][0]["net_wall_force"])
    assert np.all(np.abs(net) < 1e-8)


def _rough_wall_frame(path, n_side):
    """Two suspension spheres between two square layers of n_side^2 wall spheres each."""
    L, s = 8.0, 8.0 / n_side
    g = (np.arange(n_side) + 0.5) * s - L / 2
    gx, gz = np.meshgrid(g, g, indexing="ij")
    layer = np.column_stack([gx.ravel(), np.zeros(gx.size), gz.ravel()])
    bottom, top = layer + [0.0, -3.0 - s / 2, 0.0], layer + [0.0, 3.0 + s / 2, 0.0]
    x = np.concatenate([[[-1.5, 0.0, 0.0], [1.5, 0.0, 0.0]], bottom, top])
    f = gsd.hoomd.Frame()
    f.configuration.box = [L, 8.0 + 2 * s, L, 0, 0, 0]
    f.particles.N = len(x)
    f.particles.position = x.astype(np.float32)
    f.particles.diameter = np.concatenate([[2.0, 2.0], np.full(2 * gx.size, s)]).astype(np.float32)
    f.particles.types = ["A", "wall_bottom", "wall_top"]
    f.particles.typeid = np.repeat([0, 1, 2], [2, gx.size, gx.size]).astype(np.uint32)
    with gsd.hoomd.open(path, "w") as t:
        t.append(f)


def test_method_choice_and_memory_estimate_count_the_wall_particles(tmp_path, capsys):
    # issue 15, bug 2: 48 spheres + 3200 wall particles are not a small dense problem
    assert evaluate.choose_method(48, "auto", n_wall=3200) == "matrix_free"
    assert evaluate.choose_method(30, "auto", n_wall=10) == "dense"
    with pytest.raises(ValueError, match=r"GiB for 3248 particles \(48 suspension \+ 3200 wall"):
        evaluate.choose_method(48, "dense", n_wall=3200)
    assert evaluate.dense_memory_bytes(3248) > 30 * 1024**3
    # the CLI refuses before allocating, names the estimate and what to change
    path = tmp_path / "rough.gsd"
    _rough_wall_frame(path, 16)  # 2 + 512 particles: ~1 GiB on the dense path
    out = tmp_path / "sd"
    args = ["stokesian", str(path), "--out", str(out), "--method", "dense"]
    assert main([*args, "--max-dense-memory", "0.5"]) == 1
    err = capsys.readouterr().err
    assert "514 particles (2 suspension + 512 wall)" in err
    assert "--method matrix_free" in err and "GiB" in err
    assert not (out / "stokesian.json").exists()


def _periodic_frame(x, d, box, xy=0.0, walls=None):
    """A bulk frame as the engines write it: no wall particles, tilt xy = strain."""
    f = gsd.hoomd.Frame()
    f.configuration.box = [*box, xy, 0, 0]
    f.particles.N = len(x)
    f.particles.position = np.asarray(x, np.float32)
    f.particles.diameter = np.asarray(d, np.float32)
    f.particles.types = ["A"]
    f.particles.typeid = np.zeros(len(x), np.uint32)
    if walls is not None:  # the shear engine logs a bulk frame's box faces as wall planes
        f.log["confsusp/wall_bottom_y"] = np.array([walls[0]])
        f.log["confsusp/wall_top_y"] = np.array([walls[1]])
    return f


# the last sphere reaches through the face y = +3 of the 6-box by 0.5 of its radius
_BULK_X = np.array([[-1.5, -1.2, 0.3], [1.0, 0.9, -0.8], [0.2, 2.2, 1.9], [-2.0, 2.8, -2.0]])


@pytest.mark.parametrize("xy,walls", [(0.2, None), (0.0, None), (0.0, (-3.0, 3.0))])
def test_stokesian_cli_evaluates_bulk_frames_as_bulk(tmp_path, capsys, xy, walls):
    # issue 13 item 5: a bulk periodic GSD is evaluated as bulk (Lees-Edwards for a tilted
    # box), not as a slab with walls generated at the box faces, and the CLI says so
    L = 6.0
    path = tmp_path / "bulk.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(_periodic_frame(_BULK_X, [2.0, 2.0, 1.4, 1.4], (L, L, L), xy, walls))
    out = tmp_path / "sd"
    assert main(["stokesian", str(path), "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    doc = json.loads((out / "stokesian.json").read_text())
    f = doc["frames"][0]
    assert f["geometry"] == "bulk" and "eta_wall" not in f and f["n_wall"] == 0
    assert "frame 0 (bulk: " in stdout
    assert ("Lees-Edwards" in stdout) == (xy != 0.0)
    a = np.array([1.0, 1.0, 0.7, 0.7])
    box = ProjectBox(L, L, L, kind="lees_edwards", strain=xy)
    ref = high_frequency_viscosity(_BULK_X.astype(np.float32), a, box).eta
    # (the GSD stores the tilt in single precision)
    assert f["eta_stresslet"] == pytest.approx(ref, rel=1e-7)
    assert doc["summary"]["eta_stresslet"]["mean"] == pytest.approx(ref, rel=1e-7)
    assert ref > 1.05
    # asked for explicitly, an untilted frame is still evaluated as a slab (here without
    # the last sphere, which would overlap the walls generated at the box faces)
    if xy == 0.0 and walls is None:
        with gsd.hoomd.open(path, "w") as t:
            t.append(_periodic_frame(_BULK_X[:3], [2.0, 2.0, 1.4], (L, L, L)))
        with pytest.warns(UserWarning, match="walls at the box faces"):
            assert main(["stokesian", str(path), "--out", str(out), "--geometry", "slab"]) == 0
        slab = json.loads((out / "stokesian.json").read_text())["frames"][0]
        assert slab["geometry"] == "slab" and slab["wall_source"] == "generated"
        assert slab["geometry_reason"] == "--geometry slab"


def test_stokesian_cli_bulk_frame_bad_input_names_the_argument(tmp_path, capsys):
    for name, frame in (
        ("particles/diameter", _periodic_frame(_BULK_X, [2.0, 0.0, 1.4, 1.4], (6, 6, 6), 0.2)),
        ("box.Lx", _periodic_frame(_BULK_X, [2.0, 2.0, 1.4, 1.4], (np.nan, 6, 6), 0.2)),
    ):
        path = tmp_path / "bad.gsd"
        with gsd.hoomd.open(path, "w") as t:
            t.append(frame)
        assert main(["stokesian", str(path), "--out", str(tmp_path / "o")]) != 0
        err = capsys.readouterr().err
        assert name in err and "Traceback" not in err


def test_stokesian_cli_xi_min_option(tmp_path, capsys):
    # issue 13 item 5: the contact regularisation is an option; a touching pair's
    # lubrication is evaluated at xi_min, so a larger xi_min lowers eta
    path = tmp_path / "touch.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(_frame([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [2.0, 2.0], (5.0, 4.0, 5.0), 0))
    eta = {}
    for xi_min in ("1e-5", "1e-3"):
        out = tmp_path / xi_min
        args = ["stokesian", str(path), "--out", str(out), "--wall-radius", "0.5"]
        assert main([*args, "--xi-min", xi_min]) == 0
        doc = json.loads((out / "stokesian.json").read_text())
        assert doc["options"]["xi_min"] == float(xi_min)
        assert doc["frames"][0]["xi_min"] == float(xi_min)
        assert f"xi_min = {float(xi_min):g}" in capsys.readouterr().err
        eta[xi_min] = doc["frames"][0]["eta_stresslet"]
    assert eta["1e-3"] < eta["1e-5"]
    assert main(["stokesian", str(path), "--out", str(tmp_path / "x"), "--xi-min", "0"]) == 2
    assert "--xi-min" in capsys.readouterr().err


def test_stokesian_cli_reports_gmres_non_convergence_in_one_line(tmp_path, capsys, monkeypatch):
    import scipy.sparse.linalg as spla

    path = tmp_path / "t.gsd"
    with gsd.hoomd.open(path, "w") as t:
        t.append(_frame([[-1.0, 0.0, -1.0], [1.02, 0.05, 1.0]], [2.0, 1.3], (5.0, 4.0, 5.0), 0))
    gmres = spla.gmres

    def two_iterations(*args, **kw):
        return gmres(*args, **{**kw, "restart": 2, "maxiter": 1})

    monkeypatch.setattr(spla, "gmres", two_iterations)
    args = ["stokesian", str(path), "--out", str(tmp_path / "o"), "--wall-radius", "0.5"]
    assert main([*args, "--method", "matrix_free"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GMRES did not converge" in err[0] and "frame 0" in err[0]


def test_auto_method_follows_the_measured_cost():
    # issue 13 items 4-5: auto picked dense at N = 500, where matrix-free is ~8 times
    # faster for the same answer to 1e-4 (measured here: 23.7 s against 2.9 s CPU, bulk
    # phi 0.45, matrix-free at its default tol 1e-4)
    assert evaluate.choose_method(500, "auto") == "matrix_free"
    measured = {  # N: (dense, matrix-free) CPU seconds, one thread
        25: (0.13, 0.14), 50: (0.34, 0.34), 75: (0.70, 0.39), 100: (0.97, 0.60),
        200: (3.53, 1.19), 400: (14.3, 2.31), 500: (23.7, 2.87), 1000: (None, 7.0),
    }  # fmt: skip
    for n, (td, tm) in measured.items():
        if td is not None:
            assert evaluate.estimated_cpu_seconds(n, "dense") == pytest.approx(td, rel=0.25)
        assert evaluate.estimated_cpu_seconds(n, "matrix_free") == pytest.approx(tm, rel=0.25)
    assert 50 <= evaluate.MATRIX_FREE_ABOVE <= 100
    assert evaluate.choose_method(500, "auto") == "matrix_free"
    assert evaluate.choose_method(200, "auto") == "matrix_free"
    assert evaluate.choose_method(40, "auto") == "dense"
    # every particle counts: 40 suspension + 160 wall spheres is a 200-particle problem
    assert evaluate.choose_method(40, "auto", n_wall=160) == "matrix_free"
    # dense when faster but not when it does not fit
    assert evaluate.choose_method(40, "auto", max_dense_gib=1e-6) == "matrix_free"
    with pytest.raises(ValueError, match="GiB for 40 particles"):
        evaluate.choose_method(40, "dense", max_dense_gib=1e-6)
