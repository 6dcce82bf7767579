#!/usr/bin/env python3
"""Checks shellprint's colour outputs with programs that are not shellprint.

For each shell NAME in the folder given, expects the files that
scripts/check_colour_outputs.sh writes:

  NAME.ply            binary PLY with vertex colours (the reference colours)
  NAME-vertex.3mf     per-vertex colour
  NAME-texture.3mf    the pattern as a texture
  NAME.wrl            VRML 2.0, colorPerVertex
  NAME.obj/.mtl/.png  OBJ with texture
  NAME-paint.3mf      4 filaments, PrusaSlicer paint (optional)
  NAME-paint-both.3mf 4 filaments, PrusaSlicer and Bambu paint (optional)

and checks:
  * every 3MF loads in lib3mf (the 3MF Consortium's reference library) in
    strict mode with no warnings (the Bambu-painted one: non-strict, its only
    warnings the unprefixed paint_color attribute), every mesh object is
    manifold and oriented, and its counts are the PLY's (read by trimesh);
  * colour-group colours read back by lib3mf at every triangle corner are the
    PLY's vertex colours;
  * the texture read back by lib3mf (PNG decoded by Pillow), sampled as the
    Materials spec says at every corner's texture coordinates, is the PLY's
    vertex colour within 2/255 (the centres of caps, where corners of one
    vertex take different coordinates, aside: at most 2 vertices);
  * VRML parsed by a small parser of its own: point and colour counts, colours;
  * OBJ read by trimesh: vertices, and its texture sampled at its UVs;
  * paint attributes decoded with printing.md's table, one per triangle, each
    the filament nearest to the mean of the triangle's vertex colours.
Prints one line per check and "N passed, M failed".
"""

import io
import re
import sys
import zipfile
from pathlib import Path

import lib3mf
import numpy as np
import trimesh
from PIL import Image

TOL = 2  # colour tolerance, 1/255 units (the 2/255)
PAINT_CODES = {"4": 1, "8": 2, "0C": 3, "1C": 4}  # printing.md
MAX_MULTIVALUED = 2  # cap centres

results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(("ok   " if ok else "FAIL ") + name + (f": {detail}" if detail else ""))
    return ok


def read_3mf(path, strict=True):
    w = lib3mf.get_wrapper()
    model = w.CreateModel()
    reader = model.QueryReader("3mf")
    reader.SetStrictModeActive(strict)
    reader.ReadFromFile(str(path))
    warnings = [reader.GetWarning(i)[1] for i in range(reader.GetWarningCount())]
    return model, warnings


def mesh_objects(model):
    it = model.GetMeshObjects()
    out = []
    while it.MoveNext():
        out.append(it.GetCurrentMeshObject())
    return out


def triangles_of(obj):
    return np.array([list(t.Indices) for t in obj.GetTriangleIndices()], dtype=np.int64)


def properties_of(obj):
    """Per triangle: (resource id, [p1, p2, p3])."""
    props = obj.GetAllTriangleProperties()
    return [(p.ResourceID, list(p.PropertyIDs)) for p in props]


def sample(img, u, v, wrap_u):
    """Bilinear per the 3MF Materials spec: (0,0) lower left, texel centres."""
    h, w, _ = img.shape
    x = u * w - 0.5
    y = (1.0 - v) * h - 0.5
    x0 = np.floor(x).astype(np.int64)
    y0 = np.floor(y).astype(np.int64)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    if wrap_u:
        xa, xb = x0 % w, (x0 + 1) % w
    else:
        xa, xb = np.clip(x0, 0, w - 1), np.clip(x0 + 1, 0, w - 1)
    ya, yb = np.clip(y0, 0, h - 1), np.clip(y0 + 1, 0, h - 1)
    f = img.astype(np.float64)
    top = f[ya, xa] * (1 - fx) + f[ya, xb] * fx
    bot = f[yb, xa] * (1 - fx) + f[yb, xb] * fx
    return np.rint(top * (1 - fy) + bot * fy).astype(np.int64)


