//! Wall thickness per vertex by ray casting: from each vertex along the
//! inward normal to the first hit on another part of the surface (the
//! vertex's own triangles skipped). Minimum, percentiles, and the connected
//! regions thinner than the profile's minimum, with their area and place.

use super::options::{
    BURIED_PROBE_REL, MAX_REGIONS, MICRO_GAP_OF_WALL, RAY_T_MIN_REL, THIN_TOLERANCE_MM,
};
use crate::mesh::Mesh;
use crate::mesh::bvh::Bvh;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

/// Triangles around each vertex (compressed rows).
pub struct VertexFaces {
    offsets: Vec<u32>,
    faces: Vec<u32>,
}

impl VertexFaces {
    pub fn build(mesh: &Mesh) -> VertexFaces {
        let n = mesh.positions.len();
        let mut offsets = vec![0u32; n + 1];
        for t in &mesh.triangles {
            for &v in t {
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut faces = vec![0u32; offsets[n] as usize];
        for (f, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                faces[fill[v as usize] as usize] = f as u32;
                fill[v as usize] += 1;
            }
        }
        VertexFaces { offsets, faces }
    }

    pub fn of(&self, v: usize) -> &[u32] {
        &self.faces[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}

/// Area-weighted unit vertex normals; zero for unused or cancelling vertices.
pub fn vertex_normals(mesh: &Mesh) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; mesh.positions.len()];
    for &[a, b, c] in &mesh.triangles {
        let (pa, pb, pc) = (
            mesh.positions[a as usize],
            mesh.positions[b as usize],
            mesh.positions[c as usize],
        );
        let w = (pb - pa).cross(pc - pa); // twice the area times the normal
        n[a as usize] += w;
        n[b as usize] += w;
        n[c as usize] += w;
    }
    n.par_iter_mut().for_each(|v| *v = v.normalize_or_zero());
    n
}

/// A third of the area of the triangles around each vertex.
pub fn vertex_areas(mesh: &Mesh) -> Vec<f64> {
    let mut area = vec![0.0; mesh.positions.len()];
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle(t);
        let third = (b - a).cross(c - a).length() / 6.0;
        for &v in &mesh.triangles[t] {
            area[v as usize] += third;
        }
    }
    area
}

/// A connected region of vertices thinner than the profile's minimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThinRegion {
    pub vertices: usize,
    pub area_mm2: f64,
    pub min_mm: f64,
    pub min_at_mm: [f64; 3],
    pub centroid_mm: [f64; 3],
    pub bounds_min_mm: [f64; 3],
    pub bounds_max_mm: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Thickness {
    /// The profile's minimum wall this was compared with.
    pub min_wall_mm: f64,
    /// Analytic normals of the solid, or area-weighted normals of the mesh.
    pub normals: &'static str,
    pub measured_vertices: usize,
    /// Vertices whose ray found no other wall (open meshes) or that have no
    /// normal.
    pub unmeasured_vertices: usize,
    /// Vertices inside another part of a self-intersecting solid (where
    /// whorls overlap): not on the printed surface, not measured.
    pub buried_vertices: usize,
    pub min_mm: Option<f64>,
    pub min_at_mm: Option<[f64; 3]>,
    /// Nearest-rank percentiles of the measured vertices.
    pub p1_mm: Option<f64>,
    pub p5_mm: Option<f64>,
    pub p50_mm: Option<f64>,
    pub below_min_vertices: usize,
    pub below_min_area_mm2: f64,
    /// Vertices facing another part of the surface across an air gap
    /// narrower than the minimum wall (touching whorls: fused powder,
    /// bridged strands); a warning, not a failure.
    pub narrow_gap_vertices: usize,
    pub gap_min_mm: Option<f64>,
    pub gap_min_at_mm: Option<[f64; 3]>,
    /// All regions below the minimum; `regions` lists the largest ones.
    pub region_count: usize,
    pub regions: Vec<ThinRegion>,
}

impl Thickness {
    pub fn ok(&self) -> bool {
        self.below_min_vertices == 0
    }
}

/// Whether a measured thickness counts as below the profile's minimum.
pub fn is_thin(t_mm: f64, min_wall_mm: f64) -> bool {
    t_mm < min_wall_mm - THIN_TOLERANCE_MM
}

/// An exact normal is used where it is within 30° of the mesh's own
/// (area-weighted) one; further off, the vertex lies on a crease (where a
/// union's pieces meet, the exact normal is that of one of the two
/// surfaces, and its ray ran along the other: oliva's suture on
/// hp-mjf-color read 0.23 mm there, 1.09 mm along the mesh's normal).
const EXACT_NORMAL_MIN_COS: f64 = 0.866;
/// Nor where one of the vertex's own faces lies more than 60° off it: the
/// vertex is on a sharp edge, and the exact normal's ray runs along that
/// face, grazing it (achatina on sandstone-cjp, where the lip's flat end
/// meets the outer wall at 90°: 0.21 mm along the outer wall's normal,
/// though the end is a 3.04 mm wall; its area-weighted normal lay only 27°
/// off, the faces of the outer wall being the larger).
const EXACT_FACE_MIN_COS: f64 = 0.5;

