"""Tracked coordinates to GSD and back through ``confsusp analyze``; refused input.

The round trip compares ``confsusp import-tracks`` + ``confsusp analyze`` with the
analysis API run on configurations this test builds itself from the same CSV (its own
unit conversion, following the documented conventions), so an error in the import's
axes, units or box shows up as a different density profile.
"""

import json
import os

import numpy as np
import pytest
from synthetic_tracks import BOTTOM, GAP, PIXEL, UNITS, affine_tracks

from hoomd_confsusp import experiment
from hoomd_confsusp.analysis import analyze_trajectory, from_arrays
from hoomd_confsusp.cli import main

pd = pytest.importorskip("pandas", reason="pip install 'hoomd-confsusp[experiment]'")


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory):
    table, truth = affine_tracks(cycles=1, frames_per_cycle=12, n_per_layer=120,
                                 layer_spread=0.45, seed=2)  # fmt: skip
    path = tmp_path_factory.mktemp("tracks") / "tracks.csv"
    table.to_csv(path, index=False)
    return path, truth


def import_args(csv, out, *extra):
    return ["import-tracks", str(csv), "--pixel-size", *map(str, PIXEL), "--frame-interval",
            "0.0833333333333", "--diameter", "2", "--out", str(out), *extra]  # fmt: skip


def reference_configurations(csv):
    """The frames built here from the raw CSV: um = px * pixel, a = 1 um, walls given."""
    df = pd.read_csv(csv)
    X, Y, Z = df.x * PIXEL[0], df.y * PIXEL[1], df.z * PIXEL[2]
    cx, cy = 0.5 * (X.min() + X.max()), 0.5 * (Y.min() + Y.max())
    mid = BOTTOM + 0.5 * GAP
    box = (np.ptp(X) + 2.0, GAP + 2.0, np.ptp(Y) + 2.0)
    # flow x, gradient z, vorticity -y (right-handed), lengths in a = 1 um
    P = np.column_stack([X - cx, Z - mid, -(Y - cy)])
    confs = []
    for k in sorted(df.frame.unique()):
        m = (df.frame == k).to_numpy()
        confs.append(from_arrays(P[m], box, diameters=2.0, wall_bottom_y=-0.5 * GAP,
                                 wall_top_y=0.5 * GAP))  # fmt: skip
    return confs


def test_csv_to_gsd_to_analyze_matches_the_api(csv_file, tmp_path, capsys):
    csv, _ = csv_file
    gsd_path = tmp_path / "exp.gsd"
    walls = ["--walls", str(BOTTOM), str(BOTTOM + GAP), "--strain-amplitude", "1",
             "--frequency", "1"]  # fmt: skip
    assert main(import_args(csv, gsd_path, *walls)) == 0
    assert main(["analyze", str(gsd_path), "--out", str(tmp_path / "an"), "--no-progress",
                 "--no-figures", "--no-rdf"]) == 0  # fmt: skip
    printed = capsys.readouterr().out
    assert "walls given at 2 and 10 um" in printed
    doc = json.loads((tmp_path / "an" / "structure.json").read_text())
    confs = reference_configurations(csv)
    import gsd.hoomd

    with gsd.hoomd.open(str(gsd_path)) as traj:  # axes, signs, units, origin, box
        for k in (0, len(confs) - 1):
            np.testing.assert_allclose(traj[k].particles.position, confs[k].positions,
                                       atol=2e-5)  # fmt: skip
            np.testing.assert_allclose(traj[k].configuration.box[[0, 2]],
                                       np.array(confs[k].box)[[0, 2]], rtol=1e-6)  # fmt: skip
    ref = analyze_trajectory(confs, progress=False)
    lay = ref.layering_summary()
    assert doc["layering"]["n_layers"] == lay["n_layers"] == 4
    assert 0.3 < lay["xi"] < 0.99  # broad layers: xi is not saturated
    assert doc["layering"]["xi"] == pytest.approx(lay["xi"], abs=1e-3)
    np.testing.assert_allclose(doc["layering"]["peak_heights"], lay["peak_heights"], atol=1e-9)
    d_cli = np.array(doc["mean_profile"]["density"]["all"])
    d_api = np.array(ref.mean_profile["density"]["all"])
    np.testing.assert_allclose(doc["mean_profile"]["centers"], ref.mean_profile["centers"])
    # float32 positions in the GSD may move a centre on a bin edge into the next bin
    one = d_api[d_api > 0].min()
    assert np.abs(d_cli - d_api).sum() <= 2 * one / len(doc["frames"]) + 1e-12
    assert doc["effective_strain"]["available"]
    assert doc["effective_strain"]["gamma_eff"] == pytest.approx(0.7, abs=0.02)
    assert "effective strain = 0.7" in printed


