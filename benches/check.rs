//! Full printability check of a 2 M-triangle spherical shell (two UV
//! spheres, 1 M triangles each): prints the time of each stage.
//!
//! `cargo bench --bench check` (optionally `-- N` for the longitude count).

use glam::DVec3;
use shellprint::check::{self, CheckOptions};
use shellprint::mesh::Mesh;
use shellprint::printer as profile;
use std::time::Instant;

/// UV sphere with `n` longitudes and `n / 2` latitude bands, outward.
fn uv_sphere(r: f64, n: u32) -> Mesh {
    let m = n / 2;
    let mut mesh = Mesh::default();
    mesh.positions.push(DVec3::new(0.0, 0.0, r));
    for j in 1..m {
        let phi = std::f64::consts::PI * j as f64 / m as f64;
        for i in 0..n {
            let th = std::f64::consts::TAU * i as f64 / n as f64;
            mesh.positions.push(DVec3::new(
                r * phi.sin() * th.cos(),
                r * phi.sin() * th.sin(),
                r * phi.cos(),
            ));
        }
    }
    mesh.positions.push(DVec3::new(0.0, 0.0, -r));
    let south = mesh.positions.len() as u32 - 1;
    let id = |j: u32, i: u32| 1 + (j - 1) * n + i % n;
    for i in 0..n {
        mesh.triangles.push([0, id(1, i), id(1, i + 1)]);
        mesh.triangles.push([south, id(m - 1, i + 1), id(m - 1, i)]);
    }
    for j in 1..m - 1 {
        for i in 0..n {
            let (a, b, c, d) = (id(j, i), id(j, i + 1), id(j + 1, i), id(j + 1, i + 1));
            mesh.triangles.push([a, c, b]);
            mesh.triangles.push([b, c, d]);
        }
    }
    mesh
}

fn main() {
    let n: u32 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1000);
    let mut mesh = uv_sphere(40.0, n);
    let mut inner = uv_sphere(37.0, n);
    inner.flip();
    mesh.append(&inner);
    for p in &mut mesh.positions {
        p.z += 40.0;
    }
    let profile = profile::load("sandstone-cjp").unwrap();
    let opts = CheckOptions::new("bench");
    println!(
        "spherical shell: {} triangles, {} vertices, {} threads",
        mesh.triangles.len(),
        mesh.positions.len(),
        rayon::current_num_threads()
    );
    let start = Instant::now();
    let report = check::check_mesh(&mesh, None, &profile, &opts).unwrap();
    let total = start.elapsed().as_secs_f64();
    let t = report.timings;
    println!("  bvh build          {:.3} s", t.bvh_s);
    println!("  watertight + self-intersection {:.3} s", t.watertight_s);
    println!(
        "  thickness          {:.3} s  ({:.0} rays/s)",
        t.thickness_s,
        mesh.positions.len() as f64 / t.thickness_s
    );
    println!("  overhang           {:.3} s", t.overhang_s);
    println!("  total check        {total:.3} s");
    println!(
        "  result: pass={} min {:.3} mm, median {:.3} mm, {} intersecting pairs",
        report.pass,
        report.thickness.min_mm.unwrap_or(f64::NAN),
        report.thickness.p50_mm.unwrap_or(f64::NAN),
        report.watertight.self_intersections
    );
}
