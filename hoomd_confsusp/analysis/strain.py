r"""Effective strain, velocity profile and wall slip from particle displacements.

The plates of an oscillatory shear cell impose the strain ``gamma0 sin(omega t)``, but the
suspension may slip at the walls, so the strain it feels (the *effective* strain) can be
smaller. The seed backs it out of confocal images; this module does the same for any
sequence of frames with known times and particle identities: tracked experimental
coordinates (:mod:`hoomd_confsusp.experiment`) and the engines' trajectories alike.

Definitions (``docs/experiment.md``; lengths in the frames' unit, times in the unit of
the frame times, angles in radians). Heights ``h`` are measured from the bottom wall
plane, ``0 <= h <= H``.

1. *Displacement increments.* For every pair of consecutive frames ``k, k+1`` and every
   particle present in both, ``dx_i = x_i(t_{k+1}) - x_i(t_k)`` (flow direction), taken
   at the particle's mid height ``(h_i(t_k) + h_i(t_{k+1})) / 2``. Periodic frames are
   unwrapped with the GSD image flags, or by the minimum image where there are none;
   tracked experimental coordinates are not periodic.
2. *Slabs.* The gap is divided into height bins of width ``bin_width`` (default
   ``d_max / 4``) and into the layers of the height histogram pooled over the frames
   (:func:`~hoomd_confsusp.analysis.layering.layering_order`, the same layers as
   ``confsusp analyze``). The mean increment of the ``N_s,k`` particles of slab ``s`` is
   ``D_s,k``; ``v_s,k = D_s,k / (t_{k+1} - t_k)`` is the velocity profile at the mid
   time of the pair.
3. *Oscillating displacement.* Each slab moves as
   ``U_s(t) = a_s sin(omega t) + b_s cos(omega t) + c_s t`` (``c_s``: a steady drift),
   so that ``D_s,k = U_s(t_{k+1}) - U_s(t_k)`` exactly, whatever the frame interval; the
   weighted (``N_s,k``) least-squares fit of the increments gives the displacement phasor
   ``U~_s = a_s + i b_s``, amplitude ``|U~_s|`` and phase ``arg U~_s`` relative to
   ``sin(omega t)`` (the signal is ``|U~| sin(omega t + arg U~)``). Its velocity amplitude
   is ``omega |U~_s|``.
4. *Effective strain of the whole gap.* The weighted (``sum_k N_s,k``) least-squares line
   through the bins, ``U~(h) = U~_0 + gamma~_eff h``: the effective strain amplitude is
   ``|gamma~_eff|`` and its phase ``arg gamma~_eff``.
5. *Per layer.* The local strain at layer ``l`` is the slope between its neighbours,
   ``(U~_{l+1} - U~_{l-1}) / (h_{l+1} - h_{l-1})`` (one-sided at the outermost layers),
   and the strain between layers ``l`` and ``l+1`` is ``(U~_{l+1} - U~_l) / (h_{l+1} -
   h_l)``; ``h_l`` is the mean height of the layer's particles.
6. *Walls and slip.* With the walls' own displacements ``W_b(t)``, ``W_t(t)`` (wall
   particles, logged wall motion, or the protocol) fitted in the same way, the imposed
   strain is ``gamma~_imp = (W~_t - W~_b) / H`` and the slip at each wall is the
   difference between the wall and the suspension's profile extrapolated to it,
   ``s~_b = U~(0) - W~_b`` and ``s~_t = W~_t - U~(H)``, so that
   ``gamma~_eff H + s~_b + s~_t = gamma~_imp H`` exactly. Reported: ``|s~|`` (length),
   its share of the wall displacement ``|s~| / |W~_t - W~_b|``, and the Navier slip
   length ``|s~| / |gamma~_eff|``.
7. *Effective strain rate.* ``gammadot_eff = omega |gamma~_eff|``. The seed quotes
   ``|eta*| = |sigma~| / (gamma0 omega)`` with the strain the suspension feels; a
   viscosity normalised with the imposed ``gamma0`` becomes
   ``|eta*|_eff = |eta*| gamma0 / |gamma~_eff|`` (:func:`effective_eta_star`).

Standard errors come from the residuals of the fits (linear error propagation); they
measure the scatter of the increments, not systematic errors such as mislinked tracks.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from .frames import Configuration, from_frame, open_trajectory
from .layering import LayeringResult, layering_order
from .profiles import density_profile, pool_profiles

#: Frame log keys (stored as ``log/confsusp/<name>``).
LOG_TIME = "confsusp/time"
LOG_PARTICLE_ID = "confsusp/particle_id"
LOG_OMEGA = "confsusp/omega"
LOG_STRAIN_AMPLITUDE = "confsusp/strain_amplitude"
LOG_WALL_BOTTOM_X = "confsusp/wall_bottom_x"
LOG_WALL_TOP_X = "confsusp/wall_top_x"
LOG_OPEN = "confsusp/open_boundaries"
LOG_WALL_DISPLACEMENT = "confsusp/wall_displacement"
LOG_STRAIN = "confsusp/strain"
LOG_STRAIN_RATE = "confsusp/strain_rate"

#: Default width of the velocity-profile bins, in units of d_max.
DEFAULT_BIN_WIDTH = 0.25


@dataclass
class TrackedFrames:
    """Frames with times and particle identities: the input of :func:`effective_strain`.

    Attributes:
        times: ``(n_frames,)`` frame times, strictly increasing (time unit of the source).
        configurations: the frames as :class:`~.frames.Configuration` (walls, heights).
        ids: per frame, the identities of its suspension particles (in the order of
            ``Configuration.suspension_index``).
        x: per frame, the coordinate of its suspension particles along the flow,
            ``(n,)``, or their in-plane coordinates ``(n, 2)`` (x, z), unwrapped with the
            image flags where the source has them; in-plane increments are projected on
            ``direction``.
        periodic: apply the minimum image to increments (periodic frames without image
            flags).
        wall_x: ``(n_frames, 2)`` displacement of the bottom and the top wall along the
            flow relative to the first frame, or None where the walls' motion is unknown.
        omega: angular frequency of the drive (radians per time unit), or None.
        gamma0: the imposed strain amplitude, where known (informational; the walls'
            motion gives the imposed strain when ``wall_x`` is known).
        wall_source: where ``wall_x`` came from.
        frames: indices of the frames in their source.
        direction: the flow direction in the wall plane, ``(cos theta, sin theta)`` of the
            angle theta from x towards z.
    """

    times: np.ndarray
    configurations: list
    ids: list
    x: list
    periodic: bool = False
    wall_x: np.ndarray | None = None
    omega: float | None = None
    gamma0: float | None = None
    wall_source: str = "unknown"
    frames: list = field(default_factory=list)
    direction: tuple = (1.0, 0.0)

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        n = t.size
        if not (len(self.configurations) == len(self.ids) == len(self.x) == n):
            raise ValueError(
                "times, configurations, ids and x must have one entry per frame, got "
                f"{n}, {len(self.configurations)}, {len(self.ids)}, {len(self.x)}"
            )
        if not np.all(np.isfinite(t)):
            raise ValueError("frame times contain NaN or infinity; give finite times")
        if n > 1 and np.any(np.diff(t) <= 0):
            k = int(np.flatnonzero(np.diff(t) <= 0)[0])
            raise ValueError(
                f"frame times must increase strictly: frame {k + 1} (t = {t[k + 1]:g}) does "
                f"not come after frame {k} (t = {t[k]:g}); sort the frames by time and remove "
                "duplicates"
            )
        self.times = t
        if self.wall_x is not None:
            w = np.asarray(self.wall_x, dtype=float)
            if w.shape != (n, 2) or not np.all(np.isfinite(w)):
                raise ValueError(f"wall_x must be finite with shape ({n}, 2), got {w.shape}")
            self.wall_x = w
        if not self.frames:
            self.frames = list(range(n))


@dataclass
class StrainResult:
    """The effective strain, the velocity profile and the wall slip (module definitions).

    Complex numbers are phasors relative to ``sin(omega t)``: ``z`` stands for the signal
    ``|z| sin(omega t + arg z)``. Lengths are in the frames' unit, times in the unit of
    the frame times.

    Attributes:
        omega: angular frequency used.
        frames: frame indices analysed.
        times: their times.
        gap: mean wall-to-wall gap H.
        reference_diameter: d_max.
        gamma_eff: effective strain phasor of the whole gap (NaN if undetermined).
        gamma_eff_err: standard error of ``gamma_eff`` (modulus of the complex error).
        gamma_imposed: imposed strain phasor ``(W_t - W_b) / H``, or None.
        gamma0: the imposed amplitude stated by the source, or None.
        wall_bottom: displacement phasor of the bottom wall, or None.
        wall_top: displacement phasor of the top wall, or None.
        slip_bottom: slip phasor at the bottom wall, or None.
        slip_top: slip phasor at the top wall, or None.
        profile: the bins: ``edges``, ``centers``, ``heights`` (mean height of the
            samples), ``counts`` (samples per bin), ``displacement`` (phasors),
            ``displacement_err``, ``drift`` (steady velocity), ``velocity`` (``(n_pairs,
            n_bins)`` mean velocity per pair, NaN where a bin is empty) and ``time_mid``.
        layers: one dict per layer (see :meth:`to_dict`).
        interlayer: strain between neighbouring layers, one dict per pair.
        layering: the pooled layering the layers come from.
        n_displacements: displacement samples used.
        wall_source: where the walls' motion came from.
        notes: why a quantity could not be determined.
        direction: the flow direction used [degrees from x towards z].
    """

    omega: float
    frames: list
    times: np.ndarray
    gap: float
    reference_diameter: float
    gamma_eff: complex
    gamma_eff_err: float
    gamma_imposed: complex | None
    gamma0: float | None
    wall_bottom: complex | None
    wall_top: complex | None
    slip_bottom: complex | None
    slip_top: complex | None
    profile: dict
    layers: list
    interlayer: list
    layering: LayeringResult
    n_displacements: int
    wall_source: str
    notes: list = field(default_factory=list)
    direction: float = 0.0

    @property
    def amplitude(self) -> float:
        """Effective strain amplitude ``|gamma_eff|`` of the whole gap (dimensionless)."""
        return float(abs(self.gamma_eff))

    @property
    def phase(self) -> float:
        """Phase of the effective strain relative to ``sin(omega t)`` [rad]."""
        return float(np.angle(self.gamma_eff))

    @property
    def strain_rate(self) -> float:
        """Effective strain-rate amplitude ``omega |gamma_eff|`` [1/time]."""
        return float(self.omega * abs(self.gamma_eff))

    @property
    def imposed_amplitude(self) -> float | None:
        """Amplitude of the imposed strain: the walls' if known, else ``gamma0``."""
        if self.gamma_imposed is not None:
            return float(abs(self.gamma_imposed))
        return self.gamma0

    def summary(self) -> dict:
        """Flat JSON-ready scalars (the ones a study tabulates per job)."""
        H = self.gap

        def slip(z):
            if z is None:
                return {"amplitude": None, "phase": None, "fraction": None, "length": None}
            wall = None if self.gamma_imposed is None else abs(self.gamma_imposed) * H
            g = abs(self.gamma_eff)
            return {
                "amplitude": float(abs(z)),
                "phase": float(np.angle(z)),
                "fraction": float(abs(z) / wall) if wall else None,
                "length": float(abs(z) / g) if g > 0 and np.isfinite(g) else None,
            }

        imp = self.imposed_amplitude
        out = {
            "gamma_eff": self.amplitude,
            "gamma_eff_err": self.gamma_eff_err,
            "gamma_eff_phase": self.phase,
            "gamma_imposed": imp,
            "gamma_imposed_phase": (
                None if self.gamma_imposed is None else float(np.angle(self.gamma_imposed))
            ),
            "gamma_ratio": (self.amplitude / imp) if imp else None,
            "phase_lag": (
                None
                if self.gamma_imposed is None
                else float(np.angle(self.gamma_eff / self.gamma_imposed))
            ),
            "strain_rate_eff": self.strain_rate,
            "omega": self.omega,
            "gap": H,
            "n_frames": len(self.frames),
            "n_displacements": self.n_displacements,
            "n_layers": len(self.layers),
            "wall_source": self.wall_source,
            "shear_direction": self.direction,
        }
        for side, z in (("bottom", self.slip_bottom), ("top", self.slip_top)):
            for k, v in slip(z).items():
                out[f"slip_{side}" + ("" if k == "amplitude" else f"_{k}")] = v
        return out

    def to_dict(self) -> dict:
        """JSON-ready dictionary: the summary, the layers and the velocity profile."""

        def ph(z):
            return {"amplitude": float(abs(z)), "phase": float(np.angle(z))}

        prof = self.profile
        return {
            **self.summary(),
            "frames": list(self.frames),
            "time_span": float(self.times[-1] - self.times[0]),
            "cycles": float((self.times[-1] - self.times[0]) * self.omega / (2 * np.pi)),
            "reference_diameter": self.reference_diameter,
            "notes": list(self.notes),
            "wall_bottom": None if self.wall_bottom is None else ph(self.wall_bottom),
            "wall_top": None if self.wall_top is None else ph(self.wall_top),
            "layers": self.layers,
            "interlayer": self.interlayer,
            "profile": {
                "centers": prof["centers"].tolist(),
                "heights": prof["heights"].tolist(),
                "counts": prof["counts"].tolist(),
                "displacement_amplitude": np.abs(prof["displacement"]).tolist(),
                "displacement_phase": np.angle(prof["displacement"]).tolist(),
                "displacement_err": prof["displacement_err"].tolist(),
                "velocity_amplitude": (self.omega * np.abs(prof["displacement"])).tolist(),
                "drift": prof["drift"].tolist(),
                "time_mid": prof["time_mid"].tolist(),
                "velocity": prof["velocity"].tolist(),
            },
        }


