r"""Pair forces of the lubrication-repulsion model.

Conventions (shared with ``hoomd_confsusp``): for a pair i, j with radii
:math:`a_i, a_j` (half the particle diameters), :math:`\vec r_{ij} = \vec x_i - \vec x_j`
(minimum image), :math:`r = |\vec r_{ij}|`, :math:`\hat n = \vec r_{ij} / r` and surface
gap :math:`h = r - a_i - a_j`.

The system-wide pair virial is

.. math::

    W_{ab} = \sum_{\mathrm{pairs}} (r_{ij})_a (F_{ij})_b,

with :math:`\vec F_{ij}` the force on i from j (HOOMD-blue's sign: repulsion gives a
positive trace), and the particle stress is :math:`\sigma = -W / V`. ``W`` is not
symmetric while the lubrication carries torques; the shear stress of a flow along x with
gradient along y is :math:`\sigma_{yx}` (element ``[1][0]``, index 3 of the row-major
sequences). HOOMD-blue's per-particle virial (6 components) holds half of each pair's
*symmetrised* :math:`\mathrm{sym}(\vec r_{ij} \otimes \vec F_{ij})` on each particle of the
pair, so ``hoomd.md.compute.ThermodynamicQuantities.pressure_tensor`` sees the symmetric
part. That quantity is only computed on a step where HOOMD-blue's ``pressure_tensor``
flag is set, which happens when something requests it (a logger or writer that records
``pressure_tensor``, or a method that needs the pressure); on other steps it is not
updated. The component fills its per-particle virials at every evaluation regardless,
and its own loggables ``virial_tensor`` and ``stress`` (the full, non-symmetric
:math:`W`) are computed from the pair loop whenever they are read, without any flag.

Units: lengths in the reference radius :math:`a`, viscosity in :math:`\eta_f`, velocities
in :math:`a/\tau`; lubrication forces are then in :math:`\eta_f a^2/\tau`, stresses in
:math:`\eta_f/\tau` (with :math:`\tau = 1/\dot\gamma` for non-Brownian runs).
"""

import hoomd
import hoomd.md
from hoomd.confsusp import _confsusp
from hoomd.data.parameterdicts import ParameterDict, TypeParameterDict
from hoomd.data.typeconverter import OnlyFrom
from hoomd.data.typeparam import TypeParameter
from hoomd.logging import log
from hoomd.md import _md


