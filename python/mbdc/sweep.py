"""Sweeps from Python: the per-case table streamed as the cases finish.

`Model.sweep` starts the sweep on a thread of its own, which writes DIR/NAME.csv row by row
exactly as `mbdc sweep -o DIR` does (the same code); the rows are read back from that table
as they appear, so what Python sees is the command line's table, bit for bit (every number is
written with the shortest digits that read back to the same double).
"""

from __future__ import annotations

import os
import tempfile
import time
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np

from .diagnostics import Diagnostic, _parse

__all__ = ["Case", "Sweep", "SweepTable"]

#: How often a waiting reader looks at the table again [s].
_POLL_S = 0.02


def _split_header(cell: str) -> Tuple[str, str]:
    """`peak [N]` → (`peak`, `N`); a cell without a unit → (cell, ``)."""
    if cell.endswith("]") and " [" in cell:
        name, unit = cell[:-1].rsplit(" [", 1)
        return name, unit
    return cell, ""


def _number(cell: str) -> float:
    """A table cell: a number, or nan for an empty cell (a result the case did not give)."""
    return float(cell) if cell else float("nan")


class Case:
    """One case of a sweep, a row of its table: ``case`` (its id, from 1), ``name``,
    ``params`` (the swept values, SI) and ``results`` (by name, in the units of
    ``Sweep.units``; nan when not available), ``status`` (`ok`, or the diagnostic code the
    case failed with, e.g. `E0603`: then every result is nan). ``c["peak"]`` reads a parameter
    or a result by name."""

    def __init__(self, case: int, name: str, params: Dict[str, float], results: Dict[str, float], status: str):
        self.case = case
        self.name = name
        self.params = params
        self.results = results
        self.status = status

    @property
    def ok(self) -> bool:
        """The case gave its results."""
        return self.status == "ok"

    def __getitem__(self, key: str) -> float:
        if key in self.results:
            return self.results[key]
        if key in self.params:
            return self.params[key]
        raise KeyError(f"no parameter or result {key!r}; parameters: {', '.join(self.params)}; results: {', '.join(self.results)}")

    def __repr__(self) -> str:
        return f"mbdc.Case({self.case} {self.name!r}, {self.status})"


