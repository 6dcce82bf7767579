#!/usr/bin/env python3
"""C++ Manifold (manifold3d from PyPI) on the very pieces shellprint unites
when it fuses a shell's whorls, for the side-by-side in BENCHMARKS.md.

    SHELLPRINT_FUSION_PIECES=/tmp/pieces shellprint generate --preset nautilus \\
        --tolerance 0.0025 --max-triangles 4000000 -o /tmp/n.stl --overwrite
    python3 scripts/bench_fusion_manifold.py /tmp/pieces

shellprint's own boolean time is in its summary ("… s of it the boolean").
Prints the pieces' triangles, Manifold's union time (best of --runs, loading
and building the operands excluded) for its batch union and for a balanced tree of pairwise unions
(shellprint's order), and the union's triangles and volume.
Needs `pip install trimesh numpy manifold3d`."""
import argparse
import time
from pathlib import Path

import manifold3d as m3
import numpy as np
import trimesh


def load(dir_: Path):
    parts = []
    for f in sorted(dir_.glob("piece-*.ply")):
        t = trimesh.load(f, process=False)
        mesh = m3.Mesh(vert_properties=np.asarray(t.vertices, dtype=np.float32),
                       tri_verts=np.asarray(t.faces, dtype=np.uint32))
        parts.append((f.name, len(t.faces), mesh))
    return parts


def tree(ms):
    while len(ms) > 1:
        nxt = [ms[i] + ms[i + 1] for i in range(0, len(ms) - 1, 2)]
        if len(ms) % 2:
            nxt.append(ms[-1])
        ms = nxt
    return ms[0]


def timed(f, make_operands, runs):
    best, out = float("inf"), None
    for _ in range(runs):
        operands = make_operands()
        t0 = time.perf_counter()
        out = f(operands)
        out.num_tri()  # Manifold is lazy: force the boolean
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", type=Path)
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    parts = load(a.dir)
    if not parts:
        raise SystemExit(f"{a.dir}: no piece-*.ply (the shell was not fused: see generate's summary)")
    tris = sum(n for _, n, _ in parts)
    print(f"{len(parts)} pieces, {tris} triangles in")
    # A Manifold caches its boolean result, so each run builds fresh operands.
    fresh = lambda: [m3.Manifold(m) for _, _, m in parts]
    for k, ms in enumerate(fresh()):
        if ms.status() != m3.Error.NoError:
            raise SystemExit(f"{parts[k][0]}: not a manifold for Manifold: {ms.status()}")
    t_batch, u = timed(lambda ms: m3.Manifold.batch_boolean(ms, m3.OpType.Add), fresh, a.runs)
    print(f"manifold3d batch_boolean(Add): {t_batch:.2f} s, {u.num_tri()} triangles, volume {u.volume():.1f} mm3")
    t_tree, u = timed(tree, fresh, a.runs)
    print(f"manifold3d balanced pairwise tree: {t_tree:.2f} s, {u.num_tri()} triangles, volume {u.volume():.1f} mm3")


main()
