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


def _synthetic_study(tmp_path):
    """A small reduced study (bulk, H/2a = 2, 3) run with the synthetic engine."""
    root = tmp_path / "study"
    runner.init_study(str(root), "reduced", stokesian={"enabled": False}, L=6.0,
                      gaps=(2.0, 3.0), side_gaps=())  # fmt: skip
    runner.run_study(str(root), engine="hoomd_confsusp.workflow.synthetic:run_shear",
                     progress=False)  # fmt: skip
    return root


def test_export_copies_figures_and_counts_jobs_and_costs(tmp_path):
    root = _synthetic_study(tmp_path)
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


def test_seed_box_reads_jobs_as_they_stand(tmp_path):
    # per-cycle |eta*| of every job with a log, stripes and cross-sections of the confined
    root = _synthetic_study(tmp_path)
    # one job gets a stress log of an exact viscoelastic signal: sigma = gamma0 omega
    # (eta' cos(omega t) + eta'' sin(omega t)) for strain gamma0 sin(omega t), so that
    # |eta*| = sqrt(eta'^2 + eta''^2) in every cycle
    import gsd.hoomd
    import numpy as np

    from hoomd_confsusp.models import ShearCellSpec

    job = next(d for d in (root / "workspace").iterdir()
               if json.loads((d / "signac_statepoint.json").read_text())["gap"] == 2.0)  # fmt: skip
    p = ShearCellSpec.from_dict(json.loads((job / "signac_statepoint.json").read_text())).protocol
    t = np.linspace(0.0, 2.5 * p.period, 501)
    parts = {"": (3.0, 4.0), "_hydro": (2.0, 1.0), "_contact": (1.0, 3.0), "_wall": (0.0, 2.0)}
    with gsd.hoomd.open(str(job / "log.gsd"), "w") as f:
        for k, tk in enumerate(t):
            frame = gsd.hoomd.Frame()
            frame.configuration.step = k
            frame.log["confsusp/time"] = np.array([tk])
            for suffix, (e1, e2) in parts.items():
                s = p.gamma0 * p.omega * (e1 * np.cos(p.omega * tk) + e2 * np.sin(p.omega * tk))
                frame.log["confsusp/stress_xy" + suffix] = np.array([s])
            f.append(frame)
    out = tmp_path / "box"
    assert _load("seed_box").main(["--project", str(root), "--out", str(out),
                                   "--frames", "3"]) == 0  # fmt: skip
    cycles = list(csv.DictReader(open(out / "per_cycle.csv")))
    assert [int(r["cycle"]) for r in cycles] == [1, 2]  # whole cycles only
    for r in cycles:
        for suffix, (e1, e2) in parts.items():
            assert abs(float(r["eta_star" + suffix]) - np.hypot(e1, e2)) < 1e-6, suffix
    layers = list(csv.DictReader(open(out / "stripes.csv")))
    assert {r["gap"] for r in layers} == {"2.0", "3.0"} and all(int(r["n"]) > 0 for r in layers)
    assert (out / "cross_sections.png").stat().st_size > 1000
    assert _load("seed_box").main(["--project", str(tmp_path / "none")]) == 2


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


def _write_results(folder: pathlib.Path, rows: list[dict]) -> None:
    folder.mkdir()
    cols = ["phi", "r", "gap", "eta_rel", "eta_rel_err", "eta_eff_rel", "gamma_eff",
            "hydro_rel", "contact_rel", "xi", "n_bridges"]  # fmt: skip
    with open(folder / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, cols)
        w.writeheader()
        for row in rows:
            w.writerow({k: row.get(k, "") for k in cols})


def test_compare_walls_pairs_the_gaps_and_draws(tmp_path, capsys):
    bulk = {"phi": 0.52, "r": 0, "gap": "", "eta_rel": 1}
    rough = [bulk, {"phi": 0.52, "r": 0, "gap": 2.5, "eta_rel": 0.3, "eta_rel_err": 0.02,
                    "eta_eff_rel": 2.2, "gamma_eff": 0.14, "hydro_rel": 0.24,
                    "contact_rel": 0.06, "xi": 0.99},
             {"phi": 0.38, "r": 0, "gap": 2.5, "eta_rel": 9.0}]  # fmt: skip
    smooth = [bulk, {"phi": 0.52, "r": 0, "gap": 2.5, "eta_rel": 1.5, "eta_eff_rel": 1.7,
                     "gamma_eff": 0.9, "hydro_rel": 1.0, "contact_rel": 0.5, "xi": 1.0},
              {"phi": 0.52, "r": 0, "gap": 3.0, "eta_rel": 1.1}]  # fmt: skip
    _write_results(tmp_path / "rough", rough)
    _write_results(tmp_path / "smooth", smooth)
    fig = tmp_path / "walls.png"
    mod = _load("compare_walls")
    assert mod.main(["--rough", str(tmp_path / "rough"), "--smooth", str(tmp_path / "smooth"),
                     "--out", str(fig)]) == 0  # fmt: skip
    assert fig.stat().st_size > 1000
    table = capsys.readouterr().out
    # one column, the gap both series have; the phi = 0.38 row is left out
    assert table.splitlines()[0] == "| H/2a | 2.5 |"
    assert "| 0.3 +- 0.02 |" in table and "| 1.5 |" in table
    assert "| 0.2 |" in table and "| 0.333 |" in table  # contact shares
    # the phi = 0.38 row (eta_rel 9.0) must not leak into the phi = 0.52 particle-wall row
    assert (
        table.splitlines()[2]
        == "| \\|eta*\\|/eta_bulk, particle walls (imposed strain) | 0.3 +- 0.02 |"
    )


def test_medium_table_prints_the_series_and_the_correlation(tmp_path, capsys):
    base = {"r": 0, "eta_rel_err": "", "eta_eff_rel_err": "", "gamma_eff": 0.1,
            "hydro_rel": 0.2, "contact_rel": 0.05, "n_bridges": 10, "sd_eta": "",
            "sd_eta_lr_frozen": "", "lr_hydro": ""}  # fmt: skip
    rows = [dict(base, phi=0.52, gap="", eta_rel=1, eta_eff_rel=1, xi="")]
    for gap, eta, xi in ((3.0, 0.2, 0.9), (2.0, 0.1, 1.0), (2.5, 0.3, 0.8)):
        rows.append(dict(base, phi=0.52, gap=gap, eta_rel=eta, eta_eff_rel=2 * eta, xi=xi))
    rows.append(dict(base, phi=0.38, gap=2.5, eta_rel=9, eta_eff_rel=9, xi=0.5))
    cols = sorted(set().union(*rows))
    with open(tmp_path / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, cols)
        w.writeheader()
        w.writerows(rows)
    mod = _load("medium_table")
    assert mod.main([str(tmp_path / "results.csv")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "| H/2a | 2 | 2.5 | 3 |"  # sorted, bulk and phi = 0.38 left out
    assert out[2].endswith("| 0.1 | 0.3 | 0.2 |")
    # eta = 0.1, 0.3, 0.2 against xi = 1.0, 0.8, 0.9: perfectly anticorrelated
    assert "R(|eta*|/eta_bulk, xi) = -1.00 (imposed strain), -1.00 (effective) over 3" in out[-1]