class SweepTable:
    """A sweep's whole table, as DIR/NAME.csv of `mbdc sweep`, in columns: ``t["case"]``
    (ids, int), ``t["name"]`` and ``t["status"]`` (lists of str: `ok` or the failed case's
    diagnostic code), each swept parameter and result by name (float arrays, nan where a case
    gave none); ``params`` and ``results`` list their names, ``units`` maps every column to
    its unit; ``failed`` lists the (case, name, code) of the cases that failed."""

    def __init__(self, header: List[str], rows: List[List[str]], params: int, results: int):
        names = [_split_header(h) for h in header]
        self.params: List[str] = [n for n, _ in names[2 : 2 + params]]
        self.results: List[str] = [n for n, _ in names[2 + params : 2 + params + results]]
        self.units: Dict[str, str] = {n: u for n, u in names[2 : 2 + params + results]}
        self._columns: Dict[str, Any] = {
            "case": np.array([int(r[0]) for r in rows], dtype=int),
            "name": [r[1] for r in rows],
            "status": [r[-1] for r in rows],
        }
        for k, n in enumerate(self.params + self.results):
            self._columns[n] = np.array([_number(r[2 + k]) for r in rows], dtype=float)

    @property
    def columns(self) -> List[str]:
        """Every column's name, in the table's order."""
        return ["case", "name"] + self.params + self.results + ["status"]

    @property
    def failed(self) -> List[Tuple[int, str, str]]:
        """The cases that failed: (case id, name, diagnostic code)."""
        return [(int(c), n, s) for c, n, s in zip(self._columns["case"], self._columns["name"], self._columns["status"]) if s != "ok"]

    def __getitem__(self, name: str):
        if name not in self._columns:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}")
        return self._columns[name]

    def __len__(self) -> int:
        return len(self._columns["case"])

    def to_pandas(self):
        """The table as a pandas DataFrame indexed by `case`, a column per swept parameter and
        result (their units in ``df.attrs["units"]``), then `name` and `status`. Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("SweepTable.to_pandas needs pandas: pip install pandas") from e
        data = {"name": self._columns["name"]}
        for n in self.params + self.results:
            data[n] = self._columns[n]
        data["status"] = self._columns["status"]
        df = pd.DataFrame(data, index=pd.Index(self._columns["case"], name="case"))
        df.attrs["units"] = dict(self.units)
        return df

    def __repr__(self) -> str:
        return f"mbdc.SweepTable({len(self)} cases: {', '.join(self.params)} → {', '.join(self.results)}; {len(self.failed)} failed)"


class Sweep:
    """A sweep that runs in the background (made by `Model.sweep`). Iterating over it yields
    each case's row (:class:`Case`) as soon as the case is in the table, in case order, while
    the others still run; :meth:`table` waits for the end and returns every row as columns.

        s = m.sweep("landings")
        for case in s:                      # as the cases finish
            print(case.case, case["peak_load"], case.status)
        df = s.table().to_pandas()          # the whole table

    The table and the other files of `mbdc sweep` (NAME.csv, NAME_envelope.csv, NAME.arrow)
    are in ``directory``: the one given as ``output``, or a temporary one removed with this
    object. ``cases`` is the number of cases; :meth:`wait` returns the summary lines and
    ``warnings`` then holds the first failed cases' diagnostics. Leaving a loop early does
    not stop the sweep: it runs to its end in the background.
    """

    def __init__(self, run: Any, layout: Tuple[int, int, int], scratch: Optional[tempfile.TemporaryDirectory]):
        self._run = run
        self.cases, self._params, self._results = layout
        self._scratch = scratch
        self.warnings: List[Diagnostic] = []
        self.summary: List[str] = []
        self.files: List[str] = []
        self._ended = False

    @property
    def directory(self) -> str:
        """Where the sweep writes its files."""
        return os.path.dirname(self.table_path)

    @property
    def table_path(self) -> str:
        """DIR/NAME.csv, the table as it grows."""
        return os.fspath(self._run.table)

    @property
    def done(self) -> bool:
        """Every case has run (or the sweep stopped with an error)."""
        return self._run.done()

    def wait(self) -> List[str]:
        """Waits for the sweep to end and returns its summary lines (what `mbdc sweep`
        prints); raises ModelError when it could not run."""
        if not self._ended:
            lines, warnings, files = self._run.wait()
            self.summary = list(lines)
            self.warnings = _parse(*warnings)
            self.files = [os.fspath(f) for f in files]
            self._ended = True
        return self.summary

    def _lines(self) -> Iterator[str]:
        """The table's complete lines, header first, as they are written; ends when the sweep
        has ended and every line is read (raising its error, if it had one)."""
        pos = 0
        pending = b""
        while True:
            # Whether it had ended is asked before reading, so the last read sees every row.
            ended = self._run.done()
            try:
                with open(self.table_path, "rb") as f:
                    f.seek(pos)
                    chunk = f.read()
            except FileNotFoundError:
                chunk = b""
            pos += len(chunk)
            pending += chunk
            *complete, pending = pending.split(b"\n")
            for line in complete:
                yield line.decode("utf-8")
            if ended and not chunk:
                self.wait()
                return
            if not chunk:
                time.sleep(_POLL_S)

    def _case(self, header: List[str], cells: List[str]) -> Case:
        p, r = self._params, self._results
        names = [_split_header(h)[0] for h in header]
        params = {names[2 + k]: _number(cells[2 + k]) for k in range(p)}
        results = {names[2 + p + k]: _number(cells[2 + p + k]) for k in range(r)}
        return Case(int(cells[0]), cells[1], params, results, cells[-1])

    def __iter__(self) -> Iterator[Case]:
        header: Optional[List[str]] = None
        for line in self._lines():
            cells = line.split(",")
            if header is None:
                header = cells
                continue
            yield self._case(header, cells)

    def table(self) -> SweepTable:
        """Waits for every case and returns the whole table."""
        self.wait()
        with open(self.table_path, "r", encoding="utf-8") as f:
            lines = f.read().splitlines()
        header = lines[0].split(",")
        return SweepTable(header, [line.split(",") for line in lines[1:]], self._params, self._results)

    def __repr__(self) -> str:
        state = "done" if self.done else "running"
        return f"mbdc.Sweep({self.cases} cases, {state}, table {self.table_path!r})"


def _start(inner: Any, name: Optional[str], output: Optional[os.PathLike], jobs: Optional[int], backend: str) -> Sweep:
    """Starts a sweep of the extension's model `inner` (see `Model.sweep`)."""
    scratch = None
    if output is None:
        scratch = tempfile.TemporaryDirectory(prefix="mbdc-sweep-")
        directory = scratch.name
    else:
        directory = os.fspath(output)
        os.makedirs(directory, exist_ok=True)
    run, layout = inner.sweep(name, directory, jobs, backend)
    return Sweep(run, layout, scratch)
