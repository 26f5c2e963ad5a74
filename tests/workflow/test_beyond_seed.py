"""projects/confinement/beyond_seed.py: its estimators, its skipping, a tiny study."""

from __future__ import annotations

import importlib.util
import json
import math
import pathlib

import numpy as np
import pytest

HERE = pathlib.Path(__file__).resolve().parents[2] / "projects" / "confinement"


@pytest.fixture(scope="module")
def bs():
    import sys

    sys.path.insert(0, str(HERE))
    try:
        spec = importlib.util.spec_from_file_location("beyond_seed", HERE / "beyond_seed.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        yield mod
    finally:
        sys.path.remove(str(HERE))


def _series(h_of_t, cycles=4, period=2 * math.pi, per_cycle=100):
    t = np.arange(cycles * per_cycle + 1) * period / per_cycle
    return t, 2.0 * h_of_t(t), period  # gap_H = 2 (H/2a) with a = 1


def test_settled_gap_mean_spread_final_trend(bs):
    t, gap_h, period = _series(lambda t: 3.5 + 0.05 * np.sin(2 * t))
    s = bs.settled_gap(t, gap_h, period)
    assert s["mean"] == pytest.approx(3.5, abs=1e-3)
    assert s["spread"] == pytest.approx(0.05 / math.sqrt(2), rel=0.02)
    assert s["final"] == pytest.approx(3.5 + 0.05 * math.sin(2 * t[-1]))
    assert s["previous"] == pytest.approx(3.5, abs=1e-3)
    assert abs(s["trend"]) < 1e-3
    t, gap_h, period = _series(lambda t: 3.0 + 0.1 * t / (2 * math.pi))  # 0.1 per cycle
    s = bs.settled_gap(t, gap_h, period)
    assert s["mean"] == pytest.approx(3.35, abs=2e-3)
    assert s["trend"] == pytest.approx(0.1, abs=2e-3)
    with pytest.raises(ValueError):
        bs.settled_gap([], [], 1.0)


def test_gap_verdict_stays_jumps_drifts(bs):
    def verdict(start, h_of_t):
        t, gap_h, period = _series(h_of_t)
        return bs.gap_verdict(start, bs.settled_gap(t, gap_h, period))

    assert verdict(3.5, lambda t: 3.5 + 0.04 * np.sin(2 * t)) == "stays"
    # an incommensurate start that falls onto 3 layers within a cycle and stays there
    falls = verdict(3.5, lambda t: 3.02 + 0.48 * np.exp(-t) + 0.02 * np.sin(2 * t))
    assert falls == "jumps to 3"
    assert verdict(2.5, lambda t: 3.0 - 0.5 * np.exp(-t)) == "jumps to 3"
    # a commensurate start never "jumps"; it drifts off
    assert verdict(3.0, lambda t: 4.0 - np.exp(-t)).startswith("drifts (opens by +1.00")
    assert verdict(4.5, lambda t: 4.25 + 0.25 * np.exp(-t)) == "drifts (closes by -0.25)"
    # still moving at the end: not settled, whatever the mean
    assert verdict(3.5, lambda t: 3.4 + 0.04 * t).endswith("still moving)")


def test_stripe_orientation(bs):
    assert bs.stripe_orientation((0.0, 0.4)) == pytest.approx(0.0)  # q along z: along x
    assert bs.stripe_orientation((0.4, 0.0)) == pytest.approx(90.0)
    assert bs.stripe_orientation((0.3927, -1.9635)) == pytest.approx(11.31, abs=0.01)
    assert bs.stripe_orientation((0.3927, 1.9635)) == pytest.approx(168.69, abs=0.01)
    assert bs.stripe_orientation((1.0, 1.0)) == pytest.approx(135.0)


def test_run_once_skips_a_finished_run(bs, tmp_path, capsys):
    calls, prepared = [], []

    def runner(spec, folder, progress):
        calls.append(folder)
        s = {"completed": True, "cpu_time_s": 1.0, "n_particles": 3}
        (folder / "summary.json").write_text(json.dumps(s))
        return s

    for _ in range(2):
        bs.run_once(None, tmp_path / "r", "r", runner=runner, prepare=prepared.append)
    assert len(calls) == 1 and len(prepared) == 1
    assert "skipped" in capsys.readouterr().out
    # an unfinished one runs again, and an existing checkpoint is not re-seeded
    (tmp_path / "r" / "summary.json").write_text(json.dumps({"completed": False}))
    (tmp_path / "r" / "checkpoint.npz").write_bytes(b"")
    bs.run_once(None, tmp_path / "r", "r", runner=runner, prepare=prepared.append)
    assert len(calls) == 2 and len(prepared) == 1


def test_tiny_study_runs_then_skips(bs, tmp_path, monkeypatch, capsys):
    work, out = tmp_path / "work", tmp_path / "out"
    tiny = ["--work", str(work), "--out", str(out), "--gaps", "2", "--phi", "0.3", "--box",
            "5", "--cycles", "0.3", "--off-load-factors"]  # fmt: skip
    res = bs.main(["--part", "load", *tiny])
    row = res["load"]["rows"][0]
    assert row["N"] == 7 and row["P_N"] == pytest.approx(row["Q_over_A_fixed"])
    spec = json.loads((work / "load" / "loaded_2_x1" / "spec.json").read_text())
    assert spec["normal_load"]["pressure"] == pytest.approx(row["P_N"])
    assert (out / "load.csv").read_text().count("\n") == 2
    for name in ("load.md", "load_gap_vs_time.png", "load_settled_vs_pressure.png"):
        assert (out / name).stat().st_size > 0
    capsys.readouterr()

    def refuse(*a, **k):
        raise AssertionError("a finished run ran again")

    monkeypatch.setattr(bs, "run_shear", refuse)
    again = bs.main(["--part", "load", *tiny])
    assert capsys.readouterr().out.count("skipped") == 2
    assert again["load"]["rows"][0]["H_settled"] == row["H_settled"]
    monkeypatch.undo()

    # the direction part restarts from a finished run's last state, time reset to 0
    source = work / "load" / "fixed_2"
    res = bs.main(["--part", "direction", "--work", str(work), "--out", str(out),
                   "--source-run", str(source), "--direction-cycles", "0.3",
                   "--offsets", "90"])  # fmt: skip
    d = work / "direction" / "offset_90"
    spec = json.loads((d / "spec.json").read_text())
    assert spec["protocol"]["direction"] == pytest.approx(90.0)  # no layers: alpha = 0
    import gsd.hoomd

    with np.load(source / "checkpoint.npz") as st, gsd.hoomd.open(str(d / "trajectory.gsd")) as f:
        first = f[0]
        p = first.particles.position[first.particles.typeid == 0]
        diff = p - st["positions"]
        assert np.abs(diff - 5.0 * np.round(diff / 5.0)).max() < 1e-5
        assert first.configuration.step == 0
    assert res["direction"]["rows"][0]["direction_deg"] == pytest.approx(90.0)
    stored = json.loads((out / "results.json").read_text())
    assert set(stored) >= {"load", "direction", "cpu_s"}
