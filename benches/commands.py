#!/usr/bin/env python3
"""Whole-command times of `mbdc` as a user feels them (issue 22's targets).

Each command is started with posix_spawn and waited for (no shell, output to /dev/null or a
scratch directory), ROUNDS times, interleaved: one run of every command per round, in turn,
so that a change of load on the shared machine hits all of them alike. Printed: the median
and the quartiles of each command's wall time, from spawn to exit, and the same for
`/bin/true`, the floor that any process pays on this machine (fork, exec, dynamic loading of
libc, exit), which is part of every figure. Also printed: the median CPU time of the process
(user + system, from wait4), which a busy machine inflates far less than the wall time (the
kernel's accounting has a resolution of about 1 ms per process on some kernels: read the
small figures as upper bounds).

Run from the repository root after `cargo build --release`:

    python3 benches/commands.py [ROUNDS]        (default 200; NREL 5-MW Floquet: ROUNDS // 40 + 1)

Environment: ONLY=substring runs only the commands whose label contains it, SKIP=substring
leaves out those whose label contains it (e.g. SKIP=Floquet).
"""

import os
import statistics
import sys
import tempfile
import time

ROUNDS = int(sys.argv[1]) if len(sys.argv) > 1 else 200
BIN = os.path.abspath(os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "mbdc"))


def chain8(tmp):
    path = os.path.join(tmp, "chain8.mbd")
    text = open("models/benchmarks/chain.mbd").read()
    assert "const N = 8" in text
    open(path, "w").write(text)
    return path


def commands(tmp):
    """(label, argv, target seconds or None, rounds divisor)."""
    out = os.path.join(tmp, "out")
    return [
        ("/bin/true (process floor)", ["/bin/true"], None, 1),
        ("mbdc --version", [BIN, "--version"], 0.001, 1),
        ("mbdc check double_pendulum.mbd", [BIN, "check", "models/benchmarks/double_pendulum.mbd"], 0.003, 1),
        ("mbdc check fourbar.mbd", [BIN, "check", "models/benchmarks/fourbar.mbd"], 0.003, 1),
        ("mbdc eqs chain N = 8", [BIN, "eqs", chain8(tmp)], 0.002, 1),
        ("mbdc modes cantilever 1000 el., 6 modes", [BIN, "modes", "benches/models/cantilever1000.mbd", "-o", out], 0.005, 1),
        ("mbdc sim fourbar.mbd --backend cranelift", [BIN, "sim", "models/benchmarks/fourbar.mbd", "-o", out, "--backend", "cranelift", "--quiet"], 0.004, 1),
        (
            "mbdc linearize nrel5mw.mbd --analysis rated (Floquet)",
            [BIN, "linearize", "models/nrel5mw/nrel5mw.mbd", "--analysis", "rated", "-o", out],
            1.0,
            40,
        ),
    ]


def run(argv, devnull):
    t0 = time.perf_counter()
    pid = os.posix_spawn(argv[0], argv, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, devnull, 1), (os.POSIX_SPAWN_DUP2, devnull, 2)])
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"FAILED ({os.waitstatus_to_exitcode(status)}): {' '.join(argv)}")
    return wall, usage.ru_utime + usage.ru_stime


def main():
    only, skip = os.environ.get("ONLY"), os.environ.get("SKIP")
    with tempfile.TemporaryDirectory() as tmp:
        cases = [
            c
            for c in commands(tmp)
            if c[1][0] == "/bin/true" or ((only is None or only in c[0]) and (skip is None or skip not in c[0]))
        ]
        devnull = os.open(os.devnull, os.O_WRONLY)
        for _, argv, _, _ in cases:  # one untimed run each: page cache, output directory
            run(argv, devnull)
        times = {c[0]: [] for c in cases}
        cpu = {c[0]: [] for c in cases}
        for r in range(ROUNDS):
            for label, argv, _, div in cases:
                if r % div == 0:
                    wall, used = run(argv, devnull)
                    times[label].append(wall)
                    cpu[label].append(used)
        print(f"{ROUNDS} interleaved rounds, {BIN}")
        print("| command | runs | wall median | wall quartiles | CPU median (user + sys) | target |")
        print("|---|---|---|---|---|---|")
        for label, _, target, _ in cases:
            t = sorted(times[label])
            q = statistics.quantiles(t, n=4) if len(t) > 1 else [t[0], t[0], t[0]]
            unit, f = ("ms", 1e3) if t[len(t) // 2] < 0.1 else ("s", 1.0)
            tgt = "—" if target is None else (f"≤ {target * 1e3:g} ms" if target < 0.1 else f"≤ {target:g} s")
            c = statistics.median(cpu[label]) * f
            print(f"| `{label}` | {len(t)} | {statistics.median(t) * f:.3f} {unit} | {q[0] * f:.3f}–{q[2] * f:.3f} {unit} | {c:.3f} {unit} | {tgt} |")


main()
