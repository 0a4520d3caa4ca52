#!/usr/bin/env python3
"""First-run cost and solve speed of the three back ends (interp, cranelift, rustc).

For each case it runs the whole `mbdc sim` command with `--timings` and reports, as medians
over ROUNDS interleaved rounds (every case and back end once per round, in turn, so that a
load change on the machine hits all of them alike):

- wall: the whole command, from process start to exit;
- compile: the `compile` stage of `--timings` (Cranelift: generating the machine code;
  rustc: emitting the Rust, running rustc and loading the library);
- solve: the `solve` stage of `--timings` (the integration with its output sampling).

Every rustc run starts with an empty cache (a fresh MBDC_CACHE_DIR), so its figures are those
of a first run; Cranelift caches nothing, so each of its runs is a first run.

Run from the repository root:  python3 benches/backends.py [ROUNDS]   (default 3)
Environment: SKIP_RUSTC=1 leaves the rustc back end out (no toolchain, or to save time).
"""

import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROUNDS = int(sys.argv[1]) if len(sys.argv) > 1 else 3
BIN = os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "mbdc")
BACKENDS = ["interp", "cranelift"] + ([] if os.environ.get("SKIP_RUSTC") == "1" else ["rustc"])


def variant(tmp, src, name, edits):
    """A copy of a bundled model with whole lines replaced (`const N = …`, a duration)."""
    text = open(src).read()
    for old, new in edits:
        assert old in text, f"{src}: no line `{old}`"
        text = text.replace(old, new, 1)
    path = os.path.join(tmp, name)
    open(path, "w").write(text)
    return path


def cases(tmp):
    """(label, model file, analysis)."""
    chain = "models/benchmarks/chain.mbd"
    nfourbar = "models/benchmarks/nfourbar.mbd"
    return [
        ("transport taxi 80 s", "models/transport/transport.mbd", "taxi"),
        ("four-bar", "models/benchmarks/fourbar.mbd", "swing"),
        ("chain N = 8", variant(tmp, chain, "chain8.mbd", [("const N = 8", "const N = 8")]), "fall"),
        ("chain N = 32", variant(tmp, chain, "chain32.mbd", [("const N = 8", "const N = 32")]), "fall"),
        # 2N + 1 = 81 links; the first 2 s of the gen-α swing (it passes the first singular
        # position at t ≈ 1.2 s).
        (
            "81-link four-bar, 2 s",
            variant(
                tmp,
                nfourbar,
                "nfourbar40.mbd",
                [("const N = 2\n", "const N = 40\n"), ("duration = 20 s\n    solver = gen_alpha", "duration = 2 s\n    solver = gen_alpha")],
            ),
            "swing_gen_alpha",
        ),
    ]


STAGE = re.compile(r"(compile|solve) ([0-9.]+) ms")


def run(model, analysis, backend, out, cache):
    """Wall, compile and solve seconds of one `mbdc sim` process."""
    env = dict(os.environ, MBDC_CACHE_DIR=cache)
    cmd = [BIN, "sim", model, "-o", out, "--analysis", analysis, "--backend", backend, "--quiet", "--timings"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"FAILED ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    line = [l for l in p.stderr.splitlines() if l.startswith(f"{analysis}: timings:")]
    stages = dict((k, float(v) / 1e3) for k, v in STAGE.findall(line[-1])) if line else {}
    return wall, stages.get("compile", 0.0), stages.get("solve", float("nan"))


def main():
    subprocess.run(["cargo", "build", "--release", "-q"], check=True)
    rev = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip() if "rustc" in BACKENDS else "-"
    print(f"mbdc {rev}; {rustc}; {os.cpu_count()} CPUs; load average {open('/proc/loadavg').read().split()[:3]}")
    tmp = tempfile.mkdtemp(prefix="mbdc_backends_")
    try:
        cs = cases(tmp)
        res = {}
        for r in range(ROUNDS):
            for label, model, analysis in cs:
                for be in BACKENDS:
                    cache = os.path.join(tmp, f"cache_{r}_{be}")
                    shutil.rmtree(cache, ignore_errors=True)
                    res.setdefault((label, be), []).append(run(model, analysis, be, os.path.join(tmp, "out"), cache))
                    shutil.rmtree(cache, ignore_errors=True)
            print(f"round {r + 1}/{ROUNDS} done", file=sys.stderr)
            table(cs, res, r + 1)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def table(cs, res, rounds):
    """The medians so far (printed after every round, so that a long run shows progress)."""
    print(f"\nmedians of {rounds} interleaved rounds (first runs: empty rustc cache)\n", flush=True)
    print("| case | back end | whole command | compile | solve | solve / rustc |")
    print("|---|---|---|---|---|---|")
    for label, _, _ in cs:
        med = {be: [statistics.median(x[i] for x in res[(label, be)]) for i in range(3)] for be in BACKENDS}
        for be in BACKENDS:
            w, c, s = med[be]
            ratio = f"{s / med['rustc'][2]:.2f}" if "rustc" in med and med["rustc"][2] > 0 else "-"
            print(f"| {label} | {be} | {w:.3f} s | {c:.3f} s | {s:.3f} s | {ratio} |", flush=True)


if __name__ == "__main__":
    main()
