"""Module paths that moved after release 0.1.0, importable until the next with a warning.

Each old module (``hoomd_confsusp/cli_shear.py``, ...) is a shim that calls
:func:`alias_moved_module`: the import warns (``DeprecationWarning``) and the old name
then refers to the new module itself, so every name, private ones included, is the same
object under both paths. Remove the shims and :data:`MOVED` in the release after.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings

#: old module path -> the module that now holds its code
MOVED = {
    f"hoomd_confsusp.cli_{name}": f"hoomd_confsusp.cli.{name}"
    for name in ("analyze", "brownian", "demo", "evaluate", "experiment", "shear", "stokesian")
}


def alias_moved_module(old: str) -> types.ModuleType:
    """Warn that ``old`` moved and make it the new module (call from the old module).

    Args:
        old: the old module's ``__name__``, a key of :data:`MOVED`.

    Returns:
        The new module, which ``sys.modules[old]`` now holds.
    """
    new = MOVED[old]
    # stacklevel 3: past this function and the shim, to the line that imports the old
    # path (the warnings module skips the import machinery's frames)
    warnings.warn(f"{old} is deprecated; import {new}", DeprecationWarning, stacklevel=3)
    module = importlib.import_module(new)
    sys.modules[old] = module
    return module
