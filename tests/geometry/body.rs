//! The mesh is the body: every vertex re-evaluates, through the public
//! surfaces and an independent re-derivation of the solid's definition
//! (`volume::Loops`), to where the mesher put it; the body's own sections
//! agree with the mesh loops; edges keep within the chord tolerance.

use crate::{presets, volume};
use glam::DVec3;
use shellprint::mesh::build::Solid;
use shellprint::mesh::{Sheet, VertexParam};
use shellprint::shell::surface::Surface;
use std::collections::HashMap;

/// Positions agree to this, mm.
const SAME_POINT_MM: f64 = 1e-9;

/// The independent definition of the solid for one preset.
struct Reference {
    outer: Box<dyn Surface>,
    base: Box<dyn Surface>,
    sigma: f64,
    t: f64,
    in_plane: bool,
}

impl Reference {
    fn loops(&self) -> volume::Loops<'_> {
        volume::Loops {
            outer: self.outer.as_ref(),
            base: self.base.as_ref(),
            sigma: self.sigma,
            t: self.t,
            closed: self.outer.s_closed(),
            in_plane: self.in_plane,
        }
    }

    /// Where a vertex with these parameters lies, by the definition.
    fn point(&self, v: &VertexParam) -> Option<DVec3> {
        let (s0, s1) = self.outer.s_range();
        let l = self.loops();
        match v.sheet {
            Sheet::Outer => Some(self.outer.point(v.s, v.theta)),
            Sheet::Inner => Some(l.arc_offset(v.s, v.theta)),
            Sheet::OuterChord => {
                let (a, b) = (self.outer.point(s1, v.theta), self.outer.point(s0, v.theta));
                Some(a + v.s * (b - a))
            }
            Sheet::InnerChord => Some(l.chord_offset_at(v.theta)(v.s)),
            // Cap centres and reflex joins: checked against the body below.
            _ => None,
        }
    }
}

#[test]
fn every_vertex_lies_where_the_definition_puts_it() {
    for (name, spec, solid) in presets() {
        // The vertices the union made along the sutures lie on its
        // triangles, not on the definition (tests/fuse.rs checks them).
        if solid.fused {
            continue;
        }
        let surfaces = spec.surfaces().unwrap();
        let r = Reference {
            sigma: volume::orientation(surfaces.base.as_ref()),
            outer: surfaces.outer,
            base: surfaces.base,
            t: solid.thickness_mm(),
            in_plane: crate::in_plane(solid),
        };
        let params = solid.mesh.attributes.params.as_ref().unwrap();
        assert_eq!(params.len(), solid.mesh.positions.len(), "{name}");
        let placement = solid.placement();
        let (mut checked, mut worst) = (0usize, 0.0f64);
        let mut chords = HashMap::new();
        for (v, &p) in params.iter().zip(&solid.mesh.positions) {
            let q = match v.sheet {
                // The reference chord offset, once per row.
                Sheet::InnerChord => Some(
                    *chords
                        .entry((v.theta.to_bits(), v.s.to_bits()))
                        .or_insert_with(|| r.point(v).unwrap()),
                ),
                _ => r.point(v),
            };
            if let Some(q) = q {
                let d = (q + placement).distance(p);
                worst = worst.max(d);
                assert!(
                    d <= SAME_POINT_MM,
                    "{name}: {v:?} is {d} mm from its definition"
                );
                checked += 1;
            }
        }
        // The rounded corners' points (`Derived`) lie on neither the arc
        // nor the chord (src/mesh/corners.rs tests where the rounding puts
        // them).
        let rounded = params.iter().filter(|v| v.sheet == Sheet::Derived).count();
        assert!(
            checked + 4 >= (params.len() - rounded) * 9 / 10,
            "{name}: only {checked} of {} vertices checked ({rounded} rounded)",
            params.len()
        );
        eprintln!("{name}: {checked} vertices re-evaluated, worst {worst:.2e} mm");
    }
}

