"""Simulations through the Python package against truth: the pendulum's small-amplitude period
and the command line's own result file."""

import math
import subprocess

import numpy as np
import pytest

import mbdc

G0 = 9.80665  # std::constants::g0 [m/s^2], the pendulum model's gravity


def upward_crossings(t, x):
    """Times where x crosses zero upwards, linearly interpolated between samples."""
    i = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


def period(r):
    c = upward_crossings(r.time, r["theta"])
    assert len(c) >= 2, c
    return (c[-1] - c[0]) / (len(c) - 1)


def test_pendulum_period_is_two_pi_sqrt_l_over_g(models):
    # Released at 0.5 deg the period exceeds 2π√(L/g) by θ0²/16 = 4.8e-6 (the first term of
    # 4K(sin(θ0/2))/(2π) − 1); the run's tolerance is 1e-10 and the crossings' interpolation
    # between 10 ms samples errs by ~ω²h²·h/6 ≈ 2e-6 s per crossing, ~3e-7 of the period over
    # four periods. 2e-5 holds all of it with margin and fails for a 0.01 % wrong period.
    m = mbdc.load(models / "benchmarks" / "pendulum.mbd", set={"theta0": "0.5 deg"})
    r = m.simulate("swing")
    assert r.ok and r.error is None
    want = 2 * math.pi * math.sqrt(1.0 / G0)
    assert abs(period(r) - want) / want < 2e-5
    assert r.units["theta"] == "rad" and r.units["t"] == "s"
    assert r.time[0] == 0.0 and r.time[-1] == pytest.approx(10.0, abs=1e-12)


def test_set_changes_a_parameter(models):
    # Four times the length: twice the period (the budget above, one period of 4 s measured
    # instead of four of 2 s: the crossings' error is the same in seconds), and the run's
    # summary lists the length it ran with, in SI.
    path = models / "benchmarks" / "pendulum.mbd"
    short = mbdc.load(path, set={"theta0": "0.5 deg"}).simulate()
    long = mbdc.load(path, set={"theta0": "0.5 deg", "length": "400 cm"}).simulate()
    assert long.params["length"] == 4.0
    assert short.params["length"] == 1.0
    # Each parameter with the unit of its declared dimension, in NAME.json as in Python.
    assert long.param_units["length"] == "m"
    assert {"name": "length", "value": 4.0, "unit": "m"} in long.summary["params"]
    assert abs(period(long) / period(short) - 2.0) < 4e-5
    # The release angle set is the first sample.
    assert long["theta"][0] == pytest.approx(math.radians(0.5), rel=1e-15)


def test_fourbar_equals_the_command_lines_csv(models, mbdc_cli, tmp_path):
    # The same library runs both, so the samples are the same bits: the CSV writes each
    # value's shortest round-trip decimal, which parses back to the same double.
    path = models / "benchmarks" / "fourbar.mbd"
    subprocess.run([mbdc_cli, "sim", str(path), "-o", str(tmp_path), "--quiet"], check=True)
    csv = tmp_path / "swing.csv"
    header = csv.read_text().splitlines()[0].split(",")
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    r = mbdc.load(path).simulate("swing")
    assert header == ["t [s]"] + [f"{n} [{r.units[n]}]" for n in r.names]
    assert table.shape == (len(r), len(r.names) + 1)
    np.testing.assert_array_equal(table[:, 0], r.time)
    np.testing.assert_array_equal(table[:, 1:], r.values)
    df = r.to_pandas()
    np.testing.assert_array_equal(df["crank_angle"].to_numpy(), r["crank_angle"])
    assert df.attrs["units"]["c_pin_force.x"] == "N"


def test_backends_give_identical_results(models):
    # The interpreter and the in-process compiled back end evaluate the same op table.
    m = mbdc.load(models / "benchmarks" / "fourbar.mbd")
    a, b = m.simulate(backend="interp"), m.simulate(backend="cranelift")
    np.testing.assert_array_equal(a.values, b.values)
    with pytest.raises(ValueError, match="unknown backend"):
        m.simulate(backend="fortran")


def test_events_and_impacts_are_reported():
    # A ball dropped from 1 m on a rigid stop of restitution 0.5: the first impact at
    # t = √(2h/g) with the approach speed √(2gh) (free fall, exact to the event location's
    # 1e-9 s); the event fires when the ball first passes 0.5 m going down, at
    # t = √(2·0.5/g).
    text = """
    model Drop {
        space = planar
        gravity = [0, -9.81] m/s^2
        body ball: rigid { mass = 1 kg, inertia = 1 kg*m^2 }
        joint fall: prismatic(ground, ball, axis = y) {
            initial = 1 m
            limits = [0, 2] m
            stop = constraint
            restitution = 0.5
        }
        output height = coordinate(fall)
    }
    simulate drop on Drop {
        duration = 0.6 s
        solver = dop853(rtol = 1e-10, atol = 1e-12)
        when half: height < 0.5 m { record }
    }
    """
    r = mbdc.loads(text, name="drop.mbd").simulate()
    g = 9.81
    assert r.impacts, r.summary
    assert r.impacts[0]["time"] == pytest.approx(math.sqrt(2 / g), abs=1e-8)
    assert abs(r.impacts[0]["approach"]) == pytest.approx(math.sqrt(2 * g), rel=1e-7)
    assert r.events[0]["event"] == "half" and r.events[0]["time"] == pytest.approx(math.sqrt(1 / g), abs=1e-8)


def test_the_gil_is_released_during_a_solve(models):
    # While a thread solves (the chain takes about half a second), the main thread keeps
    # running Python: with the GIL held through the solve it could not run at all until the
    # solve ended, and would count no tick while the thread is alive.
    import threading
    import time

    m = mbdc.load(models / "benchmarks" / "chain.mbd")
    done = []
    worker = threading.Thread(target=lambda: done.append(m.simulate()))
    worker.start()
    ticks = 0
    while worker.is_alive():
        time.sleep(0.005)
        ticks += 1
    worker.join()
    assert done and done[0].ok
    assert ticks >= 5, ticks


def test_a_run_that_stops_early_keeps_its_samples_and_says_why(models):
    # Ten steps cannot cover 10 s at rtol 1e-10: the run stops (E0604) with the samples it
    # reached, marked partial, and warns rather than raising.
    text = (models / "benchmarks" / "pendulum.mbd").read_text().replace("record every 10 ms", "max_steps = 10\n    record every 10 ms")
    m = mbdc.loads(text, name="pendulum.mbd")
    with pytest.warns(RuntimeWarning, match="partial"):
        r = m.simulate()
    assert r.status == "partial" and not r.ok
    assert r.error is not None and r.error.code == "E0604"
    assert 0 < len(r) < 1001 and r.time[-1] < 10.0
    assert r.summary["partial"] is True