def test_walls_found_by_the_import_match_the_true_ones():
    table, truth = affine_tracks(cycles=0.5, frames_per_cycle=8, n_per_layer=100, seed=3)
    tr = experiment.read_tracks(table, frame_interval=1 / 8, **UNITS)
    bottom = tr.origin_um[1] - 0.5 * tr.gap
    assert (bottom, bottom + tr.gap) == pytest.approx(truth["walls"], abs=0.03)


def test_identities_and_times_survive_the_gsd(csv_file, tmp_path):
    import gsd.hoomd

    csv, _ = csv_file
    tr = experiment.read_tracks(csv, frame_interval=0.5, **UNITS)
    path = tr.write_gsd(tmp_path / "t.gsd")
    with gsd.hoomd.open(path) as f:
        assert len(f) == tr.n_frames
        fr = f[3]
        np.testing.assert_array_equal(fr.log["confsusp/particle_id"], tr.ids[3])
        assert fr.log["confsusp/time"][0] == pytest.approx(1.5)
        assert fr.configuration.step == 3
        np.testing.assert_allclose(fr.particles.position, tr.positions[3], atol=1e-5)


# ----------------------------------------------------------------------------------------
# refused input: ValueError naming what to change; CLI exit 2, one line; nothing lost


def _bad(kind, tmp_path, csv):
    df = pd.read_csv(csv)
    p = tmp_path / "bad.csv"
    if kind == "missing":
        df.drop(columns="z").to_csv(p, index=False)
    elif kind == "nan":
        df.loc[df.index[5], "x"] = np.nan
        df.to_csv(p, index=False)
    elif kind == "duplicate":
        pd.concat([df, df.iloc[:1]]).to_csv(p, index=False)
    elif kind == "binary":
        p.write_bytes(bytes(range(256)) * 10)
    elif kind == "fluid":  # too few particles for any layer peak
        rng = np.random.default_rng(0)
        pd.DataFrame({"x": rng.uniform(0, 100, 30), "y": rng.uniform(0, 100, 30),
                      "z": rng.uniform(0, 70, 30), "frame": 0}).to_csv(p, index=False)  # fmt: skip
    else:
        return csv
    return p


BAD = [
    ("missing", [], "lack the column(s) z"),
    ("nan", [], "column 'x' has 1 NaN"),
    ("duplicate", [], "appears 2 times in frame"),
    ("binary", [], "is not a CSV table"),
    ("fluid", [], "cannot find the walls"),
    ("ok", ["--walls", "3", "9"], "do not bracket the particles"),
    ("ok", ["--walls", "9", "3"], "must lie above the bottom"),
]


@pytest.mark.parametrize("kind,extra,message", BAD, ids=[b[2][:20] for b in BAD])
def test_bad_tracks_exit_2_with_one_line_and_keep_the_old_file(kind, extra, message, csv_file,
                                                                tmp_path, capsys):  # fmt: skip
    csv, _ = csv_file
    out = tmp_path / "traj.gsd"
    out.write_bytes(b"an earlier result")
    before = sorted(os.listdir(tmp_path))
    code = main(import_args(_bad(kind, tmp_path, csv), out, *extra))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("confsusp import-tracks: error:")
    assert message in err[0]
    assert out.read_bytes() == b"an earlier result"
    assert not set(os.listdir(tmp_path)) - set(before) - {"bad.csv"}  # no temporary file


