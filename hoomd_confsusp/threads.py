"""Threads of the compiled loops: one setting for the process.

The loops: pair forces and torques, the resistance matrix, the neighbour lists, the
inertial integrator's force loop and the conjugate-gradient products.

The default is ``OMP_NUM_THREADS`` when it is set (its first entry), else every core this
process may run on (``os.sched_getaffinity`` where the system has it, else
``os.cpu_count()``): a lone ``confsusp shear`` uses the machine. The workflow's operations
run each job on one thread unless told otherwise (``threads=``, or row's
``ACTION_THREADS_PER_PROCESS``), since a study runs many jobs side by side.

Results do not depend on the number of threads: every output value is computed by one
thread, in the order of the serial loop (``plugin_src/core/parallel.hpp``).
"""

from __future__ import annotations

import contextlib
import operator
import os
import warnings

from hoomd_confsusp import _core

#: The environment variable that sets the default.
THREADS_ENV = "OMP_NUM_THREADS"


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the system reports one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # macOS and Windows have no affinity call
        return max(1, os.cpu_count() or 1)


def default_num_threads() -> int:
    """``OMP_NUM_THREADS`` (its first entry, as OpenMP reads "4,2"), else all cores.

    An unreadable value (not a positive integer) is ignored with a warning.
    """
    text = os.environ.get(THREADS_ENV, "").strip()
    if text:
        first = text.split(",")[0].strip()
        try:
            value = int(first)
        except ValueError:
            value = 0
        if value >= 1:
            return value
        warnings.warn(
            f"{THREADS_ENV}={text!r} is not a positive integer; using all "
            f"{available_cores()} cores",
            RuntimeWarning,
            stacklevel=2,
        )
    return available_cores()


def check_threads(name: str, value) -> int:
    """``value`` as a positive int, or a ValueError naming the argument ``name``."""
    try:
        n = None if isinstance(value, bool) else operator.index(value)
    except TypeError:
        n = None
    if n is None or n < 1:
        raise ValueError(f"{name}: expected a positive integer number of threads, got {value!r}")
    return n


def set_num_threads(n: int | None = None) -> None:
    """Use ``n`` threads in the compiled loops from now on (None: the default).

    Raises:
        ValueError: if ``n`` is not a positive integer.
    """
    _core.set_num_threads(default_num_threads() if n is None else check_threads("threads", n))


def get_num_threads() -> int:
    """The number of threads the compiled loops use."""
    return int(_core.get_num_threads())


@contextlib.contextmanager
def num_threads(n: int | None):
    """Run the block with ``n`` threads (None: leave the setting as it is), then restore it."""
    before = get_num_threads()
    if n is not None:
        set_num_threads(n)
    try:
        yield get_num_threads()
    finally:
        _core.set_num_threads(before)


def _after_fork_in_child() -> None:
    # the parent's worker threads do not exist in a forked child: start a new pool
    _core.reset_thread_pool()


set_num_threads()
if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)