def effective_eta_star(eta_star: float, gamma0: float, result: StrainResult) -> float | None:
    """``|eta*|`` renormalised from the imposed to the effective strain amplitude.

    Args:
        eta_star: ``|eta*| = |sigma| / (gamma0 omega)`` (any viscosity unit).
        gamma0: the imposed strain amplitude it was normalised with.
        result: the effective strain.

    Returns:
        ``eta_star gamma0 / |gamma_eff|`` (same unit), or None if ``|gamma_eff|`` is 0 or
        undetermined.
    """
    g = result.amplitude
    if not (np.isfinite(g) and g > 0):
        return None
    return float(eta_star * gamma0 / g)


# ----------------------------------------------------------------------------------------
# reading frames


def _log_value(log, key):
    if key not in log:
        return None
    v = np.asarray(log[key], dtype=float).ravel()
    return float(v[0]) if v.size and np.isfinite(v[0]) else None


def _run_spec(path):
    """The shear engine's spec dict next to a trajectory (spec.json or summary.json)."""
    folder = os.path.dirname(os.path.abspath(path))
    for name, key in (("spec.json", None), ("summary.json", "spec")):
        p = os.path.join(folder, name)
        if not os.path.isfile(p):
            continue
        try:
            with open(p, encoding="utf-8") as fh:
                doc = json.load(fh)
        except (OSError, ValueError):
            continue
        doc = doc.get(key) if key else doc
        if isinstance(doc, dict) and isinstance(doc.get("protocol"), dict):
            return doc
    return None


