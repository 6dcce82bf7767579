#!/usr/bin/env python3
"""Checks shellprint's G-code with an independent reader, Printrun's gcoder.

    check_gcode.py JOB.gcode SHELL.stl --layer-height 0.2 --perimeters 2 \
        --top 5 --bottom 4 --infill 0.15 --width 0.45 --first-width 0.5 \
        --bed 250 210 210

* The file parses in gcoder; its layer count is the part's height over the
  layer height (within one layer).
* Every move (travel or extrusion) lies inside the bed.
* The filament extruded for walls, skins and infill (`;TYPE:` comments;
  skirt and supports left out) is within 10% of what the profile implies
  for the solid: cut the STL (placed as the slicer places it: standing on
  z = 0, centred on the bed) at every mid-layer height with its own
  triangle-plane cut here, then per layer, with shapely: perimeter loops
  of length L(M buffered by -(w/2 + k s)) each laying s of width; inside
  them solid where the layers within `top`/`bottom` do not all cover it,
  sparse (density rho) elsewhere; volume = h * area deposited.

Prints one line per check and exits 1 if any fails.
"""

import argparse
import math
import struct
import sys

import numpy as np
import shapely
from shapely.geometry import Polygon
from printrun import gcoder

TYPES_COUNTED = {"WALL-OUTER", "WALL-INNER", "SKIN", "FILL"}
BED_TOLERANCE_MM = 0.01


def read_stl(path):
    """Triangles (n, 3, 3) from a binary or ASCII STL."""
    data = open(path, "rb").read()
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if 84 + 50 * n == len(data):
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                                count=n, offset=84)
            return rec["v"].astype(np.float64)
    verts = [list(map(float, l.split()[1:4])) for l in data.decode().splitlines() if l.strip().startswith("vertex")]
    return np.array(verts, dtype=np.float64).reshape(-1, 3, 3)


def section(tris, z):
    """Material of the plane z as a shapely geometry (even-odd of the loops)."""
    zs = tris[:, :, 2]
    above = zs >= z
    cnt = above.sum(axis=1)
    cut = tris[(cnt == 1) | (cnt == 2)]
    ab = cut[:, :, 2] >= z
    segs = []
    for t, a in zip(cut, ab):
        pts = []
        for k in range(3):
            p, q = t[k], t[(k + 1) % 3]
            if a[k] != a[(k + 1) % 3]:
                s = (z - p[2]) / (q[2] - p[2])
                pts.append((round(p[0] + s * (q[0] - p[0]), 7), round(p[1] + s * (q[1] - p[1]), 7)))
        if len(pts) == 2 and pts[0] != pts[1]:
            segs.append(pts)
    if not segs:
        return Polygon()
    polys = list(shapely.polygonize(shapely.linestrings(segs)).geoms)
    geom = Polygon()
    for p in polys:
        geom = geom.symmetric_difference(p)
    return shapely.make_valid(geom)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("gcode")
    ap.add_argument("stl")
    ap.add_argument("--layer-height", type=float, required=True)
    ap.add_argument("--first-layer-height", type=float)
    ap.add_argument("--perimeters", type=int, required=True)
    ap.add_argument("--top", type=int, required=True)
    ap.add_argument("--bottom", type=int, required=True)
    ap.add_argument("--infill", type=float, required=True)
    ap.add_argument("--width", type=float, required=True)
    ap.add_argument("--first-width", type=float, required=True)
    ap.add_argument("--filament", type=float, default=1.75)
    ap.add_argument("--bed", type=float, nargs=3, required=True)
    a = ap.parse_args()
    h = a.layer_height
    h0 = a.first_layer_height or h
    failed = []

    def report(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failed.append(what)

    lines = open(a.gcode).read().splitlines()
    g = gcoder.GCode(lines)

    tris = read_stl(a.stl)
    lo, hi = tris.reshape(-1, 3).min(axis=0), tris.reshape(-1, 3).max(axis=0)
    shift = np.array([a.bed[0] / 2 - (lo[0] + hi[0]) / 2, a.bed[1] / 2 - (lo[1] + hi[1]) / 2, -lo[2]])
    tris = tris + shift
    height = hi[2] - lo[2]
    want_layers = height / h
    report(abs(g.layers_count - want_layers) <= 1.0,
           f"layers: gcoder counts {g.layers_count}, height {height:.3f} mm / {h} mm = {want_layers:.2f}")

    # Every move inside the bed, as gcoder tracks the position.
    worst = None
    moves = 0
    for ln in g.lines:
        if not ln.is_move:
            continue
        moves += 1
        for axis, v, top in (("X", ln.current_x, a.bed[0]), ("Y", ln.current_y, a.bed[1]), ("Z", ln.current_z, a.bed[2])):
            if v is not None and not (-BED_TOLERANCE_MM <= v <= top + BED_TOLERANCE_MM):
                worst = worst or f"{ln.raw} reaches {axis}{v}"
    report(worst is None, f"{moves} moves inside the {a.bed[0]:g} x {a.bed[1]:g} x {a.bed[2]:g} mm bed" + (f": {worst}" if worst else ""))

    # Extruded filament by ;TYPE:, from gcoder's parsed moves.
    kind = None
    by_type = {}
    e_last = 0.0
    for ln in g.lines:
        raw = ln.raw
        if raw.startswith(";TYPE:"):
            kind = raw[6:].strip()
            continue
        if not ln.is_move or ln.e is None:
            if ln.command == "G92" and ln.e is not None:
                e_last = ln.e
            continue
        de = ln.e if ln.relative_e else ln.e - e_last
        if not ln.relative_e:
            e_last = ln.e
        if de > 0 and (ln.x is not None or ln.y is not None):
            by_type[kind] = by_type.get(kind, 0.0) + de
    fil_area = math.pi * a.filament ** 2 / 4
    got = sum(v for k, v in by_type.items() if k in TYPES_COUNTED) * fil_area

    # What the profile implies for the solid.
    n_layers = int(round((height - h0) / h)) + 1
    zs = [h0 / 2] + [h0 + i * h - h / 2 for i in range(1, n_layers)]
    zs = [min(z, height - 1e-6) for z in zs]
    mats = [section(tris, z) for z in zs]
    expect = 0.0
    for i, m in enumerate(mats):
        if m.is_empty:
            continue
        lh = h0 if i == 0 else h
        w = a.first_width if i == 0 else a.width
        s = w - lh * (1 - math.pi / 4)
        deposit = 0.0
        for k in range(a.perimeters):
            deposit += m.buffer(-(w / 2 + k * s), join_style="mitre").boundary.length * s
        inner = m.buffer(-(w / 2 + (a.perimeters - 1) * s + s / 2), join_style="mitre")
        if not inner.is_empty:
            core = inner
            for k in list(range(1, a.top + 1)) + [-k for k in range(1, a.bottom + 1)]:
                j = i + k
                core = core.intersection(mats[j]) if 0 <= j < len(mats) else Polygon()
                if core.is_empty:
                    break
            solid = inner.difference(core)
            deposit += solid.area + a.infill * (inner.area - solid.area)
        expect += lh * deposit
    ratio = got / expect if expect > 0 else float("inf")
    report(abs(ratio - 1) <= 0.10,
           f"walls + skins + infill extruded {got:.0f} mm3, the profile implies {expect:.0f} mm3 (ratio {ratio:.3f})")
    others = {k: round(v * fil_area) for k, v in by_type.items() if k not in TYPES_COUNTED}
    print(f"     (not counted, mm3: {others})")
    print(f"{3 - len(failed)} passed, {len(failed)} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
