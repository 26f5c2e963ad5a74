"""hoomd_confsusp: dense suspensions confined between walls under oscillatory shear.

The package has one physics core (``plugin_src/core``, header-only C++17) driven by
an embedded engine (the compiled module ``hoomd_confsusp._core``) and, optionally,
by a HOOMD-blue component. The Python API takes and returns numpy arrays.

Units follow ``docs/physics.md``: lengths in units of the reference radius ``a``, the
solvent viscosity ``eta_f`` and, for non-Brownian runs, the time ``1/gammadot``.

The compiled loops run on threads: :func:`set_num_threads`, :func:`get_num_threads` and
the context manager :func:`num_threads` (default ``OMP_NUM_THREADS``, else every core;
see :mod:`hoomd_confsusp.threads`). Results do not depend on the number of threads.
"""

__version__ = "0.1.0"

try:
    from hoomd_confsusp.threads import get_num_threads, num_threads, set_num_threads
except ModuleNotFoundError as _err:  # a source tree without the compiled module
    if _err.name != "hoomd_confsusp._core":
        raise

__all__ = ["__version__", "get_num_threads", "num_threads", "set_num_threads"]