def _protocol_of(spec: dict):
    """(omega, gamma0, moving, direction [deg]) of an oscillatory spec dict, or None."""
    try:
        from hoomd_confsusp.models import OscillatoryShear, ShearCellSpec

        p = ShearCellSpec.from_dict(spec).protocol
    except Exception:  # noqa: BLE001 (a spec of another version: fall back to the log)
        return None
    if not isinstance(p, OscillatoryShear):
        return None
    return float(p.omega), float(p.gamma0), str(p.moving), float(getattr(p, "direction", 0.0))


def _omega_from_log(strain, rate):
    """Angular frequency and amplitude of ``strain = g0 sin(w t)``, ``rate = g0 w cos(w t)``.

    A linear least-squares fit: ``strain^2 = g0^2 - rate^2 / w^2`` is linear in ``(g0^2, 1/w^2)``.
    """
    s, r = np.asarray(strain, float), np.asarray(rate, float)
    ok = np.isfinite(s) & np.isfinite(r)
    if ok.sum() < 3 or np.ptp(r[ok] ** 2) == 0:
        return None
    A = np.column_stack([np.ones(ok.sum()), -(r[ok] ** 2)])
    (g2, inv_w2), *_ = np.linalg.lstsq(A, s[ok] ** 2, rcond=None)
    if not (inv_w2 > 0 and g2 > 0):
        return None
    return float(1.0 / math.sqrt(inv_w2)), float(math.sqrt(g2))


