r"""Integration methods of the confsusp component."""

import hoomd
from hoomd.confsusp import _confsusp
from hoomd.data.parameterdicts import ParameterDict
from hoomd.data.typeconverter import OnlyFrom, OnlyTypes
from hoomd.filter import ParticleFilter
from hoomd.logging import log
from hoomd.md.methods import Method


class OscillatoryWall(Method):
    r"""Prescribed rigid motion of a group of particles along x (a moving wall).

    Args:
        filter (hoomd.filter.filter_like): The wall particles.
        gap (float): Wall-to-wall gap :math:`H` [length].
        strain_amplitude (float): Strain amplitude :math:`\gamma_0`.
        omega (float): Angular frequency :math:`\omega` [1/time].
        shear_rate (float): Steady strain rate :math:`\dot\gamma_s` added to the
            oscillation [1/time] (0 for a purely oscillatory drive).
        weight (float): Share :math:`w` of the relative wall displacement carried by
            this group: ``1`` for a top wall over a resting bottom wall, ``+0.5`` and
            ``-0.5`` for two walls moving symmetrically.
        t0_step (int): Step at which :math:`t = 0`; `None` takes the step at which the
            simulation starts running with this method.

    With :math:`t = (\mathrm{step} - t_0)\,\Delta t`, the displacement and velocity of
    every particle of the group are

    .. math::

        u(t) = w H \left[\gamma_0 \sin(\omega t) + \dot\gamma_s t\right], \qquad
        \vec v = \frac{du}{dt}\,\hat x
               = w H \left[\gamma_0 \omega \cos(\omega t) + \dot\gamma_s\right] \hat x,

    measured from the positions at :math:`t = 0`; the angular momenta are held at
    zero. The forces on the group are ignored (the walls are driven), and the group
    contributes no degrees of freedom to thermodynamic quantities. Each step moves the
    particles by the difference of :math:`u` at the two steps and wraps them into the
    box (periodic in x).

    Example::

        top = hoomd.confsusp.methods.OscillatoryWall(
            filter=hoomd.filter.Type(["wall_top"]), gap=H, strain_amplitude=1.0,
            omega=2 * math.pi)
        integrator.methods.append(top)
    """

    def __init__(
        self, filter, gap, strain_amplitude=0.0, omega=0.0, shear_rate=0.0, weight=1.0, t0_step=None
    ):
        super().__init__()
        params = ParameterDict(
            filter=ParticleFilter,
            gap=float,
            strain_amplitude=float,
            omega=float,
            shear_rate=float,
            weight=float,
            t0_step=OnlyTypes(int, allow_none=True),
        )
        params.update(
            dict(
                filter=filter,
                gap=gap,
                strain_amplitude=strain_amplitude,
                omega=omega,
                shear_rate=shear_rate,
                weight=weight,
                t0_step=t0_step,
            )
        )
        self._param_dict.update(params)

    def _attach_hook(self):
        if not isinstance(self._simulation.device, hoomd.device.CPU):
            raise RuntimeError("OscillatoryWall runs on the CPU only in this version")
        group = self._simulation.state._get_group(self.filter)
        t0 = self._param_dict["t0_step"]
        if t0 is None:
            t0 = self._simulation.timestep
            self._param_dict._dict["t0_step"] = t0
        self._cpp_obj = _confsusp.OscillatoryWall(self._simulation.state._cpp_sys_def, group, t0)
        super()._attach_hook()

    @log(requires_run=True)
    def displacement(self):
        """float: :math:`u(t)` at the current step [length]."""
        return self._cpp_obj.displacement(self._simulation.timestep)

    @log(requires_run=True)
    def velocity(self):
        """float: :math:`du/dt` at the current step [length/time]."""
        return self._cpp_obj.velocity(self._simulation.timestep)

    @log(requires_run=True)
    def strain(self):
        """float: Wall-to-wall strain :math:`u / (w H)` at the current step."""
        return self.displacement / (self.weight * self.gap)


