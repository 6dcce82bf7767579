//! Writing a 2 M-triangle per-vertex-colour 3MF from a mesh in memory (and
//! the same mesh as a texture 3MF, PLY, VRML and OBJ): prints the best and
//! median of a few runs, wall and CPU time of the process.
//!
//! `cargo bench --bench colour` (optionally `-- N`: grid rows, default
//! 1000, which gives 2 M triangles). Also writes /tmp/shellprint-bench.3mf
//! for `scripts/bench_lib3mf.py`, the reference library on the same mesh.

#[path = "../tests/colour_support/mod.rs"]
mod colour_support;

use shellprint::colour::{ColourOptions, colour_mesh};
use shellprint::mesh::io::threemf::{Colour3mf, ThreeMfOptions, write_3mf};
use shellprint::mesh::io::{obj, ply, vrml};
use shellprint::pattern::SurfacePattern;
use std::time::Instant;

fn cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

fn time(label: &str, runs: usize, mut f: impl FnMut()) {
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..runs {
        let (t0, c0) = (Instant::now(), cpu_s());
        f();
        wall.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_s() - c0);
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    println!(
        "{label:<34} best {:.3} s, median {:.3} s (CPU median {:.3} s)",
        wall[0],
        wall[runs / 2],
        cpu[runs / 2]
    );
}

fn main() {
    let rows: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1000);
    let spec = shellprint::shell::presets::shell_preset("oliva").unwrap();
    let surfaces = spec.surfaces().unwrap();
    let pattern =
        SurfacePattern::new(spec.pattern.as_ref().unwrap(), surfaces.base.as_ref()).unwrap();
    let mut mesh = colour_support::grid_solid(surfaces.outer.as_ref(), rows, 1000 - 8, 8);
    let t = Instant::now();
    let c = colour_mesh(&mut mesh, &pattern, &ColourOptions::DEFAULT).unwrap();
    println!(
        "mesh: {} triangles, {} vertices; colour lookup {:.3} s",
        mesh.triangles.len(),
        mesh.positions.len(),
        t.elapsed().as_secs_f64()
    );
    let dir = std::env::temp_dir();
    let path = dir.join("shellprint-bench.3mf");
    let mut opts = ThreeMfOptions::new("bench");
    opts.colour = Colour3mf::Vertex;
    time("3MF, per-vertex colour", 5, || {
        write_3mf(&mesh, &opts, &path).unwrap()
    });
    println!(
        "  {} MB on disk",
        std::fs::metadata(&path).unwrap().len() / 1_000_000
    );
    let mut topts = ThreeMfOptions::new("bench");
    topts.colour = Colour3mf::Texture {
        image: &c.texture.image,
        wrap_u: c.texture.wrap_u,
    };
    let tpath = dir.join("shellprint-bench-texture.3mf");
    time("3MF, texture", 3, || {
        write_3mf(&mesh, &topts, &tpath).unwrap()
    });
    let p = dir.join("shellprint-bench.ply");
    time("PLY", 3, || ply::write_ply(&mesh, &p).unwrap());
    let p = dir.join("shellprint-bench.wrl");
    time("VRML", 3, || vrml::write_vrml(&mesh, "bench", &p).unwrap());
    let p = dir.join("shellprint-bench.obj");
    time("OBJ + MTL + PNG", 3, || {
        obj::write_obj(&mesh, Some(&c.texture.image), &p).unwrap()
    });
}