def check_3mf_geometry(label, path, ply, strict=True, allowed_warning=None):
    try:
        model, warnings = read_3mf(path, strict)
    except Exception as e:  # lib3mf raises on any strict-mode problem
        check(f"{label}: lib3mf reads it {'strictly' if strict else ''}", False, str(e))
        return None
    if allowed_warning is None:
        check(f"{label}: lib3mf strict, no warnings", not warnings, "; ".join(set(warnings)))
    else:
        bad = [x for x in warnings if x != allowed_warning]
        check(f"{label}: lib3mf, only '{allowed_warning}' warnings", not bad, "; ".join(set(bad)))
    objs = mesh_objects(model)
    check(f"{label}: one mesh object", len(objs) == 1, str(len(objs)))
    obj = objs[0]
    check(f"{label}: manifold and oriented", obj.IsManifoldAndOriented())
    nv, nt = obj.GetVertexCount(), obj.GetTriangleCount()
    check(
        f"{label}: {nv} vertices, {nt} triangles as the PLY",
        (nv, nt) == (len(ply.vertices), len(ply.faces)),
        f"PLY {len(ply.vertices)}, {len(ply.faces)}",
    )
    check(f"{label}: unit millimetre", model.GetUnit() == lib3mf.ModelUnit.MilliMeter)
    tris = triangles_of(obj)
    check(f"{label}: triangles as the PLY's", np.array_equal(tris, np.asarray(ply.faces)))
    return model, obj, tris


def check_vertex_3mf(label, path, ply, colours):
    got = check_3mf_geometry(label, path, ply)
    if got is None:
        return
    model, obj, tris = got
    props = properties_of(obj)
    groups = {}
    it = model.GetColorGroups()
    while it.MoveNext():
        g = it.GetCurrentColorGroup()
        groups[g.GetResourceID()] = g
    check(f"{label}: every triangle has a colour-group pid", all(r in groups for r, _ in props))
    if not all(r in groups for r, _ in props):
        return
    cache = {}
    worst = 0
    for t, (rid, ps) in enumerate(props):
        for k in range(3):
            key = (rid, ps[k])
            if key not in cache:
                c = groups[rid].GetColor(ps[k])
                cache[key] = (c.Red, c.Green, c.Blue)
            worst = max(worst, int(np.abs(np.array(cache[key]) - colours[tris[t][k]]).max()))
    check(f"{label}: colours read back are the vertex colours", worst == 0, f"worst {worst}/255")


def check_texture_3mf(label, path, ply, colours):
    got = check_3mf_geometry(label, path, ply)
    if got is None:
        return
    model, obj, tris = got
    props = properties_of(obj)
    it = model.GetTexture2DGroups()
    it.MoveNext()
    group = it.GetCurrentTexture2DGroup()
    texture = group.GetTexture2D()
    buf = texture.GetAttachment().WriteToBuffer()
    img = np.asarray(Image.open(io.BytesIO(bytes(buf))).convert("RGB"))
    wrap_u = texture.GetTileStyleUV()[0] == lib3mf.TextureTileStyle.Wrap
    gid = group.GetResourceID()
    check(f"{label}: every triangle uses the texture group", all(r == gid for r, _ in props))
    ids = sorted({p for _, ps in props for p in ps})
    uv = {i: group.GetTex2Coord(i) for i in ids}
    corners = np.array([[uv[p].U, uv[p].V] for _, ps in props for p in ps])
    samples = sample(img, corners[:, 0], corners[:, 1], wrap_u)
    verts = tris.reshape(-1)
    diff = np.abs(samples - colours[verts]).max(axis=1)
    # Vertices whose corners disagree among themselves (cap centres).
    per_vertex = {}
    for v, s in zip(verts, map(tuple, samples)):
        per_vertex.setdefault(v, set()).add(s)
    multi = {v for v, s in per_vertex.items() if max(np.ptp(np.array(list(s)), axis=0)) > TOL}
    check(f"{label}: at most {MAX_MULTIVALUED} multi-valued vertices (cap centres)", len(multi) <= MAX_MULTIVALUED, str(len(multi)))
    mask = np.array([v not in multi for v in verts])
    worst = int(diff[mask].max()) if mask.any() else 0
    check(f"{label}: texture at every corner is the vertex colour", worst <= TOL, f"worst {worst}/255")


