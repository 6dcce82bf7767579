//! Watertightness: open and non-manifold edges, inconsistent orientation,
//! inward shells, degenerate and duplicated triangles, self-intersections,
//! number of shells. Each finding says where (triangles, vertices, a point).

use super::options::{DEGENERATE_REL_AREA, MAX_FINDINGS_PER_KIND, WINDING_RAY_DIR};
use crate::mesh::Mesh;
use crate::mesh::bvh::Bvh;
use crate::mesh::intersect::crossing_pairs;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FindingKind {
    OpenEdge,
    NonmanifoldEdge,
    MisorientedEdge,
    InwardShell,
    DegenerateTriangle,
    DuplicateFace,
    SelfIntersection,
}

impl FindingKind {
    pub fn label(self) -> &'static str {
        match self {
            FindingKind::OpenEdge => "open edge",
            FindingKind::NonmanifoldEdge => "non-manifold edge",
            FindingKind::MisorientedEdge => "inconsistently oriented edge",
            FindingKind::InwardShell => "shell with inward normals",
            FindingKind::DegenerateTriangle => "degenerate triangle",
            FindingKind::DuplicateFace => "duplicated face",
            FindingKind::SelfIntersection => "self-intersection",
        }
    }
}

/// One defect and where it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    pub kind: FindingKind,
    pub triangles: Vec<u32>,
    pub vertices: Vec<u32>,
    pub at_mm: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Watertight {
    /// No open, non-manifold or misoriented edge, no inward shell, no
    /// duplicated face (the 3MF "must" rules). Self-intersections and
    /// degenerate triangles are reported as warnings only.
    pub ok: bool,
    pub shells: usize,
    pub euler_characteristic: i64,
    pub signed_volume_mm3: f64,
    pub open_edges: usize,
    pub nonmanifold_edges: usize,
    pub misoriented_edges: usize,
    pub inward_shells: usize,
    pub degenerate_triangles: usize,
    pub duplicate_faces: usize,
    /// Pairs of triangles that intersect beyond what they share.
    pub self_intersections: usize,
    /// At most `MAX_FINDINGS_PER_KIND` of each kind.
    pub findings: Vec<Finding>,
}

impl Watertight {
    pub fn count(&self, kind: FindingKind) -> usize {
        match kind {
            FindingKind::OpenEdge => self.open_edges,
            FindingKind::NonmanifoldEdge => self.nonmanifold_edges,
            FindingKind::MisorientedEdge => self.misoriented_edges,
            FindingKind::InwardShell => self.inward_shells,
            FindingKind::DegenerateTriangle => self.degenerate_triangles,
            FindingKind::DuplicateFace => self.duplicate_faces,
            FindingKind::SelfIntersection => self.self_intersections,
        }
    }
}

/// Per-triangle flags used by the other checks and the picture.
pub struct TriangleFlags {
    pub degenerate: Vec<bool>,
    pub intersecting: Vec<bool>,
}

