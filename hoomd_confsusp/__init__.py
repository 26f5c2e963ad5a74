"""hoomd_confsusp: dense suspensions confined between walls under oscillatory shear.

The package has one physics core (``plugin_src/core``, header-only C++17) driven by
an embedded engine (the compiled module ``hoomd_confsusp._core``) and, optionally,
by a HOOMD-blue component. The Python API takes and returns numpy arrays.

Units follow ``docs/physics.md``: lengths in units of the reference radius ``a``, the
solvent viscosity ``eta_f`` and, for non-Brownian runs, the time ``1/gammadot``.
"""

__version__ = "0.1.0"