def _wall_sides(conf: Configuration):
    """Indices (into the frame) of the bottom and the top wall particles."""
    widx = np.flatnonzero(conf.wall_mask)
    if widx.size == 0:
        return None
    names = np.array([conf.types[t].lower() for t in conf.typeid[widx]])
    bottom = np.char.find(names, "bottom") >= 0
    top = np.char.find(names, "top") >= 0
    if not (bottom.any() and top.any()):
        y = conf.positions[widx, 1]
        bottom = y < 0.5 * (conf.wall_bottom_y + conf.wall_top_y)
        top = ~bottom
    if not (bottom.any() and top.any()):
        return None
    return widx[bottom], widx[top]


def _increment(x1, x0, conf, periodic, direction=(1.0, 0.0)):
    """Displacement along the flow: x increments, or in-plane ones projected on it."""
    d = x1 - x0
    if d.ndim == 1:
        return d - conf.box[0] * np.round(d / conf.box[0]) if periodic else d
    if periodic:
        L = np.array([conf.box[0], conf.box[2]])
        d = d - L * np.round(d / L)
    return d @ np.asarray(direction, dtype=float)


def tracked_frames_from_gsd(
    path,
    frames=None,
    omega: float | None = None,
    gamma0: float | None = None,
    direction: float | None = None,
) -> TrackedFrames:
    """Read the frames of a GSD trajectory for :func:`effective_strain`.

    Times are ``log/confsusp/time``; identities ``log/confsusp/particle_id`` (written by
    :mod:`hoomd_confsusp.experiment`), else the particle order (which must then be the same
    in every frame, as in the engines' output). The walls' motion comes from the wall
    particles (types named ``wall_bottom`` / ``wall_top``), else the logged
    ``confsusp/wall_bottom_x`` and ``confsusp/wall_top_x``, else the logged
    ``confsusp/wall_displacement`` (top minus bottom) split as the run's protocol moves
    the walls. The angular frequency: the argument, else ``log/confsusp/omega``, else the
    shear engine's ``spec.json`` / ``summary.json`` beside the file, else a fit of the
    logged ``strain`` and ``strain_rate``. The flow direction: the argument, else the
    run's ``protocol.direction``, else x.

    Args:
        path: GSD file (HOOMD schema).
        frames: frame selection (see :func:`~.trajectory.select_frames`); default all.
        omega: angular frequency of the drive [rad per time unit of the frames].
        gamma0: the imposed strain amplitude (informational), overriding the file's.
        direction: the flow direction in the wall plane [degrees from x towards z].

    Raises:
        ValueError: for a missing or unreadable file, frames without times, or
            identities that do not match the particles.
    """
    from .trajectory import select_frames

    traj = open_trajectory(path)
    try:
        idx = select_frames(frames, len(traj))
        f0 = traj[idx[0]]
        spec = _run_spec(path)
        proto = _protocol_of(spec) if spec else None
        log0 = getattr(f0, "log", None) or {}
        if omega is None:
            omega = _log_value(log0, LOG_OMEGA)
        if gamma0 is None:
            gamma0 = _log_value(log0, LOG_STRAIN_AMPLITUDE)
        if proto is not None:
            omega = proto[0] if omega is None else omega
            gamma0 = proto[1] if gamma0 is None else gamma0
            direction = proto[3] if direction is None else direction
        theta = math.radians(float(direction or 0.0))
        dvec = (math.cos(theta), math.sin(theta))
        open_boundaries = bool(_log_value(log0, LOG_OPEN) or 0.0)
        has_image = traj.file.chunk_exists(frame=idx[0], name="particles/image")
        periodic = not open_boundaries and not has_image
        times, confs, ids, xs, wall_x, strain, rate = [], [], [], [], [], [], []
        modes, prev = set(), None
        for i in idx:
            try:
                f = traj[i]
            except Exception as err:  # noqa: BLE001 (gsd raises several kinds)
                raise ValueError(f"frame {i} of {path!r} cannot be read ({err})") from None
            log = getattr(f, "log", None) or {}
            t = _log_value(log, LOG_TIME)
            if t is None:
                raise ValueError(
                    f"frame {i} of {path!r} logs no {LOG_TIME}; the effective strain needs "
                    "frame times (write them as log/confsusp/time, e.g. with "
                    "hoomd_confsusp.experiment)"
                )
            conf = from_frame(f)
            s = conf.suspension_index
            pos = np.asarray(f.particles.position, dtype=np.float64)
            L = np.array([conf.box[0], conf.box[2]], dtype=np.float64)
            x = pos[:, [0, 2]].copy()
            if has_image and f.particles.image is not None:
                x += np.asarray(f.particles.image, dtype=np.float64)[:, [0, 2]] * L
            if LOG_PARTICLE_ID in log:
                pid = np.asarray(log[LOG_PARTICLE_ID]).astype(np.int64).ravel()
                if pid.size != s.size:
                    raise ValueError(
                        f"frame {i}: {LOG_PARTICLE_ID} has {pid.size} entries for "
                        f"{s.size} suspension particles; write one identity per particle"
                    )
            else:
                pid = np.arange(s.size, dtype=np.int64)
                if confs and s.size != confs[0].n_suspension:
                    raise ValueError(
                        f"frame {i} has {s.size} suspension particles and frame {idx[0]} "
                        f"{confs[0].n_suspension}, and the file logs no {LOG_PARTICLE_ID}: "
                        "write the particle identities to follow particles between frames"
                    )
            sides = _wall_sides(conf)
            if sides is not None:
                mode = "wall particles"
                cur = (x[sides[0]], x[sides[1]])
                if prev is None:
                    w = np.zeros(2)
                else:
                    w = wall_x[-1] + np.array(
                        [
                            np.mean(_increment(c, p, conf, periodic, dvec))
                            for c, p in zip(cur, prev, strict=True)
                        ]
                    )
                prev = cur
            elif LOG_WALL_BOTTOM_X in log and LOG_WALL_TOP_X in log:
                mode = "logged wall motion"
                w = np.array([_log_value(log, LOG_WALL_BOTTOM_X), _log_value(log, LOG_WALL_TOP_X)])
            elif LOG_WALL_DISPLACEMENT in log:
                u = _log_value(log, LOG_WALL_DISPLACEMENT)
                both = proto is not None and proto[2] == "both"
                mode = "logged wall displacement, " + (
                    "walls moving -u/2, +u/2" if both else "top wall moving"
                )
                w = np.array([-0.5 * u, 0.5 * u]) if both else np.array([0.0, u])
            else:
                mode = None
                w = np.full(2, np.nan)
            modes.add(mode)
            wall_x.append(w)
            times.append(t)
            confs.append(conf)
            ids.append(pid)
            xs.append(x[s])
            strain.append(_log_value(log, LOG_STRAIN))
            rate.append(_log_value(log, LOG_STRAIN_RATE))
    finally:
        traj.close()
    if omega is None:
        fit = _omega_from_log(
            [np.nan if v is None else v for v in strain], [np.nan if v is None else v for v in rate]
        )
        if fit is not None:
            omega = fit[0]
            gamma0 = fit[1] if gamma0 is None else gamma0
    wx = np.array(wall_x)
    wall_mode = modes.pop() if len(modes) == 1 else None
    if wall_mode is None or not np.all(np.isfinite(wx)):
        wx, wall_mode = None, "unknown"
    else:
        wx = wx - wx[0]
    return TrackedFrames(times=np.array(times), configurations=confs, ids=ids, x=xs,
                         periodic=periodic, wall_x=wx, omega=omega, gamma0=gamma0,
                         wall_source=wall_mode, frames=list(idx),
                         direction=dvec)  # fmt: skip


