r"""The results table: a CSV written one row at a time, and its JSON sidecar.

* :meth:`ResultsTable.create` writes the header (atomically) and opens the file for
  appending; :meth:`ResultsTable.append` writes one row, flushes it and ``fsync``\ s it, so
  a crash or Ctrl-C loses nothing finished.  Every row is one line (messages have their
  line breaks removed), floats are written with ``repr`` (they read back bit-exact).
* :meth:`ResultsTable.resume` reads an existing table: a torn last line (no newline: the
  process died mid-write) or any line that does not parse is dropped — those points run
  again — and the rest is rewritten atomically before appending resumes.  A header that
  is not the expected one raises :class:`~mmdyn.exceptions.SweepResumeError`.
* :func:`read_rows` parses a table into typed dicts (floats, ints, bools, None for empty).
* :func:`write_sidecar` / :func:`read_sidecar`: the JSON next to the table (spec, columns,
  versions), written atomically with :mod:`mmdyn.io`.
* :class:`FolderLock` (from :mod:`mmdyn.io`, where every writing command takes it through
  :class:`mmdyn.io.OutputFolder`): one writer per output folder (an exclusive ``flock`` on
  ``DIR/.mmdyn.lock``, released when the process ends, however it ends): a second sweep
  or ``--resume`` on a folder still being written is refused instead of duplicating rows.
"""

from __future__ import annotations

import csv
import io as _io
import json
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .. import io
from ..exceptions import SweepResumeError, TableRowError
from ..io import FolderLock

__all__ = [
    "ResultsTable",
    "FolderLock",
    "latest",
    "read_rows",
    "parse_value",
    "write_sidecar",
    "read_sidecar",
    "STRING_COLUMNS",
]

#: Columns kept as text; ``diverged`` is a bool, ``point``/``perturb_sample`` ints, the rest floats.
STRING_COLUMNS = frozenset({"key", "status", "message", "worker", "warnings"})
_INT_COLUMNS = frozenset({"point", "perturb_sample"})
_BOOL_COLUMNS = frozenset({"diverged"})


def _format(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        value = float(value)  # numpy's float64 is a float, but its repr is "np.float64(…)"
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else repr(value))
    if hasattr(value, "item"):  # numpy scalars
        return _format(value.item())
    return " ".join(str(value).split())


def parse_value(column: str, text: str) -> Any:
    """A cell back to its type (see :data:`STRING_COLUMNS`); a ``ValueError``
    (:class:`~mmdyn.exceptions.TableRowError` for a bool cell) for a cell that is not of it."""
    if column in STRING_COLUMNS:
        return text
    if text == "":
        return None
    if column in _BOOL_COLUMNS:
        if text not in ("True", "False"):
            raise TableRowError(f"column {column}: {text!r} is not True/False (the table writes one of the two)")
        return text == "True"
    if column in _INT_COLUMNS:
        return int(text)
    return float(text)


def _line(values: Iterable[str]) -> str:
    buf = _io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(list(values))
    return buf.getvalue()


def _parse_line(line: str, columns: list[str]) -> dict[str, Any]:
    cells = next(csv.reader([line]))
    if len(cells) != len(columns):
        raise TableRowError(f"{len(cells)} cells, expected {len(columns)} (one per header column)")
    row = {c: parse_value(c, v) for c, v in zip(columns, cells)}
    if row["point"] is None or row["status"] not in ("ok", "diverged", "failed"):
        raise TableRowError("no point id, or a status that is not ok/diverged/failed")
    return row


def read_rows(path: str | Path) -> tuple[list[str], list[dict[str, Any]], int]:
    """(header, rows that parse, number of lines dropped: torn or unreadable)."""
    data = Path(path).read_bytes().decode("utf-8", errors="replace")
    lines = data.split("\n")
    torn = lines.pop()  # "" if the file ends with a newline, else a torn last line
    dropped = 1 if torn else 0
    if not lines:
        return [], [], dropped
    header = next(csv.reader([lines[0]]))
    rows = []
    for line in lines[1:]:
        try:
            rows.append(_parse_line(line, header))
        except (ValueError, StopIteration, csv.Error):
            dropped += 1
    return header, rows, dropped


def latest(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per point key: the last one written (a retried point replaces its failure)."""
    by_key: dict[str, dict[str, Any]] = {}
    for r in rows:
        by_key.pop(r["key"], None)
        by_key[r["key"]] = dict(r)
    return sorted(by_key.values(), key=lambda r: r["point"])


class ResultsTable:
    """An append-only CSV of run rows (see the module docstring).

    ``rows`` holds every row of the table (read on resume, then appended); ``dropped`` the
    number of torn/unreadable lines removed on resume.
    """

    def __init__(self, path: Path, columns: list[str], rows: list[dict[str, Any]], dropped: int = 0) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        self.rows = rows
        self.dropped = dropped
        self._fh = io.open_append(self.path)  # never through a link

    @classmethod
    def create(cls, path: str | Path, columns: list[str]) -> ResultsTable:
        """A new table (replacing any file at ``path``) with just the header."""
        io.write_text(path, _line(columns))
        return cls(Path(path), columns, [])

    @classmethod
    def resume(cls, path: str | Path, columns: list[str]) -> ResultsTable:
        """An existing table, cleaned of torn/unreadable lines (rewritten atomically)."""
        path = Path(path)
        if not path.exists():
            return cls.create(path, columns)
        header, rows, dropped = read_rows(path)
        if header and header != list(columns):
            missing = [c for c in columns if c not in header]
            extra = [c for c in header if c not in columns]
            raise SweepResumeError(
                f"{path} has other columns than this sweep writes (missing {missing}, extra {extra}): it was written "
                f"by another sweep or mmdyn version; resume it with the same options, or use a new --out folder"
            )
        unique = list(latest(rows))
        dropped += len(rows) - len(unique)
        if dropped or not header:
            io.write_text(path, _line(columns) + "".join(_line(_format(r.get(c)) for c in columns) for r in unique))
        return cls(path, columns, unique, dropped)

    def append(self, row: Mapping[str, Any]) -> dict[str, Any]:
        """Write one row and make it durable (flush + fsync); returns it with every column
        (None where ``row`` has no value), as :func:`read_rows` would give it back."""
        unknown = set(row) - set(self.columns)
        if unknown:
            raise TableRowError(
                f"row has columns the table does not: {sorted(unknown)}; the table's columns are "
                f"fixed when it is created (ResultsTable.create(path, columns))"
            )
        full = {c: row.get(c, "" if c in STRING_COLUMNS else None) for c in self.columns}
        self._fh.write(_line(_format(full[c]) for c in self.columns))
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.rows.append(full)
        return full

    def done_keys(self, *, retry_failed: bool = False) -> set[str]:
        """Keys of the points already in the table (without the failed ones if ``retry_failed``)."""
        return {r["key"] for r in self.rows if not (retry_failed and r["status"] == "failed")}

    def close(self) -> None:
        """Close the file (the rows written are already on disk); idempotent."""
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> ResultsTable:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_sidecar(path: str | Path, payload: Mapping[str, Any]) -> Path:
    """The JSON sidecar, written atomically."""
    return io.write_json(path, dict(payload))


def read_sidecar(path: str | Path) -> dict[str, Any]:
    """The sidecar's JSON; :class:`SweepResumeError` if it cannot be read."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise SweepResumeError(
            f"cannot read the sweep's sidecar {path} ({exc}); it is written atomically, so "
            f"this is not an interrupted sweep: use a new --out folder"
        ) from None