#[test]
fn trims_are_where_the_arc_offset_meets_the_chord_offset() {
    for (name, spec, solid) in presets() {
        let Some(cavity) = solid.cavity() else {
            continue;
        };
        if solid.body.closed() {
            continue;
        }
        let surfaces = spec.surfaces().unwrap();
        let r = Reference {
            sigma: volume::orientation(surfaces.base.as_ref()),
            outer: surfaces.outer,
            base: surfaces.base,
            t: solid.thickness_mm(),
            in_plane: crate::in_plane(solid),
        };
        let (_, t1) = solid.body.theta_range();
        for k in 0..=8 {
            let theta = cavity.theta_start + (t1 - cavity.theta_start) * k as f64 / 8.0;
            let ((s_end, l_end), (s_start, l_start)) = r.loops().trim(theta);
            let sec = solid.body.section(theta);
            let [lo, hi] = sec.inner.unwrap().trims.unwrap();
            let range = {
                let (s0, s1) = r.outer.s_range();
                s1 - s0
            };
            assert!(
                (lo.s - s_start).abs() <= 1e-9 * range,
                "{name} θ {theta}: s {} vs {s_start}",
                lo.s
            );
            assert!(
                (hi.s - s_end).abs() <= 1e-9 * range,
                "{name} θ {theta}: s {} vs {s_end}",
                hi.s
            );
            assert!(
                (lo.lambda - l_start).abs() <= 1e-8,
                "{name} θ {theta}: λ {} vs {l_start}",
                lo.lambda
            );
            assert!(
                (hi.lambda - l_end).abs() <= 1e-8,
                "{name} θ {theta}: λ {} vs {l_end}",
                hi.lambda
            );
        }
    }
}

/// The cavity's cap is a fan from the inner loop's centroid unless the
/// loop is not star-shaped from it (a spike at a corner, nodules): then
/// from a point it is star-shaped from (`fan::star_centre`). Checked on the
/// mesh's own fan: every triangle of it turns the same way about the loop's
/// normal from the mesh's centre, and some would not from the centroid.
fn assert_fan_centre_moved_for_a_reason(name: &str, solid: &Solid, centre: usize, centroid: DVec3) {
    let mesh = &solid.mesh;
    let rim: Vec<(DVec3, DVec3)> = mesh
        .triangles
        .iter()
        .filter_map(|t| {
            let i = t.iter().position(|&v| v as usize == centre)?;
            let (a, b) = (t[(i + 1) % 3], t[(i + 2) % 3]);
            Some((mesh.positions[a as usize], mesh.positions[b as usize]))
        })
        .collect();
    assert!(
        rim.len() >= 3,
        "{name}: the cap's fan has {} triangles",
        rim.len()
    );
    let c = mesh.positions[centre];
    let normal: DVec3 = rim.iter().map(|&(a, b)| (a - c).cross(b - c)).sum();
    let turns = |from: DVec3| {
        rim.iter()
            .map(move |&(a, b)| (a - from).cross(b - from).dot(normal))
    };
    assert!(
        turns(c).all(|t| t > 0.0),
        "{name}: the cap's fan folds over its loop from {c}"
    );
    assert!(
        turns(centroid).any(|t| t <= 0.0),
        "{name}: the cap's centre {c} left the centroid {centroid}, from which its loop is star-shaped"
    );
}