# ----------------------------------------------------------------------------------------
# fits


def _fit_increments(t0, t1, d, w, omega):
    """Fit ``d_k = U(t1_k) - U(t0_k)``, ``U = a sin(wt) + b cos(wt) + c t`` (weights w).

    Returns:
        ``(a + i b, error of a + i b, c)``; NaNs if under-determined.
    """
    ok = np.isfinite(d) & (w > 0)
    nan = (complex(np.nan, np.nan), np.nan, np.nan)
    if ok.sum() < 4:
        return nan
    t0, t1, d, w = t0[ok], t1[ok], d[ok], w[ok]
    A = np.column_stack([np.sin(omega * t1) - np.sin(omega * t0),
                         np.cos(omega * t1) - np.cos(omega * t0), t1 - t0])  # fmt: skip
    sw = np.sqrt(w)
    Aw = A * sw[:, None]
    coef, _, rank, _ = np.linalg.lstsq(Aw, d * sw, rcond=None)
    if rank < 3:
        return nan
    dof = d.size - 3
    err = np.nan
    if dof > 0:
        r = d - A @ coef
        # weights are sample counts: s2 estimates the variance of one particle's increment
        s2 = float(np.sum(w * r**2) / dof)
        cov = s2 * np.linalg.inv(Aw.T @ Aw)
        err = float(math.sqrt(max(cov[0, 0] + cov[1, 1], 0.0)))
    return complex(coef[0], coef[1]), err, float(coef[2])


def _linear_fit(h, z, w, zerr=None):
    """Weighted line ``z = z0 + g h`` through complex values; ``(z0, g, error of g)``."""
    ok = np.isfinite(z.real) & np.isfinite(z.imag) & (w > 0)
    if ok.sum() < 2 or np.ptp(h[ok]) <= 0:
        return complex(np.nan, np.nan), complex(np.nan, np.nan), np.nan
    h, z, w = h[ok], z[ok], w[ok]
    hm = np.sum(w * h) / np.sum(w)
    zm = np.sum(w * z) / np.sum(w)
    sxx = np.sum(w * (h - hm) ** 2)
    g = np.sum(w * (h - hm) * (z - zm)) / sxx
    z0 = zm - g * hm
    err = np.nan
    if h.size > 2:
        r = z - z0 - g * h
        s2 = float(np.sum(w * np.abs(r) ** 2) / (h.size - 2))
        err = math.sqrt(s2 / sxx)
    if zerr is not None:
        # the fits' own errors of the points, propagated (weights normalised)
        e = np.asarray(zerr, float)[ok]
        if np.all(np.isfinite(e)):
            prop = math.sqrt(float(np.sum((w * (h - hm) / sxx) ** 2 * e**2)))
            err = prop if not np.isfinite(err) else max(err, prop)
    return complex(z0), complex(g), float(err)


def _slab_series(slab, n_slabs, pair, dx, n_pairs):
    """Mean increment and count of every slab in every pair of frames."""
    key = pair * n_slabs + slab
    cnt = np.bincount(key, minlength=n_pairs * n_slabs).reshape(n_pairs, n_slabs)
    tot = np.bincount(key, weights=dx, minlength=n_pairs * n_slabs).reshape(n_pairs, n_slabs)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
    return mean, cnt


