//! The lip is a round bead, and the apex a dome: along every edge of the lip's band — where it
//! meets the outer wall, the inner wall, and between the bead's own points
//! — the solid's angle is obtuse, and where the bead meets the walls they
//! run on into it nearly flat, on the mesh `generate` writes.

use shellprint::mesh::{Mesh, Sheet};
use std::collections::HashMap;

/// The least angle where the bead meets a wall, and between the bead's own
/// points along the lip (degrees). Measured: rims 158.4° (turritella's
/// oblique columellar lip; a lip folded once along a ridge had 88.7°) and
/// 170.8° (nautilus), bead edges 111.3° (turritella) and 135.0° (nautilus,
/// where a fold's beads meet its shared corner: 98.2° while each column of
/// a fold had its own frame).
const RIM_AT_LEAST: f64 = 130.0;
const BEAD_AT_LEAST: f64 = 95.0;
/// The least angle along the apex cap's edges (degrees).
const APEX_AT_LEAST: f64 = 90.0;

/// The solid's interior angle along the edge `a`–`b` shared by two outward
/// triangles (degrees): 180° less the angle between their normals at a
/// convex edge, 180° more at a concave one.
fn interior_angle(mesh: &Mesh, t1: usize, t2: usize, a: u32, b: u32) -> f64 {
    let normal = |t: usize| {
        let [p, q, r] = mesh.triangle(t);
        (q - p).cross(r - p).normalize()
    };
    let (n1, n2) = (normal(t1), normal(t2));
    let apex = mesh.triangles[t2]
        .iter()
        .copied()
        .find(|&v| v != a && v != b)
        .unwrap();
    let p = |v: u32| mesh.positions[v as usize];
    let between = n1.dot(n2).clamp(-1.0, 1.0).acos().to_degrees();
    // Convex when the far corner of t2 lies behind t1's plane.
    if (p(apex) - p(a)).dot(n1) <= 0.0 {
        180.0 - between
    } else {
        180.0 + between
    }
}

/// The solid `generate --preset preset --profile profile` makes.
fn made_for(preset: &str, profile: &str) -> shellprint::mesh::build::Solid {
    let profile = shellprint::printer::load(profile).unwrap();
    let spec = shellprint::shell::presets::shell_preset(preset).unwrap();
    let (spec, _) =
        shellprint::prepare::fit_to_profile(spec, &profile, Default::default()).unwrap();
    shellprint::prepare::build(&spec).unwrap()
}

/// The triangles on each edge of `mesh` (vertex pair, low first).
fn edge_triangles(mesh: &Mesh) -> HashMap<(u32, u32), Vec<usize>> {
    let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(t);
        }
    }
    edges
}

/// The least angles (rim, bead) along the edges of the lip's band of
/// `preset` made for `profile`, and how many of each were measured. The
/// band is the triangles whose corners all lie at the lip's θ (its two
/// loops and the bead), away from where the union cut it (a vertex it
/// made): a rim is an edge of the band on a wall's triangle, a bead edge
/// one between the bead's points of two columns (along the lip).
fn least_lip_angles(preset: &str, profile: &str) -> ((f64, usize), (f64, usize)) {
    let solid = made_for(preset, profile);
    let mesh = &solid.mesh;
    let lip_theta = solid.body.theta_range().1;
    let params = mesh.attributes.params.as_ref().unwrap();
    let sheet = |v: u32| params[v as usize].sheet;
    let wall = |v: u32| {
        matches!(
            sheet(v),
            Sheet::Outer | Sheet::Inner | Sheet::OuterChord | Sheet::InnerChord
        )
    };
    let at_lip =
        |v: u32| (sheet(v) == Sheet::LipBead || wall(v)) && params[v as usize].theta == lip_theta;
    let band = |t: usize| mesh.triangles[t].iter().all(|&v| at_lip(v));
    let edges = edge_triangles(mesh);
    let (mut rims, mut beads) = (Vec::new(), Vec::new());
    for (&(a, b), ts) in &edges {
        let [t1, t2] = ts[..] else { continue };
        let (in1, in2) = (band(t1), band(t2));
        if in1 && in2 {
            // Along the lip (two columns' points), not across it (one
            // column's: there the angle is the aperture's own corner).
            let (pa, pb) = (params[a as usize], params[b as usize]);
            if pa.sheet == Sheet::LipBead && pb.sheet == Sheet::LipBead && pa.s != pb.s {
                let angle = interior_angle(mesh, t1, t2, a, b);
                beads.push(angle);
            }
        } else if (in1 ^ in2) && wall(a) && wall(b) {
            let (tb, tw) = if in1 { (t1, t2) } else { (t2, t1) };
            if mesh.triangles[tw].iter().all(|&v| wall(v)) {
                rims.push(interior_angle(mesh, tb, tw, a, b));
            }
        }
    }
    let least = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    ((least(&rims), rims.len()), (least(&beads), beads.len()))
}

