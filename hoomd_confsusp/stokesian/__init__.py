"""Stokesian dynamics: high-frequency viscosity of sphere configurations.

Modules:
    rpy: FTS Rotne-Prager-Yamakawa grand mobility (free space, Ewald-summed).
    nearfield: Jeffrey-Onishi singular parts of the 22 two-sphere scalars, any size ratio.
    resistance: two-body lubrication correction (exact tables + general-lambda near field).
    viscosity: force- and torque-free particles in an imposed shear, stresslets,
        eta'_inf, and the confined (wall-particle) mixed problem; dense or matrix-free.
    matrixfree: far field as an operator, GMRES with the near-field preconditioner.
    evaluate: viscosity of GSD frames (walls from the frame or generated), and the
        lubrication-repulsion model's viscosity of the same frame.

The user functions are importable from the package itself:
:func:`~.viscosity.high_frequency_viscosity` (a periodic cell),
:func:`~.viscosity.confined_viscosity` (a slab between wall spheres),
:func:`~.evaluate.evaluate_configuration` (a GSD frame between walls) and
:func:`~.evaluate.evaluate_bulk` (a bulk frame).

numpy/scipy; the near-field singular coefficients of X^A, Y^A, Y^B, Y^C come from
the compiled core (:func:`hoomd_confsusp.resistance.two_sphere_singular`). Boxes:
the project's :class:`hoomd_confsusp.box.Box` or :class:`.rpy.Box`.
"""

from .evaluate import evaluate_bulk, evaluate_configuration
from .rpy import Box, RPYMobility, as_cell
from .viscosity import confined_viscosity, high_frequency_viscosity

__all__ = [
    "Box",
    "RPYMobility",
    "as_cell",
    "confined_viscosity",
    "evaluate_bulk",
    "evaluate_configuration",
    "high_frequency_viscosity",
]
