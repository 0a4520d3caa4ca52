"""mbdc for Python: load `.mbd` models, check them and run their analyses into numpy arrays.

    import mbdc
    m = mbdc.load("drop.mbd", set={"sink_rate": "3 m/s"})
    r = m.simulate("drop")
    r["tire.force"], r.time, r.units["tire.force"]

The models are compiled and solved by the same library as the `mbdc` command line, so a
simulation here gives the numbers of `mbdc sim`'s CSV file, bit for bit.
"""

from __future__ import annotations

import os
from typing import Dict, List, Mapping, Optional, Union

from . import _mbdc
from .diagnostics import Diagnostic, Label, ModelError, _parse
from .results import Campbell, Equilibrium, Floquet, LinearModel, Modes, Results
from .sweep import Case, Sweep, SweepTable, _start

__all__ = [
    "Analysis",
    "Campbell",
    "Case",
    "Diagnostic",
    "Equilibrium",
    "Floquet",
    "Label",
    "LinearModel",
    "Model",
    "ModelError",
    "Modes",
    "Results",
    "Sweep",
    "SweepTable",
    "load",
    "loads",
]

__version__ = _mbdc.__version__

Value = Union[str, int, float]


class Analysis:
    """An analysis of a file: its name, its kind (`simulate`, `equilibrium`, `modes`,
    `linearize`, `campbell`, `floquet`) and the model it runs on."""

    def __init__(self, name: str, kind: str, model: str):
        self.name = name
        self.kind = kind
        self.model = model

    def __repr__(self) -> str:
        return f"Analysis({self.kind} {self.name} on {self.model})"


def _sets(values: Optional[Mapping[str, Value]]) -> List[tuple]:
    """`set=` as (name, value expression) pairs, as `--set NAME=VALUE`: a string is an
    expression of the language (`"3 m/s"`, `"150 deg"`); a number is written as one (without
    a unit it is dimensionless, so a parameter with a unit needs the string form)."""
    out = []
    for name, value in (values or {}).items():
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise TypeError(f"set={{{name!r}: …}}: a value is a string such as '3 m/s' or a number, not {type(value).__name__}")
        out.append((str(name), value if isinstance(value, str) else repr(value)))
    return out


class Model:
    """A loaded model file, compiled once; each analysis runs on it with its own state.

    Made by :func:`load` or :func:`loads`. ``warnings`` lists the warnings of compiling it.
    """

    def __init__(self, inner: "_mbdc.Model"):
        self._inner = inner
        self.warnings: List[Diagnostic] = _parse(*inner.warnings())

    @property
    def file(self) -> str:
        """The file's name, as diagnostics name it."""
        return self._inner.file

    @property
    def analyses(self) -> List[Analysis]:
        """The file's analyses, in its order."""
        return [Analysis(n, k, m) for n, k, m in self._inner.analyses()]

    def check(self) -> List[Diagnostic]:
        """What `mbdc check` finds: errors and warnings, as objects (an empty list for a
        clean file). The analyses' set-ups are verified without running them. A model loaded
        from a file is read again (with the same `set=`), so an edited file is checked as it
        is now."""
        return _parse(*self._inner.check())

    def simulate(self, name: Optional[str] = None, *, backend: str = "interp") -> Results:
        """Runs the simulation `name` (or the file's only one). ``backend`` is `interp`,
        `cranelift` or `rustc`, as `mbdc sim --backend`; all give identical numbers.

        A run that stops early returns its samples up to the stop with ``status`` `partial`
        and the reason in ``error`` (and warns); a run that cannot start raises ModelError.
        """
        return Results(self._inner.simulate(name, backend))

    def equilibrium(self, name: Optional[str] = None) -> Equilibrium:
        """Solves the equilibrium analysis `name` (or the file's only one)."""
        return Equilibrium(self._inner.equilibrium(name))

    def linearize(self, name: Optional[str] = None) -> LinearModel:
        """Forms the linear model of the linearize analysis `name` (or the file's only one):
        A, B, C, D with the state, input and output names, about its operating point."""
        return LinearModel(self._inner.linearize(name))

    def campbell(self, name: Optional[str] = None) -> Campbell:
        """Runs the campbell analysis `name` (or the file's only one): the linear model at
        every rotor speed, its modes tracked by MAC, as `mbdc linearize` writes NAME.json."""
        return Campbell(self._inner.campbell(name))

    def floquet(self, name: Optional[str] = None) -> Floquet:
        """Runs the floquet analysis `name` (or the file's only one): the periodic orbit, the
        Floquet multipliers, frequencies and damping, and the multiblade model, as
        `mbdc linearize` writes NAME.json. (It can take minutes for a large rotor.)"""
        return Floquet(self._inner.floquet(name))

    def sweep(
        self,
        name: Optional[str] = None,
        *,
        output: Optional[Union[str, os.PathLike]] = None,
        jobs: Optional[int] = None,
        backend: str = "interp",
    ) -> Sweep:
        """Starts the sweep `name` (or the file's only one) in the background and returns at
        once: iterate over the result for each case's row as it finishes, or call
        ``.table()`` for the whole table (numpy columns, ``.to_pandas()``). It runs as
        `mbdc sweep -o OUTPUT --jobs JOBS --backend BACKEND`: the same table, bit for bit,
        written to ``output`` (a table already there is continued, as on the command line),
        or to a temporary directory when it is None. ``jobs``: threads (None: every core).
        A case that fails is a row whose ``status`` is its diagnostic code; the sweep goes on.
        """
        return _start(self._inner, name, output, jobs, backend)

    def modes(self, name: Optional[str] = None) -> Modes:
        """Computes the modes analysis `name` (or the file's only one): frequencies, damping
        ratios and mode shapes of a flexible body."""
        return Modes(self._inner.modes(name))

    def __repr__(self) -> str:
        names = ", ".join(a.name for a in self.analyses)
        return f"mbdc.Model({self.file!r}; analyses: {names or 'none'})"


def load(path: Union[str, os.PathLike], set: Optional[Mapping[str, Value]] = None) -> Model:
    """Reads and compiles a model file, as `mbdc sim FILE --set NAME=VALUE …` does.

    Raises ModelError (with the diagnostics as objects) when the file has errors or cannot be
    read.
    """
    return Model(_mbdc.load(os.fspath(path), _sets(set)))


def loads(text: str, name: str = "<string>", set: Optional[Mapping[str, Value]] = None) -> Model:
    """Compiles a model from its text; diagnostics name it `name`."""
    return Model(_mbdc.loads(text, name, _sets(set)))
