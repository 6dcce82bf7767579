#!/usr/bin/env python3
"""The reference library on the mesh `cargo bench --bench colour` writes.

Reads /tmp/shellprint-bench.3mf (or the file given) with lib3mf, the 3MF
Consortium's reference C++ library (Python package `lib3mf`), so that its
model holds the same mesh with the same per-vertex colour group and
per-triangle colour properties, then times lib3mf writing that model as a
3MF (lib3mf's writer: XML + zip, from its model in memory) a few times.
Prints best and median wall time and the process's CPU time per write.

    pip install lib3mf
    cargo bench --bench colour      # writes /tmp/shellprint-bench.3mf
    python3 scripts/bench_lib3mf.py [FILE.3mf] [RUNS]
"""

import os
import sys
import tempfile
import time

import lib3mf


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(tempfile.gettempdir(), "shellprint-bench.3mf")
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    t0 = time.perf_counter()
    model.QueryReader("3mf").ReadFromFile(path)
    read_s = time.perf_counter() - t0
    triangles = vertices = 0
    it = model.GetMeshObjects()
    while it.MoveNext():
        mesh = it.GetCurrentMeshObject()
        triangles += mesh.GetTriangleCount()
        vertices += mesh.GetVertexCount()
    colours = 0
    groups = model.GetColorGroups()
    while groups.MoveNext():
        colours += groups.GetCurrentColorGroup().GetCount()
    print(
        f"lib3mf {'.'.join(map(str, wrapper.GetLibraryVersion()[:3]))}: {triangles} triangles, "
        f"{vertices} vertices, {colours} colours in colour groups; read in {read_s:.3f} s"
    )
    if colours == 0:
        sys.exit("the model has no colour group: expected the bench's per-vertex-colour 3MF")
    out = os.path.join(tempfile.gettempdir(), "lib3mf-bench.3mf")
    writer = model.QueryWriter("3mf")
    wall, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        writer.WriteToFile(out)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    wall.sort()
    cpu.sort()
    print(
        f"{'lib3mf 3MF, per-vertex colour':<34} best {wall[0]:.3f} s, median {wall[runs // 2]:.3f} s "
        f"(CPU median {cpu[runs // 2]:.3f} s)"
    )
    print(f"  {os.path.getsize(out) // 1_000_000} MB on disk")
    os.remove(out)


if __name__ == "__main__":
    main()
