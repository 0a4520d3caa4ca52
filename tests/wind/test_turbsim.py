"""mbdc's TurbSim reader and writer against an independent implementation: openfast_io's
TurbSimFile (PyPI `openfast-io`, the OpenFAST project's readers and writers; its turbsim_file
is the weio / openfast_toolbox one).

Two fixtures in tests/wind/data/ carry the same analytic field (`analytic` below, also written
out in tests/physics/wind.rs):
- `openfast_io.bts`, written by openfast_io: mbdc reads it in tests/physics/wind.rs; here it
  is written again and must have the same header and samples (the description holds a date);
- `mbdc.bts`, written by mbdc's writer (tests/physics/wind.rs checks that it still writes
  exactly these bytes): openfast_io reads it here, and must find the header and the field.

Run `python tests/wind/test_turbsim.py --write` to regenerate `openfast_io.bts`.
"""

import os
import sys
import tempfile

import numpy as np
from openfast_io.turbsim_file import TurbSimFile

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
NT, NY, NZ, NTWR = 16, 5, 4, 2
DT, DY, DZ, Z_BOTTOM, U_HUB, Z_HUB = 0.1, 5.0, 4.0, 80.0, 10.0, 86.0


def analytic():
    """u, v, w [m/s] at sample (it, iy, iz): shape (3, nt, ny, nz); the tower's (3, nt, ntwr)."""
    it, iy, iz = np.meshgrid(np.arange(NT), np.arange(NY), np.arange(NZ), indexing="ij")
    phase = 0.7 * it + 0.3 * iy - 0.2 * iz
    u = np.stack([U_HUB + 2.0 * np.sin(phase) + 0.1 * iz, 1.5 * np.cos(phase), 0.5 * np.sin(2.0 * phase)])
    jt, jw = np.meshgrid(np.arange(NT), np.arange(NTWR), indexing="ij")
    tower = np.stack([6.0 + 0.25 * jt - jw, 0.1 * jt, -0.05 * jt + 0.0 * jw])
    return u, tower


def quantum(u, tower):
    """The 16-bit step of each component, (max - min) / 65535 over grid and tower."""
    return [(max(u[k].max(), tower[k].max()) - min(u[k].min(), tower[k].min())) / 65535.0 for k in range(3)]


def write_openfast_io(path):
    ts = TurbSimFile()
    u, tower = analytic()
    ts["u"], ts["uTwr"], ts["ID"] = u, tower, 8
    ts["t"] = np.arange(NT) * DT
    ts["y"] = np.arange(NY) * DY - (NY - 1) * DY / 2
    ts["z"] = np.arange(NZ) * DZ + Z_BOTTOM
    ts["zRef"], ts["uRef"] = Z_HUB, U_HUB
    ts.write(path)


def header_and_samples(path):
    """The file's bytes without its description (which holds the date of writing)."""
    with open(path, "rb") as f:
        b = f.read()
    n = int.from_bytes(b[66:70], "little", signed=True)
    return b[:66], b[70 + n :]


def test_openfast_io_still_writes_the_fixture():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "fresh.bts")
        write_openfast_io(path)
        assert header_and_samples(path) == header_and_samples(os.path.join(DATA, "openfast_io.bts"))


def test_openfast_io_reads_the_file_mbdc_wrote():
    ts = TurbSimFile(os.path.join(DATA, "mbdc.bts"))
    u, tower = analytic()
    assert ts["ID"] == 8
    assert ts["u"].shape == (3, NT, NY, NZ) and ts["uTwr"].shape == (3, NT, NTWR)
    np.testing.assert_allclose(ts["t"], np.arange(NT) * DT, atol=1e-7)
    np.testing.assert_allclose(ts["y"], np.arange(NY) * DY - (NY - 1) * DY / 2, atol=1e-6)
    np.testing.assert_allclose(ts["z"], np.arange(NZ) * DZ + Z_BOTTOM, atol=1e-5)
    assert abs(ts["zRef"] - Z_HUB) < 1e-5 and abs(ts["uRef"] - U_HUB) < 1e-6
    # Each sample within one 16-bit step of the field (half a step of rounding, and the
    # single-precision scale and offset).
    for k, q in enumerate(quantum(u, tower)):
        assert np.abs(ts["u"][k] - u[k]).max() <= q, k
        assert np.abs(ts["uTwr"][k] - tower[k]).max() <= q, k


if __name__ == "__main__" and "--write" in sys.argv:
    write_openfast_io(os.path.join(DATA, "openfast_io.bts"))