class _SphereVerletBase(Method):
    """Common part of `Verlet` and `LeesEdwards` (not for direct use)."""

    @staticmethod
    def _squeeze_params(squeeze, squeeze_rtol):
        """(types, values) of the squeeze parameters, checked."""
        if not 0.0 < squeeze_rtol < 1.0:
            raise ValueError(f"squeeze_rtol must lie in (0, 1), got {squeeze_rtol}")
        types = dict(squeeze=OnlyFrom(("explicit", "implicit")), squeeze_rtol=float)
        return types, dict(squeeze=squeeze, squeeze_rtol=squeeze_rtol)

    def _connect_squeeze(self):
        """Hand the integrator's Lubrication force to the C++ method (implicit squeeze)."""
        from hoomd.confsusp.force import Lubrication

        if self.squeeze != "implicit":
            return
        integrator = self._simulation.operations.integrator
        lub = [f for f in integrator.forces if isinstance(f, Lubrication) and f._attached]
        if len(lub) != 1:
            raise RuntimeError(
                f'squeeze="implicit" needs exactly one hoomd.confsusp.force.Lubrication '
                f"in the integrator's forces (found {len(lub)}); add one or use "
                f'squeeze="explicit"'
            )
        if lub[0]._cpp_obj.implicit_squeeze:
            raise RuntimeError(
                "this Lubrication force is already taken implicitly by another method: "
                'integrate all the spheres with one method with squeeze="implicit"'
            )
        self._cpp_obj.setImplicitSqueeze(lub[0]._cpp_obj, self.squeeze_rtol)

    def _detach_hook(self):
        # give the squeeze back to the force's own evaluation
        if getattr(self, "_cpp_obj", None) is not None:
            self._cpp_obj.setImplicitSqueeze(None, self.squeeze_rtol)
        super()._detach_hook()

    @log(requires_run=True)
    def squeeze_iterations(self):
        """int: Conjugate-gradient iterations of the implicit squeeze kicks so far."""
        return self._cpp_obj.getSqueezeIterations()

    @log(requires_run=True)
    def squeeze_max_iterations(self):
        """int: The most conjugate-gradient iterations one implicit kick took so far."""
        return self._cpp_obj.getSqueezeMaxIterations()


class Verlet(_SphereVerletBase):
    r"""Velocity Verlet of spheres, with the squeeze lubrication explicit or implicit.

    Args:
        filter (hoomd.filter.filter_like): The spheres to integrate.
        squeeze (str): ``"explicit"`` (plain velocity Verlet, as
            `hoomd.md.methods.ConstantVolume` without a thermostat) or ``"implicit"``.
        squeeze_rtol (float): Relative residual of the implicit kicks' solves.

    Translation is velocity Verlet; rotation is exact for spheres (isotropic moments of
    inertia, which the method checks): the space-frame angular momentum gets the two
    half kicks of the torque and the orientation turns by :math:`\omega\,\Delta t`.

    With ``squeeze="implicit"`` the squeeze part of the lubrication,
    :math:`\vec F_i = -\eta_f R_{sq}\, w_n \hat n`, is left out of the forces of the
    integrator's `hoomd.confsusp.force.Lubrication` and taken backward-Euler after each
    half kick of length :math:`\tau = \Delta t/2`:

    .. math::

        (M + \tau D)\, \vec v' = M \vec v + \tau D \vec u, \qquad
        D = \sum_k \eta_f R_{sq,k}\, \vec b_k \vec b_k^T,\quad
        \vec b_k = \hat n_k (\vec e_i - \vec e_j),

    solved by conjugate gradients to the relative residual ``squeeze_rtol``, with every
    particle outside the method's group (a wall particle) keeping its velocity
    (:math:`\vec u` its normal velocity, or a Lees-Edwards image's). The squeeze's
    damping time at the closest gap then no longer limits the step (about 20 times longer
    at St = 0.01), and the kick is unconditionally stable and dissipative. The
    lubrication force's ``stress`` and ``type_force`` then include the squeeze forces at
    the velocities of the kick that ends each step (its impulse rate). This is the
    embedded engine's ``Inertial(squeeze="implicit")``, from the same code
    (``plugin_src/core/implicit_squeeze.hpp``). Under MPI the system is gathered and
    solved whole on every rank (O(N) data per kick), so the result does not depend on the
    decomposition.

    Example::

        spheres = hoomd.confsusp.methods.Verlet(
            filter=hoomd.filter.Type(["A"]), squeeze="implicit")
        integrator.methods = [spheres, top_wall]
    """

    def __init__(self, filter, squeeze="explicit", squeeze_rtol=1e-6):
        super().__init__()
        types, values = self._squeeze_params(squeeze, squeeze_rtol)
        params = ParameterDict(filter=ParticleFilter, **types)
        params.update(dict(filter=filter, **values))
        self._param_dict.update(params)

    def _attach_hook(self):
        if not isinstance(self._simulation.device, hoomd.device.CPU):
            raise RuntimeError("Verlet runs on the CPU only in this version")
        group = self._simulation.state._get_group(self.filter)
        self._cpp_obj = _confsusp.SphereVerlet(self._simulation.state._cpp_sys_def, group)
        super()._attach_hook()

    def _post_attach_hook(self):
        super()._post_attach_hook()
        self._connect_squeeze()


