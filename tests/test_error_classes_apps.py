"""The applications' former bare built-in raises (issue 13) are mmdyn exceptions that are still
the built-in they replaced (``except ValueError`` / ``RuntimeError`` / ``NotImplementedError``
callers keep working), with messages that name the fix."""

from __future__ import annotations

import pytest

from mmdyn.exceptions import (
    ExecutorStateError,
    MmdynError,
    SweepError,
    TableRowError,
    UnsupportedOperationError,
)


def test_a_case_without_a_method_says_which(tmp_path):
    from mmdyn.cases.base import Case

    class Half(Case):
        name = "half"

    with pytest.raises(
        UnsupportedOperationError,
        match=r"case 'half' \(Half\) does not define metrics\(\); a Case "
        r"subclass must override it",
    ) as err:
        Half().metrics(None, None)
    assert isinstance(err.value, NotImplementedError)


def test_table_cells_and_rows(tmp_path):
    from mmdyn.sweep.table import ResultsTable, parse_value, read_rows

    with pytest.raises(TableRowError, match="column diverged: 'yes' is not True/False") as err:
        parse_value("diverged", "yes")
    assert isinstance(err.value, ValueError) and isinstance(err.value, SweepError)
    with ResultsTable.create(tmp_path / "t.csv", ["point", "key", "status"]) as t:
        with pytest.raises(
            TableRowError,
            match=r"row has columns the table does not: \['band'\]; the table's "
            r"columns are fixed when it is created",
        ) as err:
            t.append({"point": 0, "key": "k", "status": "ok", "band": 1.0})
        assert isinstance(err.value, ValueError)
        t.append({"point": 0, "key": "k", "status": "ok"})
    with open(tmp_path / "t.csv", "a", encoding="utf-8") as fh:
        fh.write("1,k1\n2,k2,nonsense\n3,k3,ok\n")  # too few cells; a bad status; a good row
    header, rows, dropped = read_rows(tmp_path / "t.csv")
    assert header == ["point", "key", "status"]
    assert [r["point"] for r in rows] == [0, 3] and dropped == 2


def test_dask_executor_outside_its_with_block():
    from mmdyn.sweep.execute import DaskExecutor

    pytest.importorskip("distributed")
    with pytest.raises(ExecutorStateError, match="outside its `with` block .* inside `with make_executor") as err:
        list(DaskExecutor(workers=1).imap_unordered(print, [(1,)]))
    assert isinstance(err.value, RuntimeError) and isinstance(err.value, MmdynError)
