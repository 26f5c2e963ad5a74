"""Command line interface: ``confsusp <command> ...``.

Each command lives in its own module of this package that defines
``add_parser(subparsers)`` (registering its arguments and setting ``func``); the list
below names them. ``python -m hoomd_confsusp.cli`` runs :func:`main`.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# Modules (relative to hoomd_confsusp.cli) that each register one subcommand.
COMMAND_MODULES = [
    "evaluate",
    "shear",
    "analyze",
    "brownian",
    "demo",
    "stokesian",
    "experiment",
]


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="confsusp",
        description="Confined dense suspensions under oscillatory shear.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        module = importlib.import_module(f"hoomd_confsusp.cli.{name}")
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ValueError as err:
        print(f"confsusp {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nconfsusp {args.command}: interrupted", file=sys.stderr)
        return 130
