"""Run the lubrication-repulsion model inside HOOMD-blue (the ``hoomd.confsusp`` component).

HOOMD-blue is optional: it is imported inside the functions of this module only, so
``import hoomd_confsusp.hoomd_engine`` works without it and the functions raise an
``ImportError`` that says what to install.

The functions take the same engine-independent objects as the embedded engine
(:class:`~hoomd_confsusp.box.Box`, :class:`~hoomd_confsusp.lubrication.LubricationModel`,
:class:`~hoomd_confsusp.contact.ContactModel`, positions and radii in units of ``a``)
and build a ``hoomd.Simulation`` whose forces come from the same physics core.

Geometry. A HOOMD-blue box is periodic along every axis. A ``"slab"`` box is therefore
padded in y (``y_padding``, default: twice the largest pair range) so that no pair
forms through the y boundary; the stresses use the slab volume ``Lx Ly Lz`` (or the
``volume`` given). A ``"lees_edwards"`` box becomes a triclinic box with tilt
``xy = x_offset / Ly``, integrated by ``hoomd.confsusp.methods.LeesEdwards``: the strain
``box.strain + gamma0 sin(omega t) + gammadot t`` (:class:`LeesEdwardsDrive`; by default
steady shear at ``box.shear_rate``) moves the tilt every step, a sphere that crosses a y
face gets its new frame's x velocity (``-/+ gammadot Ly``, as in the embedded engine),
and the lubrication's image velocity follows ``gammadot(t)``.

Stress sign and layout follow :mod:`hoomd_confsusp.forces`: ``W = sum r_ij (x) F_ij``,
``sigma = -W / V``, row-major 3x3; the shear stress is ``sigma[1, 0]``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hoomd_confsusp import _validate
from hoomd_confsusp.box import Box
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.lubrication import LubricationModel

# Names of the logged quantities under ``log/`` in GSD files (docs/design.md section 5): the
# same as the embedded engine's (``hoomd_confsusp.shear``, ``LOG_PREFIX + name``).
LOG_TIME = "confsusp/time"
LOG_STEP = "confsusp/step"
LOG_STRAIN = "confsusp/strain"
LOG_STRAIN_RATE = "confsusp/strain_rate"
LOG_WALL_DISPLACEMENT = "confsusp/wall_displacement"
LOG_STRESS_XY = "confsusp/stress_xy"
LOG_STRESS_XY_HYDRO = "confsusp/stress_xy_hydro"
LOG_STRESS_XY_CONTACT = "confsusp/stress_xy_contact"
LOG_STRESS_XY_DRAG = "confsusp/stress_xy_drag"
LOG_STRESS_XY_WALL = "confsusp/stress_xy_wall"
LOG_NORMAL_STRESS_YY_HYDRO = "confsusp/normal_stress_yy_hydro"
LOG_NORMAL_STRESS_YY_CONTACT = "confsusp/normal_stress_yy_contact"
LOG_PRESSURE_HYDRO = "confsusp/pressure_hydro"
LOG_PRESSURE_CONTACT = "confsusp/pressure_contact"
LOG_WALL_FORCE_BOTTOM_X = "confsusp/wall_force_bottom_x"
LOG_WALL_FORCE_BOTTOM_Y = "confsusp/wall_force_bottom_y"
LOG_WALL_FORCE_TOP_X = "confsusp/wall_force_top_x"
LOG_WALL_FORCE_TOP_Y = "confsusp/wall_force_top_y"
LOG_OVERLAP_MEAN = "confsusp/overlap_mean"
LOG_OVERLAP_MAX = "confsusp/overlap_max"
LOG_CONTACTS = "confsusp/contacts"
LOG_WALL_BOTTOM_Y = "confsusp/wall_bottom_y"
LOG_WALL_TOP_Y = "confsusp/wall_top_y"
# HOOMD-only extras: the full tensors (row-major 9)
LOG_STRESS_HYDRO = "confsusp/stress_hydro"
LOG_STRESS_CONTACT = "confsusp/stress_contact"

_INSTALL_HINT = (
    "HOOMD-blue with the hoomd.confsusp component is needed for the HOOMD engine: "
    "install HOOMD-blue (conda install -c conda-forge hoomd) and build plugin_src/hoomd "
    "against it (see the README)"
)


def _import_hoomd():
    try:
        import hoomd
        import hoomd.md
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(_INSTALL_HINT) from exc
    try:
        import hoomd.confsusp
    except ImportError as exc:  # pragma: no cover
        raise ImportError(_INSTALL_HINT) from exc
    return hoomd


def available() -> bool:
    """True when HOOMD-blue and the ``hoomd.confsusp`` component can be imported."""
    try:
        _import_hoomd()
    except ImportError:
        return False
    return True


@dataclasses.dataclass
class WallDrive:
    """Oscillatory (and/or steady) motion of the wall particles.

    The top wall moves by ``u(t) = top_weight * H * (gamma0 sin(omega t) + gammadot t)``
    and the bottom wall by ``bottom_weight`` times the same; the defaults move the top
    wall over a resting bottom wall (use 0.5 and -0.5 for symmetric walls).

    Attributes:
        gap: wall-to-wall gap H [a].
        strain_amplitude: gamma0.
        omega: angular frequency [1/time].
        shear_rate: steady strain rate added to the oscillation [1/time].
        top_weight, bottom_weight: shares of the relative displacement.
    """

    gap: float
    strain_amplitude: float = 1.0
    omega: float = 2.0 * math.pi
    shear_rate: float = 0.0
    top_weight: float = 1.0
    bottom_weight: float = 0.0


@dataclasses.dataclass
class LeesEdwardsDrive:
    """Shear of a Lees-Edwards box: ``gamma(t) = box.strain + gamma0 sin(omega t) + gammadot t``.

    Attributes:
        strain_amplitude: gamma0.
        omega: angular frequency [1/time].
        shear_rate: steady strain rate gammadot [1/time]; None takes ``box.shear_rate``.
    """

    strain_amplitude: float = 0.0
    omega: float = 0.0
    shear_rate: float | None = None


@dataclasses.dataclass
class HoomdRun:
    """A HOOMD-blue simulation of the model and its operations.

    Attributes:
        simulation: the ``hoomd.Simulation``.
        lubrication: the ``hoomd.confsusp.force.Lubrication`` force (None if disabled).
        contact: the ``hoomd.confsusp.force.Contact`` force.
        walls: ``(bottom, top)`` ``OscillatoryWall`` methods (None where absent).
        volume: V of the stresses.
        type_names: particle type names.
        lees_edwards: the ``hoomd.confsusp.methods.LeesEdwards`` method of a
            Lees-Edwards box (None for a slab).
        spheres: the method that integrates the suspension spheres (``LeesEdwards``,
            ``hoomd.confsusp.methods.Verlet`` or ``hoomd.md.methods.ConstantVolume``).
    """

    simulation: object
    lubrication: object
    contact: object
    walls: tuple
    volume: float
    type_names: list
    lees_edwards: object = None
    spheres: object = None

    def stress(self) -> dict:
        """Current hydrodynamic and contact stress tensors, (3, 3) arrays."""
        out = {}
        out["contact"] = np.array(self.contact.stress).reshape(3, 3)
        if self.lubrication is not None:
            out["hydro"] = np.array(self.lubrication.stress).reshape(3, 3)
        else:
            out["hydro"] = np.zeros((3, 3))
        out["total"] = out["hydro"] + out["contact"]
        return out


def _quat_mul(a, b):
    """Hamilton product of quaternions stored (s, x, y, z), arrays (..., 4)."""
    s1, v1 = a[..., :1], a[..., 1:]
    s2, v2 = b[..., :1], b[..., 1:]
    s = s1 * s2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    v = s1 * v2 + s2 * v1 + np.cross(v1, v2)
    return np.concatenate([s, v], axis=-1)


def angular_momentum_quaternion(orientation, angular_velocity, moment_inertia):
    """HOOMD-blue's angular-momentum quaternion of spheres with given angular velocity.

    HOOMD-blue stores ``p = 2 q (0, L_b)`` with the body-frame angular momentum
    ``L_b = I omega_b`` and ``omega_b = q* omega q``.

    Args:
        orientation: (N, 4) unit quaternions (s, x, y, z).
        angular_velocity: (N, 3) space-frame angular velocities [1/time].
        moment_inertia: (N, 3) principal moments of inertia.

    Returns:
        (N, 4) array.
    """
    q = np.asarray(orientation, dtype=float)
    w = np.asarray(angular_velocity, dtype=float)
    inertia = np.asarray(moment_inertia, dtype=float)
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    w_q = np.concatenate([np.zeros(w.shape[:-1] + (1,)), w], axis=-1)
    w_body = _quat_mul(_quat_mul(conj, w_q), q)[..., 1:]
    l_body = np.concatenate([np.zeros(w.shape[:-1] + (1,)), inertia * w_body], axis=-1)
    return 2.0 * _quat_mul(q, l_body)


def make_snapshot(
    positions,
    radii,
    box: Box,
    velocities=None,
    angular_velocities=None,
    typeid=None,
    type_names=("A",),
    density: float = 1.0,
    orientations=None,
    y_padding: float | None = None,
):
    """A ``hoomd.Snapshot`` of spheres with explicit diameters, velocities and spins.

    Args:
        positions: (N, 3) centres [a].
        radii: (N,) radii [a] (diameters in the snapshot are twice these).
        box: slab or Lees-Edwards box.
        velocities: (N, 3) [a/time] (default zero).
        angular_velocities: (N, 3) space-frame angular velocities [1/time].
        typeid: (N,) type indices into ``type_names`` (default all 0).
        type_names: particle type names; names starting with ``"wall"`` are walls.
        density: mass density; mass = density * 4/3 pi a^3, moment of inertia
            (2/5) m a^2.
        orientations: (N, 4) unit quaternions (default identity).
        y_padding: extra box height of a slab on each side (default 4 a_max + 1).

    Returns:
        ``hoomd.Snapshot`` (filled on rank 0).
    """
    hoomd = _import_hoomd()
    pos = _validate.as_vectors("positions", positions)
    n = pos.shape[0]
    rad = _validate.as_radii("radii", radii, n)
    vel = (
        np.zeros((n, 3))
        if velocities is None
        else _validate.as_vectors("velocities", velocities, n)
    )
    omg = (
        np.zeros((n, 3))
        if angular_velocities is None
        else _validate.as_vectors("angular_velocities", angular_velocities, n)
    )
    q = (
        np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        if orientations is None
        else np.asarray(orientations, dtype=float)
    )
    mass = density * 4.0 / 3.0 * np.pi * rad**3
    inertia = np.repeat((0.4 * mass * rad**2)[:, None], 3, axis=1)

    snap = hoomd.Snapshot()
    if snap.communicator.rank == 0:
        if box.kind == "slab":
            pad = 4.0 * rad.max() + 1.0 if y_padding is None else float(y_padding)
            Ly = box.Ly + 2.0 * pad
            xy = 0.0
        else:
            Ly = box.Ly
            xy = box.x_offset / box.Ly
        snap.configuration.box = [box.Lx, Ly, box.Lz, xy, 0.0, 0.0]
        snap.particles.N = n
        snap.particles.types = list(type_names)
        snap.particles.typeid[:] = 0 if typeid is None else np.asarray(typeid)
        p = pos.copy()
        if box.kind == "lees_edwards":
            # the triclinic box holds x in [-Lx/2, Lx/2) relative to the sheared axis
            ny = np.round(p[:, 1] / box.Ly)
            p[:, 1] -= ny * box.Ly
            p[:, 0] -= ny * box.x_offset
            p[:, 0] -= np.round((p[:, 0] - xy * p[:, 1]) / box.Lx) * box.Lx
        p[:, 2] -= np.round(p[:, 2] / box.Lz) * box.Lz
        if box.kind == "slab":
            p[:, 0] -= np.round(p[:, 0] / box.Lx) * box.Lx
        snap.particles.position[:] = p
        snap.particles.diameter[:] = 2.0 * rad
        snap.particles.mass[:] = mass
        snap.particles.moment_inertia[:] = inertia
        snap.particles.velocity[:] = vel
        snap.particles.orientation[:] = q
        snap.particles.angmom[:] = angular_momentum_quaternion(q, omg, inertia)
    return snap


def build_simulation(
    positions,
    radii,
    box: Box,
    lubrication: LubricationModel | None = None,
    contact: ContactModel | None = None,
    velocities=None,
    angular_velocities=None,
    typeid=None,
    type_names=("A",),
    wall_drive: WallDrive | None = None,
    dt: float = 1.0e-4,
    density: float = 1.0,
    volume: float | None = None,
    nlist_buffer: float = 0.05,
    wall_lubrication: bool = False,
    device=None,
    seed: int = 0,
    orientations=None,
    lees_edwards: LeesEdwardsDrive | None = None,
    domain_decomposition=None,
    timestep: int = 0,
    t0_step: int | None = None,
    squeeze: str = "explicit",
    squeeze_rtol: float = 1e-6,
):
    """A ``hoomd.Simulation`` of the lubrication-repulsion model.

    Suspension particles (types not starting with ``"wall"``) are integrated with
    velocity Verlet including rotations (``hoomd.md.methods.ConstantVolume`` without a
    thermostat, or ``hoomd.confsusp.methods.Verlet`` with the squeeze implicit);
    particles of types ``"wall_bottom"`` and ``"wall_top"`` follow ``wall_drive`` (or
    stay at rest if it is None). Pairs of two wall particles do not
    interact.

    Args:
        positions: (N, 3) centres [a].
        radii: (N,) radii [a].
        box: slab or Lees-Edwards box.
        lubrication: lubrication model (default: the seed's); ``enabled=False`` leaves
            the lubrication force out.
        contact: contact law (default Hookean, k = 1e4).
        wall_drive: motion of the wall particles.
        dt: time step.
        volume: V of the stresses (default: the box volume, ``Lx Ly Lz`` of the slab).
        nlist_buffer: neighbour-list buffer [a].
        wall_lubrication: whether wall particles lubricate suspension spheres (the
            seed: repulsion only).
        device: a ``hoomd.device`` (default CPU).
        seed: simulation seed.
        velocities: (N, 3) [a/time].
        angular_velocities: (N, 3) [1/time].
        typeid: (N,) type indices into ``type_names``.
        type_names: particle type names (``"wall_bottom"``, ``"wall_top"`` for walls).
        density: mass density of the spheres.
        orientations: (N, 4) unit quaternions (default identity).
        lees_edwards: shear of a Lees-Edwards box (default: steady at ``box.shear_rate``
            from ``box.strain``); every particle is then integrated by
            ``hoomd.confsusp.methods.LeesEdwards``.
        domain_decomposition: ranks along (x, y, z) under MPI (``None`` entries or None:
            HOOMD-blue's choice), passed to ``create_state_from_snapshot``.
        timestep: the simulation's first step (a resumed run's).
        t0_step: step at which the drives' time is 0 (None: the first step of the run).
        squeeze: ``"explicit"`` or ``"implicit"`` (the squeeze lubrication backward-Euler
            after each half kick, the embedded engine's ``Inertial(squeeze="implicit")``;
            needs the lubrication enabled).
        squeeze_rtol: relative residual of the implicit kicks' conjugate gradients.

    Returns:
        :class:`HoomdRun`.
    """
    hoomd = _import_hoomd()
    lub = lubrication or LubricationModel()
    if lub.form != "jeffrey_onishi" or lub.overlapping != "regularised":
        raise ValueError(
            f"lubrication: form {lub.form!r} / overlapping {lub.overlapping!r} is not in the "
            "HOOMD component (it has the seed's model only); use the embedded engine"
        )
    con = contact or ContactModel()
    if squeeze not in ("explicit", "implicit"):
        raise ValueError(f"squeeze must be 'explicit' or 'implicit', got {squeeze!r}")
    if squeeze == "implicit" and not lub.enabled:
        raise ValueError("squeeze='implicit' needs the lubrication (lubrication.enabled)")
    vol = box.volume if volume is None else _validate.positive("volume", volume)
    snap = make_snapshot(
        positions,
        radii,
        box,
        velocities,
        angular_velocities,
        typeid,
        type_names,
        density,
        orientations,
    )
    sim = hoomd.Simulation(device=device or hoomd.device.CPU(), seed=seed)
    sim.timestep = int(timestep)
    if domain_decomposition is None:
        sim.create_state_from_snapshot(snap)
    else:
        sim.create_state_from_snapshot(snap, domain_decomposition=tuple(domain_decomposition))

    names = list(type_names)
    walls = [t for t in names if t.startswith("wall")]
    fluid = [t for t in names if not t.startswith("wall")]
    nlist = hoomd.md.nlist.Cell(buffer=nlist_buffer)
    forces = []
    lub_force = None
    if lub.enabled:
        lub_force = hoomd.confsusp.force.Lubrication(
            nlist,
            viscosity=lub.viscosity,
            h_min=lub.h_min,
            h_max=lub.h_max,
            gap_scale=lub.gap_scale,
            image_shear_rate=box.shear_rate if box.kind == "lees_edwards" else 0.0,
            volume=vol,
        )
        forces.append(lub_force)
    con_force = hoomd.confsusp.force.Contact(
        nlist, law=con.law, stiffness=con.stiffness, volume=vol
    )
    forces.append(con_force)
    for f in forces:
        for a in walls:
            for b in walls:
                f.enabled[(a, b)] = False
    if lub_force is not None and not wall_lubrication:
        for a in walls:
            for b in fluid:
                lub_force.enabled[(a, b)] = False

    methods = []
    le_method = None
    if box.kind == "lees_edwards":
        if walls:
            raise ValueError(
                f"a Lees-Edwards box has no walls, but type_names holds {walls}: use a "
                "slab box for wall particles"
            )
        drive = lees_edwards or LeesEdwardsDrive()
        rate = box.shear_rate if drive.shear_rate is None else drive.shear_rate
        le_method = hoomd.confsusp.methods.LeesEdwards(
            filter=hoomd.filter.All(),
            initial_strain=box.strain,
            t0_step=t0_step,
            strain_amplitude=_validate.finite("lees_edwards.strain_amplitude",
                                              drive.strain_amplitude),
            omega=_validate.finite("lees_edwards.omega", drive.omega),
            shear_rate=_validate.finite("lees_edwards.shear_rate", rate),
            squeeze=squeeze, squeeze_rtol=squeeze_rtol,
        )  # fmt: skip
        methods.append(le_method)
    elif lees_edwards is not None:
        raise ValueError("lees_edwards: only a Lees-Edwards box is sheared this way (the box "
                         "is a slab; drive its walls with wall_drive)")  # fmt: skip
    elif fluid and squeeze == "implicit":
        spheres = hoomd.filter.Type(fluid)
        methods.append(
            hoomd.confsusp.methods.Verlet(
                filter=spheres, squeeze=squeeze, squeeze_rtol=squeeze_rtol
            )
        )
    elif fluid:
        methods.append(hoomd.md.methods.ConstantVolume(filter=hoomd.filter.Type(fluid)))
    bottom = top = None
    if wall_drive is not None:

        def wall_method(type_name, weight):
            method = hoomd.confsusp.methods.OscillatoryWall(
                filter=hoomd.filter.Type([type_name]),
                gap=wall_drive.gap,
                strain_amplitude=wall_drive.strain_amplitude,
                omega=wall_drive.omega,
                shear_rate=wall_drive.shear_rate,
                weight=weight,
                t0_step=t0_step,
            )
            methods.append(method)
            return method

        if "wall_top" in names:
            top = wall_method("wall_top", wall_drive.top_weight)
        if "wall_bottom" in names:
            bottom = wall_method("wall_bottom", wall_drive.bottom_weight)
    integrator = hoomd.md.Integrator(
        dt=dt, methods=methods, forces=forces, integrate_rotational_dof=True
    )
    sim.operations.integrator = integrator
    return HoomdRun(
        simulation=sim,
        lubrication=lub_force,
        contact=con_force,
        walls=(bottom, top),
        volume=vol,
        type_names=names,
        lees_edwards=le_method,
        spheres=methods[0] if fluid else None,
    )


def make_logger(run: HoomdRun, wall_bottom_y: float | None = None, wall_top_y: float | None = None):
    """A ``hoomd.logging.Logger`` with the embedded engine's log names (``confsusp/...``).

    Logged as scalars: time, step, strain, strain_rate and wall_displacement (top minus
    bottom, when walls are driven), ``stress_xy`` = hydro + contact (+ drag, always 0
    here: the HOOMD engine has no isolated-sphere drag), the yx shear stresses, yy
    normal stresses and pressures of the hydrodynamic and contact parts, the forces per
    wall area that the walls exert on the suspension (``wall_force_{bottom,top}_{x,y}``,
    minus the force on the wall particles) and ``stress_xy_wall`` = (top_x -
    bottom_x) / 2, overlap mean/max, the number of contacts, and the wall planes if
    given. As sequences: the full stress tensors (row-major 9).
    """
    hoomd = _import_hoomd()
    sim = run.simulation
    logger = hoomd.logging.Logger(categories=["scalar", "sequence"])
    box = sim.state.box
    area = box.Lx * box.Lz

    def key(name):
        return tuple(name.split("/"))

    def hydro():
        if run.lubrication is None:
            return np.zeros((3, 3))
        return np.reshape(run.lubrication.stress, (3, 3))

    def contact():
        return np.reshape(run.contact.stress, (3, 3))

    scalars = {
        LOG_TIME: lambda: sim.timestep * sim.operations.integrator.dt,
        LOG_STEP: lambda: float(sim.timestep),
        LOG_STRESS_XY_HYDRO: lambda: float(hydro()[1, 0]),
        LOG_STRESS_XY_CONTACT: lambda: float(contact()[1, 0]),
        LOG_STRESS_XY_DRAG: lambda: 0.0,
        LOG_STRESS_XY: lambda: float(hydro()[1, 0] + contact()[1, 0]),
        LOG_NORMAL_STRESS_YY_HYDRO: lambda: float(hydro()[1, 1]),
        LOG_NORMAL_STRESS_YY_CONTACT: lambda: float(contact()[1, 1]),
        LOG_PRESSURE_HYDRO: lambda: -float(np.trace(hydro())) / 3.0,
        LOG_PRESSURE_CONTACT: lambda: -float(np.trace(contact())) / 3.0,
        LOG_OVERLAP_MEAN: lambda: run.contact.overlap_mean,
        LOG_OVERLAP_MAX: lambda: run.contact.overlap_max,
        LOG_CONTACTS: lambda: float(run.contact.n_pairs),
    }
    bottom, top = run.walls
    driven = [w for w in (bottom, top) if w is not None]
    if driven:
        w0 = driven[0]

        def disp():
            return sum(w.displacement * (1.0 if w is top else -1.0) for w in driven)

        def rate():
            return sum(w.velocity * (1.0 if w is top else -1.0) for w in driven) / w0.gap

        scalars[LOG_WALL_DISPLACEMENT] = disp
        scalars[LOG_STRAIN] = lambda: disp() / w0.gap
        scalars[LOG_STRAIN_RATE] = rate
    if run.lees_edwards is not None:
        scalars[LOG_STRAIN] = lambda: run.lees_edwards.strain
        scalars[LOG_STRAIN_RATE] = lambda: run.lees_edwards.shear_rate_now
    if wall_bottom_y is not None:
        scalars[LOG_WALL_BOTTOM_Y] = lambda: float(wall_bottom_y)
    if wall_top_y is not None:
        scalars[LOG_WALL_TOP_Y] = lambda: float(wall_top_y)

    def wall_force(type_name, component):
        def per_area():
            f = 0.0
            for force in (run.lubrication, run.contact):
                if force is not None:
                    f += force.type_force(type_name)[component]
            return -f / area  # force of the wall on the suspension

        return per_area

    names = run.type_names
    if "wall_bottom" in names and "wall_top" in names:
        scalars[LOG_WALL_FORCE_BOTTOM_X] = wall_force("wall_bottom", 0)
        scalars[LOG_WALL_FORCE_BOTTOM_Y] = wall_force("wall_bottom", 1)
        scalars[LOG_WALL_FORCE_TOP_X] = wall_force("wall_top", 0)
        scalars[LOG_WALL_FORCE_TOP_Y] = wall_force("wall_top", 1)
        scalars[LOG_STRESS_XY_WALL] = lambda: (
            0.5 * (scalars[LOG_WALL_FORCE_TOP_X]() - scalars[LOG_WALL_FORCE_BOTTOM_X]())
        )
    for name, fn in scalars.items():
        logger[key(name)] = (fn, "scalar")
    logger[key(LOG_STRESS_HYDRO)] = (lambda: list(hydro().ravel()), "sequence")
    logger[key(LOG_STRESS_CONTACT)] = (lambda: list(contact().ravel()), "sequence")
    return logger


def add_gsd_writer(run: HoomdRun, filename: str, period: int, logger=None, mode: str = "wb"):
    """Write a GSD trajectory every ``period`` steps with the project's log names.

    Frames hold positions, orientations, velocities, angular momenta, images and the
    diameters (``write_diameter`` is switched on and ``dynamic`` includes
    ``"attribute"``, so every frame carries them).

    Returns:
        The ``hoomd.write.GSD`` writer (already added to the simulation).
    """
    hoomd = _import_hoomd()
    writer = hoomd.write.GSD(
        trigger=hoomd.trigger.Periodic(int(period)),
        filename=str(filename),
        mode=mode,
        dynamic=["property", "momentum", "attribute"],
        logger=logger if logger is not None else make_logger(run),
    )
    # HOOMD-blue 4 leaves particles/diameter out of GSD files unless asked
    writer.write_diameter = True
    run.simulation.operations.writers.append(writer)
    return writer


def cell_particles(sim_cell, spec):
    """A :class:`~hoomd_confsusp.shear.ShearCell`'s spheres and wall particles at t = 0.

    Args:
        sim_cell: the embedded engine's cell (its packing, wall lattices and velocities).
        spec: its state point.

    Returns:
        ``(positions, radii, typeid, velocities)`` of the spheres followed by the wall
        particles (moving with their wall's velocity), for :func:`build_simulation`.
    """
    c = sim_cell.cell
    pos, rad, tid, vel = [c.positions], [c.radii], [c.typeid], [sim_cell.velocities]
    if not spec.bulk:
        wall_v = sim_cell.wall_velocities(0.0)
        for side, w in enumerate(c.walls):
            pos.append(w.positions(0.0))
            rad.append(np.full(w.n, w.radius))
            tid.append(np.full(w.n, c.types.index(w.type_name)))
            vel.append(np.tile([wall_v[side], 0.0, 0.0], (w.n, 1)))
    return np.vstack(pos), np.concatenate(rad), np.concatenate(tid), np.vstack(vel)


def run_shear(spec, out_dir, progress: bool = True, max_wall_time=None, threads=None) -> dict:
    """Run (or resume) one shear-cell simulation in HOOMD-blue: the workflow's HOOMD engine.

    The same signature and products as :func:`hoomd_confsusp.shear.run_shear`
    (``trajectory.gsd``, ``log.gsd`` with the same log names, ``summary.json`` with the
    same rheology keys), so a signac study runs its shear jobs on HOOMD-blue with
    ``CONFSUSP_SHEAR_ENGINE=hoomd_confsusp.hoomd_engine:run_shear``. HOOMD-blue
    integrates the seed's model only: an :class:`~hoomd_confsusp.models.Inertial`
    integrator without one-body drag (``self_drag=0``), walls of particles or a bulk
    Lees-Edwards box, shear along x. The cell, its start and the time step are the
    embedded engine's (:class:`~hoomd_confsusp.shear.ShearCell`). Resumable: a
    checkpoint (``checkpoint.gsd``, the last frame only) is written with every
    trajectory frame; a resumed run appends to the logs.

    The logged stresses are those of each step's force evaluation, at the half-step
    velocities (the embedded engine re-evaluates at the full-step ones; the two differ
    by O(dt), under 1 % at the default step, see ``tests/hoomd``).

    Args:
        spec: the state point (:class:`~hoomd_confsusp.models.ShearCellSpec`).
        out_dir: the run's folder.
        progress: print the progress per frame.
        max_wall_time: stop cleanly (resumable) after about this many seconds.
        threads: ignored (HOOMD-blue's CPU build runs one thread per rank).

    Returns:
        The summary dict (also written to ``summary.json``).

    Raises:
        ValueError: for a model HOOMD-blue does not carry (overdamped, one-body drag,
            smooth walls, a shear direction other than x) or a folder of another run.
    """
    import json
    import pathlib
    import sys
    import time

    import gsd.hoomd

    from hoomd_confsusp.io import atomic_write_json
    from hoomd_confsusp.models import Inertial, OscillatoryShear
    from hoomd_confsusp.shear import ShearCell
    from hoomd_confsusp.shear.run import rheology_summary
    from hoomd_confsusp.shear.sampling import _read_log

    del threads
    integ, p = spec.integrator, spec.protocol
    if not isinstance(integ, Inertial) or integ.self_drag != 0.0:
        raise ValueError(
            "the HOOMD engine integrates the seed's inertial model without one-body drag: "
            "use integrator=Inertial(self_drag=0.0), or the embedded engine "
            "(unset CONFSUSP_SHEAR_ENGINE) for overdamped or drag runs"
        )
    if getattr(p, "direction", 0.0) != 0.0:
        raise ValueError("the HOOMD engine shears along x only (protocol.direction = 0)")
    if integ.lubrication == "implicit":
        raise ValueError(
            "the HOOMD engine takes the squeeze implicitly, not the whole lubrication: use "
            "integrator=Inertial(lubrication='explicit'), or the embedded engine"
        )
    hoomd = _import_hoomd()
    t_wall0, t_cpu0 = time.perf_counter(), time.process_time()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec_path = out / "spec.json"
    if spec_path.exists() and json.loads(spec_path.read_text()) != spec.to_dict():
        raise ValueError(f"{out}: holds a run of a different state point; use another folder")
    emb = ShearCell(spec)
    if not spec.bulk and not emb.cell.walls:
        raise ValueError("the HOOMD engine needs walls of particles (smooth walls are not in it)")
    from hoomd_confsusp.workflow.operations import launched_rank

    if not spec_path.exists() and launched_rank() == 0:
        atomic_write_json(spec_path, spec.to_dict())
    pos, rad, tid, vel = cell_particles(emb, spec)
    dt = emb.dt_inertial
    oscillatory = isinstance(p, OscillatoryShear)
    gamma0 = p.gamma0 if oscillatory else 0.0
    omega = p.omega if oscillatory else 0.0
    rate = 0.0 if oscillatory else emb.strain_rate(0.0)
    both = p.moving == "both"
    drive = lees = None
    if spec.bulk:
        lees = LeesEdwardsDrive(strain_amplitude=gamma0, omega=omega, shear_rate=rate)
    else:
        drive = WallDrive(gap=emb.cell.H, strain_amplitude=gamma0, omega=omega,
                          shear_rate=rate, top_weight=0.5 if both else 1.0,
                          bottom_weight=-0.5 if both else 0.0)  # fmt: skip
    ckpt = out / "checkpoint.gsd"
    start = 0
    if ckpt.exists():
        try:
            with gsd.hoomd.open(str(ckpt), "r") as f:
                frame = f[-1]
        except (IndexError, RuntimeError, OSError, ValueError) as err:
            # killed while HOOMD-blue rewrote it in place (truncate mode)
            raise ValueError(
                f"{ckpt}: unreadable or empty checkpoint ({err!r}); the run cannot resume "
                "from it: move the folder aside to start over"
            ) from None
        start = int(frame.configuration.step)
    run = build_simulation(
        pos, rad, emb.box_at(0.0) if spec.bulk else emb.cell.box, lubrication=spec.lubrication,
        contact=spec.contact, velocities=vel,
        angular_velocities=np.vstack([emb.omegas, np.zeros((len(pos) - emb.n, 3))]),
        typeid=tid, type_names=emb.cell.types,
        wall_drive=drive, lees_edwards=lees, dt=dt, density=integ.stokes_number,
        volume=emb.cell.stress_volume, wall_lubrication=spec.wall.lubrication, timestep=start,
        t0_step=0, squeeze=integ.squeeze, squeeze_rtol=emb.SQUEEZE_RTOL,
    )  # fmt: skip
    sim = run.simulation
    if start:
        # the dynamic state from the checkpoint, the rest (diameters, masses, inertia) as
        # built: HOOMD-blue's truncated GSD frames do not hold the diameters
        snap = sim.state.get_snapshot()
        if snap.communicator.rank == 0:
            part = snap.particles
            if frame.particles.N != part.N:
                raise ValueError(f"{ckpt}: {frame.particles.N} particles, the state point "
                                 f"has {part.N}; move the folder aside to start over")  # fmt: skip
            part.position[:] = frame.particles.position
            part.velocity[:] = frame.particles.velocity
            part.orientation[:] = frame.particles.orientation
            part.angmom[:] = frame.particles.angmom
            part.image[:] = frame.particles.image
        sim.state.set_snapshot(snap)
    period = p.period if oscillatory else 1.0
    total_steps = int(round(p.duration / dt))
    frame_period = max(1, round(period / spec.frames_per_cycle / dt))
    sample_period = max(1, round(period / spec.samples_per_cycle / dt))
    y0, y1 = emb.cell.y_surfaces if not spec.bulk else (None, None)
    logger = make_logger(run, wall_bottom_y=y0, wall_top_y=y1)
    sim.run(0)
    traj, logf = out / "trajectory.gsd", out / "log.gsd"
    if not start:  # HOOMD-blue's writers never write the initial state: write it here
        hoomd.write.GSD.write(sim.state, str(logf), filter=hoomd.filter.Null(), logger=logger)
        hoomd.write.GSD.write(sim.state, str(traj), logger=logger)
    writers = [
        hoomd.write.GSD(trigger=hoomd.trigger.Periodic(sample_period), filename=str(logf),
                        filter=hoomd.filter.Null(), mode="ab", logger=logger),
        hoomd.write.GSD(trigger=hoomd.trigger.Periodic(frame_period), filename=str(traj),
                        mode="ab", logger=logger, dynamic=["property", "momentum"]),
        hoomd.write.GSD(trigger=hoomd.trigger.Periodic(frame_period), filename=str(ckpt),
                        mode="wb", truncate=True, dynamic=["property", "momentum"]),
    ]  # fmt: skip
    sim.operations.writers.extend(writers)
    stopped = False
    while sim.timestep < total_steps:
        sim.run(min(frame_period, total_steps - sim.timestep))
        # to disk at every frame: HOOMD-blue's GSD writers buffer, and a killed run must
        # not leave a checkpoint ahead of its logs
        for w in writers:
            w.flush()
        if progress and sim.device.communicator.rank == 0:
            print(f"hoomd engine: step {sim.timestep} of {total_steps}", file=sys.stderr)
        if max_wall_time is not None and time.perf_counter() - t_wall0 > max_wall_time:
            stopped = sim.timestep < total_steps
            break
    for w in writers:
        w.flush()
    completed = not stopped and sim.timestep >= total_steps
    summary = {
        "spec": spec.to_dict(),
        "engine": f"HOOMD-blue {hoomd.version.version} (hoomd.confsusp)",
        "self_drag": 0.0,
        "completed": completed,
        "n_particles": emb.n,
        "n_wall_particles": int(sum(w.n for w in emb.cell.walls)),
        "phi": emb.cell.phi,
        "H": emb.cell.H,
        "steps": int(sim.timestep),
        "time": float(sim.timestep * dt),
        "wall_time_s": time.perf_counter() - t_wall0,
        "cpu_time_s": time.process_time() - t_cpu0,
        "mpi_ranks": sim.device.communicator.num_ranks,
        "time_step": dt,
    }
    if integ.squeeze == "implicit":
        # conjugate-gradient iterations of the implicit squeeze (this segment's kicks)
        summary["squeeze_iterations_max"] = run.spheres.squeeze_max_iterations
    if completed and sim.device.communicator.rank == 0:
        log = _read_log(logf)
        n = len(log["time"])
        for suffix in ("_drag", "_wall"):  # parts the HOOMD engine has no term for
            log.setdefault("stress_xy" + suffix, np.zeros(n))
        summary["overlap_mean"] = float(np.mean(log["overlap_mean"]))
        summary["overlap_max"] = float(np.max(log["overlap_max"]))
        summary.update(rheology_summary(spec, log))
    if sim.device.communicator.rank == 0:
        atomic_write_json(out / "summary.json", summary)
    return summary
