"""Campbell diagrams and Floquet analyses through the Python package: the numbers of the
command line's NAME.json bit for bit, and the closed forms they must reproduce."""

import json
import math
import subprocess

import numpy as np
import pytest

import mbdc

# A hub driven at Ω = W with two rigid blades on flap hinges at e = 0.5 m from the shaft, each
# a slender body of m = 10 kg with its centre of mass d = 2 m beyond the hinge (inertia about
# it Ix = 0.1, Iy = Iz = 40/3 kg·m²), held by flap springs K₀ = 2000 and K₁ = 4000 N·m/rad: the
# model of tests/plots.rs. The hub is driven, so the blades do not couple; each flaps at
#   ω² = (K + Ω² (m d (e + d) + Iz − Ix)) / (Iy + m d²)
# (Bramwell, Done & Balmford, "Bramwell's Helicopter Dynamics", 2nd ed., 2001, §5.2: the
# Southwell form of a blade flapping about a hinge on a turning hub, linearized about β = 0).
M, D, E, IX, IYZ, K = 10.0, 2.0, 0.5, 0.1, 40.0 / 3.0, (2000.0, 4000.0)
ROTOR = f"""
model Rotor {{
    gravity = [0, 0, 0] m/s^2
    param W = 0 rad/s
    body hub: rigid {{ mass = 20 kg, inertia = [2, 2, 2] kg*m^2 }}
    joint spin: revolute(ground, hub, axis = z) {{ driven = W * t }}
    for i in 0..2 {{
        body blade[i]: rigid {{
            mass = {M} kg, inertia = [{IX}, {IYZ}, {IYZ}] kg*m^2
            at = [(1 - 2 * i) * {E + D}, 0, 0] m
        }}
        joint flap[i]: revolute(hub, blade[i], at = [(1 - 2 * i) * {E}, 0, 0] m, axis = y) {{
            spring = ({K[0]} + {K[1] - K[0]} * i) * 1 N*m/rad
        }}
    }}
}}

campbell rotor on Rotor {{
    about = given
    rotor_speed = W
    speeds = [0, 15, 30, 45, 60] rpm
}}
"""

# A forced, damped oscillator ẍ + c ẋ + k x = F cos ωt of unit mass, periodic with
# T = 2π/ω. Its state matrix is constant, so the monodromy matrix is exp(A T) (Magnus-4 is
# exact for a constant A) and its multipliers are μ = e^{λT} with λ = −c/2 ± i ω_d,
# ω_d = √(k − c²/4): |μ| = e^{−cT/2}, the resolved frequency ω_d/2π and the damping ratio
# c/(2√k) (any vibrations text, e.g. Thomson & Dahleh, Theory of Vibration with Applications,
# 5th ed., §2.6). ω_d T = 8.4 rad > π, so the frequency is found only with the harmonic.
KF, CF, FF, WF = 4.0, 0.3, 2.0, 1.5
FORCED = f"""
model Forced {{
    gravity = [0, 0, 0] m/s^2
    body m: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
    joint s: prismatic(ground, m, axis = x) {{
        force = {KF} N/m * coordinate(s) + {CF} N*s/m * rate(s) - {FF} N * cos({WF} * t / 1 s)
    }}
    output pos = coordinate(s)
}}
floquet forced on Forced {{ period = 2 * pi / {WF} * 1 s, steps = 32 }}
"""


def cli_json(mbdc_cli, tmp_path, text, name):
    """Runs `mbdc linearize` on `text` and returns its NAME.json."""
    f = tmp_path / "model.mbd"
    f.write_text(text)
    out = tmp_path / "out"
    subprocess.run([mbdc_cli, "linearize", str(f), "-o", str(out)], check=True, capture_output=True)
    return json.loads((out / f"{name}.json").read_text())


def flap(b, omega):
    return math.sqrt((K[b] + omega * omega * (M * D * (E + D) + IYZ - IX)) / (IYZ + M * D * D))


