#!/usr/bin/env python3
"""`shellprint fuse` against C++ Manifold (manifold3d, through trimesh):
overlapping parts written by trimesh, fused by shellprint, read back by
trimesh; the result must be one watertight, consistently wound body whose
volume is Manifold's union volume (same input) to 1e-4.
Needs `pip install trimesh numpy manifold3d`. Usage: scripts/check_fuse.py BIN"""
import subprocess, sys, tempfile
from pathlib import Path

import manifold3d as m3
import numpy as np
import trimesh

def manifold_volume(parts):
    ms = [m3.Manifold(m3.Mesh(vert_properties=np.asarray(p.vertices, dtype=np.float32),
                              tri_verts=np.asarray(p.faces, dtype=np.uint32))) for p in parts]
    return m3.Manifold.batch_boolean(ms, m3.OpType.Add).volume()

def cases():
    a = trimesh.creation.icosphere(subdivisions=5, radius=10.0)
    b = trimesh.creation.icosphere(subdivisions=5, radius=10.0)
    b.apply_translation([12.0, 0.5, 0.25])
    yield "two spheres", [a, b]
    box = trimesh.creation.box(extents=[10, 10, 10])
    cyl = trimesh.creation.cylinder(radius=3.0, height=20.0, sections=96)
    cyl.apply_translation([2.0, 1.0, 0.0])
    ring = trimesh.creation.torus(major_radius=8.0, minor_radius=2.0, major_sections=96, minor_sections=48)
    yield "box, rod through it, ring around it", [box, cyl, ring]

def main():
    binary = sys.argv[1]
    failed = 0
    with tempfile.TemporaryDirectory() as d:
        for k, (name, parts) in enumerate(cases()):
            src, out = Path(d) / f"in{k}.stl", Path(d) / f"out{k}.stl"
            trimesh.util.concatenate(parts).export(src)
            subprocess.run([binary, "fuse", str(src), "-o", str(out)], check=True,
                           stdout=subprocess.DEVNULL)
            m = trimesh.load(out)
            want = manifold_volume(parts)
            ok = (m.is_watertight and m.is_winding_consistent and m.body_count == 1
                  and abs(m.volume - want) <= 1e-4 * want)
            print(f"{'ok  ' if ok else 'FAIL'} {name}: watertight {m.is_watertight}, "
                  f"bodies {m.body_count}, volume {m.volume:.3f} mm3, Manifold {want:.3f} mm3")
            failed += not ok
    print(f"{2 - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)

main()
