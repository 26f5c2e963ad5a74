"""hoomd_confsusp.stokesian exports its user functions (issue 13, item 6)."""

import numpy as np
import pytest

import hoomd_confsusp.stokesian as sd
from hoomd_confsusp.stokesian import evaluate, viscosity


@pytest.mark.parametrize(
    ("name", "module"),
    [
        ("high_frequency_viscosity", viscosity),
        ("confined_viscosity", viscosity),
        ("evaluate_configuration", evaluate),
        ("evaluate_bulk", evaluate),
    ],
)
def test_user_functions_are_exported(name, module):
    assert name in sd.__all__
    assert getattr(sd, name) is getattr(module, name)


def test_all_names_exist():
    assert all(hasattr(sd, name) for name in sd.__all__)


def test_exported_function_runs():
    # one sphere in a periodic cube of side 8a (phi = 0.008): close to Einstein's 1 + 5/2 phi
    from hoomd_confsusp.stokesian import high_frequency_viscosity

    res = high_frequency_viscosity(np.zeros((1, 3)), np.ones(1), sd.Box(8.0 * np.eye(3)))
    phi = 4.0 / 3.0 * np.pi / 8.0**3
    assert res.eta == pytest.approx(1.0 + 2.5 * phi, rel=1e-3)
