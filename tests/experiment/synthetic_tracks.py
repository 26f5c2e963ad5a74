"""Tracked coordinates with a prescribed oscillatory flow, as trackpy would give them.

The suspension: spheres of diameter 2 um in layers at fixed heights above the bottom
plate. Every particle moves along the flow as ``Im[U(h) exp(i omega t)] + drift t`` with
the linear phasor profile ``U(h) = s_b + g h`` (so ``g`` is the effective strain and
``s_b`` the slip at the bottom plate), while the top plate moves by ``gamma0 H sin(omega
t)`` (the bottom one is fixed). The slip at the top plate is then ``gamma0 H - U(H)``.
Coordinates get Gaussian localisation noise (heights clipped to 0.7 a from the plates)
and are given in pixels (x, y, z with z the optical axis, normal to the plates); the rows
are shuffled and the identities are arbitrary integers.
"""

import numpy as np

PIXEL = (0.2, 0.2, 0.135)  # um per pixel for x, y, z
DIAMETER = 2.0  # um
BOTTOM = 2.0  # um: z of the bottom plate in the stack
LAYERS = (1.0, 3.0, 5.0, 7.0)  # um above the bottom plate
GAP = 8.0  # um


GAMMA = 0.7 * np.exp(-0.2j)  # the effective strain phasor of the default tracks
SLIP_BOTTOM = 0.8 * np.exp(0.3j)  # um


def affine_tracks(
    gamma=GAMMA,
    slip_bottom=SLIP_BOTTOM,
    gamma0=1.0,
    frequency=1.0,
    frames_per_cycle=20,
    cycles=2,
    n_per_layer=150,
    layer_spread=0.1,
    noise=(0.03, 0.03, 0.05),
    drift=0.05,
    fov=40.0,
    seed=1,
):
    """A shuffled trackpy-style table and the true values.

    Returns:
        ``(table, truth)``; ``truth`` holds ``gamma``, ``slip_bottom``, ``slip_top``
        (phasors, um), ``layers`` (um above the bottom plate), ``walls`` (z of the plates,
        um), ``frame_interval`` [s], ``frequency`` [Hz] and ``gamma0``.
    """
    import pandas as pd

    rng = np.random.default_rng(seed)
    h = np.repeat(np.asarray(LAYERS), n_per_layer)
    h = h + rng.normal(0.0, layer_spread, h.size)
    n = h.size
    x0, y0 = rng.uniform(0, fov, n), rng.uniform(0, fov, n)
    omega = 2 * np.pi * frequency
    U = slip_bottom + gamma * h
    dt = 1.0 / (frames_per_cycle * frequency)
    ids = rng.permutation(n) + 100
    rows = []
    for k in range(int(cycles * frames_per_cycle) + 1):
        t = k * dt
        u = (U * np.exp(1j * omega * t)).imag + drift * t
        x = x0 + u + rng.normal(0.0, noise[0], n)
        y = y0 + rng.normal(0.0, noise[1], n)
        # no centre closer than 0.7 a to a plate (a sphere cannot sink into it)
        z = BOTTOM + np.clip(h + rng.normal(0.0, noise[2], n), 0.7, GAP - 0.7)
        rows.append(pd.DataFrame({"x": x / PIXEL[0], "y": y / PIXEL[1], "z": z / PIXEL[2],
                                  "frame": k, "particle": ids, "mass": 1.0}))  # fmt: skip
    table = pd.concat(rows, ignore_index=True).sample(frac=1.0, random_state=seed)
    truth = {
        "gamma": gamma, "slip_bottom": slip_bottom,
        "slip_top": gamma0 * GAP - (slip_bottom + gamma * GAP), "layers": np.asarray(LAYERS),
        "walls": (BOTTOM, BOTTOM + GAP), "frame_interval": dt, "frequency": frequency,
        "gamma0": gamma0, "omega": omega,
    }  # fmt: skip
    return table, truth


UNITS = {"pixel_size": PIXEL, "diameter": DIAMETER}