/// Thickness marker of a vertex inside another part of the solid.
pub const BURIED: f64 = f64::NEG_INFINITY;
/// Most surface crossings followed by one ray through overlapping parts.
const MAX_UNION_CROSSINGS: usize = 64;

/// Measures every used vertex. `exact_normals`, when given (one per vertex,
/// outward, unit, zero where undefined), replace the mesh's own normals.
/// With `union` (the surface intersects itself, e.g. overlapping whorls,
/// printed by the positive fill rule) rays walk through overlapping parts
/// and vertices buried inside another part are not measured.
/// Returns the summary and the thickness per vertex (NaN where unmeasured,
/// `BURIED` where buried).
pub fn measure(
    mesh: &Mesh,
    bvh: &Bvh,
    vf: &VertexFaces,
    exact_normals: Option<&[DVec3]>,
    min_wall_mm: f64,
    union: bool,
) -> (Thickness, Vec<f64>) {
    let mesh_normals = vertex_normals(mesh);
    let exact = exact_normals.filter(|n| n.len() == mesh.positions.len());
    let diag = mesh
        .bounds()
        .map(|(lo, hi)| (hi - lo).length())
        .unwrap_or(1.0);
    let t_min = RAY_T_MIN_REL * diag;
    let probe_range = BURIED_PROBE_REL * diag;

    // Narrow gaps (e.g. between touching whorls) are looked for up to the
    // minimum wall along the outward normal.
    let gap_range = min_wall_mm;
    let micro_gap = MICRO_GAP_OF_WALL * min_wall_mm;
    // Twice a face's area times its outward normal.
    let face_cross = |t: u32| {
        let [a, b, c] = mesh.triangle(t as usize);
        (b - a).cross(c - a)
    };
    let (per_vertex, gaps): (Vec<f64>, Vec<f64>) = (0..mesh.positions.len())
        .into_par_iter()
        .map(|v| {
            let faces = vf.of(v);
            if faces.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            let n = match exact.map(|e| e[v]) {
                Some(e) if e.length_squared() > 0.25 => Some(e.normalize()),
                _ => None,
            }
            .filter(|e| {
                e.dot(mesh_normals[v]) >= EXACT_NORMAL_MIN_COS
                    && faces
                        .iter()
                        .all(|&t| face_cross(t).normalize_or_zero().dot(*e) >= EXACT_FACE_MIN_COS)
            })
            .unwrap_or(mesh_normals[v]);
            if n == DVec3::ZERO {
                return (f64::NAN, f64::NAN);
            }
            let p = mesh.positions[v];
            let skip = |t: u32| faces.contains(&t);
            let facing = |t: u32, dir: DVec3| face_cross(t).dot(dir);
            // Outward: the air gap to another part facing this one, and (with
            // overlapping parts) whether this vertex is buried in another
            // part: its outward ray first leaves material. Buried vertices
            // are looked for within `probe_range`; one buried deeper is
            // measured as if on the surface, which can only make it thinner.
            let reach = if union {
                probe_range.max(gap_range)
            } else {
                gap_range
            };
            let mut gap = f64::NAN;
            if let Some(h) = bvh.closest_hit(p, n, t_min, reach, skip) {
                if facing(h.triangle, n) > 0.0 {
                    if union {
                        return (BURIED, f64::NAN);
                    }
                } else if h.t < gap_range {
                    gap = h.t;
                }
            }
            // Walk inward: +1 entering a part, −1 leaving; the wall ends
            // where the winding number drops to zero (at the first exit of
            // a solid that does not cross itself), unless the ray enters
            // again within a micro-gap.
            let mut winding = 1i32;
            let mut from = t_min;
            let mut crossed = false;
            for _ in 0..MAX_UNION_CROSSINGS {
                let Some(h) = bvh.closest_hit(p, -n, from, f64::INFINITY, skip) else {
                    return (f64::NAN, gap);
                };
                let leaving = facing(h.triangle, -n) > 0.0;
                from = h.t + t_min.max(h.t * 1e-12);
                if !union && !leaving && !crossed {
                    // A solid's ray meets an entering face first only where
                    // the surface touches itself: a face grazing the start
                    // (within a micro-gap, a boolean's folded flap) is passed;
                    // further on, the wall is where it is.
                    if h.t < micro_gap {
                        continue;
                    }
                    return (h.t, gap);
                }
                winding += if leaving { -1 } else { 1 };
                crossed = true;
                if winding <= 0 {
                    let again = bvh.closest_hit(p, -n, from, h.t + micro_gap, skip);
                    if !again.is_some_and(|g| facing(g.triangle, -n) < 0.0) {
                        return (h.t, gap);
                    }
                }
            }
            (f64::NAN, gap)
        })
        .unzip();
    let narrow: Vec<(f64, usize)> = gaps
        .iter()
        .enumerate()
        .filter(|(_, g)| g.is_finite())
        .map(|(v, &g)| (g, v))
        .collect();
    let narrow_gap_vertices = narrow.len();
    let gap_min = narrow.iter().copied().min_by(|a, b| a.0.total_cmp(&b.0));

    let mut measured: Vec<(f64, u32)> = per_vertex
        .iter()
        .enumerate()
        .filter(|(_, t)| t.is_finite())
        .map(|(v, &t)| (t, v as u32))
        .collect();
    measured.par_sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let used = (0..mesh.positions.len())
        .filter(|&v| !vf.of(v).is_empty())
        .count();
    let buried_vertices = per_vertex.iter().filter(|&&t| t == BURIED).count();
    let pct = |q: f64| -> Option<f64> {
        (!measured.is_empty())
            .then(|| measured[((measured.len() - 1) as f64 * q).floor() as usize].0)
    };

    let thin: Vec<bool> = per_vertex
        .iter()
        .map(|&t| t.is_finite() && is_thin(t, min_wall_mm))
        .collect();
    let areas = vertex_areas(mesh);
    let (region_count, regions) = thin_regions(mesh, &thin, &per_vertex, &areas);
    let below_min_vertices = thin.iter().filter(|&&b| b).count();
    // (An empty float sum is −0.0.)
    let below_min_area_mm2 = 0.0
        + thin
            .iter()
            .zip(&areas)
            .filter(|(t, _)| **t)
            .map(|(_, a)| a)
            .sum::<f64>();

    let summary = Thickness {
        min_wall_mm,
        normals: if exact.is_some() {
            "analytic"
        } else {
            "area-weighted"
        },
        measured_vertices: measured.len(),
        unmeasured_vertices: used - measured.len() - buried_vertices,
        buried_vertices,
        min_mm: measured.first().map(|m| m.0),
        min_at_mm: measured
            .first()
            .map(|m| mesh.positions[m.1 as usize].to_array()),
        p1_mm: pct(0.01),
        p5_mm: pct(0.05),
        p50_mm: pct(0.5),
        below_min_vertices,
        below_min_area_mm2,
        narrow_gap_vertices,
        gap_min_mm: gap_min.map(|g| g.0),
        gap_min_at_mm: gap_min.map(|g| mesh.positions[g.1].to_array()),
        region_count,
        regions,
    };
    (summary, per_vertex)
}

