r"""The parameter vector π of the reduced regressor: names, units, nominal values, groups.

Layout (:class:`ParameterLayout`), in this order:

1. **Inertial**: 10 standard parameters per body of Pinocchio's tree, in Pinocchio's joint
   order (``model.inertias[1:]``: the planar base first, then every joint's body; links
   fixed to a joint are lumped into its body, as Pinocchio's URDF reader does), in
   :meth:`pinocchio.Inertia.toDynamicParameters`' convention, about the joint's frame::

       [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]

   with ``I = I_C + m S(c)ᵀ S(c)`` the rotational inertia about the joint frame's origin.
   Named ``m_<link>``, ``mx_<link>``, ``my_<link>``, ``mz_<link>``, ``Ixx_<link>``, …, with
   ``<link>`` the body's (first) link, the joint's child.
2. Optional columns (:class:`~.regressor.ReducedRegressor`'s options), per tree joint:
   ``armature_<joint>`` (kg·m² or kg), ``viscous_<joint>`` (N·m·s/rad or N·s/m),
   ``coulomb_<joint>`` (N·m or N), per actuator ``offset_<actuator>`` (N·m or N: the
   measured τ is the applied one plus this constant), and per passive spring–damper joint
   ``stiffness_<joint>`` (N/m), ``damping_<joint>`` (N·s/m), ``preload_<joint>`` (N).

A body's pseudo-inertia (:func:`pseudo_inertia`), the 4 × 4 matrix
``J = [[½ tr(I) 1 − I, h], [hᵀ, m]]`` (``h = m c``), is positive semi-definite exactly when
some mass distribution has these parameters (Wensing, Kim, Slotine 2017): the condition
:mod:`.consistent` imposes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = [
    "INERTIAL_SYMBOLS",
    "INERTIAL_UNITS",
    "ParameterLayout",
    "body_links",
    "inertia_from_parameters",
    "pseudo_inertia",
]

#: the 10 standard parameters' symbols, in ``toDynamicParameters`` order
INERTIAL_SYMBOLS = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
#: their units
INERTIAL_UNITS = ("kg", "kg·m", "kg·m", "kg·m", "kg·m²", "kg·m²", "kg·m²", "kg·m²", "kg·m²", "kg·m²")


def body_links(model: pin.Model) -> tuple[str, ...]:
    """For each body of the tree (joints 1 … njoints−1), the name of its link: the first BODY
    frame attached to the joint (the joint's child link; fixed links lumped into it follow)."""
    names: list[str | None] = [None] * model.njoints
    for f in model.frames:
        if f.type == pin.FrameType.BODY and 0 < f.parentJoint < model.njoints and names[f.parentJoint] is None:
            names[f.parentJoint] = f.name
    return tuple(n if n is not None else model.names[j] for j, n in enumerate(names) if j > 0)


def pseudo_inertia(p: np.ndarray) -> np.ndarray:
    """The 4 × 4 pseudo-inertia ``[[½ tr(I) 1 − I, h], [hᵀ, m]]`` of 10 standard parameters
    (``toDynamicParameters`` order); positive semi-definite iff physically realisable."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = (float(x) for x in p)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = (hx, hy, hz)
    J[3, 3] = m
    return J


def inertia_from_parameters(p: np.ndarray) -> pin.Inertia:
    """A :class:`pinocchio.Inertia` from 10 standard parameters, a massless body included
    (``Inertia.FromDynamicParameters`` divides by the mass: a massless wheel with a spin
    inertia would be NaN): the centre of mass is ``h/m`` (0 if m = 0), the inertia about it
    ``I − m S(c)ᵀ S(c)``."""
    p = np.asarray(p, dtype=float)
    m, h = float(p[0]), p[1:4]
    ixx, ixy, iyy, ixz, iyz, izz = p[4:10]
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    c = h / m if m != 0.0 else np.zeros(3)
    Sc = pin.skew(c)
    Ic = inertia - m * Sc.T @ Sc
    return pin.Inertia(m, c, 0.5 * (Ic + Ic.T))  # symmetric to the last bit (Pinocchio checks)


@dataclass(frozen=True)
class ParameterLayout:
    """The columns of a reduced regressor: one entry per parameter (see the module docstring)."""

    names: tuple[str, ...]  #: parameter names, in column order
    units: tuple[str, ...]  #: their SI units
    kinds: tuple[str, ...]  #: "inertial", "armature", "viscous", "coulomb", "offset", "stiffness", "damping", "preload"
    nominal: np.ndarray  #: the loaded model's values (the URDF's inertias, armature, friction, springs)
    bodies: tuple[str, ...]  #: the link naming each body (10 inertial columns each, in order)

    @property
    def n(self) -> int:
        """Number of parameters (columns)."""
        return len(self.names)

    @property
    def n_inertial(self) -> int:
        """Number of inertial parameters (10 per body; they come first)."""
        return 10 * len(self.bodies)

    def index(self, name: str) -> int:
        """The column of parameter ``name``."""
        from ..exceptions import JointNotFoundError

        try:
            return self.names.index(name)
        except ValueError:
            raise JointNotFoundError(name, self.names, role="parameter") from None

    def body_parameters(self, pi: np.ndarray, k: int) -> np.ndarray:
        """Body ``k``'s 10 standard parameters taken from a full parameter vector ``pi``."""
        return np.asarray(pi, dtype=float)[10 * k : 10 * k + 10]