/// The lip of `preset` for `profile` has obtuse rims and bead edges (at
/// least [`RIM_AT_LEAST`] and [`BEAD_AT_LEAST`]), over enough of each.
fn assert_round_lip(preset: &str, profile: &str) {
    let ((rim, rims), (bead, beads)) = least_lip_angles(preset, profile);
    println!("{preset}: least rim {rim:.2}° of {rims}, least bead edge {bead:.2}° of {beads}");
    assert!(rims > 60 && beads > 150, "{rims} {beads}");
    assert!(rim >= RIM_AT_LEAST, "a rim of the lip at {rim:.2}°");
    assert!(
        bead >= BEAD_AT_LEAST,
        "an edge of the lip's bead at {bead:.2}°"
    );
}

/// Turritella for FDM: near the axis its walls cross the aperture's plane
/// 20°–30° obliquely, where a flat lip met one wall at 60°–70° (the check
/// measured a thin strip of 2.1 mm² there). Every edge between the lip's
/// band and the walls, and along the bead, is obtuse.
#[test]
fn no_edge_of_turritellas_lip_is_acute() {
    assert_round_lip("turritella", "fdm-pla-0.4");
}

/// Nautilus for sandstone: at both ends of its aperture's chord lip
/// columns fold onto one corner of the inner loop; flat there, the band met
/// the chord's wall at 81.8° (measured by this test with such pairs kept
/// flat; the check found 0.27 mm there whatever the wall). Folded pairs
/// get their bead too.
#[test]
fn no_edge_of_nautiluss_lip_is_acute_at_the_chords_ends() {
    assert_round_lip("nautilus", "sandstone-cjp");
}

/// The least angle along the edges of the triangles of `preset` made for
/// `profile` that have a corner on one of `sheets`, and how many edges.
fn least_cap_angle(preset: &str, profile: &str, sheets: &[Sheet]) -> (f64, usize) {
    let solid = made_for(preset, profile);
    let mesh = &solid.mesh;
    let params = mesh.attributes.params.as_ref().unwrap();
    let cap = |v: u32| sheets.contains(&params[v as usize].sheet);
    let on_cap = |t: usize| mesh.triangles[t].iter().any(|&v| cap(v));
    let edges = edge_triangles(mesh);
    let angles: Vec<f64> = edges
        .iter()
        .filter_map(|(&(a, b), ts)| {
            let [t1, t2] = ts[..] else { return None };
            (on_cap(t1) || on_cap(t2)).then(|| interior_angle(mesh, t1, t2, a, b))
        })
        .collect();
    (
        angles.iter().copied().fold(f64::INFINITY, f64::min),
        angles.len(),
    )
}

/// The least angle along the edges of the apex cap: where its dome meets
/// the wall (its first loop), between the dome's rings and at its centre.
fn least_apex_angle(preset: &str, profile: &str) -> (f64, usize) {
    least_cap_angle(preset, profile, &[Sheet::ApexDome, Sheet::ApexCap])
}

/// Turritella's uncut apex for FDM, capped over its first loop: a flat cap
/// met the wall at an acute edge (0.14 mm² at 0.01 mm), a low cone at
/// about 96°, where the cone's large triangles outweighed the wall's tiny
/// first rows in the vertex's normal and the written file's check read
/// 0.09 mm. The dome leaves the wall towards the tip, as the wall runs:
/// every edge of the cap is obtuse, the rim nearly flat.
#[test]
fn the_apex_cap_is_a_dome_with_no_sharp_edge() {
    let (least, edges) = least_apex_angle("turritella", "fdm-pla-0.4");
    println!("turritella's apex: least angle {least:.2}° of {edges} edges");
    assert!(edges > 200, "{edges}");
    assert!(
        least >= APEX_AT_LEAST,
        "an edge of the apex cap at {least:.2}°"
    );
}

/// Terebra for FDM is solid to its lip. Near the axis its wall runs back
/// from the lip obliquely, and a flat fan met it at an acute edge (the
/// written file's check: 3.4 mm² at 0.06 mm at the siphonal tip). The cap
/// rises to meet it square, by up to 45°. Measured by this test: least
/// angle 37.5° with the cap's rings kept flat, 65.0° with the rise (61.2°
/// before the rise was spread along the rim).
#[test]
fn a_solid_lips_cap_meets_its_wall_at_no_sharp_edge() {
    let (least, edges) =
        least_cap_angle("terebra", "fdm-pla-0.4", &[Sheet::LipDome, Sheet::LipCap]);
    println!("terebra's lip cap: least angle {least:.2}° of {edges} edges");
    assert!(edges > 200, "{edges}");
    assert!(least >= 55.0, "an edge of the lip cap at {least:.2}°");
}