def check_paint(label, path, ply, colours, strict, allowed_warning=None):
    got = check_3mf_geometry(label, path, ply, strict=strict, allowed_warning=allowed_warning)
    if got is None:
        return
    with zipfile.ZipFile(path) as z:
        text = z.read("3D/3dmodel.model").decode()
        names = z.namelist()
    meta = re.search(r'<metadata name="shellprint:FilamentColours">([^<]*)</metadata>', text)
    check(f"{label}: filament colours in the metadata", meta is not None)
    filaments = [tuple(int(c[i:i + 2], 16) for i in (1, 3, 5)) for c in meta.group(1).split()]
    check(f"{label}: 4 filaments", len(filaments) == 4, str(filaments))
    check(f"{label}: PrusaSlicer config part", "Metadata/Slic3r_PE.config" in names)
    tri_re = re.compile(r"<triangle ([^>]*)/>")
    attr_re = re.compile(r'([\w:]+)="([^"]*)"')
    codes, bambu_same = [], True
    for m in tri_re.finditer(text):
        a = dict(attr_re.findall(m.group(1)))
        codes.append(a.get("slic3rpe:mmu_segmentation"))
        if "paint_color" in a and a["paint_color"] != codes[-1]:
            bambu_same = False
    check(f"{label}: a paint code on every triangle", all(c in PAINT_CODES for c in codes), str(set(codes) - set(PAINT_CODES)))
    check(f"{label}: paint_color equals mmu_segmentation", bambu_same)
    if not all(c in PAINT_CODES for c in codes):
        return
    extruder = np.array([PAINT_CODES[c] for c in codes]) - 1
    _, _, tris = got
    # The intended filament: nearest, in the "redmean" metric, to the mean of
    # the triangle's vertex colours (sRGB), as the README says.
    mean = colours[tris].astype(np.float64).mean(axis=1)
    pal = np.array(filaments, dtype=np.float64)
    r = (mean[:, None, 0] + pal[None, :, 0]) / 2
    d = mean[:, None, :] - pal[None, :, :]
    dist = (2 + r / 256) * d[..., 0] ** 2 + 4 * d[..., 1] ** 2 + (2 + (255 - r) / 256) * d[..., 2] ** 2
    nearest = dist.argmin(axis=1)
    agree = float((nearest == extruder).mean())
    check(f"{label}: each triangle painted with its intended filament", agree >= 0.999, f"{100 * agree:.2f}%")
    used = np.bincount(extruder, minlength=4)
    check(f"{label}: every filament used", bool((used > 0).all()), str(used.tolist()))


def parse_vrml(path):
    text = Path(path).read_text()

    def block(start):
        i = text.index(start) + len(start)
        j = text.index("]", i)
        return text[i:j]

    nums = lambda s: [float(x) for x in re.split(r"[\s,]+", s.strip()) if x]
    pts = np.array(nums(block("point ["))).reshape(-1, 3)
    cols = np.array(nums(block("color ["))).reshape(-1, 3)
    idx = np.array(nums(block("coordIndex [")), dtype=np.int64).reshape(-1, 4)
    return pts, cols, idx


def check_vrml(label, path, ply, colours):
    if not check(f"{label}: header", Path(path).read_text().startswith("#VRML V2.0 utf8\n")):
        return
    pts, cols, idx = parse_vrml(path)
    check(f"{label}: {len(pts)} points as the PLY", len(pts) == len(ply.vertices))
    check(f"{label}: a colour per point", len(cols) == len(pts))
    check(f"{label}: faces closed by -1", bool((idx[:, 3] == -1).all()) and len(idx) == len(ply.faces))
    worst = int(np.abs(np.rint(cols * 255) - colours).max())
    check(f"{label}: colours", worst <= 1, f"worst {worst}/255")
    check(f"{label}: coordinates", float(np.abs(pts - ply.vertices).max()) < 1e-4)


