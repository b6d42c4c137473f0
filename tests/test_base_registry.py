"""The base-kind registry (issue 23, item 3): one class a kind, read by everything else.

``base=`` takes a name or an instance with its options; the registry's order is the order
of every listing; a kind registered here (a toy one) is loadable by name without touching
any other module; the URDF extension's ``type`` values are the registry's names.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mmdyn
import mmdyn.robot
from mmdyn import bases
from mmdyn.bases import kind as kind_module
from mmdyn.control.generic import HOLONOMIC_KINDS, LEADER_FOLLOWER_KINDS
from mmdyn.description.urdf import BASE_KIND_NAMES

from .helpers import random_states

SKID = Path(__file__).parent / "data" / "skid_arm.urdf"


def test_the_registry_lists_the_kinds_in_their_order():
    assert bases.names() == (
        "differential",
        "skid",
        "omni",
        "mecanum",
        "mecanum_o",
        "swedish",
        "planar",
        "steered",
        "swerve",
    )
    assert bases.names() == BASE_KIND_NAMES  # <mmdyn:base type=...> accepts exactly these
    assert tuple(mmdyn.robot.BASE_KINDS) == bases.names()
    assert set(HOLONOMIC_KINDS) == {"omni", "mecanum", "mecanum_o", "swedish", "planar"}
    assert LEADER_FOLLOWER_KINDS == ("differential", "skid")
    from mmdyn.reduction.wheels import PlanarBase

    assert bases.Planar.base_actuators == PlanarBase.ACTUATORS
    for k in bases.kinds():
        assert bases.kind_class(k.name) is k and all(bases.kind_class(a) is k for a in k.aliases)


def test_base_takes_an_instance_with_its_options():
    by_name = mmdyn.load(SKID, base="skid", icr_offset=0.05)
    by_instance = mmdyn.load(SKID, base=bases.Skid(icr_offset=0.05))
    assert by_instance.base_kind == "skid" and by_instance.base_type == bases.Skid(icr_offset=0.05)
    assert by_instance.base_map.icr_offset == 0.05
    for q, _eta in random_states(by_name, 3, seed=3):
        np.testing.assert_array_equal(by_instance.S(q), by_name.S(q))
    default = mmdyn.load(SKID, base="skid")
    assert default.base_map.icr_offset == 0.0
    assert not np.array_equal(default.S(q), by_name.S(q))  # the option has an effect


def test_an_instances_options_win_and_the_others_fill_in():
    made = bases.make(bases.Skid(icr_offset=0.2), icr_offset=0.1, velocity_frame=None)
    assert made == bases.Skid(icr_offset=0.2)
    made = bases.make(bases.Omni(), velocity_frame="body")
    assert made.velocity_frame == "body"
    robot = mmdyn.load("omni", base=bases.Omni(velocity_frame="body"))
    assert robot.base_map.frame == "body"
    with pytest.raises(mmdyn.BaseDetectionError, match="is not a base kind; use one of 'differential', 'skid'"):
        bases.make("tank")
    with pytest.raises(mmdyn.BaseDetectionError, match="icr_offset applies to skid-steered bases"):
        mmdyn.load("omni", base=bases.Omni(icr_offset=0.1))


def test_a_kind_registered_elsewhere_is_loadable_by_name(monkeypatch):
    """A new kind is one class: registered, it is a ``base=`` name, in the listings, in
    ``info``; no other module names it."""
    monkeypatch.setattr(kind_module, "_REGISTRY", dict(kind_module._REGISTRY))
    monkeypatch.setattr(kind_module, "_KINDS", list(kind_module._KINDS))

    @bases.register
    class Unicycle(bases.Differential):
        name = "unicycle_test"
        aliases = ()
        summary = "a differential base under another name"
        order = 50
        wheel_count = None

        def describe(self, base_map):
            return {**super().describe(base_map), "note": "registered by a test"}

    assert "unicycle_test" in bases.names() and bases.names()[-1] == "unicycle_test"
    robot = mmdyn.load("diff", base="unicycle_test")
    assert robot.base_kind == "unicycle_test" and isinstance(robot.base_type, Unicycle)
    assert robot.info()["base"]["note"] == "registered by a test"
    reference = mmdyn.load("diff")
    for q, _ in random_states(robot, 2, seed=1):
        np.testing.assert_array_equal(robot.S(q), reference.S(q))
    with pytest.raises(mmdyn.MmdynError, match="taken by"):

        @bases.register
        class Clash(bases.Differential):
            name = "skid"


def test_detection_reads_the_registry():
    assert bases.detect(2, "", "x", ["a", "b"])[0] is bases.Differential
    assert bases.detect(3, "", "x", ["a", "b", "c"])[0] is bases.Omni
    assert bases.detect(4, "front_mecanum_omni_wheel", "x", list("abcd"))[0] is bases.Mecanum  # mecanum first
    assert bases.detect(4, "front_omni_wheel", "x", list("abcd"))[0] is bases.Omni
    with pytest.raises(mmdyn.BaseDetectionError, match="does not say which kind"):
        bases.detect(4, "front_wheel", "x", list("abcd"))
    with pytest.raises(mmdyn.BaseDetectionError, match="cannot tell the base type from 1 wheel"):
        bases.detect(1, "", "x", ["a"])
