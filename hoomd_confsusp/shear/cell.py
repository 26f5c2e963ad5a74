"""The shear cell being integrated: :class:`ShearCell`, the state of the embedded engine.

Its initial configuration (spheres, wall lattices, box, stress volume) comes from the
top-level :mod:`hoomd_confsusp.cell` (:func:`~hoomd_confsusp.cell.build_cell`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hoomd_confsusp.cell import Cell, build_cell
from hoomd_confsusp.models import Inertial, ShearCellSpec, shear_direction
from hoomd_confsusp.shear.forces import Forces
from hoomd_confsusp.shear.geometry import CellGeometry
from hoomd_confsusp.shear.integrate import Integration
from hoomd_confsusp.shear.neighbours import NeighbourLists
from hoomd_confsusp.shear.sampling import Sampling
from hoomd_confsusp.shear.solve import OverdampedSolve, ReusedCholesky


class ShearCell(CellGeometry, NeighbourLists, Forces, OverdampedSolve, Integration, Sampling):
    """A shear cell being integrated (the state of the embedded engine).

    The state (positions, velocities, time, step) and the models are set up here; the
    methods come by concern from the classes it inherits, one module each:

    * :class:`~hoomd_confsusp.shear.geometry.CellGeometry`: the walls' motion, the gap,
      the box at time t, the imposed flow;
    * :class:`~hoomd_confsusp.shear.neighbours.NeighbourLists`: pair lists and the
      walls' partners;
    * :class:`~hoomd_confsusp.shear.forces.Forces`: ``evaluate``, the forces and
      stresses of a velocity field;
    * :class:`~hoomd_confsusp.shear.solve.OverdampedSolve`: the overdamped problem and
      its solution;
    * :class:`~hoomd_confsusp.shear.integrate.Integration`: ``advance``, overdamped
      and inertial steps;
    * :class:`~hoomd_confsusp.shear.sampling.Sampling`: ``sample``, ``frame``, ``state``
      and ``restore``.

    Args:
        spec: what to simulate.
        cell: an already built initial configuration (default: ``build_cell(spec)``).
    """

    def __init__(self, spec: ShearCellSpec, cell: Cell | None = None):
        self.spec = spec
        self.cell = cell if cell is not None else build_cell(spec)
        #: the normal load that sets the gap (None: a fixed gap)
        self.load = spec.normal_load
        #: the gap the wall displacement is prescribed from, u = gamma H_drive
        self.H_drive = float(self.cell.H)
        #: dH/dt of a load-controlled gap (the walls move at -+W/2)
        self.gap_rate = 0.0
        if self.load is not None:
            # this run moves the walls: its own copy of the geometry
            walls = [dataclasses.replace(w) for w in self.cell.walls]
            self.cell = dataclasses.replace(self.cell, walls=walls)
        c = self.cell
        self.radii = c.radii
        self.n = len(c.radii)
        self.positions = c.positions.copy()
        self.velocities = np.zeros((self.n, 3))
        self.omegas = np.zeros((self.n, 3))
        # warm start of the implicit solve (and the gap rate, last, under a load)
        self.nonaffine = np.zeros(6 * self.n + (self.load is not None))
        self._factor = ReusedCholesky()  # an earlier step's factor, preconditions CG
        self.time = 0.0
        self.step = 0
        self.lub = spec.lubrication
        self.con = spec.contact
        self.wall_lub = dataclasses.replace(
            spec.lubrication, enabled=spec.lubrication.enabled and spec.wall.lubrication
        )
        self.skin = 0.2 * float(self.radii.min())
        #: unit vector of the wall motion (cos theta, 0, sin theta)
        self.direction = shear_direction(spec.protocol)
        #: run the inertial integrator's steps in C++ where it can (bulk, rough walls,
        #: shear along x)
        self.use_native = True
        self._pairs = None
        self._pairs_ref = None
        self._wall_pairs = None
        self._wall_ref = None
        eta = self.lub.viscosity
        drag = spec.integrator.self_drag
        self.drag_t = drag * 6.0 * math.pi * eta * self.radii
        self.drag_r = drag * 8.0 * math.pi * eta * self.radii**3
        if isinstance(spec.integrator, Inertial):
            self.mass = self._mass_of(self.radii)
            self.inertia = 0.4 * self.mass * self.radii**2
            self.dt_inertial = self._stable_time_step()
            # conjugate-gradient iterations of the implicit squeeze kicks (all, largest)
            self.squeeze_iterations = 0
            self.squeeze_max_iterations = 0
            self._check_implicit_squeeze(native=self._native_geometry())