pub fn analyse(mesh: &Mesh, bvh: &Bvh) -> (Watertight, TriangleFlags) {
    let topo = mesh.topology();
    let mut findings = Vec::new();
    let centroid = |t: usize| {
        let [a, b, c] = mesh.triangle(t);
        ((a + b + c) / 3.0).to_array()
    };

    // Degenerate triangles.
    let degenerate: Vec<bool> = mesh
        .triangles
        .par_iter()
        .map(|&[a, b, c]| {
            if a == b || b == c || c == a {
                return true;
            }
            let (pa, pb, pc) = (
                mesh.positions[a as usize],
                mesh.positions[b as usize],
                mesh.positions[c as usize],
            );
            let longest = (pb - pa)
                .length_squared()
                .max((pc - pb).length_squared())
                .max((pa - pc).length_squared());
            (pb - pa).cross(pc - pa).length() <= DEGENERATE_REL_AREA * longest
        })
        .collect();
    let degenerate_count = degenerate.iter().filter(|&&d| d).count();
    for (t, _) in degenerate
        .iter()
        .enumerate()
        .filter(|(_, d)| **d)
        .take(MAX_FINDINGS_PER_KIND)
    {
        findings.push(Finding {
            kind: FindingKind::DegenerateTriangle,
            triangles: vec![t as u32],
            vertices: mesh.triangles[t].to_vec(),
            at_mm: centroid(t),
        });
    }

    // Duplicated faces: same three vertices, in any order. In one closed,
    // oriented shell of more than two faces there can be none (a face and
    // its copy would use up all three of their edges, closing a shell of
    // two), so the sort is skipped there.
    let may_have_duplicates =
        !topo.is_closed_oriented() || topo.components > 1 || mesh.triangles.len() <= 2;
    let mut keys: Vec<([u32; 3], u32)> = if may_have_duplicates {
        mesh.triangles
            .par_iter()
            .enumerate()
            .map(|(i, t)| {
                let mut k = *t;
                k.sort_unstable();
                (k, i as u32)
            })
            .collect()
    } else {
        Vec::new()
    };
    keys.par_sort_unstable();
    let mut duplicate_faces = 0;
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            duplicate_faces += 1;
            if findings
                .iter()
                .filter(|f| f.kind == FindingKind::DuplicateFace)
                .count()
                < MAX_FINDINGS_PER_KIND
            {
                findings.push(Finding {
                    kind: FindingKind::DuplicateFace,
                    triangles: vec![w[0].1, w[1].1],
                    vertices: w[0].0.to_vec(),
                    at_mm: centroid(w[0].1 as usize),
                });
            }
        }
    }

    // Edges and shells: the counts come from `Mesh::topology`; where they are
    // not clean (or there are several shells), locate them.
    let mut inward_shells = 0;
    let labels = if !topo.is_closed_oriented() {
        let (edge_findings, labels) = locate_edges(mesh);
        findings.extend(edge_findings);
        Some(labels)
    } else if topo.components > 1 {
        // Closed and oriented: shells are the vertex-connected pieces.
        Some(vertex_shell_labels(mesh))
    } else {
        None
    };
    // Self-intersections.
    let mut pairs = crossing_pairs(mesh, bvh, &degenerate);
    pairs.par_sort_unstable();
    let mut intersecting = vec![false; mesh.triangles.len()];
    for &(i, j) in &pairs {
        intersecting[i as usize] = true;
        intersecting[j as usize] = true;
    }
    for &(i, j) in pairs.iter().take(MAX_FINDINGS_PER_KIND) {
        let (a, b) = (mesh.triangle(i as usize), mesh.triangle(j as usize));
        let at = (a[0] + a[1] + a[2] + b[0] + b[1] + b[2]) / 6.0;
        findings.push(Finding {
            kind: FindingKind::SelfIntersection,
            triangles: vec![i, j],
            vertices: vec![],
            at_mm: at.to_array(),
        });
    }

    let signed_volume = mesh.signed_volume();
    match &labels {
        None => {
            if signed_volume < 0.0 {
                inward_shells = 1;
                findings.push(Finding {
                    kind: FindingKind::InwardShell,
                    triangles: vec![0],
                    vertices: vec![],
                    at_mm: centroid(0),
                });
            }
        }
        Some((n_shells, label)) => {
            for f in inward_shell_findings(mesh, bvh, *n_shells, label, &intersecting, &centroid) {
                inward_shells += 1;
                if inward_shells <= MAX_FINDINGS_PER_KIND {
                    findings.push(f);
                }
            }
        }
    }

    // Self-intersections are a "should not" of 3MF (the positive fill rule
    // resolves overlaps, e.g. of whorls): reported, but not a failure.
    let ok = topo.is_closed_oriented() && inward_shells == 0 && duplicate_faces == 0;
    (
        Watertight {
            ok,
            shells: topo.components,
            euler_characteristic: topo.euler_characteristic(),
            signed_volume_mm3: signed_volume,
            open_edges: topo.boundary_edges,
            nonmanifold_edges: topo.nonmanifold_edges,
            misoriented_edges: topo.misoriented_edges,
            inward_shells,
            degenerate_triangles: degenerate_count,
            duplicate_faces,
            self_intersections: pairs.len(),
            findings,
        },
        TriangleFlags {
            degenerate,
            intersecting,
        },
    )
}