def nearest_vertices(ref, query, cell=1e-3):
    """Index of the nearest point of `ref` to each of `query` (grid hash)."""
    grid = {}
    for i, k in enumerate(map(tuple, np.floor(ref / cell).astype(np.int64))):
        grid.setdefault(k, []).append(i)
    out = np.empty(len(query), dtype=np.int64)
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]
    for j, q in enumerate(query):
        k = np.floor(q / cell).astype(np.int64)
        cand = [i for o in offsets for i in grid.get((k[0] + o[0], k[1] + o[1], k[2] + o[2]), [])]
        if not cand:
            raise ValueError(f"no vertex near {q}")
        out[j] = cand[int(np.argmin(((ref[cand] - q) ** 2).sum(axis=1)))]
    return out


def check_obj(label, path, ply, colours):
    m = trimesh.load(path, process=False, force="mesh")
    # trimesh splits vertices where texture coordinates differ (the seam).
    check(f"{label}: trimesh reads {len(m.vertices)} vertices, {len(m.faces)} faces", len(m.faces) == len(ply.faces) and len(m.vertices) >= len(ply.vertices))
    img = m.visual.material.image
    check(f"{label}: texture found through the MTL", img is not None)
    if img is None:
        return
    img = np.asarray(img.convert("RGB"))
    uv = np.asarray(m.visual.uv)
    # The colour of each trimesh vertex is the PLY vertex at its position.
    index = nearest_vertices(np.asarray(ply.vertices), np.asarray(m.vertices))
    ref = colours[index]
    got = sample(img, uv[:, 0], uv[:, 1], True)  # OBJ textures repeat
    samples = {}
    for i, s in zip(index, map(tuple, got)):
        samples.setdefault(i, set()).add(s)
    multi = {i for i, s in samples.items() if max(np.ptp(np.array(list(s)), axis=0)) > TOL}
    check(f"{label}: at most {MAX_MULTIVALUED} multi-valued vertices (cap centres)", len(multi) <= MAX_MULTIVALUED, str(len(multi)))
    mask = np.array([i not in multi for i in index])
    diff = np.abs(got - ref).max(axis=1)[mask]
    check(f"{label}: texture at the UVs is the vertex colour", int(diff.max()) <= TOL, f"worst {int(diff.max())}/255")


def main(folder):
    folder = Path(folder)
    for ply_path in sorted(folder.glob("*.ply")):
        name = ply_path.stem
        ply = trimesh.load(ply_path, process=False)
        colours = np.asarray(ply.visual.vertex_colors)[:, :3].astype(np.int64)
        print(f"== {name}: {len(ply.vertices)} vertices, {len(ply.faces)} faces (PLY by trimesh)")
        check(f"{name}.ply: colours read", colours.shape == (len(ply.vertices), 3))
        check_vertex_3mf(f"{name}-vertex.3mf", folder / f"{name}-vertex.3mf", ply, colours)
        check_texture_3mf(f"{name}-texture.3mf", folder / f"{name}-texture.3mf", ply, colours)
        check_vrml(f"{name}.wrl", folder / f"{name}.wrl", ply, colours)
        check_obj(f"{name}.obj", folder / f"{name}.obj", ply, colours)
        if (folder / f"{name}-paint.3mf").exists():
            check_paint(f"{name}-paint.3mf", folder / f"{name}-paint.3mf", ply, colours, strict=True)
        if (folder / f"{name}-paint-both.3mf").exists():
            check_paint(f"{name}-paint-both.3mf", folder / f"{name}-paint-both.3mf", ply, colours, strict=False, allowed_warning="Invalid Attribute in namespace.")
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if results and passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
