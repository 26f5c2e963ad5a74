r"""Integration methods of the confsusp component."""

import hoomd
from hoomd.confsusp import _confsusp
from hoomd.data.parameterdicts import ParameterDict
from hoomd.data.typeconverter import OnlyTypes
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


class LeesEdwards(Method):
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
    ):
        super().__init__()
        params = ParameterDict(
            filter=ParticleFilter,
            initial_strain=float,
            strain_amplitude=float,
            omega=float,
            shear_rate=float,
            t0_step=OnlyTypes(int, allow_none=True),
        )
        params.update(
            dict(
                filter=filter,
                initial_strain=initial_strain,
                strain_amplitude=strain_amplitude,
                omega=omega,
                shear_rate=shear_rate,
                t0_step=t0_step,
            )
        )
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
