"""Argument checking shared by the public functions: clear errors that name the argument."""

from __future__ import annotations

import numpy as np


def as_vectors(name: str, value, n: int | None = None) -> np.ndarray:
    """Return ``value`` as a C-contiguous float64 array of shape (n, 3).

    Raises:
        ValueError: if the shape is wrong or an entry is NaN or infinite.
    """
    try:
        arr = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as an array of floats ({err})") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (N, 3), got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name}: expected {n} rows (one per particle), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"{name}: row {bad} contains NaN or infinity")
    return arr


def as_radii(name: str, value, n: int | None = None) -> np.ndarray:
    """Return positive finite radii as a float64 vector (a scalar is broadcast to n)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as an array of floats ({err})") from None
    if arr.ndim == 0 and n is not None:
        arr = np.full(n, float(arr))
    arr = np.ascontiguousarray(arr)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-d array of radii, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name}: expected {n} radii (one per particle), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        bad = int(np.argwhere(~(np.isfinite(arr) & (arr > 0.0)))[0, 0])
        raise ValueError(f"{name}: entry {bad} is {arr[bad]!r}; every radius must be positive")
    return arr


def positive(name: str, value: float, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, checking it is finite and positive."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    ok = np.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        need = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name}: must be finite and {need}, got {value!r}")
    return v


def finite(name: str, value: float) -> float:
    """Return ``value`` as a float, checking it is finite (any sign)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def as_pairs(pairs, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return a pair list as two int32 index vectors, checked against n particles."""
    if isinstance(pairs, tuple) and len(pairs) == 2:
        pi, pj = pairs
    else:
        arr = np.asarray(pairs)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"pairs: expected shape (M, 2) or a tuple (i, j), got {arr.shape}")
        pi, pj = arr[:, 0], arr[:, 1]
    pi = np.ascontiguousarray(pi, dtype=np.int32)
    pj = np.ascontiguousarray(pj, dtype=np.int32)
    if pi.shape != pj.shape or pi.ndim != 1:
        raise ValueError("pairs: i and j must be 1-d and of equal length")
    if pi.size and (pi.min() < 0 or pj.min() < 0 or pi.max() >= n or pj.max() >= n):
        raise ValueError(f"pairs: indices must lie in [0, {n})")
    return pi, pj
