"""The module paths that moved (issue 13, item 6) still import, with a DeprecationWarning.

``hoomd_confsusp.cli_<command>`` is now ``hoomd_confsusp.cli.<command>``; the old path
gives the new module itself, so every name is the same object. ``hoomd_confsusp.shear``
and ``hoomd_confsusp.cli`` kept their paths (modules become packages) and do not warn.
"""

import importlib
import subprocess
import sys
import warnings

import pytest

import hoomd_confsusp
from hoomd_confsusp._deprecated import MOVED


def fresh_import(name):
    """Import ``name`` as if for the first time in this process (the shim runs again)."""
    sys.modules.pop(name, None)
    parent, _, child = name.rpartition(".")
    if hasattr(sys.modules[parent], child):
        delattr(sys.modules[parent], child)
    return importlib.import_module(name)


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_path_warns_and_is_the_new_module(old):
    new = importlib.import_module(MOVED[old])
    with pytest.warns(DeprecationWarning, match=rf"^{old} is deprecated; import {MOVED[old]}$"):
        module = fresh_import(old)
    assert module is new
    assert getattr(hoomd_confsusp, old.rpartition(".")[2]) is new  # from hoomd_confsusp import ...
    names = [n for n in vars(new) if not n.startswith("__")]
    assert "add_parser" in names
    for name in names:
        assert getattr(module, name) is getattr(new, name)


def test_the_warning_names_the_importing_line(tmp_path):
    # the default filters show a DeprecationWarning only when it is attributed to __main__
    # (run outside the checkout, so that "-c" imports the installed package, not the
    # source tree, which has no compiled extension in CI)
    code = "import hoomd_confsusp.cli_shear"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=tmp_path)  # fmt: skip
    assert "<string>:1: DeprecationWarning: hoomd_confsusp.cli_shear is deprecated" in res.stderr


def test_the_package_itself_imports_no_old_path(tmp_path):
    # every public module of the package, imported in a fresh interpreter: none reaches
    # a shim
    code = """
import importlib, pkgutil, sys, warnings
warnings.filterwarnings("error", r"hoomd_confsusp\\.\\S+ is deprecated", DeprecationWarning)
import hoomd_confsusp
from hoomd_confsusp._deprecated import MOVED
for m in pkgutil.walk_packages(hoomd_confsusp.__path__, "hoomd_confsusp."):
    if m.name not in MOVED and not any(p.startswith("_") for p in m.name.split(".")):
        importlib.import_module(m.name)
print(sorted(set(MOVED) & set(sys.modules)))
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"


def test_shear_and_cli_keep_their_paths_and_names():
    import hoomd_confsusp.cli as cli
    import hoomd_confsusp.shear as shear

    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from hoomd_confsusp.shear import (  # noqa: F401
            LOG_PREFIX,
            Evaluation,
            ReusedCholesky,
            ShearCell,
            _read_log,
            bulk_normal_stress,
            drag_stress_xy,
            rheology_summary,
            run_shear,
            solve_spd,
            solve_spd_many,
            step_warnings,
        )
    assert callable(cli.main) and callable(cli.build_parser)
    assert set(shear.__all__) <= set(vars(shear))
    methods = ("sample", "frame", "state", "restore", "advance", "evaluate", "set_gap",
               "refresh_neighbors", "imposed_flow", "box_at", "_solve", "_system")  # fmt: skip
    for name in methods:
        assert callable(getattr(ShearCell, name)), name