class _PairForce(hoomd.md.force.Force):
    r"""Common part of the component's pair forces (not for direct use).

    Attributes:
        nlist (hoomd.md.nlist.NeighborList): Neighbor list. The force sets the
            list's cut-off of every type pair it needs from the largest diameters of
            the two types, so the list's own ``r_cut`` does not need to be set.
        volume (float): Volume :math:`V` of the stress :math:`\sigma = -W/V`
            [length^3]; ``0`` uses the box volume. For a wall-bounded
            slab use the volume the suspension can reach (gap times wall area).
        enabled (`TypeParameter` [`tuple` [``particle_type``, ``particle_type``],
            `bool`]): whether a type pair interacts (default `True`). Switch off pairs
            of wall particles, which move rigidly together.
    """

    _ext_module = _confsusp
    _cpp_class_name = None

    def __init__(self, nlist, volume):
        super().__init__()
        enabled = TypeParameter("enabled", "particle_types", TypeParameterDict(bool, len_keys=2))
        enabled.default = True
        self._extend_typeparam([enabled])
        self._param_dict.update(ParameterDict(nlist=hoomd.md.nlist.NeighborList, volume=float))
        self.nlist = nlist
        self.volume = 0.0 if volume is None else volume

    def _attach_hook(self):
        if self.nlist._attached and self._simulation != self.nlist._simulation:
            raise RuntimeError(f"{self}: the neighbor list belongs to another simulation")
        self.nlist._attach(self._simulation)
        if not isinstance(self._simulation.device, hoomd.device.CPU):
            raise RuntimeError("hoomd.confsusp forces run on the CPU only in this version")
        self.nlist._cpp_obj.setStorageMode(_md.NeighborList.storageMode.half)
        cls = getattr(self._ext_module, self._cpp_class_name)
        self._cpp_obj = cls(self._simulation.state._cpp_sys_def, self.nlist._cpp_obj)

    def _detach_hook(self):
        self.nlist._detach()

    def _setattr_param(self, attr, value):
        if attr == "nlist":
            if value is self.nlist:
                return
            if self._attached:
                raise RuntimeError("nlist cannot be set after scheduling.")
            self._param_dict._dict["nlist"] = value
            return
        super()._setattr_param(attr, value)

    def _update(self):
        # the step's own evaluation (HOOMD-blue's compute() would redo it, at the full-step
        # velocities, after particles were reordered, e.g. by an MPI migration)
        self._cpp_obj.computeOnce(self._simulation.timestep)

    @log(category="sequence", requires_run=True)
    def virial_tensor(self):
        r"""(9,) `list` [`float`]: :math:`W_{ab}` of the last evaluation, row-major [energy]."""
        self._update()
        return self._cpp_obj.getVirialTensor()

    @log(category="sequence", requires_run=True)
    def stress(self):
        r"""(9,) `list` [`float`]: :math:`\sigma_{ab} = -W_{ab}/V`, row-major [energy/length^3]."""
        self._update()
        return self._cpp_obj.getStress()

    @log(requires_run=True)
    def shear_stress(self):
        r"""float: :math:`\sigma_{yx} = -(1/V) \sum r_y F_x` [energy/length^3]."""
        self._update()
        return self._cpp_obj.getStress()[3]

    @log(requires_run=True)
    def n_pairs(self):
        """int: Number of pairs that interacted in the last evaluation."""
        self._update()
        return self._cpp_obj.getNPairs()

    def group_force(self, filter):
        """Total force of this interaction on a group of particles.

        Args:
            filter (hoomd.filter.filter_like): the particles (e.g. a wall).

        Returns:
            tuple[float, float, float]: the summed force [force].
        """
        self._cpp_obj.compute(self._simulation.timestep)  # per-particle forces, current order
        group = self._simulation.state._get_group(filter)
        return self._cpp_obj.getGroupForce(group)

    def type_force(self, type_name):
        """Total force of this interaction on the particles of a type, last evaluation.

        Args:
            type_name (str): a particle type (e.g. ``"wall_top"``).

        Returns:
            tuple[float, float, float]: the summed force over all ranks [force].
        """
        self._update()
        return self._cpp_obj.getTypeForce(type_name)

    def r_cut(self, type_a, type_b):
        """Cut-off requested from the neighbor list for a type pair [length]."""
        return self._cpp_obj.getRCut((type_a, type_b))