def _phasor_dict(z, err=None):
    out = {"amplitude": float(abs(z)), "phase": float(np.angle(z))}
    if err is not None:
        out["amplitude_err"] = float(err)
    return out


def _as_tracked(source, frames, omega, gamma0, direction=None):
    if isinstance(source, TrackedFrames):
        tf = source
    elif hasattr(source, "tracked_frames"):
        tf = source.tracked_frames()
    elif isinstance(source, (str, bytes)) or hasattr(source, "__fspath__"):
        return tracked_frames_from_gsd(
            source, frames=frames, omega=omega, gamma0=gamma0, direction=direction
        )
    else:
        raise ValueError(
            f"cannot compute an effective strain from an object of type "
            f"{type(source).__name__}; pass a GSD file name, a TrackedFrames or a "
            "hoomd_confsusp.experiment.Tracks"
        )
    if frames is not None:
        from .trajectory import select_frames

        idx = select_frames(frames, len(tf.times))
        tf = TrackedFrames(
            times=tf.times[idx], configurations=[tf.configurations[i] for i in idx],
            ids=[tf.ids[i] for i in idx], x=[tf.x[i] for i in idx], periodic=tf.periodic,
            wall_x=None if tf.wall_x is None else tf.wall_x[idx] - tf.wall_x[idx[0]],
            omega=tf.omega, gamma0=tf.gamma0, wall_source=tf.wall_source,
            frames=[tf.frames[i] for i in idx], direction=tf.direction,
        )  # fmt: skip
    if omega is not None or gamma0 is not None or direction is not None:
        theta = None if direction is None else math.radians(float(direction))
        tf = TrackedFrames(**{**tf.__dict__, "omega": omega or tf.omega,
                              "gamma0": gamma0 if gamma0 is not None else tf.gamma0,
                              "direction": tf.direction if theta is None else
                              (math.cos(theta), math.sin(theta))})  # fmt: skip
    return tf


# ----------------------------------------------------------------------------------------
# the analysis


