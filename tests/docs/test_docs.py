"""The Sphinx documentation in docs/: its API pages cover the package and it builds.

The fast tests check that every module an ``automodule`` directive names imports, and
that every public module of the package has one. The build itself (``sphinx-build -W``,
warnings are errors; about 20-30 s) is marked ``validation`` and skipped where Sphinx is
not installed (``pip install ".[docs]"``).
"""

import importlib
import pathlib
import pkgutil
import re
import subprocess
import sys

import pytest

import hoomd_confsusp
from hoomd_confsusp._deprecated import MOVED

DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs"


def documented_modules():
    names = []
    for page in sorted((DOCS / "api").glob("*.rst")):
        names += re.findall(r"^\.\. automodule:: (\S+)", page.read_text(), flags=re.M)
    return names


def public_modules():
    out = []
    for info in pkgutil.walk_packages(hoomd_confsusp.__path__, "hoomd_confsusp."):
        # the old paths of moved modules (deprecated shims) are not documented
        if not any(part.startswith("_") for part in info.name.split(".")) and (
            info.name not in MOVED
        ):
            out.append(info.name)
    return out


def test_doc_extra_equals_docs_extra():
    # pip install ".[doc]" and ".[docs]" install the same build requirements
    tomllib = pytest.importorskip("tomllib", reason="Python 3.11 or later")
    extras = tomllib.loads((DOCS.parent / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    assert extras["doc"] == extras["docs"]


def test_index_lists_every_page():
    index = (DOCS / "index.md").read_text()
    pages = [p.relative_to(DOCS).with_suffix("").as_posix() for p in DOCS.glob("**/*.md")]
    missing = [p for p in pages if p != "index" and not p.startswith("_build")
               and not re.search(rf"^{re.escape(p)}$", index, flags=re.M)]  # fmt: skip
    assert not missing, f"add to a toctree of docs/index.md: {missing}"


def test_api_pages_name_modules():
    assert len(documented_modules()) > 40


@pytest.mark.parametrize("name", documented_modules())
def test_every_documented_module_imports(name):
    importlib.import_module(name)


def test_every_public_module_is_documented():
    missing = sorted(set(public_modules()) - set(documented_modules()))
    assert not missing, f"add to a page in docs/api/: {missing}"


@pytest.mark.validation
def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("sphinx", reason='pip install ".[docs]"')
    pytest.importorskip("furo", reason='pip install ".[docs]"')
    pytest.importorskip("myst_nb", reason='pip install ".[docs]"')
    pytest.importorskip("sphinxarg", reason='pip install ".[docs]"')
    res = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html", str(DOCS), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,  # not the repository root: `-m` would import the uncompiled source tree
    )
    assert res.returncode == 0, res.stderr[-5000:]
    assert (tmp_path / "index.html").exists()
    assert (tmp_path / "api" / "analysis.html").exists()
    assert (tmp_path / "notebooks" / "analysis.html").exists()  # the examples' notebooks
    for page in ("quickstart", "analysis", "workflow", "validation", "benchmarks",
                 "engines/lubrication_repulsion", "engines/brownian", "engines/stokesian",
                 "engines/hoomd"):  # fmt: skip
        assert (tmp_path / f"{page}.html").exists(), page
    assert "--wall-lubrication" in (tmp_path / "cli.html").read_text()  # the CLI reference