class Lubrication(_PairForce):
    r"""Pairwise lubrication between near-contacting spheres.

    Args:
        nlist (hoomd.md.nlist.NeighborList): Neighbor list.
        viscosity (float): Solvent viscosity :math:`\eta_f`
            :math:`[\mathrm{force}\,\mathrm{time}/\mathrm{length}^2]`.
        h_min (float): Inner regularisation of the gap, in units of the gap scale
            (seed: 0.002).
        h_max (float): Lubrication range, in units of the gap scale (seed: 0.1).
        gap_scale (str): ``"reduced_radius"`` (:math:`a_i a_j/(a_i + a_j)`, the seed's)
            or ``"mean_radius"`` (:math:`(a_i + a_j)/2`).
        image_shear_rate (float): Shear rate :math:`\dot\gamma` of a sheared periodic
            box (Lees-Edwards images through an xy tilt): the image of j across the
            y boundary moves with :math:`n_y \dot\gamma L_y` along x. Keep 0 for a
            wall-bounded slab :math:`[1/\mathrm{time}]`.
        volume (float): Volume of the stress (default: the box volume).

    For a pair within range (:math:`h \le h_{max} \ell`, :math:`\ell` the gap scale),
    with :math:`h_{eff} = \max(h, h_{min} \ell)`, the relative normal velocity
    :math:`w_n = (\vec v_i - \vec v_j)\cdot\hat n`, the sliding velocity of the surfaces
    :math:`\vec q_t = (I - \hat n\hat n)(\vec v_i - \vec v_j)
    + \hat n \times (l_i \vec\omega_i + l_j \vec\omega_j)` (lever arms
    :math:`l_i = a_i r/(a_i + a_j)`) and the relative rolling
    :math:`\vec q_r = (I - \hat n\hat n)(\vec\omega_i - \vec\omega_j)`:

    .. math::

        \vec F_i = -\eta_f \left[R_{sq} w_n \hat n + R_{sh} \vec q_t
                   - R_c\, \hat n \times \vec q_r\right],

        \vec T_i = -\eta_f \left[(R_c - l_i R_{sh})\, \hat n\times\vec q_t
                   + (R_{pu} - l_i R_c)\, \vec q_r\right],

        \vec T_j = \eta_f \left[(l_j R_{sh} + R_c)\, \hat n\times\vec q_t
                   + (R_{pu} + l_j R_c)\, \vec q_r\right],

    and :math:`\vec F_j = -\vec F_i`, where the resistances :math:`R_{sq}, R_{sh}, R_c,
    R_{pu}` match the singular parts of the Jeffrey-Onishi two-sphere functions
    :math:`X^A, Y^A, Y^B, Y^C` at :math:`h_{eff}` (``plugin_src/core/lubrication.hpp``).
    The force dissipates energy and has no potential energy.

    The angular velocity of a particle is read from its angular momentum, orientation
    and moment of inertia (:math:`\vec\omega = q\, (L_b / I)\, q^*`), so give the
    spheres a moment of inertia (``particles.moment_inertia``) and integrate their
    rotational degrees of freedom (``integrate_rotational_dof=True``).

    Under MPI domain decomposition the ranks share the angular velocities of their
    particles every step (HOOMD-blue 4.x does not send ghost angular momenta), O(N) data
    per rank and step: fine for the few ranks of a workstation or a node. Ghosts sent
    across a sheared y boundary carry the image velocity jump.

    Example::

        nlist = hoomd.md.nlist.Cell(buffer=0.05)
        lub = hoomd.confsusp.force.Lubrication(nlist, viscosity=1.0)
        lub.enabled[("wall", "wall")] = False
        integrator.forces.append(lub)
    """

    _cpp_class_name = "LubricationForce"

    def __init__(
        self,
        nlist,
        viscosity=1.0,
        h_min=0.002,
        h_max=0.1,
        gap_scale="reduced_radius",
        image_shear_rate=0.0,
        volume=None,
    ):
        super().__init__(nlist, volume)
        params = ParameterDict(
            viscosity=float,
            h_min=float,
            h_max=float,
            gap_scale=OnlyFrom(("reduced_radius", "mean_radius")),
            image_shear_rate=float,
        )
        params.update(
            dict(
                viscosity=viscosity,
                h_min=h_min,
                h_max=h_max,
                gap_scale=gap_scale,
                image_shear_rate=image_shear_rate,
            )
        )
        self._param_dict.update(params)
        if not (0 < h_min < h_max):
            raise ValueError(f"need 0 < h_min < h_max, got {h_min}, {h_max}")
        if not viscosity > 0:
            raise ValueError(f"viscosity must be positive, got {viscosity}")


class Contact(_PairForce):
    r"""Diameter-aware repulsion between overlapping spheres.

    Args:
        nlist (hoomd.md.nlist.NeighborList): Neighbor list.
        law (str): ``"hookean"`` (the seed's linear spring) or ``"hertzian"``.
        stiffness (float): :math:`k` :math:`[\mathrm{force}/\mathrm{length}]`.
        volume (float): Volume of the stress (default: the box volume).

    For an overlap :math:`\delta = a_i + a_j - r > 0`, with
    :math:`a_{ij} = a_i a_j/(a_i + a_j)`:

    .. math::

        \vec F_i = k\,\delta\,\hat n \quad\text{(Hookean)}, \qquad
        \vec F_i = k\,\delta\,(\delta/a_{ij})^{1/2}\,\hat n \quad\text{(Hertzian)},

    with energies :math:`k\delta^2/2` and :math:`(2/5) k \delta^{5/2}/a_{ij}^{1/2}`
    (split equally between the two particles). The radii are half the particle
    diameters, so polydisperse suspensions need no per-type parameters.

    Example::

        contact = hoomd.confsusp.force.Contact(nlist, law="hookean", stiffness=1e4)
        integrator.forces.append(contact)
    """

    _cpp_class_name = "ContactForce"

    def __init__(self, nlist, law="hookean", stiffness=1.0e4, volume=None):
        super().__init__(nlist, volume)
        params = ParameterDict(law=OnlyFrom(("hookean", "hertzian")), stiffness=float)
        params.update(dict(law=law, stiffness=stiffness))
        self._param_dict.update(params)
        if not stiffness > 0:
            raise ValueError(f"stiffness must be positive, got {stiffness}")

    @log(requires_run=True)
    def overlap_mean(self):
        """float: Mean overlap over touching pairs [length]."""
        self._update()
        n = self._cpp_obj.getNPairs()
        return self._cpp_obj.getOverlapSum() / n if n else 0.0

    @log(requires_run=True)
    def overlap_max(self):
        """float: Largest overlap [length]."""
        self._update()
        return self._cpp_obj.getOverlapMax()
