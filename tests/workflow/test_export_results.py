"""projects/confinement/export_results.py on a small synthetic study."""

import csv
import importlib.util
import json
import pathlib

from hoomd_confsusp.workflow import runner

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "projects" / "confinement"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, SCRIPT / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_export_copies_figures_and_counts_jobs_and_costs(tmp_path):
    root = tmp_path / "study"
    runner.init_study(str(root), "reduced", stokesian={"enabled": False}, L=6.0,
                      gaps=(2.0, 3.0), side_gaps=())  # fmt: skip
    runner.run_study(str(root), engine="hoomd_confsusp.workflow.synthetic:run_shear",
                     progress=False)  # fmt: skip
    out = tmp_path / "results"
    assert _load("export_results").main(["--project", str(root), "--out", str(out),
                                         "--command", "test"]) == 0  # fmt: skip
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["jobs"] == 3 and manifest["job_states"] == {"finished": 3}
    assert manifest["command"] == "test"
    assert (out / "viscosity_vs_gap.png").stat().st_size > 1000
    rows = list(csv.DictReader(open(out / "costs.csv")))
    assert len(rows) == 3 and all(r["state"] == "finished" for r in rows)
    assert (out / "results.csv").read_text().startswith("phi,r,gap")


def test_export_refuses_a_folder_without_a_workspace(tmp_path):
    assert _load("export_results").main(["--project", str(tmp_path), "--out",
                                         str(tmp_path / "o")]) == 2  # fmt: skip


def test_convergence_runs_and_locks(tmp_path, monkeypatch):
    conv = _load("convergence")
    runs = conv.runs()
    groups = {g for g, _ in runs.values()}
    assert groups == {"fidelity", "size", "cycles"}
    # the fidelity group compares the seed's drag-free inertial model with the drags
    fid = [s for g, s in runs.values() if g == "fidelity"]
    assert {type(s.integrator).__name__ for s in fid} == {"Inertial", "Overdamped"}
    assert all(s.integrator.self_drag == 0.0 for s in fid
               if type(s.integrator).__name__ == "Inertial")  # fmt: skip
    # the chosen size has no 3-cycle runs of its own: the 10-cycle runs stand in
    assert not any(n.startswith("size_") and f"_L{conv.CHOSEN_SIZE:g}_gap" in n for n in runs)
    monkeypatch.setattr(conv, "RUNS", tmp_path)
    assert conv._lock("a") and not conv._lock("a")  # a live runner holds it
    (tmp_path / "a" / conv.LOCK).write_text("999999999")  # a runner that is gone
    assert conv._lock("a")