@pytest.mark.parametrize(
    "kw,message",
    [
        ({"pixel_size": 0.0}, "pixel_size: the value for x is 0.0"),
        ({"pixel_size": (0.2, -0.2, 0.135)}, "pixel_size: the value for y"),
        ({"pixel_size": (0.2, 0.2)}, "give one value or three"),
        ({"frame_interval": 0.0}, "frame_interval must be a positive number [s]"),
        ({"diameter": -2.0}, "diameter must be a positive number [um]"),
        ({"frequency": float("nan")}, "frequency must be a positive number [Hz]"),
        ({"gradient": "x"}, "two different columns"),
        ({"columns": {"xc": "x"}}, "are not in the table"),
    ],
)
def test_bad_units_raise_value_error_naming_the_option(kw, message, csv_file):
    csv, _ = csv_file
    args = {"pixel_size": PIXEL, "frame_interval": 0.1, "diameter": 2.0} | kw
    with pytest.raises(ValueError) as info:
        experiment.read_tracks(csv, **args)
    assert message in str(info.value)


def test_a_write_that_fails_midway_keeps_the_old_file(csv_file, tmp_path, monkeypatch):
    csv, _ = csv_file
    tr = experiment.read_tracks(csv, frame_interval=0.1, **UNITS)
    out = tmp_path / "t.gsd"
    out.write_bytes(b"an earlier result")
    frames = tr.to_frames()

    def failing(self):  # two frames written, then the disk is full
        yield frames[0]
        yield frames[1]
        raise OSError("no space left on device")

    monkeypatch.setattr(experiment.Tracks, "to_frames", failing)
    with pytest.raises(OSError, match="no space"):
        tr.write_gsd(out)
    assert out.read_bytes() == b"an earlier result"
    assert os.listdir(tmp_path) == ["t.gsd"]  # no temporary file left behind


def test_cli_non_positive_pixel_size_exits_2(csv_file, tmp_path, capsys):
    csv, _ = csv_file
    args = import_args(csv, tmp_path / "t.gsd")
    args[args.index("--pixel-size") + 1] = "-0.2"
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pixel_size: the value for x is -0.2" in err[0]
    assert not (tmp_path / "t.gsd").exists()


def test_strain_cli_reports_and_refuses(csv_file, tmp_path, capsys):
    csv, _ = csv_file
    gsd_path = tmp_path / "exp.gsd"
    assert main(import_args(csv, gsd_path, "--strain-amplitude", "1", "--frequency", "1")) == 0
    out = tmp_path / "strain.json"
    assert main(["strain", str(gsd_path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "effective strain gamma_eff = 0.7" in printed and "slip at the top wall" in printed
    doc = json.loads(out.read_text())
    assert doc["schema"] == "hoomd_confsusp.strain/1" and len(doc["layers"]) == 4
    assert main(["strain", str(gsd_path), "--frames", "0:4"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "select at least 5 frames" in err[0]
    # without a frequency in the file or on the command line
    assert main(import_args(csv, gsd_path)) == 0
    assert main(["strain", str(gsd_path)]) == 2
    assert "--frequency" in capsys.readouterr().err
    assert main(["strain", str(gsd_path), "--frequency", "1"]) == 0


def test_a_dataframe_indexed_by_frame_is_read(csv_file):
    csv, _ = csv_file
    df = pd.read_csv(csv)
    a = experiment.read_tracks(df, frame_interval=0.1, **UNITS)
    b = experiment.read_tracks(df.set_index("frame"), frame_interval=0.1, **UNITS)
    c = experiment.read_tracks(df.set_index("frame", drop=False).rename_axis("frame"),
                               frame_interval=0.1, **UNITS)  # fmt: skip
    for other in (b, c):
        assert other.n_frames == a.n_frames
        np.testing.assert_array_equal(other.positions[-1], a.positions[-1])
