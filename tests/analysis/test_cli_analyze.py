import argparse
import json

import pytest
from two_layer_frames import two_layer_frames

from hoomd_confsusp.analysis import synthetic
from hoomd_confsusp.cli import analyze as cli_analyze


def parse(argv):
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="command")
    cli_analyze.add_parser(sub)
    return p.parse_args(argv)


def test_cli_writes_json_and_figures(tmp_path, capsys):
    confs = [synthetic.buckled_layer(nx=16, nz=16, mode=(0, 2), amplitude=0.3)[0]] * 2
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, confs)
    out = tmp_path / "out"
    args = parse(["analyze", str(path), "--out", str(out), "--no-progress"])
    assert args.func(args) == 0
    doc = json.loads((out / "structure.json").read_text())
    assert doc["frames"] == [0, 1]
    assert doc["averages"]["regime"] == "buckled"
    assert doc["per_frame"][0]["stripes"][0]["buckled"] is True
    for name in ("profile.png", "layers.png", "bridges.png", "rdf.png", "series.png"):
        assert (out / name).stat().st_size > 0
    assert "regime = buckled" in capsys.readouterr().out


def test_cli_quotes_the_pooled_xi_of_small_frames(tmp_path, capsys):
    # issue 15, bug 6: 30 spheres in two layers per frame are too few for one frame's
    # peak test (its xi is 0); the CLI prints, plots and labels by the pooled xi

    confs = two_layer_frames()
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, confs)
    out = tmp_path / "out"
    args = parse(["analyze", str(path), "--out", str(out), "--no-progress", "--no-rdf"])
    assert args.func(args) == 0
    printed = capsys.readouterr().out
    assert "(2 layers; histogram pooled over 8 frames; per-frame mean 0.000)" in printed
    assert "regime = layered" in printed
    doc = json.loads((out / "structure.json").read_text())
    assert doc["layering"]["xi"] > 0.9 and doc["layering"]["n_layers"] == 2
    assert doc["averages"]["xi"]["mean"] == 0.0  # the per-frame values are kept
    assert doc["averages"]["regime"] == "layered"
    assert len(doc["per_frame"][-1]["layers"]) == 2


def test_cli_json_only_and_frame_selection(tmp_path):
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, [synthetic.layered_crystal(2, nx=6, nz=6)] * 3)
    out = tmp_path / "o"
    args = parse(
        [
            "analyze",
            str(path),
            "--out",
            str(out),
            "--frames",
            "last:1",
            "--no-figures",
            "--no-rdf",
            "--no-progress",
        ]
    )
    args.func(args)
    doc = json.loads((out / "structure.json").read_text())
    assert doc["frames"] == [2] and doc["mean_rdf"] is None
    assert sorted(p.name for p in out.iterdir()) == ["structure.json"]


def test_cli_bad_input(tmp_path):
    args = parse(["analyze", str(tmp_path / "missing.gsd"), "--out", str(tmp_path / "o")])
    with pytest.raises(ValueError, match="does not exist"):
        args.func(args)
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, [synthetic.layered_crystal(1, nx=6, nz=6)])
    args = parse(["analyze", str(path), "--out", str(tmp_path / "o"), "--bin-width", "-1"])
    with pytest.raises(ValueError, match="bin-width"):
        args.func(args)


def test_registered_in_command_modules():
    from hoomd_confsusp import cli

    assert "analyze" in cli.COMMAND_MODULES