/// Locates open, non-manifold and misoriented edges (same half-edge sort as
/// `Mesh::topology`) and labels each face with its shell.
fn locate_edges(mesh: &Mesh) -> (Vec<Finding>, (usize, Vec<u32>)) {
    let half = mesh.sorted_half_edges();
    let mut parent: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    let mut findings = Vec::new();
    let mut per_kind = [0usize; 3];
    let mut i = 0;
    while i < half.len() {
        let mut j = i + 1;
        while j < half.len() && half[j].0 == half[i].0 && half[j].1 == half[i].1 {
            j += 1;
        }
        let (a, b) = (half[i].0, half[i].1);
        let kind = match j - i {
            1 => Some((0, FindingKind::OpenEdge)),
            2 if half[i].2 == half[i + 1].2 => Some((2, FindingKind::MisorientedEdge)),
            2 => None,
            _ => Some((1, FindingKind::NonmanifoldEdge)),
        };
        if let Some((slot, kind)) = kind {
            per_kind[slot] += 1;
            if per_kind[slot] <= MAX_FINDINGS_PER_KIND {
                let mid = (mesh.positions[a as usize] + mesh.positions[b as usize]) * 0.5;
                findings.push(Finding {
                    kind,
                    triangles: half[i..j].iter().map(|h| h.3).collect(),
                    vertices: vec![a, b],
                    at_mm: mid.to_array(),
                });
            }
        }
        for k in i + 1..j {
            let (x, y) = (find(&mut parent, half[i].3), find(&mut parent, half[k].3));
            if x != y {
                parent[x.max(y) as usize] = x.min(y);
            }
        }
        i = j;
    }
    // Dense shell labels.
    let mut label = vec![u32::MAX; mesh.triangles.len()];
    let mut root_label = vec![u32::MAX; mesh.triangles.len()];
    let mut n = 0u32;
    for (f, l) in label.iter_mut().enumerate() {
        let r = find(&mut parent, f as u32) as usize;
        if root_label[r] == u32::MAX {
            root_label[r] = n;
            n += 1;
        }
        *l = root_label[r];
    }
    (findings, (n as usize, label))
}

/// Shell label per face from a union–find over vertices.
pub(crate) fn vertex_shell_labels(mesh: &Mesh) -> (usize, Vec<u32>) {
    let mut parent: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for &[a, b, c] in &mesh.triangles {
        for (x, y) in [(a, b), (b, c)] {
            let (x, y) = (find(&mut parent, x), find(&mut parent, y));
            if x != y {
                parent[x.max(y) as usize] = x.min(y);
            }
        }
    }
    let mut root_label = vec![u32::MAX; mesh.positions.len()];
    let mut n = 0u32;
    let labels = mesh
        .triangles
        .iter()
        .map(|t| {
            let r = find(&mut parent, t[0]) as usize;
            if root_label[r] == u32::MAX {
                root_label[r] = n;
                n += 1;
            }
            root_label[r]
        })
        .collect();
    (n as usize, labels)
}

/// A shell is inward when its orientation disagrees with its nesting: a
/// shell outside every other must enclose positive volume, a cavity inside
/// one other must enclose negative volume (parity of the winding number of
/// the other shells at a point of this one, by signed ray crossings). A
/// shell that intersects others must enclose positive volume.
fn inward_shell_findings(
    mesh: &Mesh,
    bvh: &Bvh,
    n_shells: usize,
    label: &[u32],
    intersecting: &[bool],
    centroid: &(dyn Fn(usize) -> [f64; 3] + Sync),
) -> Vec<Finding> {
    let mut volume = vec![0.0; n_shells];
    // Shells that cut through others have no nesting depth: their own
    // volume must be positive.
    let mut cuts = vec![false; n_shells];
    for (f, &x) in intersecting.iter().enumerate() {
        if x {
            cuts[label[f] as usize] = true;
        }
    }
    let mut first_face = vec![usize::MAX; n_shells];
    for (f, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        let s = label[f] as usize;
        let (pa, pb, pc) = (
            mesh.positions[a as usize],
            mesh.positions[b as usize],
            mesh.positions[c as usize],
        );
        volume[s] += pa.dot(pb.cross(pc)) / 6.0;
        if first_face[s] == usize::MAX {
            first_face[s] = f;
        }
    }
    let dir = DVec3::from_array(WINDING_RAY_DIR).normalize();
    (0..n_shells)
        .into_par_iter()
        .filter_map(|s| {
            let f = first_face[s];
            if cuts[s] {
                return (volume[s] < 0.0).then(|| Finding {
                    kind: FindingKind::InwardShell,
                    triangles: vec![f as u32],
                    vertices: vec![],
                    at_mm: centroid(f),
                });
            }
            let origin = DVec3::from_array(centroid(f));
            let mut winding = 0i64;
            bvh.for_each_hit(origin, dir, |hit| {
                let t = hit.triangle as usize;
                if label[t] as usize == s {
                    return;
                }
                let [a, b, c] = mesh.triangle(t);
                let n = (b - a).cross(c - a);
                winding += if n.dot(dir) > 0.0 { 1 } else { -1 };
            });
            let expect_positive = winding.rem_euclid(2) == 0;
            let inward = (volume[s] > 0.0) != expect_positive;
            inward.then(|| Finding {
                kind: FindingKind::InwardShell,
                triangles: vec![f as u32],
                vertices: vec![],
                at_mm: centroid(f),
            })
        })
        .collect()
}
