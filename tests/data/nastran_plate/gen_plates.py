#!/usr/bin/env python3
"""Writes plate_N.bdf (N = 4, 8, 16): a simply supported square steel plate, 1 m x 1 m x
1 cm, of N x N CQUAD4 elements, in SI units, for tests/physics/nastran_plate.rs.

Simply supported: w (component 3) held on the four edges; the in-plane rigid motions are
left free (mbdc finds and removes them as rigid-body modes).

    python3 tests/data/nastran_plate/gen_plates.py
"""
import os

here = os.path.dirname(os.path.abspath(__file__))
for n in (4, 8, 16):
    lines = [f"$ Simply supported square plate, {n} x {n} CQUAD4, SI units (gen_plates.py).", "BEGIN BULK",
             "MAT1,1,2.1+11,,.3,7850.", "PSHELL,1,1,.01,1"]
    gid = lambda i, j: 1 + i + (n + 1) * j
    edge = []
    for j in range(n + 1):
        for i in range(n + 1):
            lines.append(f"GRID,{gid(i, j)},,{i / n!r},{j / n!r},0.")
            if i in (0, n) or j in (0, n):
                edge.append(gid(i, j))
    eid = 1
    for j in range(n):
        for i in range(n):
            lines.append(f"CQUAD4,{eid},1,{gid(i, j)},{gid(i + 1, j)},{gid(i + 1, j + 1)},{gid(i, j + 1)}")
            eid += 1
    for k in range(0, len(edge), 6):
        lines.append("SPC1,1,3," + ",".join(str(g) for g in edge[k:k + 6]))
    lines.append("ENDDATA")
    open(os.path.join(here, f"plate_{n}.bdf"), "w").write("\n".join(lines) + "\n")
