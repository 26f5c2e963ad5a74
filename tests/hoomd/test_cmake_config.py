"""The component's CMake configuration against stub HOOMD-blue packages of several versions.

HOOMD-blue writes its package version file with CMake's ``SameMajorVersion``
compatibility, so ``find_package(HOOMD 4.0)`` refuses 5.x and later. These tests build
such a stub package (the version file from CMake's own helper, a config file with the few
variables, functions and targets the component uses) and run only the configure step, so
they need CMake and a C++ compiler but not HOOMD-blue.
"""

import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COMPONENT = os.path.join(ROOT, "plugin_src", "hoomd")

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not on PATH")

STUB_CONFIG = """
set(HOOMD_INSTALL_PREFIX "${CMAKE_CURRENT_LIST_DIR}/prefix")
set(PYTHON_SITE_INSTALL_DIR "hoomd")
set(ENABLE_MPI OFF)
if(NOT TARGET HOOMD::_hoomd)
  add_library(HOOMD::_hoomd INTERFACE IMPORTED)
  add_library(HOOMD::_md INTERFACE IMPORTED)
endif()
function(hoomd_add_module name type)
  set(sources ${ARGN})
  list(REMOVE_ITEM sources NO_EXTRAS)
  add_library(${name} ${type} ${sources})
endfunction()
function(copy_files_to_build files target pattern)
endfunction()
"""


def _stub(tmp_path, version):
    pkg = tmp_path / f"hoomd-{version}"
    pkg.mkdir()
    (pkg / "HOOMDConfig.cmake").write_text(STUB_CONFIG)
    script = tmp_path / "version.cmake"
    script.write_text(
        "include(CMakePackageConfigHelpers)\n"
        'write_basic_package_version_file("${OUT}/HOOMDConfigVersion.cmake" '
        "VERSION ${VER} COMPATIBILITY SameMajorVersion)\n"
    )
    subprocess.run(["cmake", f"-DOUT={pkg}", f"-DVER={version}", "-P", str(script)],
                   check=True, capture_output=True)  # fmt: skip
    return pkg


def _configure(tmp_path, version):
    pkg = _stub(tmp_path, version)
    build = tmp_path / f"build-{version}"
    return subprocess.run(
        ["cmake", "-S", COMPONENT, "-B", str(build), f"-DHOOMD_DIR={pkg}"],
        capture_output=True, text=True,
    )  # fmt: skip


@pytest.mark.parametrize("version", ["4.8.2", "5.0.0", "7.1.0"])
def test_configures_against_hoomd_4_and_later(tmp_path, version):
    res = _configure(tmp_path, version)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"Found HOOMD {version}" in res.stdout
    newer = version != "4.8.2"
    assert ("newer than the newest release" in res.stderr) == newer, res.stderr


def test_refuses_hoomd_3_with_a_message(tmp_path):
    res = _configure(tmp_path, "3.11.0")
    assert res.returncode != 0
    assert "needs HOOMD-blue 4.0 or later" in res.stderr
    assert "found 3.11.0" in res.stderr
