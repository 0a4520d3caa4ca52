"""Sweeps through the Python package: the rows streamed as the cases finish, the whole table
as numpy columns and a DataFrame, failed cases with their diagnostic codes; all of it the
table `mbdc sweep` writes, bit for bit."""

import subprocess

import numpy as np
import pytest

import mbdc

# A mass on a spring released from x0 at rest, x(t) = x0 cos(√(k/m) t); the model of
# tests/sweep.rs. Its output `stretch` is not finite once x < −5 cm, so a case released from
# 10 cm fails (E0616); a zero mass is refused (E0401).
OSCILLATOR = """
model Oscillator {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param m = 1 kg
    param x0 = 0.1 m
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k }
    output travel = coordinate(slide)
    output v = rate(slide)
    output stretch = ln(1 + coordinate(slide) / 0.05 m)
}
simulate ring on Oscillator {
    duration = 0.5 s
    record every 0.1 ms
    rtol = 1e-11
    atol = 1e-13
    initial slide = x0
}
sweep masses on ring {
    list = { m = [1, 0, 2, 0.5] kg, x0 = [0.01, 0.01, 0.1, 0.02] m }
    results = { low = min(travel), fastest = max(v), last = final(stretch) }
}
"""


def cli_table(mbdc_cli, tmp_path, text, name, jobs="2"):
    """Runs `mbdc sweep` on `text` and returns the path of its table."""
    f = tmp_path / "osc.mbd"
    f.write_text(text)
    out = tmp_path / "cli"
    subprocess.run([mbdc_cli, "sweep", str(f), "-o", str(out), "--backend", "interp", "--jobs", jobs], check=True, capture_output=True)
    return out / f"{name}.csv"


def test_sweep_table_is_the_command_lines(mbdc_cli, tmp_path):
    table = cli_table(mbdc_cli, tmp_path, OSCILLATOR, "masses")
    lines = table.read_text().splitlines()
    header, rows = lines[0].split(","), [line.split(",") for line in lines[1:]]
    s = mbdc.loads(OSCILLATOR, name="osc.mbd").sweep("masses", output=tmp_path / "py", jobs=2)
    streamed = list(s)
    t = s.table()
    # The same file, byte for byte (the one writer), and the same numbers read back.
    assert (tmp_path / "py" / "masses.csv").read_bytes() == table.read_bytes()
    assert t.params == ["m", "x0"] and t.results == ["low", "fastest", "last"]
    assert t.units == {"m": "kg", "x0": "m", "low": "m", "fastest": "m/s", "last": "1"}
    assert t.columns == [h.split(" [")[0] for h in header]
    np.testing.assert_array_equal(t["case"], [1, 2, 3, 4])
    assert t["name"] == [r[1] for r in rows]
    for k, name in enumerate(t.params + t.results):
        want = np.array([float(r[2 + k]) if r[2 + k] else np.nan for r in rows])
        np.testing.assert_array_equal(t[name], want)
        assert t[name].tobytes() == want.tobytes(), f"{name}: not bit for bit"
    # The failed cases carry their codes and no results.
    assert t["status"] == ["ok", "E0401", "E0616", "ok"]
    assert t.failed == [(2, rows[1][1], "E0401"), (3, rows[2][1], "E0616")]
    assert np.isnan(t["low"][1]) and np.isnan(t["last"][2])
    # The closed form, x(t) = x0 cos(√(k/m) t): the lowest point of case 1 (m = 1 kg,
    # x0 = 1 cm, half a period of 0.628 s inside 0.5 s: the reversal at t = π/10 s = 0.314 s is
    # recorded to within 0.1 ms, so min x = −x0 to 1 − cos(10 · 5e-5) ≈ 1.3e-7 relative).
    assert t["low"][0] == pytest.approx(-0.01, rel=2e-7)
    # The rows streamed are the table's rows, in case order.
    assert [c.case for c in streamed] == [1, 2, 3, 4]
    assert [c.status for c in streamed] == t["status"]
    assert streamed[0]["m"] == 1.0 and streamed[0]["low"] == t["low"][0] and streamed[0].ok
    assert not streamed[1].ok and np.isnan(streamed[1]["fastest"])
    # The first failed cases' diagnostics are the command line's warnings (W0601).
    assert s.done and any(w.code == "W0601" and "E0401" in w.message for w in s.warnings)
    df = t.to_pandas()
    assert list(df.columns) == ["name", "m", "x0", "low", "fastest", "last", "status"]
    assert df.attrs["units"]["fastest"] == "m/s" and df.loc[3, "status"] == "E0616"


def test_rows_arrive_while_the_sweep_runs(tmp_path):
    # 120 cases on one thread: each row is yielded as soon as it is in the table, while the
    # later cases still run (the rows are read as the table grows, not after the end).
    text = OSCILLATOR.replace(
        "list = { m = [1, 0, 2, 0.5] kg, x0 = [0.01, 0.01, 0.1, 0.02] m }", "grid = { m = linspace(0.5 kg, 2 kg, 120) }"
    ).replace(", last = final(stretch)", "")
    s = mbdc.loads(text, name="osc.mbd").sweep("masses", jobs=1)
    running_at_first = None
    cases = []
    for c in s:
        if running_at_first is None:
            running_at_first = not s.done
        cases.append(c.case)
    assert cases == list(range(1, 121))
    assert running_at_first, "the first row came only after the sweep had ended"
    assert len(s.table()) == 120 and s.table().failed == []


def test_a_table_in_the_output_is_continued(mbdc_cli, tmp_path):
    # As on the command line, a rerun into the same directory continues the table: nothing is
    # run again and the rows are the same.
    m = mbdc.loads(OSCILLATOR, name="osc.mbd")
    first = m.sweep("masses", output=tmp_path / "py").table()
    again = m.sweep("masses", output=tmp_path / "py")
    assert [c.case for c in again] == [1, 2, 3, 4]
    again.wait()
    assert any("4 already in the table" in line for line in again.summary), again.summary
    np.testing.assert_array_equal(again.table()["low"], first["low"])


def test_sweep_errors_are_raised():
    m = mbdc.loads(OSCILLATOR, name="osc.mbd")
    with pytest.raises(ValueError, match="no sweep analysis `mases`.*did you mean `masses`"):
        m.sweep("mases")
    with pytest.raises(ValueError, match="jobs = 0"):
        m.sweep("masses", jobs=0)
