r"""The pairwise lubrication model (squeeze, shear and pump resistances).

For a pair i, j with ``r_ij = x_i - x_j``, ``n = r_ij / |r_ij|`` and surface gap
``h = |r_ij| - a_i - a_j``, the model dissipates

.. math::

    P = \eta_f \left[ R_{sq} w_n^2 + R_{sh} |q_t|^2 + R_{pu} |q_r|^2
        - 2 R_c\, q_t \cdot (n \times q_r) \right]

with the normal approach rate ``w_n = (v_i - v_j).n``, the sliding velocity of the
surfaces ``q_t = (I - nn).(v_i - v_j) + n x (l_i w_i + l_j w_j)`` and the relative
rolling ``q_r = (I - nn).(w_i - w_j)`` (lever arms ``l_i = a_i |r|/(a_i + a_j)``), and
exerts ``F = -(1/2) dP/dv``, ``T = -(1/2) dP/dw``. The resistances reproduce the singular
parts of the exact two-sphere functions (Jeffrey & Onishi 1984); see
``plugin_src/core/lubrication.hpp``. The gap is regularised at ``h_min`` and the force is
omitted beyond ``h_max``, both in units of the reduced radius ``a_i a_j / (a_i + a_j)``
(the seed's convention) or of the mean radius.

Optional forms, for comparison with other codes (the default is the seed's model):

* ``form="leading_order"``: only the leading squeeze and shear terms, regularised by a
  shift of the gap as in LF_DEM (Mari, Seto, Morris & Denn 2014),

  .. math::

      R_{sq} = 6\pi a_i \frac{g_1}{\xi + \delta},\quad
      R_{sh} = 6\pi a_i\, y_2 \ln\frac{1}{\xi + \delta},\quad R_c = R_{pu} = 0,

  with ``xi = 2 max(h, 0) / (a_i + a_j)``, ``delta = 2 h_min / (a_i + a_j)`` (h_min as a
  length; with ``gap_scale="mean_radius"`` delta is the number ``h_min``), ``g1 = 2
  lambda^2 / (1 + lambda)^3`` and ``y2 = 4 lambda (2 + lambda + 2 lambda^2) / (15 (1 +
  lambda)^3)``;
* ``form="leading_singular"``: the leading singular term of each of X^A, Y^A, Y^B and
  Y^C at the same shifted gap: the squeeze and shear above plus the coupling and pump of
  the default model with ``L = ln(1/(xi + delta))``, ``R_c = (6 y2 - 4 b2) pi a_i^2 L``
  and ``R_pu = (8 c2 + 6 y2 - 8 b2) pi a_i^3 L``; this is LF_DEM's
  ``lubrication_model = tangential`` (its XA, YA, YB, YC with ``1/(xi + delta)`` and
  ``log(1/(xi + delta))``), see docs/validation.md, "Bulk rheology against LF_DEM";
* ``overlapping="off"``: no lubrication between overlapping spheres (h < 0), which then
  interact by contact only.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from hoomd_confsusp import _core, _validate

GAP_SCALES = {"reduced_radius": 0, "mean_radius": 1}
#: Resistance forms (core: LubricationForm).
FORMS = {"jeffrey_onishi": 0, "leading_order": 1, "leading_singular": 2}
#: What overlapping pairs feel: the lubrication at the regularised gap, or none.
OVERLAPPING = ("regularised", "off")

#: A partner this many times larger than a sphere acts as a plane (core: kPlaneRatio).
PLANE_RATIO = 1.0e4


@dataclasses.dataclass(frozen=True)
class LubricationModel:
    """Parameters of the pairwise lubrication force.

    Attributes:
        viscosity: solvent viscosity eta_f [eta_f units; 1 in reduced units].
        h_min: inner cut-off of the gap (regularisation), in units of ``gap_scale``
            (seed: 0.002 a_ij).
        h_max: lubrication range; pairs with larger gap feel no lubrication (seed: 0.1 a_ij).
        gap_scale: ``"reduced_radius"`` (a_i a_j/(a_i + a_j), the seed's) or
            ``"mean_radius"`` ((a_i + a_j)/2).
        enabled: switch lubrication off (contact forces only).
        form: ``"jeffrey_onishi"`` (the seed's model: the singular parts of X^A, Y^A,
            Y^B, Y^C at ``h_eff = max(h, h_min)``) or ``"leading_order"`` (squeeze
            ``g1/(xi + delta)`` and shear ``y2 ln(1/(xi + delta))`` only, delta the
            h_min in units of (a_i + a_j)/2; see the module docstring) or
            ``"leading_singular"`` (the leading singular term of each of X^A, Y^A, Y^B,
            Y^C at that shifted gap: LF_DEM's ``tangential`` lubrication).
        overlapping: ``"regularised"`` (overlapping pairs lubricate at the regularised
            gap, the seed's; with a shifted-gap form this is LF_DEM's contact dashpot at
            ``contact_relaxation_time < 0``) or ``"off"`` (no lubrication while h < 0).
    """

    viscosity: float = 1.0
    h_min: float = 0.002
    h_max: float = 0.1
    gap_scale: str = "reduced_radius"
    enabled: bool = True
    form: str = "jeffrey_onishi"
    overlapping: str = "regularised"

    #: fields left out of the state point while at their default, so that the state
    #: points (signac job ids, spec.json of existing runs) of the seed's model stay those
    #: written before these options existed
    _OMIT_AT_DEFAULT = ("form", "overlapping")

    def __post_init__(self):
        _validate.positive("lubrication.viscosity", self.viscosity)
        _validate.positive("lubrication.h_min", self.h_min)
        _validate.positive("lubrication.h_max", self.h_max)
        if self.h_min >= self.h_max:
            raise ValueError(
                f"lubrication: h_min ({self.h_min}) must be smaller than h_max ({self.h_max})"
            )
        if self.gap_scale not in GAP_SCALES:
            raise ValueError(
                f"lubrication.gap_scale: expected one of {sorted(GAP_SCALES)}, "
                f"got {self.gap_scale!r}"
            )
        if self.form not in FORMS:
            raise ValueError(
                f"lubrication.form: expected one of {sorted(FORMS)}, got {self.form!r}"
            )
        if self.overlapping not in OVERLAPPING:
            raise ValueError(
                f"lubrication.overlapping: expected one of {list(OVERLAPPING)}, "
                f"got {self.overlapping!r}"
            )

    def core_args(self) -> tuple:
        """(viscosity, h_min, h_max, gap_scale, form, lubricate overlaps) for the core."""
        return (self.viscosity, self.h_min, self.h_max, GAP_SCALES[self.gap_scale],
                FORMS[self.form], self.overlapping == "regularised")  # fmt: skip

    def gap_scale_length(self, a_i, a_j):
        """The length in which h_min and h_max are measured for radii a_i, a_j."""
        a_i, a_j = np.asarray(a_i, float), np.asarray(a_j, float)
        if self.gap_scale == "reduced_radius":
            scale = a_i * a_j / (a_i + a_j)
        else:
            scale = 0.5 * (a_i + a_j)
        # a partner 1e4 times larger is a plane: the scale is the sphere's radius
        plane = PLANE_RATIO * np.minimum(a_i, a_j) < np.maximum(a_i, a_j)
        return np.where(plane, np.minimum(a_i, a_j), scale)


class PairLubrication(NamedTuple):
    """Lubrication of one pair.

    Attributes:
        active: whether the pair is within the lubrication range.
        force_i: force on i [eta_f a^2 / time]; the force on j is ``-force_i``.
        torque_i: torque on i.
        torque_j: torque on j.
        dissipation: dissipated power, ``-(F_i.v_i + F_j.v_j + T_i.w_i + T_j.w_j)`` >= 0.
        blocks: (4, 6, 6) resistance blocks ii, ij, ji, jj (times eta_f), such that
            ``(F_i, T_i) = -(ii @ (v_i, w_i) + ij @ (v_j, w_j))``.
    """

    active: bool
    force_i: np.ndarray
    torque_i: np.ndarray
    torque_j: np.ndarray
    dissipation: float
    blocks: np.ndarray


def pair_lubrication(
    r_ij, a_i: float, a_j: float, v_i, v_j, w_i, w_j, model: LubricationModel | None = None
) -> PairLubrication:
    """Lubrication force, torques and resistance blocks of one pair.

    Args:
        r_ij: x_i - x_j (3,) [a].
        a_i: radius of i [a].
        a_j: radius of j [a].
        v_i: translational velocity of i (3,).
        v_j: translational velocity of j (3,).
        w_i: angular velocity of i (3,).
        w_j: angular velocity of j (3,).
        model: the lubrication parameters (default: the seed's).
    """
    model = model or LubricationModel()
    vecs = [
        _validate.as_vectors(name, np.reshape(np.asarray(x, float), (1, 3)))[0]
        for name, x in zip(
            ("r_ij", "v_i", "v_j", "w_i", "w_j"), (r_ij, v_i, v_j, w_i, w_j), strict=True
        )
    ]
    a_i = _validate.positive("a_i", a_i)
    a_j = _validate.positive("a_j", a_j)
    active, ft, diss, blocks = _core.pair_lubrication(
        vecs[0], a_i, a_j, *vecs[1:], *model.core_args()
    )
    return PairLubrication(bool(active), ft[0].copy(), ft[1].copy(), ft[2].copy(), diss, blocks)
