"""Pinocchio models from descriptions.

The URDF's root link is attached to the world by a Pinocchio planar joint
(``JointModelPlanar``): configuration ``[x, y, cos θ, sin θ]`` (world frame), velocity
``[v_x, v_y, ω]`` in the **base (body) frame**.  The world-frame rates follow as
``ẋ = cos θ v_x - sin θ v_y``, ``ẏ = sin θ v_x + cos θ v_y``, ``θ̇ = ω`` (see
:mod:`mmdyn.conventions`).
"""

from __future__ import annotations

import sys

import numpy as np
import pinocchio as pin

from ..exceptions import DescriptionError
from .urdf import Description, captured_stderr

__all__ = ["build_model", "build_geometry"]


def build_model(desc: Description) -> pin.Model:
    """The Pinocchio model of ``desc`` with a planar root joint; errors name the file."""
    failure: Exception | None = None
    with captured_stderr() as err:
        try:
            model = pin.buildModelFromXML(desc.urdf, pin.JointModelPlanar())
        except (ValueError, RuntimeError) as exc:
            failure = exc
    text = err["text"].strip()
    if failure is not None:
        details = " | ".join(
            line.strip() for line in text.splitlines() if line.strip() and not line.strip().startswith("at line")
        )
        raise DescriptionError(
            f"{desc.source}: Pinocchio cannot build a model from this URDF: {failure}"
            + (f" (urdfdom: {details})" if details else "")
        ) from None
    if text:  # warnings of a successful parse: pass them on
        print(text, file=sys.stderr)
    model.name = desc.name
    params = desc.params or {}
    if "gravity" in params:
        model.gravity.linear = np.array([0.0, 0.0, -float(params["gravity"])])
    return model


def build_geometry(desc: Description, model: pin.Model, kind: str = "visual") -> pin.GeometryModel:
    """Visual or collision geometry of ``desc`` (meshes resolved in its package dirs)."""
    gtype = {"visual": pin.GeometryType.VISUAL, "collision": pin.GeometryType.COLLISION}[kind]
    failure: Exception | None = None
    with captured_stderr() as err:
        try:
            geom = pin.buildGeomFromUrdfString(model, desc.urdf, gtype, package_dirs=list(desc.package_dirs))
        except (ValueError, RuntimeError) as exc:
            failure = exc
    if failure is not None:
        raise DescriptionError(
            f"{desc.source}: cannot load its {kind} geometry: {failure} {err['text'].strip()}"
        ) from None
    return geom
