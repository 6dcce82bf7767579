//! How far layer contours lie from a preset shell's true sections: cut
//! from meshes of about 200 k and 2 M triangles as they are, and moved onto
//! the exact surface (what `shellprint slice` does for a generated shell).
//!
//! `cargo run --release --example contour_deviation -- [PRESET] [LAYER_MM]`

use shellprint::mesh::build::mesh_body;
use shellprint::mesh::tessellate::TessellationOptions;
use shellprint::shell::body::ShellBody;
use shellprint::shell::presets::shell_preset;
use shellprint::slice::contours::slice_mesh_crossings;
use shellprint::slice::exact::{CONTOUR_TOLERANCE_MM, ExactSections};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let preset = args.get(1).map_or("raup", String::as_str);
    let layer: f64 = args.get(2).map_or(Ok(0.2), |s| s.parse())?;
    let body = ShellBody::from_spec(&shell_preset(preset)?)?;
    println!(
        "preset {preset}, layers every {layer} mm, contour tolerance {CONTOUR_TOLERANCE_MM} mm"
    );
    println!(
        "| mesh | chord tol (mm) | cut from the mesh: max deviation | on the exact surface: max deviation | refine time |"
    );
    println!("|---|---|---|---|---|");
    for budget in [200_000u64, 2_000_000] {
        let opts = TessellationOptions {
            chord_tol_mm: 1e-4,
            max_triangles: budget,
            coarsen: true,
        };
        let solid = mesh_body(&body, &opts)?;
        let params = solid.mesh.attributes.params.as_deref().ok_or("no params")?;
        let top = solid
            .mesh
            .positions
            .iter()
            .fold(f64::MIN, |a, p| a.max(p.z));
        let zs: Vec<f64> = (0..)
            .map(|k| (k as f64 + 0.5) * layer)
            .take_while(|z| *z < top)
            .collect();
        let (layers, _) = slice_mesh_crossings(&solid.mesh, &zs)?;
        let sections = ExactSections::new(
            &body,
            params,
            glam::DQuat::IDENTITY,
            glam::DVec3::ZERO,
            CONTOUR_TOLERANCE_MM,
        );
        let worst = |refine: bool| {
            layers
                .iter()
                .zip(&zs)
                .flat_map(|(ls, z)| ls.iter().map(move |l| (l, *z)))
                .map(|(l, z)| sections.max_deviation_mm(l, z, refine))
                .fold(0.0f64, f64::max)
        };
        let mesh_dev = worst(false);
        let t0 = Instant::now();
        let mut st = shellprint::slice::exact::ExactStats::default();
        for (ls, z) in layers.iter().zip(&zs) {
            for l in ls {
                sections.refine_loop(l, *z, &mut st);
            }
        }
        let refine_s = t0.elapsed().as_secs_f64();
        let exact_dev = worst(true);
        println!(
            "| {} triangles | {:.4} | {:.4} mm | {:.4} mm | {:.2} s (one thread) |",
            solid.mesh.triangles.len(),
            solid.chord_tol_mm,
            mesh_dev,
            exact_dev,
            refine_s
        );
    }
    Ok(())
}
