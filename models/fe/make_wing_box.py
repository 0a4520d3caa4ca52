#!/usr/bin/env python3
"""Writes wing_box.bdf: a small cantilever wing box as a NASTRAN bulk-data deck, in the
mm-t-s unit system (N, MPa), for the tutorial and the tests.

Synthesized here (not from a real aircraft): two spars with caps of CBARs (PBARL BOX) and
webs of CQUAD4, upper and lower aluminium skins of CQUAD4 (PSHELL, 2 mm), ribs of CQUAD4 at
every station, a store (CONM2 with offset and inertia) hung from the tip rib by an RBE2, and
the root nodes joined by an RBE2 to one root node at the origin, which the .mbd model
clamps. No SPCs: the deck alone is free-free.

    python3 models/fe/make_wing_box.py        # rewrites models/fe/wing_box.bdf
"""
import os

span, chord, depth = 3000.0, 600.0, 150.0  # mm
stations, cells = 12, 3  # elements along the span and across the chord
here = os.path.dirname(os.path.abspath(__file__))
lines = ["$ wing_box.bdf: a synthesized cantilever wing box (mm, t, s; N, MPa).",
         "$ Written by make_wing_box.py; regenerate with it, do not edit by hand.",
         "BEGIN BULK",
         "$ Aluminium 2024: E = 73 100 MPa, nu = 0.33, rho = 2.78e-9 t/mm^3",
         "MAT1    1       73100.          .33     2.78-9"]


def field(v):
    if isinstance(v, int):
        s = str(v)
    else:
        s = f"{v:.6g}"
        if "e" in s:
            m, e = s.split("e")
            s = m + ("" if "." in m else ".") + e.replace("+0", "+").replace("-0", "-")
        elif "." not in s:
            s += "."
    assert len(s) <= 8, s
    return s.ljust(8)


def card(name, *fields):
    lines.append(name.ljust(8) + "".join(field(f) if f is not None else " " * 8 for f in fields).rstrip())


def grid(i, x, y, z):
    card("GRID", i, None, x, y, z)


nid = lambda j, k, top: 1000 * (j + 1) + 100 * top + k  # station j, chord point k
for j in range(stations + 1):
    y = span * j / stations
    for k in range(cells + 1):
        x = chord * k / cells
        for top in (0, 1):
            grid(nid(j, k, top), x, y, depth * (top - 0.5))
# Skins (PSHELL 1, 2 mm) and ribs (PSHELL 2, 1.5 mm).
card("PSHELL", 1, 1, 2.0, 1)
card("PSHELL", 2, 1, 1.5, 1)
eid = 1
for j in range(stations):
    for k in range(cells):
        for top in (0, 1):
            card("CQUAD4", eid, 1, nid(j, k, top), nid(j + 1, k, top), nid(j + 1, k + 1, top), nid(j, k + 1, top))
            eid += 1
for j in range(1, stations + 1):
    for k in range(cells):
        card("CQUAD4", eid, 2, nid(j, k, 0), nid(j, k + 1, 0), nid(j, k + 1, 1), nid(j, k, 1))
        eid += 1
# Spar webs (PSHELL 2) at the front and rear: they carry the shear that makes the two skins
# one box.
for j in range(stations):
    for k in (0, cells):
        card("CQUAD4", eid, 2, nid(j, k, 0), nid(j + 1, k, 0), nid(j + 1, k, 1), nid(j, k, 1))
        eid += 1
# Spar caps: CBARs along the span at the four corners (PBARL BOX 40 x 30 mm, walls 3 mm).
lines.append("PBARL   3       1               BOX")
lines.append("        40.     30.     3.      3.")
for j in range(stations):
    for k in (0, cells):
        for top in (0, 1):
            card("CBAR", eid, 3, nid(j, k, top), nid(j + 1, k, top), 0.0, 0.0, 1.0)
            eid += 1
# Store: 40 kg (0.04 t) 300 mm below the tip rib's mid-chord, joined to the lower tip nodes.
card("GRID", 99001, None, chord / 2, span, -depth / 2 - 300.0)
card("CONM2", eid, 99001, None, 0.04, 0.0, 0.0, 0.0)
lines.append("        " + "".join(field(v) for v in (2.0e3, 0.0, 4.0e3, 0.0, 0.0, 4.0e3)))
eid += 1
tip = [nid(stations, k, 0) for k in range(cells + 1)]
card("RBE2", eid, 99001, 123456, *tip[:5])
eid += 1
# Root: every root node follows one node at the origin (the .mbd model clamps it).
grid(1, 0.0, 0.0, 0.0)
root = [nid(0, k, top) for k in range(cells + 1) for top in (0, 1)]
first, rest = root[:5], root[5:]
lines.append("RBE2    " + "".join(field(v) for v in (eid, 1, 123456, *first)))
while rest:
    lines.append("        " + "".join(field(v) for v in rest[:8]))
    rest = rest[8:]
lines.append("ENDDATA")
open(os.path.join(here, "wing_box.bdf"), "w").write("\n".join(l.rstrip() for l in lines) + "\n")
print(f"wing_box.bdf: {sum(1 for l in lines if l.startswith('GRID'))} grids, {eid} elements")
