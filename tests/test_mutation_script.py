"""scripts/mutation.py stays runnable: every mutant's source text occurs exactly once in the
file it edits (the script refuses to run otherwise), names are unique, and each names test
files that exist.  Seven of its mutants had silently gone stale across refactors of the laws,
the reduction and the memo before this test existed."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("mmdyn_mutation_script", ROOT / "scripts" / "mutation.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_every_mutant_applies_once_and_names_existing_tests():
    script = _script()
    names = [m.name for m in script.MUTANTS]
    assert len(names) == len(set(names))
    for m in script.MUTANTS:
        script.check(m)  # raises SystemExit naming the mutant whose text moved on
        for t in m.tests:
            assert (ROOT / "tests" / t).is_file(), (m.name, t)


def test_a_stale_mutant_is_refused(tmp_path):
    script = _script()
    stale = script.Mutant("stale", "fast/reduced.py", (("no such source text", "x"),), ("test_perf.py",), "stale")
    with pytest.raises(SystemExit, match="stale.*occurs 0 times"):
        script.check(stale)


def test_a_sample_is_seeded_and_of_the_size_asked(capsys):
    script = _script()
    a, b = script.sample(script.MUTANTS, 5, 3), script.sample(script.MUTANTS, 5, 3)
    assert [m.name for m in a] == [m.name for m in b] and len(a) == 5
    assert [m.name for m in script.sample(script.MUTANTS, 5, 4)] != [m.name for m in a]
    assert script.sample(script.MUTANTS, 10_000, 0) == script.MUTANTS
    assert script.main(["--list", "--sample", "3", "--seed", "1"]) == 0
    assert capsys.readouterr().out.strip().endswith("3 mutants")
    with pytest.raises(SystemExit):
        script.main(["--list", "--sample", "0"])
