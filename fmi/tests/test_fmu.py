"""FMUs written by `mbdc fmu`, run by fmpy (an independent FMI 3.0 importer), against the
results `mbdc sim` writes for the same analysis.

Each communication step of an FMU restarts the analysis' integrator at the communication
point (docs/fmi.md), so an FMU run and the `mbdc sim` run are two integrations of the same
equations with the same tolerances; they agree to the integrators' global error, which is
what each tolerance below is derived from.
"""

import csv
import os
import pathlib
import shutil
import subprocess

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
HERE = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def mbdc():
    """The `mbdc` command line ($MBDC_BIN, else target/debug/mbdc); the FMU library
    (libmbdc_fmi) must be built beside it, or named in $MBDC_FMI_LIB."""
    for c in [os.environ.get("MBDC_BIN"), str(REPO / "target" / "debug" / "mbdc"), shutil.which("mbdc")]:
        if c and os.access(c, os.X_OK):
            return c
    pytest.fail("the mbdc command line is not built: run `cargo build -p mbdc -p mbdc-fmi` (or set MBDC_BIN)")


def run(mbdc, *args):
    out = subprocess.run([mbdc, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out


def build_fmu(mbdc, model, analysis, tmp_path, *extra):
    fmu = tmp_path / f"{analysis}.fmu"
    run(mbdc, "fmu", model, "--analysis", analysis, "-o", fmu, *extra)
    # The modelDescription.xml against the FMI 3.0 schema, and fmpy's own checks.
    assert validate_fmu(str(fmu)) == []
    return str(fmu)


def sim_csv(mbdc, model, analysis, tmp_path, *extra):
    """The columns of `mbdc sim`'s CSV file by name (the unit stripped from the header)."""
    out = tmp_path / "sim"
    run(mbdc, "sim", model, "--analysis", analysis, "-o", out, "-q", *extra)
    with open(out / f"{analysis}.csv") as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    data = np.array(rows[1:], dtype=float)
    return {n: data[:, k] for k, n in enumerate(names)}


def at_times(result, sim):
    """The FMU's samples at the times of the `mbdc sim` samples (both on the same grid)."""
    idx = np.argmin(np.abs(sim["t"][:, None] - result["time"][None, :]), axis=0)
    assert np.allclose(sim["t"][idx], result["time"], rtol=0, atol=1e-9)
    return idx


def test_pendulum_reproduces_mbdc_sim(mbdc, tmp_path):
    model = MODELS / "benchmarks" / "pendulum.mbd"
    result = fmpy.simulate_fmu(build_fmu(mbdc, model, "swing", tmp_path))
    sim = sim_csv(mbdc, model, "swing", tmp_path)
    # DefaultExperiment: stopTime = duration (10 s), stepSize = the output interval (10 ms).
    assert result["time"][-1] == pytest.approx(10.0) and len(result) == 1001
    idx = at_times(result, sim)
    # DOP853 at rtol 1e-10, atol 1e-12 over 10 s (about 1000 steps): each run's global
    # error is below ~1e-8 rad; 1e-7 bounds their difference with a margin of 5.
    for name in ["theta", "omega", "bob_position.x", "bob_position.y"]:
        assert np.max(np.abs(result[name] - sim[name][idx])) < 1e-7, name
    # Conservation: the undamped pendulum keeps its energy (-g0·L·cos θ0 = 0 J at 90°).
    assert np.max(np.abs(result["total_energy"] - sim["total_energy"][0])) < 1e-7


def test_a_parameter_start_value_acts_as_set_does(mbdc, tmp_path):
    model = MODELS / "benchmarks" / "pendulum.mbd"
    fmu = build_fmu(mbdc, model, "swing", tmp_path)
    result = fmpy.simulate_fmu(fmu, start_values={"theta0": 0.5, "length": 2.0})
    sim = sim_csv(mbdc, model, "swing", tmp_path, "--set", "theta0=0.5 rad", "--set", "length=2 m")
    idx = at_times(result, sim)
    # The same tolerance as the default run: the parameters are numbers in the same equations.
    assert np.max(np.abs(result["theta"] - sim["theta"][idx])) < 1e-7
    # The start values did act: at 0.5 rad and 2 m the swing is another.
    default = fmpy.simulate_fmu(fmu)
    assert np.max(np.abs(default["theta"] - result["theta"])) > 0.3
    # A pendulum released at rest from θ0 never swings beyond ±θ0.
    assert np.max(np.abs(result["theta"])) == pytest.approx(0.5, abs=1e-7)


def test_four_bar_closed_loop_reproduces_mbdc_sim(mbdc, tmp_path):
    model = MODELS / "benchmarks" / "fourbar.mbd"
    result = fmpy.simulate_fmu(build_fmu(mbdc, model, "swing", tmp_path))
    sim = sim_csv(mbdc, model, "swing", tmp_path)
    idx = at_times(result, sim)
    # DOP853 at rtol = atol = 1e-12 with the loop constraints projected after every step
    # (their tolerance about 1e-10): the runs agree to ~1e-8 of each signal's size; 1e-6
    # of it (c_pin_force about 20 N, angles about 6 rad) leaves room for the projections.
    for name in ["crank_angle", "crank_rate", "rocker_angle", "c_pin_force.x", "c_pin_force.y"]:
        scale = np.max(np.abs(sim[name]))
        assert np.max(np.abs(result[name] - sim[name][idx])) < 1e-6 * scale, name
    # The gravity-driven mechanism without friction keeps its energy.
    assert np.max(np.abs(result["total_energy"] - result["total_energy"][0])) < 1e-6 * abs(result["total_energy"][0])


def shortened_taxi(tmp_path):
    """transport.mbd with the taxi run cut to 1 s (and without its report, which analyses
    the ride after 5 s)."""
    text = (MODELS / "transport" / "transport.mbd").read_text()
    start = text.index("simulate taxi on Transport {")
    report = text.index("report {", start)
    end = text.index("\n    }\n", report) + len("\n    }\n")
    taxi = text[start:report].replace("duration = 80 s", "duration = 1 s")
    path = tmp_path / "transport.mbd"
    path.write_text(text[:start] + taxi + text[end:])
    return path


def test_transport_taxi_on_its_runway_reproduces_mbdc_sim(mbdc, tmp_path):
    model = shortened_taxi(tmp_path)
    fmu = build_fmu(mbdc, model, "taxi", tmp_path)
    # 40 ms communication steps: five of the analysis' 8 ms generalized-α steps each, on the
    # grid of the `mbdc sim` run.
    result = fmpy.simulate_fmu(fmu, stop_time=1.0, output_interval=0.04)
    sim = sim_csv(mbdc, model, "taxi", tmp_path)
    idx = at_times(result, sim)
    # The FMU restarts generalized-α at every communication point from a consistent
    # acceleration, where the continuous run carries its acceleration-like variable over:
    # the two differ by the method's discretization error, which transport.mbd puts at 1 %
    # of the accelerations (against dop853, rtol 1e-4) and which is far smaller on the
    # strokes, loads and positions the accelerations integrate to.
    accelerations = {"cockpit_az", "tip_az", "pitch_rate"}
    for name in sim:
        if name == "t":
            continue
        scale = np.max(np.abs(sim[name]))
        tol = 0.01 if name in accelerations else 1e-4
        assert np.max(np.abs(result[name] - sim[name][idx])) <= tol * scale, name
    # The aircraft rolls at the analysis' ground speed: 30 kn for 1 s along the runway (the
    # nose tire's station also moves with the strut and the airframe's pitch: millimetres).
    assert result["station"][-1] - result["station"][0] == pytest.approx(30 * 1852 / 3600, abs=5e-3)


def test_an_input_driven_from_fmpy_acts_as_its_value_does(mbdc, tmp_path):
    model = HERE / "models" / "motor_pendulum.mbd"
    fmu = build_fmu(mbdc, model, "swing", tmp_path)
    signal = np.array([(0.0, 3.0), (4.0, 3.0)], dtype=[("time", np.float64), ("motor", np.float64)])
    driven = fmpy.simulate_fmu(fmu, input=signal)
    # The input adds to its `value = motor_torque`: 3 N·m from the FMU is `--set motor_torque`.
    sim = sim_csv(mbdc, model, "swing", tmp_path, "--set", "motor_torque=3 N*m")
    idx = at_times(driven, sim)
    # theta is recorded in degrees; DOP853 at rtol 1e-10: 1e-6 deg bounds the two runs.
    assert np.max(np.abs(driven["theta"] - sim["theta"][idx])) < 1e-6
    # It acts: the damped pendulum settles where the motor's torque balances gravity,
    # sin θ = T / (m g L) = 3 / (2 · 9.80665 · 1), away from the 10° start it keeps without it.
    free = fmpy.simulate_fmu(fmu)
    assert abs(driven["theta"][-1] - free["theta"][-1]) > 1.0
    # The derived parameter is reported, and is an output's value.
    assert driven["weight"][-1] == pytest.approx(2 * 9.80665)


def test_a_derived_parameter_cannot_be_set(mbdc, tmp_path):
    model = HERE / "models" / "motor_pendulum.mbd"
    fmu = build_fmu(mbdc, model, "swing", tmp_path)
    md = fmpy.read_model_description(fmu)
    kinds = {v.name: (v.causality, v.variability) for v in md.modelVariables}
    assert kinds["length"] == ("parameter", "fixed")
    assert kinds["rod_weight"] == ("calculatedParameter", "fixed")
    assert kinds["motor"][0] == "input" and kinds["theta"][0] == "output"
    units = {u.name: u for u in md.unitDefinitions}
    assert units["deg"].baseUnit.rad == 1 and units["deg"].baseUnit.factor == pytest.approx(np.pi / 180)
    assert (units["N*m"].baseUnit.kg, units["N*m"].baseUnit.m, units["N*m"].baseUnit.s) == (1, 2, -2)