class LeesEdwards(_SphereVerletBase):
    r"""Velocity Verlet in a periodic box sheared by Lees-Edwards boundary conditions.

    Args:
        filter (hoomd.filter.filter_like): The particles to integrate: every particle
            (``hoomd.filter.All()``), since the method moves the box.
        initial_strain (float): Strain :math:`\gamma_i` at :math:`t = 0` (that of the
            box's tilt, :math:`xy\,L_y/L_x` modulo 1 images).
        strain_amplitude (float): Strain amplitude :math:`\gamma_0`.
        omega (float): Angular frequency :math:`\omega` [1/time].
        shear_rate (float): Steady strain rate :math:`\dot\gamma_s` [1/time].
        t0_step (int): Step at which :math:`t = 0`; `None` takes the step at which the
            simulation starts running with this method.
        squeeze (str): ``"explicit"`` or ``"implicit"``: the squeeze lubrication
            backward-Euler after each half kick, as in `Verlet`.
        squeeze_rtol (float): Relative residual of the implicit kicks' solves.

    The box is sheared along x with the gradient along y, with the strain and rate

    .. math::

        \gamma(t) = \gamma_i + \gamma_0 \sin(\omega t) + \dot\gamma_s t, \qquad
        \dot\gamma(t) = \gamma_0 \omega \cos(\omega t) + \dot\gamma_s,

    :math:`t = (\mathrm{step} - t_0)\,\Delta t`. The upper y image is displaced by
    :math:`\gamma L_y` along x; each step sets the box tilt to that offset wrapped into
    :math:`[-L_x/2, L_x/2)`, divided by :math:`L_y` (the same lattice of images, kept
    compact under steady shear), moves the particles as
    `hoomd.md.methods.ConstantVolume` without a thermostat does, and gives a particle
    that crossed a y face the velocity of its new frame:

    .. math::

        v_x \leftarrow v_x - \Delta n_y\, \dot\gamma(t)\, L_y,

    :math:`\Delta n_y = \pm 1` the change of its y image (HOOMD-blue's wrap moves the
    position by :math:`xy\,L_y` but leaves the velocity, which turns a sphere's
    lubrication with its new neighbours into nonsense). The method also keeps
    ``image_shear_rate`` of every `hoomd.confsusp.force.Lubrication` in the integrator's
    forces (when the method is attached) equal to :math:`\dot\gamma(t)`, so oscillatory
    shear needs no other setting. Do not combine it with ``hoomd.update.BoxResize``.

    Example::

        le = hoomd.confsusp.methods.LeesEdwards(
            filter=hoomd.filter.All(), strain_amplitude=1.0, omega=2 * math.pi)
        integrator.methods = [le]
    """

    def __init__(
        self,
        filter,
        initial_strain=0.0,
        strain_amplitude=0.0,
        omega=0.0,
        shear_rate=0.0,
        t0_step=None,
        squeeze="explicit",
        squeeze_rtol=1e-6,
    ):
        super().__init__()
        types, squeeze_values = self._squeeze_params(squeeze, squeeze_rtol)
        params = ParameterDict(
            filter=ParticleFilter,
            initial_strain=float,
            strain_amplitude=float,
            omega=float,
            shear_rate=float,
            t0_step=OnlyTypes(int, allow_none=True),
            **types,
        )
        values = dict(
            filter=filter,
            initial_strain=initial_strain,
            strain_amplitude=strain_amplitude,
            omega=omega,
            shear_rate=shear_rate,
            t0_step=t0_step,
        )
        values.update(squeeze_values)
        params.update(values)
        self._param_dict.update(params)

    def _attach_hook(self):
        if not isinstance(self._simulation.device, hoomd.device.CPU):
            raise RuntimeError("LeesEdwards runs on the CPU only in this version")
        group = self._simulation.state._get_group(self.filter)
        t0 = self._param_dict["t0_step"]
        if t0 is None:
            t0 = self._simulation.timestep
            self._param_dict._dict["t0_step"] = t0
        self._cpp_obj = _confsusp.LeesEdwards(self._simulation.state._cpp_sys_def, group, t0)
        super()._attach_hook()

    def _post_attach_hook(self):
        # after the parameters reach the C++ object; the integrator's forces are attached
        # before its methods
        from hoomd.confsusp.force import Lubrication

        super()._post_attach_hook()
        integrator = self._simulation.operations.integrator
        for force in integrator.forces:
            if isinstance(force, Lubrication) and force._attached:
                self._cpp_obj.addImageShearTarget(force._cpp_obj)
        self._connect_squeeze()
        # the box and image velocity of the current step, for the run's first forces
        self._cpp_obj.applyStrain(self._simulation.timestep)

    @log(requires_run=True)
    def strain(self):
        r"""float: :math:`\gamma(t)` at the current step."""
        return self._cpp_obj.strain(self._simulation.timestep)

    @log(requires_run=True)
    def shear_rate_now(self):
        r"""float: :math:`\dot\gamma(t)` at the current step [1/time]."""
        return self._cpp_obj.shearRate(self._simulation.timestep)
