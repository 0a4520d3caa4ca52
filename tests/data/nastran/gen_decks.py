#!/usr/bin/env python3
"""Writes the NASTRAN bulk-data decks of tests/physics/nastran.rs (run from anywhere:
`python3 tests/data/nastran/gen_decks.py`; plain Python 3, no packages).

- beam_small.bdf, beam_large.bdf, beam_free.bdf (+ beam_material.bdf, included by the
  large- and free-field decks): one free-free steel beam of 20 CBARs, L = 10 m, PBARL BAR
  section 0.05 m (DIM1, along element z) x 0.06 m (DIM2, along y), orientation vector
  (0, 1, 1), in SI units, written in small-field (with case control, tabs, comments and
  `+` continuations), large-field (`*` continuations) and free-field (blank-field
  continuations, an INCLUDE split over two lines) formats. The three must read the same.
- beam_mm.bdf: the same beam in mm-t-s units (coordinates x 1000, E in MPa, rho in t/mm^3).
- cantilever.bdf: 10 CBARs with a PBAR, SPC1 123456 at the root grid (set 1).
- coords.bdf: CORD2R/CORD2C systems (a RID chain), GRIDs with CP and CD, CONM2 masses with
  offsets and inertia in CID 0, 1 and -1, CBARs oriented in a CD system and in basic
  (OFFT B), a PBAR with I12 != 0.
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))

N_ELEMENTS = 20
LENGTH = 10.0


def real8(v):
    """A real in at most 8 characters, NASTRAN style (2.1+11, .05, 7850.), exactly v."""
    r = repr(float(v))
    if "e" not in r:
        r = r.rstrip("0")
        r = r[1:] if r.startswith("0.") and len(r) > 2 else r
        if len(r) <= 8:
            return r
    for p in range(1, 8):
        g = "%.*g" % (p, v)
        if float(g) != v:
            continue
        if "e" in g:
            m, e = g.split("e")
            if "." not in m:
                m += "."
            s = m + ("%+d" % int(e))
        else:
            s = g if "." in g else g + "."
        if s.startswith("0.") and len(s) > 2:
            s = s[1:]
        elif s.startswith("-0.") and len(s) > 3:
            s = "-" + s[2:]
        if len(s) <= 8:
            return s
    raise ValueError(v)


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return real8(v)
    return str(v)


def small(name, fields, marker_base=None):
    """Small-field card: 8 data fields a line, explicit `+` markers on continuations."""
    lines = []
    chunks = [fields[i:i + 8] for i in range(0, len(fields), 8)] or [[]]
    for k, chunk in enumerate(chunks):
        first = name if k == 0 else "+%s%d" % (marker_base, k)
        body = "".join("%-8s" % fmt(f) for f in chunk)
        if k + 1 < len(chunks):
            body = "%-64s+%s%d" % (body, marker_base, k + 1)
        lines.append(("%-8s" % first + body).rstrip())
    return "\n".join(lines) + "\n"


def large(name, fields, marker_base):
    """Large-field card: 4 data fields of 16 columns a line, `*` continuations."""
    lines = []
    chunks = [fields[i:i + 4] for i in range(0, len(fields), 4)] or [[]]
    for k, chunk in enumerate(chunks):
        first = name + "*" if k == 0 else "*%s%d" % (marker_base, k)
        body = "".join("%-16s" % fmt(f) for f in chunk)
        if k + 1 < len(chunks):
            body = "%-64s*%s%d" % (body, marker_base, k + 1)
        lines.append(("%-8s" % first + body).rstrip())
    return "\n".join(lines) + "\n"


def free(name, fields):
    """Free-field card: commas, blank-first-field continuations after 8 data fields."""
    chunks = [fields[i:i + 8] for i in range(0, len(fields), 8)] or [[]]
    lines = []
    for k, chunk in enumerate(chunks):
        lines.append((name if k == 0 else "") + "," + ",".join(fmt(f) for f in chunk))
    return "\n".join(lines) + "\n"


def beam_cards(scale_length=1.0, e=2.1e11, rho=7850.0):
    """(name, fields, marker) of the free-free beam; lengths times `scale_length`."""
    cards = []
    for i in range(N_ELEMENTS + 1):
        x = LENGTH * i / N_ELEMENTS * scale_length
        cards.append(("GRID", [i + 1, None, x, 0.0, 0.0], "G%d" % (i + 1)))
    for i in range(N_ELEMENTS):
        cards.append(("CBAR", [i + 1, 7, i + 1, i + 2, 0.0, 1.0, 1.0], "B%d" % (i + 1)))
    dims = [0.05 * scale_length, 0.06 * scale_length]
    cards.append(("PBARL", [7, 3, None, "BAR", None, None, None, None] + dims, "P7"))
    material = ("MAT1", [3, e, None, 0.3, rho], "M3")
    return cards, material


def write(name, text):
    with open(os.path.join(HERE, name), "w") as f:
        f.write(text)


def beam_decks():
    cards, material = beam_cards()
    # Small field: executive and case control, comments, tabs in the first GRIDs.
    out = ["$ free-free steel beam, 20 CBARs, SI units\nSOL 103\nCEND\nTITLE = FREE-FREE BEAM\n",
           "METHOD = 1\nBEGIN BULK\n$ grids\n"]
    for k, (name, fields, marker) in enumerate(cards):
        line = small(name, fields, marker)
        if name == "GRID" and k < 3:
            line = "\t".join([name] + [fmt(f) for f in fields]) + "\n"
        out.append(line)
    out.append("$ material\n" + small(*material) + "ENDDATA\nGRID    999             1.      2.      3.\n")
    write("beam_small.bdf", "".join(out))
    write("beam_material.bdf", "$ steel\n" + large(material[0], material[1], material[2]))
    out = ["$ the same beam in large-field format\n"]
    out += [large(n, f, m) for n, f, m in cards]
    out.append("INCLUDE 'beam_material.bdf'\n")
    write("beam_large.bdf", "".join(out))
    out = ["$ the same beam in free-field format\n"]
    out += [free(n, f) for n, f, _ in cards]
    out.append("INCLUDE 'beam_\n        material.bdf'\nENDDATA\n")
    write("beam_free.bdf", "".join(out))
    # mm-t-s: E [MPa = t/(mm s^2)], rho [t/mm^3].
    cards, material = beam_cards(scale_length=1000.0, e=2.1e5, rho=7.85e-9)
    write("beam_mm.bdf", "$ the beam in mm-t-s units\n" + "".join(small(n, f, m) for n, f, m in cards + [material]))


def cantilever_deck():
    out = ["$ cantilever: 10 CBARs, clamped at grid 1 (SPC1 set 1)\n"]
    for i in range(11):
        out.append(small("GRID", [i + 1, None, float(i), 0.0, 0.0], "G"))
    for i in range(10):
        out.append(small("CBAR", [i + 1, 2, i + 1, i + 2, 0.0, 0.0, 1.0], "B"))
    out.append(small("PBAR", [2, 1, 4e-4, 2e-7, 3e-7, 4e-7], "P"))
    out.append(small("MAT1", [1, 7e10, 2.6e10, None, 2700.0], "M"))
    out.append(small("SPC1", [1, 123456, 1], "S"))
    write("cantilever.bdf", "".join(out))


def coords_deck():
    out = ["$ coordinate systems, CP/CD grids, CONM2 masses, oriented CBARs\n"]
    # System 1: origin (1, 2, 3), z along basic x, x along basic y.
    out.append(small("CORD2R", [1, None, 1.0, 2.0, 3.0, 2.0, 2.0, 3.0, 1.0, 3.0, 3.0], "C1"))
    # System 2, cylindrical, defined in system 1: z along basic x, x along basic z.
    out.append(small("CORD2C", [2, 1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0], "C2"))
    # System 3: rotated 45 degrees about basic z.
    out.append(small("CORD2R", [3, None, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0], "C3"))
    out.append(small("GRID", [10, 2, 2.0, 90.0, 0.5, 2], "G"))
    out.append(small("GRID", [11, 1, 1.0, 1.0, 1.0, 1], "G"))
    out.append(small("GRID", [12, None, 3.0, 0.0, 0.0], "G"))
    out.append(small("GRID", [13, 3, 2.0, 0.0, 0.0], "G"))
    out.append(small("GRID", [14, None, 5.0, 3.0, 4.0], "G"))
    out.append(small("CONM2", [100, 12, None, 2.0, 0.1, 0.2, 0.3, None, 1.0, 0.1, 2.0, 0.2, 0.3, 3.0], "M0"))
    out.append(small("CONM2", [101, 12, 1, 1.0, 1.0, 0.0, 0.0, None, 4.0, 0.5, 5.0, None, None, 6.0], "M1"))
    out.append(small("CONM2", [102, 12, -1, 1.0, 4.0, 1.0, 0.0], "M2"))
    # Bar 20 from grid 11 (CD = system 1) to 14 along basic x: X = (1, 0, 0) in system 1 is
    # basic y. Bar 21: the same vector in basic (OFFT B) would be the axis, so (0, 0, 1).
    out.append(small("CBAR", [20, 5, 11, 14, 1.0, 0.0, 0.0], "B"))
    out.append(small("CBAR", [21, 5, 11, 14, 0.0, 0.0, 1.0, "BGG"], "B"))
    out.append(small("PBAR", [5, 1, 1.0, 2.0, 1.0, 0.5, None, None, None, None, None, None, None, None, None, None, None, None, 0.5], "P"))
    out.append(small("MAT1", [1, 1.0e3, None, 0.25, 1.0], "M"))
    write("coords.bdf", "".join(out))


if __name__ == "__main__":
    beam_decks()
    cantilever_deck()
    coords_deck()
