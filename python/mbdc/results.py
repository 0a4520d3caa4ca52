"""The results of mbdc's analyses as numpy arrays with names and units."""

from __future__ import annotations

import json
import warnings
from typing import Any, Dict, List, Optional

import numpy as np

from .diagnostics import Diagnostic, _parse

__all__ = ["Campbell", "Equilibrium", "Floquet", "LinearModel", "Modes", "Results"]


class Results:
    """A simulation's recorded samples, as `mbdc sim` writes them to NAME.csv.

    ``time`` holds the sample times [s]; ``r["name"]`` one column's samples in its display
    unit (``r.units["name"]``); ``values`` all columns (samples × columns, in ``names``'
    order). ``status`` is `ok`, `partial` (stopped early: ``error`` says why) or `failed`.
    ``summary`` is the run's NAME.json as a dict (``params`` and ``param_units``: the
    parameters it ran with, in SI, and their units); ``events`` and ``impacts`` list the
    event firings and impacts of the run, ``report`` its ``report { … }`` (or None).
    """

    def __init__(self, raw: Dict[str, Any]):
        self.time: np.ndarray = raw["time"]
        self.values: np.ndarray = raw["values"]
        self.names: List[str] = list(raw["names"])
        self.units: Dict[str, str] = dict(zip(self.names, raw["units"]))
        self.units.setdefault("t", "s")
        self.status: str = raw["status"]
        err = _parse(*raw["error"]) if raw["error"] else []
        self.error: Optional[Diagnostic] = err[0] if err else None
        self.warnings: List[Diagnostic] = _parse(*raw["warnings"])
        self.summary: Dict[str, Any] = json.loads(raw["summary"])
        self.report: Optional[Dict[str, Any]] = json.loads(raw["report"]) if raw["report"] else None
        rep = _parse(*raw["report_error"]) if raw["report_error"] else []
        self.report_error: Optional[Diagnostic] = rep[0] if rep else None
        self._index = {n: i for i, n in enumerate(self.names)}
        if self.error is not None:
            warnings.warn(f"{self.summary.get('analysis')}: stopped early, partial results: {self.error}", RuntimeWarning, stacklevel=3)

    @property
    def ok(self) -> bool:
        """The run reached its end time (or an event's `stop`)."""
        return self.status == "ok"

    @property
    def params(self) -> Dict[str, float]:
        """The model's parameters as run, in SI (their units in ``param_units``)."""
        return _quantities(self.summary.get("params", []))

    @property
    def param_units(self) -> Dict[str, str]:
        """The SI unit of each parameter's declared dimension (`N/m`, `rad/s`, `1`)."""
        return _units(self.summary.get("params", []))

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Every firing of the events (`when … { … }`), in time order: `event`, `time` [s],
        `count`, and with `record` the recorded columns' `values` (display units)."""
        return self.summary.get("events", [])

    @property
    def impacts(self) -> List[Dict[str, Any]]:
        """The impacts at rigid stops and touch-downs, in time order: `time` [s], `element`,
        `impulse`, `approach` and `rebound` rates, `held` impulses."""
        return self.summary.get("impacts", [])

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.time
        i = self._index.get(name)
        if i is None:
            raise KeyError(f"no result column {name!r}; columns: {', '.join(self.names)}")
        return self.values[:, i]

    def __contains__(self, name: str) -> bool:
        return name == "t" or name in self._index

    def __len__(self) -> int:
        return len(self.time)

    def to_pandas(self):
        """The samples as a pandas DataFrame indexed by time `t` [s], one column per result
        column; ``df.attrs["units"]`` maps each column to its unit. Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Results.to_pandas needs pandas: pip install pandas") from e
        df = pd.DataFrame(self.values, columns=self.names, index=pd.Index(self.time, name="t"))
        df.attrs["units"] = {n: self.units[n] for n in self.names}
        return df

    def __repr__(self) -> str:
        return f"mbdc.Results({self.summary.get('analysis')!r}: {len(self)} samples of {len(self.names)} columns, {self.status})"


def _quantities(items: List[Dict[str, Any]]) -> Dict[str, float]:
    return {q["name"]: q["value"] for q in items}


def _units(items: List[Dict[str, Any]]) -> Dict[str, str]:
    return {q["name"]: q["unit"] for q in items}


class Equilibrium:
    """A solved equilibrium, as NAME.json of `mbdc sim`: ``coordinates``,
    ``constraint_forces``, ``spring_forces`` and ``outputs`` map names to values, with their
    units in ``units``; ``params`` the parameters solved with (SI, units in ``param_units``); ``stable``, ``iterations`` and ``residual`` (largest unbalanced load)."""

    def __init__(self, raw: Dict[str, Any]):
        r = json.loads(raw["report"])
        self.report: Dict[str, Any] = r
        self.analysis: str = r["analysis"]
        self.stable: bool = r["stable"]
        self.iterations: int = r["iterations"]
        self.residual: float = r["residual"]
        self.time: float = r["time"]
        self.params: Dict[str, float] = _quantities(r["params"])
        self.param_units: Dict[str, str] = _units(r["params"])
        self.coordinates = _quantities(r["coordinates"])
        self.constraint_forces = _quantities(r["constraint_forces"])
        self.spring_forces = _quantities(r["spring_forces"])
        self.outputs = _quantities(r["outputs"])
        self.units: Dict[str, str] = {}
        for group in ("coordinates", "constraint_forces", "spring_forces", "outputs"):
            self.units.update(_units(r[group]))

    def __repr__(self) -> str:
        return f"mbdc.Equilibrium({self.analysis!r}: {'stable' if self.stable else 'unstable'}, {self.iterations} iterations)"


class LinearModel:
    """The linear model ẋ = A x + B w, y = C x + D w about an operating point, with
    M δẍ + C δẋ + K δx = F w (``mass``, ``damping``, ``stiffness``, ``input_forces``).

    ``states``, ``inputs`` and ``outputs`` name the rows and columns (their units in
    ``state_units``, ``input_units``, ``output_units``); ``operating_point`` maps every
    coordinate and speed to its value there, at time ``time`` [s]. ``eigenvalues`` [1/s] and
    ``modes`` (natural and damped frequencies [Hz], damping ratios, shapes) are those of A.
    """

    def __init__(self, raw: Dict[str, Any]):
        r = json.loads(raw["report"])
        self.report: Dict[str, Any] = r
        self.analysis: str = r["analysis"]
        self.A: np.ndarray = raw["a"]
        self.B: np.ndarray = raw["b"]
        self.C: np.ndarray = raw["c"]
        self.D: np.ndarray = raw["d"]
        self.mass: np.ndarray = raw["mass"]
        self.damping: np.ndarray = raw["damping"]
        self.stiffness: np.ndarray = raw["stiffness"]
        self.input_forces: np.ndarray = raw["input_forces"]
        self.states: List[str] = [s["name"] for s in r["states"]]
        self.state_units: List[str] = [s["unit"] for s in r["states"]]
        self.coordinates: List[str] = [s["name"] for s in r["coordinates"]]
        self.inputs: List[str] = [s["name"] for s in r["inputs"]]
        self.input_units: List[str] = [s["unit"] for s in r["inputs"]]
        self.outputs: List[str] = [s["name"] for s in r["outputs"]]
        self.output_units: List[str] = [s["unit"] for s in r["outputs"]]
        self.time: float = r["time"]
        self.operating_point: Dict[str, float] = {n: v for n, v in r["operating_point"]}
        self.residual: float = r["residual"]
        self.modes: List[Dict[str, Any]] = r["modes"]
        self.eigenvalues: np.ndarray = np.array([complex(m["real"], m["imag"]) for m in r["modes"]])

    def __repr__(self) -> str:
        return f"mbdc.LinearModel({self.analysis!r}: {len(self.states)} states, {len(self.inputs)} inputs, {len(self.outputs)} outputs)"


class Modes:
    """The modes of a flexible body: ``frequencies`` [Hz], ``omega`` [rad/s], ``damping``
    (modal damping ratios; nan for the modes of a rotating structure, which have none) and
    ``shapes`` (modes × nodes × degrees of freedom per node, mass-normalised; per node ux, uy,
    rz in a plane or ux, uy, uz, rx, ry, rz in space) at the nodes ``node_positions`` [m]."""

    def __init__(self, raw: Dict[str, Any]):
        r = json.loads(raw["report"])
        self.report: Dict[str, Any] = r
        self.analysis: str = r["analysis"]
        self.body: str = r["body"]
        modes = r["modes"]
        self.frequencies = np.array([m["frequency_hz"] for m in modes], dtype=float)
        self.omega = np.array([m["omega_rad_s"] for m in modes], dtype=float)
        self.damping = np.array([np.nan if m["damping_ratio"] is None else m["damping_ratio"] for m in modes], dtype=float)
        self.node_positions: np.ndarray = raw["node_positions"]
        self.node_numbers: List[int] = list(raw["node_numbers"])
        p = r["dofs_per_node"]
        shapes = raw["shapes"]
        self.shapes: np.ndarray = shapes.reshape(shapes.shape[0], -1, p) if shapes.size else shapes.reshape(0, len(self.node_numbers), p)

    def __repr__(self) -> str:
        return f"mbdc.Modes({self.analysis!r}: {len(self.frequencies)} modes of {self.body})"


def _floats(values: List[Any]) -> np.ndarray:
    """A JSON list of numbers as a float array (null, which serde writes for a value that is
    not a number, as nan)."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


