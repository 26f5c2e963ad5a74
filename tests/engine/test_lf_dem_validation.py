"""The bulk overdamped engine against LF_DEM's numbers at matched physics (issue 19).

``tests/data/lf_dem/`` holds two small initial configurations (N = 100 bidisperse spheres,
radii 1 and 1.4, equal solid volumes, phi = 0.50 and 0.56, Lees-Edwards box), the
parameter file LF_DEM ran them with, and the viscosities LF_DEM (commit 00fa7cc0)
printed every 0.02 of strain up to 0.2 (see that folder's README). The engine shears the
same configurations with the matched model of ``benchmarks/compare_lf_dem.py``
(``form="leading_singular"``, lubrication range 0.5 and shift 1e-3 in the mean radius,
overlapping pairs lubricated at the shifted gap, Hookean contacts, full one-body drag,
the same step rule) and must reproduce, sample by sample, the total relative viscosity
and LF_DEM's contact part (spring, dashpot of overlapping pairs, and the lubrication
stress of the contact-driven velocities). LF_DEM is not needed: the numbers are stored.
"""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

from hoomd_confsusp.box import Box

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "lf_dem"


def _compare_module():
    path = ROOT / "benchmarks" / "compare_lf_dem.py"
    spec = importlib.util.spec_from_file_location("compare_lf_dem", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("compare_lf_dem", mod)  # (its dataclass needs its module)
    spec.loader.exec_module(mod)
    return sys.modules["compare_lf_dem"]


def read_lf_dem_configuration(path: pathlib.Path, mod):
    """LF_DEM's text configuration back in the engine's units and frame."""
    lines = path.read_text().splitlines()
    keys, values = lines[0].split()[1:], lines[1].split()[1:]
    head = dict(zip(keys, values, strict=True))
    s = mod.SIZE_RATIO
    lx, ly, lz = (float(head[k]) / s for k in ("lx", "ly", "lz"))
    data = np.loadtxt(lines[2:])
    box = Box(lx, lz, ly, "lees_edwards")  # LF_DEM's gradient is z, the engine's y
    pos = np.column_stack([data[:, 0] / s - lx / 2, data[:, 2] / s - lz / 2,
                           data[:, 1] / s - ly / 2])  # fmt: skip
    return mod.Configuration(pos, data[:, 3] / s, box, float(head["vf"]))


def read_lf_dem_numbers(path: pathlib.Path) -> dict[str, np.ndarray]:
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    names = lines[0].split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {name: data[:, k] for k, name in enumerate(names)}


@pytest.mark.parametrize("phi", ["0.50", "0.56"])
def test_bulk_viscosity_and_contact_stress_match_lf_dem(phi):
    mod = _compare_module()
    conf = read_lf_dem_configuration(DATA / f"conf_n100_phi{phi}.dat", mod)
    ref = read_lf_dem_numbers(DATA / f"lf_dem_n100_phi{phi}.csv")
    strain_end = float(ref["strain"][-1])
    dt = float(ref["strain"][1] - ref["strain"][0])
    ts = mod.run_engine(conf, mod.engine_spec(conf, strain_end), dt_output=dt)
    np.testing.assert_allclose(ts["strain"], ref["strain"], atol=1e-9)
    eta = ts["eta_r"]
    contact = ts["contact_lf"]
    scale = np.max(ref["viscosity"])
    # the initial configuration, the same in both codes: the engine is 1 to 3 % above,
    # because it evaluates the affine relative motion and the virial of a pair at the
    # centre distance, LF_DEM its resistances and stresslets at contact (a_i + a_j)
    assert 1.0 < eta[0] / ref["viscosity"][0] < 1.03
    # then every 0.02 of strain (the two trajectories stay together this long): the total
    # within 4 %, the contact part in LF_DEM's booking within 2.5 % of the largest
    # viscosity (the offset above is in the hydrodynamic part)
    np.testing.assert_allclose(eta, ref["viscosity"], rtol=0.04)
    np.testing.assert_allclose(contact, ref["contact"], atol=0.025 * scale)
    assert np.all(eta - contact > ref["viscosity"] - ref["contact"])
    # the largest overlap (LF_DEM's "min gap" is minus the overlap over the mean radius)
    overlap = np.maximum(-ref["min_gap"], 0.0)
    np.testing.assert_allclose(ts["overlap_max"], overlap, rtol=0.25, atol=2e-4)


def test_compare_lf_dem_timing_table_without_lf_dem(monkeypatch, capsys):
    # the benchmark's timing mode runs the engine alone where LF_DEM is absent, says so,
    # and leaves LF_DEM's columns empty instead of failing
    mod = _compare_module()
    monkeypatch.delenv("LF_DEM", raising=False)
    monkeypatch.setattr(mod, "find_lf_dem", lambda: None)
    mod.main(["--timing", "--phis", "0.5", "--sizes", "60", "--timing-strain", "0.004",
              "--timing-warmup", "0.002"])  # fmt: skip
    out = capsys.readouterr()
    assert "LF_DEM not found" in out.err
    row = [line for line in out.out.splitlines() if line.strip().startswith("60 ")][-1].split()
    assert float(row[1]) > 0 and int(row[2]) >= 990  # max_strain_step 1e-3: >= 1000 per strain
    assert row[-1] == "-"
