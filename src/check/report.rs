//! The check report: what passed, what failed and where. Serialises to the
//! stable JSON schema `shellprint-check/1` documented in the README, and
//! prints a short summary for the terminal.

use super::options::{CheckOptions, Orient};
use super::overhang::Score;
use super::thickness::Thickness;
use super::volume::Fit;
use super::watertight::{FindingKind, Watertight};
use crate::mesh::Mesh;
use crate::printer::{Process, Profile};
use glam::DVec3;
use serde::Serialize;
use std::fmt::Write as _;

/// Version of the JSON layout; bumped on any incompatible change.
pub const SCHEMA: &str = "shellprint-check/1";

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileSummary {
    pub name: String,
    pub process: Process,
    pub min_wall_mm: f64,
    pub overhang_max_deg: Option<f64>,
    pub build_volume_mm: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshSummary {
    pub vertices: usize,
    pub triangles: usize,
    pub area_mm2: f64,
    pub volume_mm3: f64,
    pub bounds_min_mm: [f64; 3],
    pub bounds_max_mm: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrientationScore {
    /// Build direction in model coordinates (unit).
    pub up: [f64; 3],
    pub overhang_area_mm2: f64,
    pub height_mm: f64,
}

impl From<Score> for OrientationScore {
    fn from(s: Score) -> Self {
        OrientationScore {
            up: s.up.to_array(),
            overhang_area_mm2: s.area_mm2,
            height_mm: s.height_mm,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overhang {
    /// The profile's limit from the vertical; `null` when the process needs
    /// no supports (the area is then 0).
    pub max_deg: Option<f64>,
    /// "as-is", "auto" or "given".
    pub orientation: &'static str,
    /// The orientation checked.
    pub chosen: OrientationScore,
    /// +Z up, as modelled (equal to `chosen` for "as-is").
    pub as_is: OrientationScore,
    /// Share of the surface area that overhangs in `chosen`.
    pub fraction: f64,
    /// Directions tried by the search (0 unless "auto").
    pub searched: usize,
}

/// Wall-clock seconds per stage (not part of the JSON schema).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    pub bvh_s: f64,
    pub watertight_s: f64,
    pub thickness_s: f64,
    pub overhang_s: f64,
}

/// Per-vertex and per-triangle results, for the picture.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Detail {
    /// Thickness per vertex, NaN where unmeasured, −∞ where buried inside
    /// another part.
    pub thickness: Vec<f64>,
    /// Overhang per triangle in the chosen orientation.
    pub overhang: Vec<bool>,
    /// Triangles in a self-intersection.
    pub intersecting: Vec<bool>,
    pub up: DVec3,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub schema: &'static str,
    pub input: String,
    pub profile: ProfileSummary,
    pub pass: bool,
    /// One line per reason the part fails.
    pub failures: Vec<String>,
    /// Things worth knowing that do not fail the part.
    pub warnings: Vec<String>,
    pub mesh: MeshSummary,
    pub watertight: Watertight,
    pub thickness: Thickness,
    pub overhang: Overhang,
    pub build_volume: Fit,
    #[serde(skip)]
    pub detail: Detail,
    #[serde(skip)]
    pub timings: Timings,
    #[serde(skip)]
    pub origin: Origin,
}

pub struct Parts<'a> {
    pub mesh: &'a Mesh,
    pub profile: &'a Profile,
    pub opts: &'a CheckOptions,
    pub watertight: Watertight,
    pub thickness: Thickness,
    pub as_is: Score,
    pub chosen: Score,
    pub searched: usize,
    pub total_area: f64,
    pub fit: Fit,
    pub detail: Detail,
    pub timings: Timings,
    pub origin: Origin,
}

/// Where the checked mesh came from, which decides what crossing triangles
/// mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// A file from elsewhere: overlapping parts print as their union, so
    /// crossing triangles only warn.
    Foreign,
    /// A solid shellprint made: it must not cross itself, so a crossing
    /// pair fails it.
    Generated,
}

fn mm(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

fn pt(p: [f64; 3]) -> String {
    format!("({}, {}, {})", mm(p[0]), mm(p[1]), mm(p[2]))
}

impl Report {
    pub fn assemble(p: Parts<'_>) -> Report {
        let (lo, hi) = p.mesh.bounds().unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let mut failures = Vec::new();
        let mut warnings = Vec::new();
        let w = &p.watertight;
        for kind in [
            FindingKind::OpenEdge,
            FindingKind::NonmanifoldEdge,
            FindingKind::MisorientedEdge,
            FindingKind::InwardShell,
            FindingKind::DuplicateFace,
        ] {
            let n = w.count(kind);
            if n > 0 {
                let first = w.findings.iter().find(|f| f.kind == kind);
                let at = first
                    .map(|f| format!(", first at {}", pt(f.at_mm)))
                    .unwrap_or_default();
                let plural = if n == 1 { "" } else { "s" };
                failures.push(format!("{n} {}{plural}{at}", kind.label()));
            }
        }
        if w.self_intersections > 0 {
            let first = w
                .findings
                .iter()
                .find(|f| f.kind == FindingKind::SelfIntersection)
                .map(|f| format!(", first at {}", pt(f.at_mm)))
                .unwrap_or_default();
            match p.origin {
                Origin::Foreign => warnings.push(format!(
                    "{} triangle pairs intersect{first} (overlapping parts print as their union)",
                    w.self_intersections
                )),
                Origin::Generated => failures.push(format!(
                    "{} triangle pairs intersect{first}: the solid crosses itself where it could not be fused (the notes above say why; a limitation of this version)",
                    w.self_intersections
                )),
            }
        }
        if w.degenerate_triangles > 0 {
            warnings.push(format!("{} degenerate triangles", w.degenerate_triangles));
        }
        let t = &p.thickness;
        if !t.ok() {
            failures.push(format!(
                "walls thinner than {} mm: {} region{}, {} mm² in all, thinnest {} mm at {}",
                mm(p.profile.min_wall_mm),
                t.region_count,
                if t.region_count == 1 { "" } else { "s" },
                mm(t.below_min_area_mm2),
                t.min_mm.map(mm).unwrap_or_default(),
                t.min_at_mm.map(pt).unwrap_or_default(),
            ));
        }
        if let (Some(g), Some(at)) = (t.gap_min_mm, t.gap_min_at_mm) {
            warnings.push(format!(
                "{} vertices face another part across a gap narrower than {} mm (narrowest {} mm at {})",
                t.narrow_gap_vertices,
                mm(p.profile.min_wall_mm),
                mm(g),
                pt(at)
            ));
        }
        if t.buried_vertices > 0 {
            warnings.push(format!(
                "{} vertices lie inside another part of the solid (not measured)",
                t.buried_vertices
            ));
        }
        if t.unmeasured_vertices > 0 {
            warnings.push(format!(
                "{} vertices without a wall thickness (their ray left the part)",
                t.unmeasured_vertices
            ));
        }
        if !p.fit.fits {
            let e = p.fit.excess_mm;
            failures.push(format!(
                "does not fit the build volume {}×{}×{} mm: too long by {} mm in x, {} mm in y, {} mm in z",
                mm(p.fit.volume_mm[0]),
                mm(p.fit.volume_mm[1]),
                mm(p.fit.volume_mm[2]),
                mm(e[0]),
                mm(e[1]),
                mm(e[2])
            ));
        }
        if let Some(deg) = p.profile.overhang_max_deg
            && p.chosen.area_mm2 > 0.0
        {
            warnings.push(format!(
                "{} mm² overhang beyond {deg}° needs supports",
                mm(p.chosen.area_mm2)
            ));
        }
        let orientation = match p.opts.orient {
            Orient::AsIs => "as-is",
            Orient::Auto => "auto",
            Orient::Up(_) => "given",
        };
        Report {
            origin: p.origin,
            schema: SCHEMA,
            input: p.opts.input.clone(),
            profile: ProfileSummary {
                name: p.profile.name.clone(),
                process: p.profile.process,
                min_wall_mm: p.profile.min_wall_mm,
                overhang_max_deg: p.profile.overhang_max_deg,
                build_volume_mm: p.profile.build_volume.as_array(),
            },
            pass: failures.is_empty(),
            failures,
            warnings,
            mesh: MeshSummary {
                vertices: p.mesh.positions.len(),
                triangles: p.mesh.triangles.len(),
                area_mm2: p.total_area,
                volume_mm3: w.signed_volume_mm3,
                bounds_min_mm: lo.to_array(),
                bounds_max_mm: hi.to_array(),
            },
            watertight: p.watertight,
            thickness: p.thickness,
            overhang: Overhang {
                max_deg: p.profile.overhang_max_deg,
                orientation,
                chosen: p.chosen.into(),
                as_is: p.as_is.into(),
                fraction: if p.total_area > 0.0 {
                    p.chosen.area_mm2 / p.total_area
                } else {
                    0.0
                },
                searched: p.searched,
            },
            build_volume: p.fit,
            detail: p.detail,
            timings: p.timings,
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Whether the mesh itself passes: watertight, and for a shell made here
    /// also free of crossing triangles (the same rule as the failures).
    fn mesh_ok(&self) -> bool {
        let w = &self.watertight;
        w.ok && !(self.origin == Origin::Generated && w.self_intersections > 0)
    }

    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let p = &self.profile;
        let verdict = |ok: bool| if ok { "ok" } else { "FAIL" };
        let _ = writeln!(
            s,
            "{}: checked for {} ({}, min wall {} mm)",
            self.input,
            p.name,
            p.process.label(),
            mm(p.min_wall_mm)
        );
        let w = &self.watertight;
        let mut defects = Vec::new();
        for (n, what) in [
            (w.open_edges, "open edges"),
            (w.nonmanifold_edges, "non-manifold edges"),
            (w.misoriented_edges, "misoriented edges"),
            (w.inward_shells, "inward shells"),
            (w.duplicate_faces, "duplicated faces"),
            (w.self_intersections, "intersecting pairs"),
            (w.degenerate_triangles, "degenerate triangles"),
        ] {
            if n > 0 {
                defects.push(format!("{n} {what}"));
            }
        }
        let _ = writeln!(
            s,
            "  mesh       {} triangles, {} shell{}, {}  {}",
            self.mesh.triangles,
            w.shells,
            if w.shells == 1 { "" } else { "s" },
            if defects.is_empty() {
                "closed, oriented outward, no self-intersection".to_string()
            } else {
                defects.join(", ")
            },
            verdict(self.mesh_ok())
        );
        let t = &self.thickness;
        match (t.min_mm, t.p1_mm, t.p5_mm, t.p50_mm) {
            (Some(min), Some(p1), Some(p5), Some(p50)) => {
                let _ = writeln!(
                    s,
                    "  thickness  min {} mm (p1 {}, p5 {}, median {}) over {} vertices{}  {}",
                    mm(min),
                    mm(p1),
                    mm(p5),
                    mm(p50),
                    t.measured_vertices,
                    if t.ok() {
                        String::new()
                    } else {
                        format!(
                            "; {} region{} below {} mm",
                            t.region_count,
                            if t.region_count == 1 { "" } else { "s" },
                            mm(t.min_wall_mm)
                        )
                    },
                    verdict(t.ok())
                );
            }
            _ => {
                let _ = writeln!(s, "  thickness  not measured (no ray found another wall)");
            }
        }
        for (i, r) in t.regions.iter().take(5).enumerate() {
            let _ = writeln!(
                s,
                "             {}. {} mm² around {}, thinnest {} mm at {}",
                i + 1,
                mm(r.area_mm2),
                pt(r.centroid_mm),
                mm(r.min_mm),
                pt(r.min_at_mm)
            );
        }
        if t.region_count > 5 {
            let _ = writeln!(s, "             … and {} more", t.region_count - 5);
        }
        let o = &self.overhang;
        let up = o.chosen.up;
        match o.max_deg {
            Some(deg) => {
                let _ = writeln!(
                    s,
                    "  overhang   {} mm² beyond {deg}° ({:.1} % of the surface), up = {}, height {} mm",
                    mm(o.chosen.overhang_area_mm2),
                    100.0 * o.fraction,
                    pt(up),
                    mm(o.chosen.height_mm)
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "  overhang   no limit for {} (the powder supports the part), up = {}, height {} mm",
                    p.process.label(),
                    pt(up),
                    mm(o.chosen.height_mm)
                );
            }
        }
        if o.orientation == "auto" {
            let _ = writeln!(
                s,
                "             auto-orientation tried {} directions; as modelled (+Z up): {} mm² overhang, height {} mm",
                o.searched,
                mm(o.as_is.overhang_area_mm2),
                mm(o.as_is.height_mm)
            );
        }
        let b = &self.build_volume;
        let _ = writeln!(
            s,
            "  build      {}×{}×{} mm in {}×{}×{} mm{}  {}",
            mm(b.size_mm[0]),
            mm(b.size_mm[1]),
            mm(b.size_mm[2]),
            mm(b.volume_mm[0]),
            mm(b.volume_mm[1]),
            mm(b.volume_mm[2]),
            if b.rotated_90 {
                " (turned 90° about z)"
            } else {
                ""
            },
            verdict(b.fits)
        );
        for wline in &self.warnings {
            let _ = writeln!(s, "  warning: {wline}");
        }
        if self.pass {
            let _ = writeln!(s, "PASS");
        } else {
            for f in &self.failures {
                let _ = writeln!(s, "FAIL: {f}");
            }
        }
        s
    }
}