class Campbell:
    """A Campbell diagram, as NAME.json of `mbdc linearize`: the linear model's modes over the
    rotor speeds, each followed from speed to speed by the modal assurance criterion.

    ``speeds`` are the values of the swept parameter ``param`` in ``unit`` (``speeds_rpm`` the
    same as rotor speeds [rpm] when the parameter is a rotation rate, else None);
    ``frequencies`` [Hz] and ``damping`` [1] are modes × speeds; ``labels`` name each mode as
    the plot's legend does (its dominant body and coordinate, its share of the kinetic
    energy, collective or cyclic for blades), with ``groups``, ``coordinates``,
    ``energy_shares`` and ``blade_motion`` the parts; ``blades`` the rotor's blade count.
    """

    def __init__(self, raw: Dict[str, Any]):
        r = json.loads(raw["report"])
        self.report: Dict[str, Any] = r
        self.analysis: str = r["analysis"]
        self.model: str = r["model"]
        self.param: str = r["param"]
        self.unit: str = r["unit"]
        self.speeds: np.ndarray = _floats(r["speeds"])
        self.speeds_rpm: Optional[np.ndarray] = None if r["speeds_rpm"] is None else _floats(r["speeds_rpm"])
        modes = r["modes"]
        n = len(self.speeds)
        self.frequencies: np.ndarray = np.array([_floats(m["frequency_hz"]) for m in modes]).reshape(len(modes), n)
        self.damping: np.ndarray = np.array([_floats(m["damping_ratio"]) for m in modes]).reshape(len(modes), n)
        self.labels: List[str] = [m["label"] for m in modes]
        self.groups: List[str] = [m["group"] for m in modes]
        self.coordinates: List[str] = [m["coordinate"] for m in modes]
        self.energy_shares: np.ndarray = _floats([m["energy_share"] for m in modes])
        self.blade_motion: List[Optional[str]] = [m["blades"] for m in modes]
        self.blades: Optional[int] = r["blades"]

    def to_pandas(self):
        """The diagram as a pandas DataFrame indexed by speed (``param`` in ``unit``), a column
        per mode of frequency [Hz] and one of damping ratio, as NAME.csv (`mode1 f [Hz]`,
        `mode1 zeta [1]`, …); ``df.attrs["labels"]`` maps `modeK` to its label. Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Campbell.to_pandas needs pandas: pip install pandas") from e
        columns = {}
        for k in range(len(self.labels)):
            columns[f"mode{k + 1} f [Hz]"] = self.frequencies[k]
            columns[f"mode{k + 1} zeta [1]"] = self.damping[k]
        df = pd.DataFrame(columns, index=pd.Index(self.speeds, name=f"{self.param} [{self.unit}]"))
        df.attrs["labels"] = {f"mode{k + 1}": label for k, label in enumerate(self.labels)}
        return df

    def __repr__(self) -> str:
        return f"mbdc.Campbell({self.analysis!r}: {len(self.labels)} modes at {len(self.speeds)} speeds of {self.param})"


class Floquet:
    """A Floquet analysis, as NAME.json of `mbdc linearize`: the periodic orbit found by
    shooting, the monodromy matrix Φ(T) and the Floquet modes (one per multiplier with
    Im μ ≥ 0, sorted by frequency).

    Per mode: ``multipliers`` μ (complex), ``moduli`` |μ| (> 1: unstable), ``growth_rates``
    Re λ = ln|μ|/T [1/s], ``frequencies`` [Hz] resolved by the mode's harmonic content
    (``harmonics``; ``principal_frequencies`` [Hz] are arg μ/(2πT), defined only up to
    multiples of the rotor frequency), ``damping`` −Re λ/|λ| [1], ``shapes`` (modes ×
    coordinates, complex, at t = 0). ``period`` [s], ``rotor_speed`` [rad/s] (or None),
    ``iterations`` and ``orbit_residual`` of the shooting, ``orbit_start`` (every coordinate
    and speed), ``states`` and ``coordinates`` (names; units in ``state_units``),
    ``monodromy``; ``mbc`` the multiblade model (its ``a``, ``coordinates``, ``variation`` and
    ``modes`` with ``frequencies`` [Hz] and ``damping``) or None.
    """

    def __init__(self, raw: Dict[str, Any]):
        r = json.loads(raw["report"])
        self.report: Dict[str, Any] = r
        self.analysis: str = r["analysis"]
        self.model: str = r["model"]
        self.period: float = r["period"]
        self.rotor_speed: Optional[float] = r["rotor_speed"]
        self.iterations: int = r["iterations"]
        self.orbit_residual: float = r["orbit_residual"]
        self.orbit_start: Dict[str, float] = {n: v for n, v in r["orbit_start"]}
        self.coordinates: List[str] = [s["name"] for s in r["coordinates"]]
        self.states: List[str] = [s["name"] for s in r["states"]]
        self.state_units: List[str] = [s["unit"] for s in r["states"]]
        ns = len(self.states)
        self.monodromy: np.ndarray = np.array(r["monodromy"], dtype=float).reshape(ns, ns)
        modes = r["modes"]
        self.modes: List[Dict[str, Any]] = modes
        self.multipliers: np.ndarray = np.array([complex(*m["multiplier"]) for m in modes], dtype=complex)
        self.moduli: np.ndarray = _floats([m["modulus"] for m in modes])
        self.growth_rates: np.ndarray = _floats([m["growth_rate"] for m in modes])
        self.frequencies: np.ndarray = _floats([m["frequency_hz"] for m in modes])
        self.principal_frequencies: np.ndarray = _floats([m["principal_frequency_hz"] for m in modes])
        self.harmonics: np.ndarray = np.array([m["harmonic"] for m in modes], dtype=int)
        self.damping: np.ndarray = _floats([m["damping_ratio"] for m in modes])
        nc = len(self.coordinates)
        self.shapes: np.ndarray = np.array([[complex(*x) for x in m["shape"]] for m in modes], dtype=complex).reshape(len(modes), nc)
        self.times: np.ndarray = _floats(r["times"])
        self.mbc: Optional[Dict[str, Any]] = None
        if r["mbc"] is not None:
            m = r["mbc"]
            self.mbc = {
                "coordinates": [s["name"] for s in m["coordinates"]],
                "a": np.array(m["a"], dtype=float).reshape(len(m["coordinates"]), len(m["coordinates"])),
                "variation": m["variation"],
                "modes": m["modes"],
                "frequencies": _floats([e["natural_frequency_hz"] for e in m["modes"]]),
                "damping": _floats([e["damping_ratio"] for e in m["modes"]]),
            }

    @property
    def stable(self) -> bool:
        """Every multiplier inside or on the unit circle (to 1e-9)."""
        return bool(np.all(self.moduli <= 1.0 + 1e-9))

    def __repr__(self) -> str:
        return f"mbdc.Floquet({self.analysis!r}: {len(self.modes)} modes over T = {self.period} s, {self.iterations} shooting iterations)"
