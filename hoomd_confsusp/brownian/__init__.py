"""Brownian dynamics of confined hard spheres (Heyes-Melrose rule, repulsive LJ walls).

The seed's configuration generator for Stokesian dynamics: overdamped Brownian dynamics
with a Stokes drag, the Heyes-Melrose hard-sphere rule, the force-shifted LJ walls, and the
compression + oscillatory-shear protocol. See :mod:`.integrator`, :mod:`.protocol`,
:mod:`.runner`, :mod:`.reservoir` (exchange with a reservoir) and ``docs/design.md``
section 3.4.
"""

from hoomd_confsusp.brownian.integrator import (
    BrownianSimulation,
    BrownianWalls,
    OverlapError,
    StepAverages,
)
from hoomd_confsusp.brownian.protocol import PRESETS, REDUCED, SEED, BrownianProtocol
from hoomd_confsusp.brownian.reservoir import Reservoir
from hoomd_confsusp.brownian.runner import run_protocol, summarize

__all__ = [
    "PRESETS",
    "REDUCED",
    "SEED",
    "BrownianProtocol",
    "BrownianSimulation",
    "BrownianWalls",
    "OverlapError",
    "Reservoir",
    "StepAverages",
    "run_protocol",
    "summarize",
]
