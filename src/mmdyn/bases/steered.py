r"""Steered standard wheels with zero offset: Campion's (1,1) and (1,2) bases.

A **steered wheel** is a standard wheel (continuous spin joint, horizontal axle) hanging
from a **steer joint** (revolute or continuous, vertical axis) on the base body, the steer
axis through the wheel centre and its contact point (zero offset).  The steering angle β is
a configuration variable driven by its own motor; turning it does not move the contact
point.  With the base twist ``t = [v_x, v_y, ω]`` (body frame), ``perp(x) = ẑ × x`` and a
wheel at ``p`` (base plane) heading ``d(β) = R_z(σβ) d₀`` (``d₀``: its rolling direction at
β = 0, σ = ±1 the steer axis' direction), rolling without slip is

.. math:: [I_2 \;\; \mathrm{perp}(p)]\, t = r\,\dot φ\; d(β)

(rolling along ``d``, no slip along ``n = perp(d)``).  Two kinds (``docs/base-kinds.md``):

* :class:`Steered` (``base="steered"``, Campion (1,1)): one fixed axle (≥ 1 standard wheels on
  the base body, coaxial) and **one** steered wheel (a tricycle, or a car as a bicycle).
  ``η_b = [u, β̇]``: ``u`` the steered wheel's rolling speed (m/s along ``d(β)``), β̇ its
  steering rate.  With the fixed axle's lateral direction ``n_r`` the twist solves
  ``Q t = [u d(β); 0]``, ``Q = [[I_2, perp(p_s)], [n_rᵀ, n_r·perp(p_r)]]``: Q is constant
  and ``det Q = ±L`` (the steered wheel's distance from the axle line), so **S is smooth and
  full rank for every β** (at β = ±90° the base turns about the axle point under the wheel).
* :class:`Swerve` (``base="swerve"``, Campion (1,2)): N ≥ 2 steered wheels and no fixed one.
  The ICR is parametrised from the **reference wheel** a (the first steered wheel): its
  heading β_a and the curvature κ of its path (``ω = κ u``).  ``η_b = [u, β̇_a, κ̇]``; every
  wheel's contact velocity is ``u g_k``, ``g_k = d_a + κ perp(p_k − p_a)``; wheel k's steering
  angle is coordinated at the configuration level (``d_k ∥ g_k``: every axle through the
  ICR), its rate ``β̇_k = σ_k (σ_a (g_k·d_a) β̇_a + (g_k·r_k) κ̇)/|g_k|²``.  κ is read from
  q as the least-squares solution of the other wheels' ``d_k × g_k = 0``;
  :meth:`SteeredBase.close` projects the other steering angles onto the coordinated ones
  (``robot.close(q)``).  **Singular** where the ICR is at a steered wheel's contact point
  (``g_k = 0``: that wheel's steering angle is undefined; at wheel a, κ = ∞) — the
  mechanism's own singularity, no other.

S depends on the steering angles, so the compiled path (:func:`~mmdyn.reduction.form.fast_form`)
declines and the plain (numpy) reduced dynamics run.  Ṡ is the exact derivative of S along
``v = S η`` by complex-step differentiation of S(β) (no subtraction, exact to rounding);
∂S/∂q and ∂(Ṡη)/∂q come from :mod:`mmdyn.reduction.derivatives`' finite differences.

Torque allocation: the wheels' and the steer motors' torques act through ``P = Sᵀ B``;
with N > 2 steer motors for two steering rates (and several wheel motors for ``u``) the
coordination's reaction is an ideal constraint: torques along the null space of P fight
each other and do no work; a law allocates the reduced force by ``τ = P⁺ f`` (minimum norm).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ..exceptions import BaseDetectionError
from .kind import BaseKind, register

if TYPE_CHECKING:
    from ..reduction.steered import SteeredBase

__all__ = ["Steered", "Swerve"]


class _SteeredKind(BaseKind):
    """What the two steered kinds share: the steer joints as wheel mounts and the map."""

    law = "steered"
    mode = ""

    def wheel_mounts(self, model: Any) -> tuple[int, ...]:
        """The steer joints (:func:`~mmdyn.reduction.steered.steer_mounts`): the wheels under
        them are the base's too."""
        from ..reduction.steered import steer_mounts

        return steer_mounts(model)

    def velocity_map(self, wheels: Sequence[Any], spec: Any = None, *, model: Any = None) -> SteeredBase:
        """The :class:`SteeredBase` of ``wheels`` (the model tells which hang from steer joints)."""
        if self.velocity_frame not in (None, "body"):
            raise BaseDetectionError(
                f"base_velocity={self.velocity_frame!r}: a {self.name} base's reduced velocities are "
                f"{self.summary.split('η_b = ')[-1]}; base_velocity applies to the holonomic bases"
            )
        if self.roller_angle_deg is not None or (spec is not None and spec.roller_angles_deg):
            raise BaseDetectionError(
                f"roller_angle_deg applies to Swedish wheels (base='swedish', 'mecanum'); this base is {self.name!r}"
            )
        if self.icr_offset is not None or (spec is not None and spec.icr_offset is not None):
            raise BaseDetectionError(
                f"icr_offset applies to skid-steered bases (base='skid'); this base is {self.name!r}"
            )
        if model is None:
            raise BaseDetectionError(
                f"base={self.name!r}: its velocity map needs the model (velocity_map(..., model=))"
            )
        from ..reduction.steered import SteeredBase, steered_wheels

        fixed, steered = steered_wheels(model, wheels)
        if not steered:
            raise BaseDetectionError(
                f"base={self.name!r}: none of the wheels {[w.joint for w in wheels]} hangs from a steer joint (a "
                f"vertical revolute joint on the base body through the wheel centre); use another kind "
                f"(base='diff', 'skid', ...)"
            )
        if self.mode == "1,2" and fixed:
            raise BaseDetectionError(
                f"base='swerve' takes steered wheels only; {[w.joint for w in fixed]} are fixed wheels: "
                f"with one fixed axle and one steered wheel use base='steered'"
            )
        if self.mode == "1,1" and not fixed:
            raise BaseDetectionError(
                f"base='steered' needs a fixed axle besides the steered wheel {[s.wheel.joint for s in steered]}; "
                f"a base of steered wheels only is base='swerve'"
            )
        return SteeredBase(fixed, steered)

    def wheel_role(self, base_map: Any, joint: str) -> str:
        """A fixed or a steered wheel, or a steer joint."""
        for s in base_map.steered:
            if s.steer == joint:
                if base_map.mode == "1,1" or s is base_map.steered[0]:
                    return "steer joint, driven by its motor (its rate is an η entry)"
                return "steer joint, driven by its motor (coordinated: its axle through the ICR, follows η)"
            if s.wheel.joint == joint:
                return f"steered wheel under {s.steer!r} (rolls without slip; zero offset)"
        return "fixed-axle wheel (rolls without slip, no side slip)"

    def describe(self, base_map: Any) -> dict[str, Any]:
        """Campion's type, the steer joints, η_b and where S is singular."""
        out: dict[str, Any] = {"campion_type": f"({base_map.mode})", "steer_joints": list(base_map.steer_joints)}
        if base_map.mode == "1,1":
            out["wheelbase_m"] = base_map.wheelbase
            out["singular"] = "nowhere (S is smooth and full rank for every steering angle)"
        else:
            out["reference_wheel"] = base_map.reference
            out["singular"] = "the ICR at a steered wheel's contact point (κ = ∞ at the reference wheel)"
        return out


@register
class Steered(_SteeredKind):
    """Campion (1,1): one fixed axle and one zero-offset steered wheel (a tricycle; a car as
    a bicycle); η_b = [u, β̇] (the steered wheel's rolling speed, its steering rate)."""

    name = "steered"
    aliases = ("tricycle", "bicycle")
    summary = "a fixed axle and one zero-offset steered wheel (Campion (1,1), tricycle/bicycle); η_b = [u, β̇]"
    order = 7
    mode = "1,1"


@register
class Swerve(_SteeredKind):
    """Campion (1,2): two or more zero-offset steered wheels, coordinated through one ICR;
    η_b = [u, β̇_a, κ̇] (the reference wheel's rolling speed and steering rate, the rate of its
    path curvature)."""

    name = "swerve"
    aliases = ("steered_12",)
    summary = "2+ zero-offset steered wheels through one ICR (Campion (1,2)); η_b = [u, β̇_a, κ̇]"
    order = 8
    mode = "1,2"
