"""Load options as one object (issue 23, item 6): ``mmdyn.load(robot, LoadOptions(...))``
and keywords are the same load; an unknown option is one clear error; a built-in's own
defaults fill only what is not given."""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn import LoadOptions
from mmdyn.exceptions import InvalidArgumentError

from .helpers import random_states


def test_an_options_object_and_keywords_load_the_same_robot():
    opts = LoadOptions(casters="lock", wheel_radius=0.1)
    a = mmdyn.load("tiago_dual", opts)
    b = mmdyn.load("tiago_dual", casters="lock", wheel_radius=0.1)
    c = mmdyn.load("tiago_dual", LoadOptions(casters="rolling"), casters="lock", wheel_radius=0.1)  # keywords win
    assert a.info() == b.info() == c.info()
    assert a.casters == () and a.wheels[0].radius == 0.1
    assert mmdyn.load("tiago_dual").casters != ()  # the options had an effect
    for q, eta in random_states(a, 2, seed=5):
        np.testing.assert_array_equal(a.eta_dot(q, eta, np.zeros(a.nu)), b.eta_dot(q, eta, np.zeros(b.nu)))


def test_unknown_options_are_named_with_the_closest():
    with pytest.raises(InvalidArgumentError, match=r"no option 'castors'\. Did you mean 'casters'\?"):
        mmdyn.load("diff", castors="lock")
    with pytest.raises(InvalidArgumentError, match="Its options: params, base,"):
        LoadOptions().replace(nothing_like_it=1)


def test_a_builtins_defaults_fill_only_what_is_not_given():
    assert mmdyn.load("tiago_pro").base_kind == "mecanum"
    assert mmdyn.load("tiago_pro", LoadOptions(base="mecanum_o")).base_kind == "mecanum_o"
    assert mmdyn.load("tiago_pro", base="mecanum_o").base_kind == "mecanum_o"
    assert LoadOptions(base="skid").with_defaults({"base": "mecanum"}).base == "skid"
    assert LoadOptions().with_defaults({"base": "mecanum"}).base == "mecanum"


def test_the_options_split_into_description_and_assembly():
    opts = LoadOptions(trusted=True, casters="lock", icr_offset=0.1)
    assert opts.description_options()["trusted"] is True and "casters" not in opts.description_options()
    assembly = opts.assembly_options()
    assert assembly["casters"] == "lock" and assembly["icr_offset"] == 0.1 and "trusted" not in assembly
    assert LoadOptions().assembly_options()["suspension"] == "lock"  # the documented defaults
    assert LoadOptions().assembly_options()["casters"] == "rolling"
    from mmdyn.options import INPUT_FIELDS  # what load() applies itself (a Pinocchio model's geometry, ...)

    assert set(opts.description_options()) | set(assembly) | set(INPUT_FIELDS) == set(LoadOptions.names())