/// Connected components (through triangle edges) of the thin vertices,
/// largest area first; returns the count and the first `MAX_REGIONS`.
fn thin_regions(
    mesh: &Mesh,
    thin: &[bool],
    thickness: &[f64],
    areas: &[f64],
) -> (usize, Vec<ThinRegion>) {
    let mut parent: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if thin[a as usize] && thin[b as usize] {
                let (x, y) = (find(&mut parent, a), find(&mut parent, b));
                if x != y {
                    parent[x.max(y) as usize] = x.min(y);
                }
            }
        }
    }
    struct Acc {
        n: usize,
        area: f64,
        weighted: DVec3,
        min: f64,
        min_at: DVec3,
        lo: DVec3,
        hi: DVec3,
    }
    let mut acc: std::collections::HashMap<u32, Acc> = std::collections::HashMap::new();
    for v in 0..mesh.positions.len() {
        if !thin[v] {
            continue;
        }
        let r = find(&mut parent, v as u32);
        let p = mesh.positions[v];
        let e = acc.entry(r).or_insert(Acc {
            n: 0,
            area: 0.0,
            weighted: DVec3::ZERO,
            min: f64::INFINITY,
            min_at: p,
            lo: p,
            hi: p,
        });
        e.n += 1;
        e.area += areas[v];
        e.weighted += p * areas[v];
        if thickness[v] < e.min {
            e.min = thickness[v];
            e.min_at = p;
        }
        e.lo = e.lo.min(p);
        e.hi = e.hi.max(p);
    }
    let mut regions: Vec<ThinRegion> = acc
        .into_values()
        .map(|a| ThinRegion {
            vertices: a.n,
            area_mm2: a.area,
            min_mm: a.min,
            min_at_mm: a.min_at.to_array(),
            centroid_mm: if a.area > 0.0 {
                (a.weighted / a.area).to_array()
            } else {
                a.min_at.to_array()
            },
            bounds_min_mm: a.lo.to_array(),
            bounds_max_mm: a.hi.to_array(),
        })
        .collect();
    regions.sort_by(|a, b| {
        b.area_mm2
            .total_cmp(&a.area_mm2)
            .then(a.min_mm.total_cmp(&b.min_mm))
    });
    let count = regions.len();
    regions.truncate(MAX_REGIONS);
    (count, regions)
}
