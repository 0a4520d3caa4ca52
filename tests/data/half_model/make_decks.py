"""Writes the airframe-like frame of tests/physics/half_model.rs as bulk data (free field,
SI units): `airframe_half.bdf`, the starboard side (y >= 0) with the parts on the plane of
symmetry y = 0 whole, and `airframe_full.bdf`, the whole structure, written out with both
wings, tails, struts, engines and their masses (the mirror GRIDs numbered id + 1000). The
half has SET1 1: the wing's nodes and its root.

A synthesized frame, not an aircraft: a fuselage beam along x on the plane, swept wings
with dihedral, a wing strut (CROD), an engine on an RBE2 below each wing with a CONM2,
horizontal tails, a fin on the plane, centreline masses. Run `python3 make_decks.py`.
"""

# (id, x, y, z): the fuselage, the fin and their masses lie on the plane y = 0.
fuselage = [(i + 1, 2.0 * i, 0.0, 0.0) for i in range(11)]
wing = [(101 + i, 8.0 + 0.25 * y, y, 0.06 * y) for i, y in enumerate([2.0 * (k + 1) for k in range(8)])]
tail = [(201 + i, 18.0 + 0.3 * y, y, 0.4) for i, y in enumerate([1.5, 3.0, 4.5])]
fin = [(301 + i, 20.0 + 0.3 * z, 0.0, z) for i, z in enumerate([1.0, 2.0, 3.0])]
w3 = wing[2]
engine = (150, w3[1] - 2.0, w3[2], w3[3] - 1.0)

side_nodes = wing + tail + [engine]
plane_nodes = fuselage + fin


def chain(first, nodes):
    ids = [first] + [n[0] for n in nodes]
    return list(zip(ids[:-1], ids[1:]))


# (GA, GB, PID, orientation vector): the fuselage's and the fin's section axes lie along and
# across the plane's normal (so that they are their own mirror images).
bars_plane = [(a, b, 1, (0.0, 0.0, 1.0)) for a, b in chain(1, fuselage[1:])]
bars_plane += [(a, b, 4, (0.0, 1.0, 0.0)) for a, b in chain(11, fin)]
bars_side = [(a, b, 2, (0.0, 0.0, 1.0)) for a, b in chain(5, wing)]
bars_side += [(a, b, 3, (0.0, 0.0, 1.0)) for a, b in chain(10, tail)]
rods_side = [(4, 102)]
rbe2_side = [(103, 150)]
# (node, mass, offset, (I11, I21, I22, I31, I32, I33))
masses_plane = [(n, 2000.0, (0.0, 0.0, 0.0), (1000.0, 0.0, 3000.0, 0.0, 0.0, 3000.0)) for n in (2, 5, 8, 10)]
masses_plane.append((303, 150.0, (0.5, 0.0, 0.2), (20.0, 0.0, 30.0, 4.0, 0.0, 25.0)))
masses_side = [(150, 3000.0, (0.3, 0.0, -0.2), (800.0, 50.0, 2500.0, 30.0, 20.0, 2600.0)), (108, 80.0, (0.0, 0.0, 0.0), (0.0,) * 6)]

MIRROR = 1000


def m(n):
    """The mirror GRID of a node of the half (nodes on the plane are their own)."""
    return n + MIRROR if n in {s[0] for s in side_nodes} else n


def deck(full):
    out = ["$ " + ("whole airframe-like frame" if full else "starboard half, plane y = 0"), "$ written by make_decks.py", "BEGIN BULK"]
    nodes = plane_nodes + side_nodes
    if full:
        nodes += [(m(n), x, -y, z) for n, x, y, z in side_nodes]
    for n, x, y, z in nodes:
        out.append(f"GRID,{n},,{x!r},{y!r},{z!r}")
    eid = 1
    bars = bars_plane + bars_side
    if full:
        bars += [(m(a), m(b), p, (v[0], -v[1], v[2])) for a, b, p, v in bars_side]
    for a, b, p, v in bars:
        out.append(f"CBAR,{eid},{p},{a},{b},{v[0]!r},{v[1]!r},{v[2]!r}")
        eid += 1
    rods = rods_side + ([(m(a), m(b)) for a, b in rods_side] if full else [])
    for a, b in rods:
        out.append(f"CROD,{eid},5,{a},{b}")
        eid += 1
    rbes = rbe2_side + ([(m(a), m(b)) for a, b in rbe2_side] if full else [])
    for a, b in rbes:
        out.append(f"RBE2,{eid},{a},123456,{b}")
        eid += 1
    masses = masses_plane + masses_side
    if full:
        # Reflected: the offset's y and the products of inertia with y change sign.
        masses += [(m(n), w, (o[0], -o[1], o[2]), (i[0], -i[1], i[2], i[3], -i[4], i[5])) for n, w, o, i in masses_side]
    for n, w, o, i in masses:
        out.append(f"CONM2,{eid},{n},0,{w!r},{o[0]!r},{o[1]!r},{o[2]!r},")
        out.append(f",{i[0]!r},{i[1]!r},{i[2]!r},{i[3]!r},{i[4]!r},{i[5]!r}")
        eid += 1
    if not full:
        # The starboard wing and its root node, for the modal kinetic energy by region.
        out += ["SET1,1,5,101,102,103,104,105,106", ",107,108"]
    out += [
        "MAT1,1,7.0e10,,0.33,2700.0",
        "PBAR,1,1,0.2,0.05,0.06,0.1",
        "PBAR,2,1,0.05,0.002,0.0004,0.001",
        "PBAR,3,1,0.02,0.0005,0.0001,0.0002",
        "PBAR,4,1,0.03,0.001,0.0003,0.0005",
        "PROD,5,1,0.002",
        "ENDDATA",
    ]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    for name, full in [("airframe_half.bdf", False), ("airframe_full.bdf", True)]:
        with open(os.path.join(here, name), "w") as f:
            f.write(deck(full))