def effective_strain(
    source,
    frames=None,
    omega: float | None = None,
    gamma0: float | None = None,
    bin_width: float | None = None,
    layering: LayeringResult | None = None,
    min_cycles: float = 1.0,
    direction: float | None = None,
) -> StrainResult:
    """Effective strain amplitude and phase, velocity profile and wall slip.

    Args:
        source: a GSD file name (see :func:`tracked_frames_from_gsd`), a
            :class:`TrackedFrames`, or a :class:`hoomd_confsusp.experiment.Tracks`.
        frames: frame selection (``"start:stop:step"``, ``"last:N"``, indices); default
            all. Increments are taken between consecutive selected frames.
        omega: angular frequency of the drive [rad per time unit of the frames]; default
            the source's.
        gamma0: the imposed strain amplitude, where the source does not give the walls'
            motion (informational: it sets ``gamma_imposed`` when the walls are unknown).
        bin_width: width of the velocity-profile bins, frame length unit (default
            ``d_max / 4``).
        layering: layers to use (default: those of the height histogram pooled over the
            frames).
        min_cycles: the frames must span at least this many periods.
        direction: the flow direction in the wall plane [degrees from x towards z];
            default the source's (a shear run's ``protocol.direction``, else x). Frames
            whose particles carry in-plane coordinates are projected on it; tracks read by
            :mod:`hoomd_confsusp.experiment` are already along their flow axis.

    Returns:
        :class:`StrainResult`.

    Raises:
        ValueError: no angular frequency, fewer than 5 frames, frames that span less than
            ``min_cycles`` periods, no particle followed between frames, or non-increasing
            times.
    """
    tf = _as_tracked(source, frames, omega, gamma0, direction)
    omega = tf.omega
    if omega is None or not (np.isfinite(omega) and omega > 0):
        raise ValueError(
            "the effective strain needs the angular frequency of the drive: pass omega= "
            "(confsusp strain --frequency F), or log it as log/confsusp/omega"
        )
    n = len(tf.times)
    if n < 5:
        raise ValueError(
            f"{n} frames are too few for an oscillation fit; select at least 5 frames "
            "spanning at least one period"
        )
    span = (tf.times[-1] - tf.times[0]) * omega / (2 * np.pi)
    if span < min_cycles * (1 - 1e-6):
        raise ValueError(
            f"the frames span {span:.3g} periods of the drive, fewer than {min_cycles:g}; "
            "select frames covering at least one whole cycle (e.g. --frames last:N with N "
            "one more than the frames per cycle)"
        )
    confs = tf.configurations
    dmax = max(c.reference_diameter for c in confs)
    if bin_width is None:
        bin_width = DEFAULT_BIN_WIDTH * dmax
    if not (np.isfinite(bin_width) and bin_width > 0):
        raise ValueError(f"bin_width must be a positive length, got {bin_width}")
    gaps = np.array([c.gap for c in confs])
    H = float(np.mean(gaps))
    if layering is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            layering = layering_order(pool_profiles([density_profile(c) for c in confs]))
    # displacement samples of every consecutive pair
    pairs, dxs, hs = [], [], []
    for k in range(n - 1):
        c0, c1 = confs[k], confs[k + 1]
        common, i0, i1 = np.intersect1d(tf.ids[k], tf.ids[k + 1], assume_unique=True,
                                        return_indices=True)  # fmt: skip
        if common.size == 0:
            continue
        dx = _increment(tf.x[k + 1][i1], tf.x[k][i0], c0, tf.periodic, tf.direction)
        y0 = c0.suspension_positions()[i0, 1] - c0.wall_bottom_y
        y1 = c1.suspension_positions()[i1, 1] - c1.wall_bottom_y
        pairs.append(np.full(common.size, k))
        dxs.append(dx)
        hs.append(0.5 * (y0 + y1))
    if not pairs:
        raise ValueError(
            "no particle appears in two consecutive frames: link the tracks (trackpy.link) "
            "or write the particle identities"
        )
    pair = np.concatenate(pairs)
    dx = np.concatenate(dxs)
    h = np.concatenate(hs)
    n_pairs = n - 1
    t0, t1 = tf.times[:-1], tf.times[1:]
    notes = []
    # bins
    n_bins = max(1, int(round(H / bin_width)))
    edges = np.linspace(0.0, H, n_bins + 1)
    b = np.clip((h / (H / n_bins)).astype(np.int64), 0, n_bins - 1)
    mean, cnt = _slab_series(b, n_bins, pair, dx, n_pairs)
    hsum = np.bincount(b, weights=h, minlength=n_bins)
    ctot = cnt.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        bin_h = np.where(ctot > 0, hsum / np.maximum(ctot, 1), np.nan)
    disp = np.full(n_bins, complex(np.nan, np.nan))
    derr = np.full(n_bins, np.nan)
    drift = np.full(n_bins, np.nan)
    for s in range(n_bins):
        disp[s], derr[s], drift[s] = _fit_increments(t0, t1, mean[:, s], cnt[:, s], omega)
    _, g_eff, g_err = _linear_fit(bin_h, disp, ctot.astype(float), derr)
    z0, _, _ = _linear_fit(bin_h, disp, ctot.astype(float))
    if not np.isfinite(g_eff.real):
        notes.append(
            "the whole-gap strain is undetermined: fewer than two populated heights with an "
            "oscillation fit"
        )
    elif np.ptp(bin_h[np.isfinite(disp.real) & (ctot > 0)]) < 0.5 * dmax:
        notes.append(
            "the particles span less than half a diameter across the gap (a monolayer): "
            "the whole-gap strain is not meaningful"
        )
    # layers
    nl = layering.n_layers
    layers, inter = [], []
    if nl:
        lab = np.full(h.size, -1, dtype=np.int64)
        for i, (lo, hi) in enumerate(layering.layer_bounds):
            last = i == nl - 1
            sel = (h >= lo) & ((h <= hi) if last else (h < hi))
            if i == 0:
                sel |= h < 0
            if last:
                sel |= h > H
            lab[sel & (lab < 0)] = i
        m = lab >= 0
        lmean, lcnt = _slab_series(lab[m], nl, pair[m], dx[m], n_pairs)
        lh = np.bincount(lab[m], weights=h[m], minlength=nl) / np.maximum(
            np.bincount(lab[m], minlength=nl), 1
        )
        U = []
        for i in range(nl):
            z, e, c = _fit_increments(t0, t1, lmean[:, i], lcnt[:, i], omega)
            U.append((z, e, c))
        Uz = np.array([u[0] for u in U])
        for i in range(nl):
            lo_i, hi_i = max(i - 1, 0), min(i + 1, nl - 1)
            g = (Uz[hi_i] - Uz[lo_i]) / (lh[hi_i] - lh[lo_i]) if hi_i > lo_i else None
            layers.append({
                "index": i, "peak_height": float(layering.peak_heights[i]),
                "height": float(lh[i]), "n_samples": int(lcnt[:, i].sum()),
                "displacement": _phasor_dict(Uz[i], U[i][1]),
                "velocity_amplitude": float(omega * abs(Uz[i])),
                "drift": U[i][2],
                "strain": None if g is None or not np.isfinite(g) else _phasor_dict(g),
            })  # fmt: skip
        for i in range(nl - 1):
            g = (Uz[i + 1] - Uz[i]) / (lh[i + 1] - lh[i])
            inter.append({"layers": [i, i + 1], "height": float(0.5 * (lh[i] + lh[i + 1])),
                          "strain": _phasor_dict(g) if np.isfinite(g) else None})  # fmt: skip
    else:
        notes.append("no significant layers in the pooled height histogram: no per-layer strain")
    # walls and slip
    wb = wt = sb = st = g_imp = None
    if tf.wall_x is not None:
        ones = np.ones(n_pairs)
        wb = _fit_increments(t0, t1, np.diff(tf.wall_x[:, 0]), ones, omega)[0]
        wt = _fit_increments(t0, t1, np.diff(tf.wall_x[:, 1]), ones, omega)[0]
        g_imp = (wt - wb) / H
        if np.isfinite(g_eff.real):
            sb = z0 - wb
            st = wt - (z0 + g_eff * H)
    elif tf.gamma0 is not None:
        g_imp = complex(tf.gamma0)
        notes.append(
            "the walls' motion is unknown: gamma_imposed is the stated amplitude with zero "
            "phase, and the slip is not reported"
        )
    else:
        notes.append("the walls' motion is unknown: no imposed strain and no slip")
    time_mid = 0.5 * (t0 + t1)
    with np.errstate(invalid="ignore"):
        velocity = mean / (t1 - t0)[:, None]
    profile = {"edges": edges, "centers": 0.5 * (edges[1:] + edges[:-1]), "heights": bin_h,
               "counts": ctot, "displacement": disp, "displacement_err": derr, "drift": drift,
               "velocity": velocity, "time_mid": time_mid}  # fmt: skip
    return StrainResult(
        omega=float(omega), frames=list(tf.frames), times=tf.times, gap=H,
        reference_diameter=float(dmax), gamma_eff=complex(g_eff), gamma_eff_err=g_err,
        gamma_imposed=g_imp, gamma0=tf.gamma0, wall_bottom=wb, wall_top=wt, slip_bottom=sb,
        slip_top=st, profile=profile, layers=layers, interlayer=inter, layering=layering,
        n_displacements=int(dx.size), wall_source=tf.wall_source, notes=notes,
        direction=float(np.degrees(np.arctan2(tf.direction[1], tf.direction[0]))),
    )  # fmt: skip