def test_campbell_is_the_command_lines_and_the_flap_frequency(mbdc_cli, tmp_path):
    c = mbdc.loads(ROTOR, name="rotor.mbd").campbell("rotor")
    want = cli_json(mbdc_cli, tmp_path, ROTOR, "rotor")
    # Bit for bit: the same report, its numbers read back from the shortest digits.
    np.testing.assert_array_equal(c.speeds, want["speeds"])
    np.testing.assert_array_equal(c.speeds_rpm, want["speeds_rpm"])
    assert c.frequencies.shape == (2, 5) and c.damping.shape == (2, 5)
    for k, m in enumerate(want["modes"]):
        np.testing.assert_array_equal(c.frequencies[k], m["frequency_hz"])
        np.testing.assert_array_equal(c.damping[k], m["damping_ratio"])
    assert c.labels == [m["label"] for m in want["modes"]] == ["blade[0] flap[0] (100 %)", "blade[1] flap[1] (100 %)"]
    assert c.groups == ["blade[0]", "blade[1]"] and c.coordinates == ["flap[0]", "flap[1]"]
    assert c.blades == 2 and c.param == "W" and c.unit == "rpm"
    # The closed form, relative 1e-9 (the linear model is exact; the rest is the eigensolver's
    # round-off).
    for k in range(2):
        for i, n in enumerate([0, 15, 30, 45, 60]):
            f = flap(k, n * 2 * math.pi / 60) / (2 * math.pi)
            assert c.frequencies[k, i] == pytest.approx(f, rel=1e-9)
    df = c.to_pandas()
    assert list(df.columns) == ["mode1 f [Hz]", "mode1 zeta [1]", "mode2 f [Hz]", "mode2 zeta [1]"]
    assert df.index.name == "W [rpm]" and df.attrs["labels"]["mode2"] == "blade[1] flap[1] (100 %)"


def test_floquet_is_the_command_lines_and_the_damped_oscillator(mbdc_cli, tmp_path):
    f = mbdc.loads(FORCED, name="forced.mbd").floquet()
    want = cli_json(mbdc_cli, tmp_path, FORCED, "forced")
    assert f.states == ["s", "s.rate"] == [s["name"] for s in want["states"]]
    np.testing.assert_array_equal(f.monodromy, want["monodromy"])
    np.testing.assert_array_equal(f.multipliers, [complex(*m["multiplier"]) for m in want["modes"]])
    np.testing.assert_array_equal(f.frequencies, [m["frequency_hz"] for m in want["modes"]])
    np.testing.assert_array_equal(f.damping, [m["damping_ratio"] for m in want["modes"]])
    np.testing.assert_array_equal(f.moduli, [m["modulus"] for m in want["modes"]])
    assert f.iterations == want["iterations"] >= 1 and f.orbit_residual == want["orbit_residual"]
    assert f.mbc is None and f.rotor_speed is None
    # The closed form: one mode (the conjugate multiplier is left out), to 1e-10 relative
    # (exp(A T) to round-off; the 1e-9 of the shooting does not enter Φ of a linear system).
    period = 2 * math.pi / WF
    wd = math.sqrt(KF - CF * CF / 4)
    assert f.period == pytest.approx(period, rel=1e-15)
    assert len(f.modes) == 1
    assert f.moduli[0] == pytest.approx(math.exp(-CF * period / 2), rel=1e-10)
    assert f.multipliers[0] == pytest.approx(complex(math.exp(-CF * period / 2) * math.cos(wd * period), abs(math.exp(-CF * period / 2) * math.sin(wd * period))), rel=1e-10)
    assert f.frequencies[0] == pytest.approx(wd / (2 * math.pi), rel=1e-10)
    assert f.damping[0] == pytest.approx(CF / (2 * math.sqrt(KF)), rel=1e-10)
    assert f.growth_rates[0] == pytest.approx(-CF / 2, rel=1e-10)
    assert f.stable
    # The orbit is the steady response x = X cos(ωt − φ), X = F/√((k − ω²)² + (cω)²).
    amplitude = FF / math.hypot(KF - WF * WF, CF * WF)
    phase = math.atan2(CF * WF, KF - WF * WF)
    assert f.orbit_start["s"] == pytest.approx(amplitude * math.cos(phase), abs=1e-8)


def test_the_wrong_kind_is_named():
    m = mbdc.loads(FORCED, name="forced.mbd")
    with pytest.raises(ValueError, match="`forced` is a floquet analysis, not a campbell analysis"):
        m.campbell("forced")
