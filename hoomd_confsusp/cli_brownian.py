"""Deprecated: this module is now :mod:`hoomd_confsusp.cli.brownian` (importing it warns)."""

from hoomd_confsusp._deprecated import alias_moved_module

alias_moved_module(__name__)