def strain_report(result: StrainResult) -> str:
    """A few lines of text: the effective and imposed strain, the slip, the strain rate."""
    s = result.summary()
    lines = [
        f"effective strain gamma_eff = {s['gamma_eff']:.4g} +- {s['gamma_eff_err']:.2g}, "
        f"phase {s['gamma_eff_phase']:+.3f} rad ({s['n_frames']} frames, "
        f"{s['n_displacements']} displacements, {s['n_layers']} layers)"
    ]
    if s["gamma_imposed"] is not None:
        lag = "" if s["phase_lag"] is None else f", lag {s['phase_lag']:+.3f} rad"
        lines.append(
            f"imposed strain {s['gamma_imposed']:.4g}: gamma_eff / gamma_imposed = "
            f"{s['gamma_ratio']:.4g}{lag}"
        )
    for side in ("bottom", "top"):
        if s[f"slip_{side}"] is not None:
            frac = s[f"slip_{side}_fraction"]
            lines.append(
                f"slip at the {side} wall: {s[f'slip_{side}']:.4g} (length unit)"
                + ("" if frac is None else f", {100 * frac:.1f} % of the wall displacement")
            )
    lines.append(f"effective strain rate omega gamma_eff = {s['strain_rate_eff']:.4g}")
    lines += [f"note: {n}" for n in result.notes]
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------
# shear-engine runs


def run_frames(path) -> str | None:
    """Frames of a shear run's analysed cycles, ``"last:N"`` (None without a spec).

    ``N = analysed_cycles * frames_per_cycle + 1``: the frames that bound the cycles the
    run's rheology analyses, read from the ``spec.json`` (or ``summary.json``) beside the
    trajectory.
    """
    spec = _run_spec(path)
    if spec is None:
        return None
    try:
        from hoomd_confsusp.models import OscillatoryShear, ShearCellSpec

        s = ShearCellSpec.from_dict(spec)
    except Exception:  # noqa: BLE001 (another version's spec: use every frame)
        return None
    if not isinstance(s.protocol, OscillatoryShear):
        return None
    return f"last:{int(s.protocol.analysed_cycles) * int(s.frames_per_cycle) + 1}"


def run_record(path, summary: dict | None = None, frames=None) -> dict:
    """The effective strain of a shear-engine run as JSON scalars, never raising.

    Args:
        path: the run's ``trajectory.gsd``.
        summary: its ``summary.json`` (for ``eta_star``; read from beside the file if
            None).
        frames: frame selection (default :func:`run_frames`, the analysed cycles).

    Returns:
        A dict: ``available`` True with the scalars of :meth:`StrainResult.summary`,
        ``eta_star_effective``, ``frames`` and ``notes``; or ``available`` False with the
        ``reason`` where the strain cannot be determined (no trajectory, a bulk box, a
        steady drive, too few frames).
    """
    path = os.fspath(path)
    if summary is None:
        p = os.path.join(os.path.dirname(os.path.abspath(path)), "summary.json")
        try:
            with open(p, encoding="utf-8") as fh:
                summary = json.load(fh)
        except (OSError, ValueError):
            summary = {}
    if summary.get("synthetic"):
        return {"available": False, "reason": "synthetic engine output (no dynamics)"}
    if not os.path.isfile(path):
        return {"available": False, "reason": f"{os.path.basename(path)} is missing"}
    frames = run_frames(path) if frames is None else frames
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            r = effective_strain(path, frames=frames)
    except (ValueError, OSError, RuntimeError) as err:
        return {"available": False, "reason": str(err)}
    rec = {"available": True, **r.summary(), "frames": frames or "all",
           "notes": list(r.notes)}  # fmt: skip
    eta, g0 = summary.get("eta_star"), r.gamma0
    rec["eta_star_effective"] = (
        effective_eta_star(float(eta), float(g0), r)
        if isinstance(eta, (int, float)) and g0 and math.isfinite(float(eta))
        else None
    )
    return rec


def update_run_summary(path, result: StrainResult | None = None) -> str:
    """Add ``effective_strain`` to the ``summary.json`` beside a run's trajectory.

    The file is rewritten atomically; the engine's own keys are kept.

    Args:
        path: the run's ``trajectory.gsd``.
        result: an already computed result (default: :func:`run_record` of the analysed
            cycles).

    Returns:
        The path of ``summary.json``.

    Raises:
        ValueError: if there is no readable ``summary.json`` beside the trajectory.
    """
    from hoomd_confsusp.io import atomic_write_json

    p = os.path.join(os.path.dirname(os.path.abspath(os.fspath(path))), "summary.json")
    try:
        with open(p, encoding="utf-8") as fh:
            summary = json.load(fh)
    except (OSError, ValueError) as err:
        raise ValueError(
            f"{p}: no readable summary.json beside the trajectory ({err}); --update-summary "
            "is for shear-engine runs"
        ) from None
    if result is None:
        rec = run_record(path, summary)
    else:
        rec = {"available": True, **result.summary(), "frames": list(result.frames),
               "notes": list(result.notes)}  # fmt: skip
        eta = summary.get("eta_star")
        rec["eta_star_effective"] = (
            effective_eta_star(float(eta), float(result.gamma0), result)
            if isinstance(eta, (int, float)) and result.gamma0
            else None
        )
    summary["effective_strain"] = rec
    atomic_write_json(p, summary)
    return p
