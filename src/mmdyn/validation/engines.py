r"""A second physics engine: MuJoCo's mass matrix and bias forces against Pinocchio's.

MuJoCo reads the same URDF text (its URDF importer), with three root joints added to the
root link: slide x, slide y, hinge z, so its base velocities are **world-frame** rates
``(ẋ, ẏ, θ̇)``, whereas Pinocchio's planar joint uses the body twist.  mmdyn's
:func:`~mmdyn.conventions.world_mass_matrix` and :func:`~mmdyn.conventions.world_bias`
convert Pinocchio's ``M`` and ``nle`` to MuJoCo's coordinates; the comparison is then
``mj_fullM`` against ``M_w`` and ``qfrc_bias`` (``C(q, q̇) q̇ + G``) against ``h_w``, with
joints matched by name.

MuJoCo-specific settings (documented because they touch the model):

* Visual and collision geometry is dropped (M and the bias forces need only the
  inertials), so robots with meshes (TIAGo) load without their mesh files.
* ``fusestatic="false"`` keeps the fixed-joint links as welded bodies; ``discardvisual``.
* MuJoCo refuses moving bodies without mass; mmdyn's wheels are massless (both papers
  put the wheels' mass in the base), so the importer is given ``boundmass`` = 1e-9 kg
  (and ``boundinertia`` = 1e-12 kg·m² for the diff paper's inertia-free wheels).  The
  effect on M is below 1e-9, far under the comparison's tolerance.
* MuJoCo also checks the triangle inequality (``balanceinertia="false"``): it refuses
  the diff paper's Table 1 link inertias, exactly as mmdyn's own check does; those are
  compared with random physically valid parameters instead.
"""

from __future__ import annotations

from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from ..conventions import rotate_back, world_bias, world_mass_matrix
from ..exceptions import MissingDependencyError, MmdynError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["MujocoModel", "compare_with_mujoco"]

_COMPILER = (
    '<mujoco><compiler discardvisual="true" fusestatic="false" balanceinertia="false" '
    'boundmass="1e-9" boundinertia="1e-12" angle="radian"/></mujoco>'
)


def _import_mujoco() -> ModuleType:
    try:
        import mujoco
    except ImportError as exc:
        raise MissingDependencyError(
            f"the engine cross-check needs MuJoCo ({exc}): pip install 'mmdyn[validate]'"
        ) from None
    return mujoco


def _without_geometry(urdf: str) -> str:
    """The URDF without <visual>/<collision> (MuJoCo needs no meshes for M and bias forces)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    for el in list(root):
        if not isinstance(el.tag, str) or el.tag.startswith("{"):
            root.remove(el)  # mmdyn extension elements
    return ET.tostring(root, encoding="unicode")


class MujocoModel:
    """The robot's URDF in MuJoCo with a slide-x/slide-y/hinge-z root (world-frame rates)."""

    def __init__(self, robot: MobileManipulator) -> None:
        mujoco = _import_mujoco()
        urdf = _without_geometry(robot.description.urdf)
        start = urdf.index(">", urdf.index("<robot")) + 1
        spec = mujoco.MjSpec.from_string(urdf[:start] + _COMPILER + urdf[start:])
        root = spec.worldbody.first_body()
        root.add_joint(name="mmdyn_root_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        root.add_joint(name="mmdyn_root_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
        root.add_joint(name="mmdyn_root_theta", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
        try:
            self.model = spec.compile()
        except ValueError as exc:
            raise MmdynError(f"MuJoCo refuses {robot.name!r}: {' '.join(str(exc).split())}") from None
        self.model.opt.gravity[:] = robot.model.gravity.linear
        self.data = mujoco.MjData(self.model)
        self.robot = robot
        self._mujoco = mujoco
        m, pm = self.model, robot.model
        # MuJoCo dof index of each Pinocchio tree velocity index (world-frame rates for the base)
        dof = np.zeros(pm.nv, dtype=int)
        qadr = {}
        for k, name in enumerate(("mmdyn_root_x", "mmdyn_root_y", "mmdyn_root_theta")):
            j = m.joint(name).id
            dof[k] = m.jnt_dofadr[j]
            qadr[k] = m.jnt_qposadr[j]
        self._joints = []
        for jid in range(2, pm.njoints):
            name = pm.names[jid]
            j = m.joint(name).id
            dof[pm.idx_vs[jid]] = m.jnt_dofadr[j]
            self._joints.append((pm.idx_qs[jid], pm.nqs[jid], m.jnt_qposadr[j]))
        self._dof = dof
        self._root_q = qadr

    def terms(self, q: np.ndarray, qdot_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's (M, bias) in Pinocchio's velocity order with world-frame base rates."""
        mujoco, m, d = self._mujoco, self.model, self.data
        d.qpos[self._root_q[0]], d.qpos[self._root_q[1]] = q[0], q[1]
        d.qpos[self._root_q[2]] = np.arctan2(q[3], q[2])
        for iq, nq, adr in self._joints:
            d.qpos[adr] = np.arctan2(q[iq + 1], q[iq]) if nq == 2 else q[iq]
        d.qvel[self._dof] = qdot_world
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        idx = self._dof
        return M[np.ix_(idx, idx)], d.qfrc_bias[idx].copy()


def compare_with_mujoco(robot: MobileManipulator, n_states: int = 20, seed: int = 0) -> dict:
    """Worst relative differences of M and of the bias forces over random states."""
    mj = MujocoModel(robot)
    rng = np.random.default_rng(seed)
    errM = errh = scaleM = scaleh = 0.0
    for _ in range(n_states):
        q, _ = robot.random_state(rng)
        th = np.arctan2(q[3], q[2])
        qdot_w = rng.standard_normal(robot.nv)
        v = qdot_w.copy()
        v[0], v[1] = rotate_back(th, qdot_w[0], qdot_w[1])
        t = robot.full(q, v)
        M_pin, h_pin = world_mass_matrix(t.M, th), world_bias(t.M, t.nle, th, qdot_w)
        M_mj, h_mj = mj.terms(q, qdot_w)
        errM, scaleM = max(errM, np.abs(M_mj - M_pin).max()), max(scaleM, np.abs(M_pin).max())
        errh, scaleh = max(errh, np.abs(h_mj - h_pin).max()), max(scaleh, np.abs(h_pin).max())
    return {
        "robot": robot.name,
        "states": n_states,
        "M_max_abs_diff": errM,
        "M_max_rel_diff": errM / scaleM,
        "bias_max_abs_diff": errh,
        "bias_max_rel_diff": errh / scaleh,
    }