#[test]
fn the_body_section_at_each_row_is_the_mesh_loop_there() {
    for (name, _spec, solid) in presets() {
        // A fused solid's vertices along the sutures lie on its triangles,
        // not on a section (tests/fuse.rs checks those).
        if solid.fused {
            continue;
        }
        let params = solid.mesh.attributes.params.as_ref().unwrap();
        let placement = solid.placement();
        // One section per row (vertices of a row share its θ exactly).
        let mut rows: HashMap<u64, Vec<usize>> = HashMap::new();
        for (k, v) in params.iter().enumerate() {
            rows.entry(v.theta.to_bits()).or_default().push(k);
        }
        let (mut checked, mut bead, mut rounded) = (0, 0, 0);
        for (theta_bits, members) in rows {
            let sec = solid.body.section(f64::from_bits(theta_bits));
            for k in members {
                let (v, p) = (&params[k], solid.mesh.positions[k]);
                let q = match v.sheet {
                    Sheet::Outer => sec.outer_arc(v.s).0,
                    Sheet::OuterChord => sec.outer_chord(v.s).unwrap().0,
                    Sheet::Inner | Sheet::InnerJoint => sec.inner_arc(v.s).unwrap().0,
                    Sheet::InnerChord => sec.inner_chord(v.s).unwrap().0,
                    Sheet::ApexCap | Sheet::LipCap => solid.body.cap_centre(v.theta, false),
                    Sheet::InnerCap => {
                        let centroid = solid.body.cap_centre(v.theta, true);
                        if (centroid + placement).distance(p) > SAME_POINT_MM {
                            assert_fan_centre_moved_for_a_reason(
                                name,
                                solid,
                                k,
                                centroid + placement,
                            );
                        }
                        checked += 1;
                        continue;
                    }
                    Sheet::Cut => continue,
                    // A rounded corner's points lie inside the section's
                    // corner, within the rounding's reach of it.
                    Sheet::Derived => {
                        rounded += 1;
                        continue;
                    }
                    // The lip's bead stands in front of the lip's section
                    // by design (tests/geometry/lip.rs), the apex's dome
                    // over the first loop, a solid lip's cap over the last.
                    Sheet::LipBead | Sheet::ApexDome | Sheet::LipDome => {
                        bead += 1;
                        continue;
                    }
                };
                let d = (q + placement).distance(p);
                assert!(
                    d <= SAME_POINT_MM,
                    "{name}: {v:?} is {d} mm from the body's section"
                );
                checked += 1;
            }
        }
        assert_eq!(checked + bead + rounded, params.len(), "{name}");
        assert!(
            bead <= (shellprint::mesh::LIP_BEAD_POINTS
                + shellprint::mesh::APEX_DOME_RINGS
                + shellprint::mesh::LIP_DOME_RINGS)
                * solid.loop_len,
            "{name}: {bead} bead vertices"
        );
    }
}

#[test]
fn every_outer_edge_keeps_within_the_chord_tolerance() {
    for (name, spec, solid) in presets() {
        // A fused solid's edges along the sutures join two whorls' sheets
        // (tests/fuse.rs checks where its vertices lie).
        if solid.fused {
            continue;
        }
        let tol = solid.chord_tol_mm;
        let surfaces = spec.surfaces().unwrap();
        let outer = surfaces.outer.as_ref();
        let (s0, s1) = outer.s_range();
        let period = if outer.s_closed() {
            s1 - s0
        } else {
            f64::INFINITY
        };
        let params = solid.mesh.attributes.params.as_ref().unwrap();
        let pos = &solid.mesh.positions;
        let placement = solid.placement();
        let (mut worst, mut edges) = (0.0f64, 0usize);
        for t in &solid.mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                if a > b {
                    continue; // each edge once (both triangles list it)
                }
                let (pa, pb) = (&params[a], &params[b]);
                if pa.sheet != Sheet::Outer || pb.sheet != Sheet::Outer {
                    continue;
                }
                // Across the wrap of a closed aperture, s continues.
                let mut sb = pb.s;
                if (sb - pa.s).abs() > 0.5 * period {
                    sb += if sb < pa.s { period } else { -period };
                }
                let mid = outer.point(0.5 * (pa.s + sb), 0.5 * (pa.theta + pb.theta)) + placement;
                let d = (0.5 * (pos[a] + pos[b])).distance(mid);
                worst = worst.max(d);
                edges += 1;
            }
        }
        eprintln!("{name}: {edges} outer edges, worst midpoint {worst:.5} mm (tolerance {tol} mm)");
        assert!(
            worst <= tol,
            "{name}: an edge's midpoint is {worst} mm from the surface (tolerance {tol})"
        );
    }
}
