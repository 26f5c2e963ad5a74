"""The worked examples in examples/: the notebooks execute, the HOOMD-blue script fails cleanly.

The notebook tests execute every cell with nbclient in a temporary folder (where the
notebooks write their small runs) and fail on the first cell that raises. Each takes
about 30 s (stokesian) to 60 s (analysis) on one loaded core, so they are marked
``validation``. The HOOMD-blue script itself runs in tests/hoomd/test_example_script.py
where HOOMD-blue is installed.
"""

import json
import pathlib
import subprocess
import sys
import time

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
NOTEBOOKS = ["analysis.ipynb", "stokesian.ipynb"]


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_is_stored_small_and_without_outputs(name):
    path = EXAMPLES / name
    assert path.stat().st_size < 2_000_000
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, f"{name} has no code cells"
    for cell in code:
        assert cell.get("outputs", []) == [], f"{name}: stored with outputs (clear them)"
        assert cell.get("execution_count") is None


@pytest.mark.validation
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_executes(name, tmp_path):
    nbformat = pytest.importorskip("nbformat", reason="pip install '.[test]' (nbformat)")
    nbclient = pytest.importorskip("nbclient", reason="pip install '.[test]' (nbclient)")
    pytest.importorskip("ipykernel", reason="pip install '.[test]' (ipykernel)")
    nb = nbformat.read(EXAMPLES / name, as_version=4)
    client = nbclient.NotebookClient(
        nb,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},  # the notebook's working folder
    )
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError on the first failing cell
    elapsed = time.perf_counter() - t0
    print(f"{name}: executed in {elapsed:.0f} s")
    errors = [
        out
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.outputs
        if out.output_type == "error"
    ]
    assert not errors


def _hoomd_installed():
    # find_spec("hoomd") is not enough: with tests/ on sys.path, tests/hoomd is found as a
    # namespace package where HOOMD-blue is absent
    try:
        import hoomd
    except ImportError:
        return False
    return hasattr(hoomd, "Simulation")


@pytest.mark.skipif(
    _hoomd_installed(),
    reason="HOOMD-blue is installed: tests/hoomd/test_example_script.py runs the script",
)
def test_hoomd_script_without_hoomd_says_what_to_install(tmp_path):
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / "hoomd_confined_shear.py"), "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 1
    assert "cannot import hoomd" in res.stderr
    assert "conda-forge" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "run").exists()


@pytest.mark.validation
def test_implicit_squeeze_script_runs_and_reports_the_viscosity(tmp_path):
    # examples/inertial_implicit_squeeze.py: one cycle on small walls (about 20 s)
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / "inertial_implicit_squeeze.py"), "--out",
         str(tmp_path / "run"), "--L", "5", "--cycles", "1"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert "implicit:" in res.stdout and "|eta*| =" in res.stdout
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["completed"] and summary["eta_star"] > 0
    assert summary["spec"]["integrator"]["squeeze"] == "implicit"
