//! Colour outputs (issue 10): 3MF read back by the tests' own reader (counts,
//! colours, texture sampled at every corner against the vertex colours,
//! package structure), vertex colours against the pattern's own lookup,
//! multi-material paint decoded with printing.md's table, PLY/VRML/OBJ
//! structure. Independent programs (lib3mf, trimesh, PrusaSlicer) check the
//! same files in `scripts/check_colour_outputs.py` (through `scripts/check_colour_outputs.sh`), run by `.ci/run`.

mod colour_support;

use colour_support::read3mf::{self, decode_png, sample};
use colour_support::{channel_diff, grid_solid};
use shellprint::colour::{ColourOptions, colour_mesh};
use shellprint::mesh::io::threemf::{Colour3mf, Paint3mf, ThreeMfOptions, write_3mf_to};
use shellprint::mesh::io::{obj, ply, vrml};
use shellprint::mesh::{Mesh, Sheet};
use shellprint::pattern::{self, SurfacePattern};
use shellprint::shell::presets::shell_preset;
use std::io::Cursor;

/// Colour within this of what was written (the 2/255).
const COLOUR_TOL: u8 = 2;

struct Shell {
    mesh: Mesh,
    pattern: SurfacePattern,
    colouring: shellprint::colour::Colouring,
}

/// A preset's outer surface on a grid, coloured with `pattern_name` (or the
/// preset's own pattern).
fn shell(preset: &str, pattern_name: Option<&str>, filaments: Option<usize>) -> Shell {
    let spec = shell_preset(preset).unwrap();
    let surfaces = spec.surfaces().unwrap();
    let pspec = match pattern_name {
        Some(n) => pattern::preset(n).unwrap(),
        None => spec.pattern.clone().expect("the preset names a pattern"),
    };
    let pattern = SurfacePattern::new(&pspec, surfaces.base.as_ref()).unwrap();
    let mut mesh = grid_solid(surfaces.outer.as_ref(), 160, 96, 8);
    let opts = ColourOptions::DEFAULT.with_filaments(filaments);
    let colouring = colour_mesh(&mut mesh, &pattern, &opts).unwrap();
    Shell {
        mesh,
        pattern,
        colouring,
    }
}

/// Oliva with its own pattern, built once for the tests that share it.
fn oliva() -> &'static Shell {
    static OLIVA: std::sync::OnceLock<Shell> = std::sync::OnceLock::new();
    OLIVA.get_or_init(|| shell("oliva", None, None))
}

fn write(mesh: &Mesh, opts: &ThreeMfOptions<'_>) -> Vec<u8> {
    write_3mf_to(mesh, opts, Cursor::new(Vec::new()))
        .unwrap()
        .into_inner()
}

#[test]
fn the_3mf_reads_back_with_the_mesh_counts_and_its_vertex_colours() {
    let s = oliva();
    let mut opts = ThreeMfOptions::new("oliva <&> \"test\"");
    opts.colour = Colour3mf::Vertex;
    let pkg = read3mf::read(&write(&s.mesh, &opts));
    assert_eq!(pkg.vertices.len(), s.mesh.positions.len());
    assert_eq!(pkg.triangles.len(), s.mesh.triangles.len());
    assert_eq!(pkg.unit.as_deref(), Some("millimeter"));
    for (got, want) in pkg.vertices.iter().zip(&s.mesh.positions) {
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() <= 0.6e-5, "{got:?} vs {want}");
        }
    }
    let names: Vec<&str> = pkg.metadata.iter().map(|(n, _)| n.as_str()).collect();
    for n in ["Title", "Application", "CreationDate"] {
        assert!(names.contains(&n), "{names:?}");
    }
    assert_eq!(pkg.metadata[0].1, "oliva <&> \"test\"");
    // The colour group comes before the object that uses it.
    assert_eq!(pkg.resource_order[0].0, "colorgroup");
    assert_eq!(pkg.resource_order.last().unwrap().0, "object");
    let gid = pkg.resource_order[0].1;
    assert_eq!(pkg.object_pid, Some(gid));
    let colours = s.mesh.attributes.colours.as_ref().unwrap();
    for t in &pkg.triangles {
        assert_eq!(t.pid, Some(gid));
        let p = t.p.expect("p1..p3 on every triangle");
        for k in 0..3 {
            assert_eq!(
                pkg.colour_groups[&gid][p[k] as usize],
                colours[t.v[k] as usize]
            );
        }
    }
    // Geometry only: no colour, no texture part.
    let plain = read3mf::read(&write(&s.mesh, &ThreeMfOptions::new("plain")));
    assert!(
        plain
            .triangles
            .iter()
            .all(|t| t.pid.is_none() && t.p.is_none())
    );
    assert_eq!(plain.triangles.len(), s.mesh.triangles.len());
}

/// The texture sampled at every corner's coordinates is the vertex colour.
fn check_texture_matches_vertex_colours(s: &Shell) {
    let mut opts = ThreeMfOptions::new("texture");
    opts.colour = Colour3mf::Texture {
        image: &s.colouring.texture.image,
        wrap_u: s.colouring.texture.wrap_u,
    };
    let pkg = read3mf::read(&write(&s.mesh, &opts));
    assert!(
        String::from_utf8_lossy(&pkg.parts["[Content_Types].xml"])
            .contains("Extension=\"png\" ContentType=\"image/png\"")
    );
    let rels = String::from_utf8_lossy(&pkg.parts["3D/_rels/3dmodel.model.rels"]).into_owned();
    assert!(rels.contains("http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture"));
    let (&gid, (texid, coords)) = pkg.texture_groups.iter().next().expect("a texture group");
    let (path, tile_u) = &pkg.textures[texid];
    assert!(rels.contains(&format!("Target=\"{path}\"")));
    assert_eq!(
        tile_u,
        if s.colouring.texture.wrap_u {
            "wrap"
        } else {
            "clamp"
        }
    );
    let img = decode_png(&pkg.parts[path.trim_start_matches('/')]);
    let colours = s.mesh.attributes.colours.as_ref().unwrap();
    let params = s.mesh.attributes.params.as_ref().unwrap();
    let mut worst = 0;
    for t in &pkg.triangles {
        assert_eq!(t.pid, Some(gid));
        let p = t.p.unwrap();
        for k in 0..3 {
            // A cap's centre takes its u from the rim in each triangle.
            if matches!(
                params[t.v[k] as usize].sheet,
                Sheet::ApexCap | Sheet::InnerCap
            ) {
                continue;
            }
            let [u, v] = coords[p[k] as usize];
            let got = sample(&img, u, v, tile_u == "wrap");
            worst = worst.max(channel_diff(got, colours[t.v[k] as usize]));
        }
    }
    assert!(
        worst <= COLOUR_TOL,
        "texture and vertex colours differ by {worst}/255"
    );
}

#[test]
fn the_texture_at_each_vertex_uv_is_the_vertex_colour() {
    check_texture_matches_vertex_colours(oliva());
}

#[test]
fn a_closed_aperture_wraps_its_texture_without_a_seam() {
    let s = shell("torus-wentletrap", Some("bankivia-fasciata"), None);
    assert!(s.colouring.texture.wrap_u);
    check_texture_matches_vertex_colours(&s);
    // No triangle spans more than a sliver of the texture across u.
    let uvs = s.mesh.attributes.uvs.as_ref().unwrap();
    let widest = uvs
        .chunks_exact(3)
        .map(|c| {
            let (lo, hi) = c
                .iter()
                .fold((f32::MAX, f32::MIN), |(l, h), x| (l.min(x[0]), h.max(x[0])));
            hi - lo
        })
        .fold(0.0f32, f32::max);
    assert!(widest < 0.1, "a triangle spans {widest} of the texture");
}

#[test]
fn vertex_colours_are_the_patterns_colour_away_from_cell_edges() {
    let s = oliva();
    let params = s.mesh.attributes.params.as_ref().unwrap();
    let colours = s.mesh.attributes.colours.as_ref().unwrap();
    let tex = &s.colouring.texture;
    // One texel in pattern coordinates, each way.
    let du = 1.0 / tex.image.width as f64;
    let drow = tex.rows as f64 / tex.image.height as f64;
    let (mut checked, mut agree) = (0, 0);
    for (p, &c) in params.iter().zip(colours) {
        if p.sheet != Sheet::Outer {
            continue;
        }
        let (u, row) = s.pattern.coords(p.s, p.theta);
        let here = s.pattern.colour_at(p.s, p.theta);
        let uniform = [-1.0, 0.0, 1.0].iter().all(|&a| {
            [-1.0, 0.0, 1.0].iter().all(|&b| {
                s.pattern
                    .colour_at_coords((u + a * du).clamp(0.0, 1.0), row + b * drow)
                    == here
            })
        });
        if uniform {
            checked += 1;
            agree += usize::from(channel_diff(c, here) <= COLOUR_TOL);
        }
    }
    assert!(checked > params.len() / 2, "{checked} of {}", params.len());
    assert_eq!(
        agree, checked,
        "vertex colours off the pattern inside cells"
    );
}

/// printing.md: "4" = extruder 1, "8" = 2, "0C" = 3, "1C" = 4.
fn printing_md_extruder(code: &str) -> Option<u32> {
    match code {
        "4" => Some(1),
        "8" => Some(2),
        "0C" => Some(3),
        "1C" => Some(4),
        _ => None,
    }
}

#[test]
fn paint_decodes_to_the_intended_filament_per_triangle() {
    let base = oliva();
    let mut mesh = base.mesh.clone();
    let opts = ColourOptions::DEFAULT.with_filaments(Some(4));
    let colouring = colour_mesh(&mut mesh, &base.pattern, &opts).unwrap();
    let s = Shell {
        mesh,
        pattern: base.pattern.clone(),
        colouring,
    };
    let filaments = s.colouring.filament_colours.as_ref().unwrap();
    assert_eq!(filaments.len(), 4);
    let mut opts = ThreeMfOptions::new("paint");
    opts.colour = Colour3mf::Vertex;
    opts.paint = Some(Paint3mf {
        filament_colours: filaments,
        prusa: true,
        bambu: true,
    });
    let pkg = read3mf::read(&write(&s.mesh, &opts));
    let materials = s.mesh.attributes.materials.as_ref().unwrap();
    let mut used = [0usize; 4];
    for (t, &m) in pkg.triangles.iter().zip(materials) {
        let prusa = &t.attrs["slic3rpe:mmu_segmentation"];
        let bambu = &t.attrs["paint_color"];
        assert_eq!(prusa, bambu);
        let e = printing_md_extruder(prusa).unwrap_or_else(|| panic!("code {prusa}"));
        assert_eq!(e, m + 1);
        used[m as usize] += 1;
    }
    // Filament 1 is the ground, the most used; every filament is used.
    assert!(used.iter().all(|&n| n > 0), "{used:?}");
    assert!(used[0] >= *used.iter().max().unwrap(), "{used:?}");
    let hex: Vec<String> = filaments
        .iter()
        .map(|c| format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2]))
        .collect();
    let meta = pkg
        .metadata
        .iter()
        .find(|(n, _)| n == "shellprint:FilamentColours")
        .unwrap();
    assert_eq!(meta.1, hex.join(" "));
    let prusa_cfg = String::from_utf8_lossy(&pkg.parts["Metadata/Slic3r_PE.config"]).into_owned();
    assert!(prusa_cfg.contains(&format!("; extruder_colour = {}", hex.join(";"))));
    let bambu_cfg: serde_json::Value =
        serde_json::from_slice(&pkg.parts["Metadata/project_settings.config"]).unwrap();
    assert_eq!(bambu_cfg["filament_colour"], serde_json::json!(hex));
    assert!(
        pkg.metadata
            .iter()
            .any(|(n, v)| n == "slic3rpe:MmPaintingVersion" && v == "1")
    );
}

#[test]
fn a_mesh_without_parameters_cannot_be_coloured() {
    let s = oliva();
    let mut bare = Mesh::new(s.mesh.positions.clone(), s.mesh.triangles.clone());
    let err = colour_mesh(&mut bare, &s.pattern, &ColourOptions::DEFAULT).unwrap_err();
    assert!(err.to_string().contains("surface parameters"), "{err}");
    assert!(err.is_user_input());
}

#[test]
fn ply_is_binary_with_a_colour_per_vertex() {
    let s = oliva();
    let mut out = Vec::new();
    ply::write_ply_to(&s.mesh, &mut out).unwrap();
    let end = out.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let header = String::from_utf8_lossy(&out[..end]).into_owned();
    let (nv, nt) = (s.mesh.positions.len(), s.mesh.triangles.len());
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    assert!(header.contains(&format!("element vertex {nv}\n")));
    assert!(header.contains("property uchar red\nproperty uchar green\nproperty uchar blue\n"));
    assert!(header.contains(&format!("element face {nt}\n")));
    // 3 floats + 3 bytes per vertex, a count byte + 3 ints per face.
    assert_eq!(out.len() - end, nv * 15 + nt * 13);
    let colours = s.mesh.attributes.colours.as_ref().unwrap();
    for v in [0, nv / 2, nv - 1] {
        let o = end + v * 15;
        let x = f32::from_le_bytes(out[o..o + 4].try_into().unwrap());
        assert_eq!(x, s.mesh.positions[v].x as f32);
        assert_eq!(&out[o + 12..o + 15], &colours[v]);
    }
}

#[test]
fn vrml_has_one_colour_per_point_and_closed_faces() {
    let s = oliva();
    let mut out = Vec::new();
    vrml::write_vrml_to(&s.mesh, "oliva \"x\"", &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.starts_with("#VRML V2.0 utf8\n"));
    assert!(text.contains("title \"oliva \\\"x\\\"\""));
    assert!(text.contains("colorPerVertex TRUE"));
    let section = |start: &str| {
        let from = text.find(start).unwrap() + start.len();
        let to = from + text[from..].find(']').unwrap();
        text[from..to].to_string()
    };
    let points = section("point [");
    assert_eq!(points.matches(',').count(), s.mesh.positions.len());
    let colours = section("color Color { color [");
    assert_eq!(colours.matches(',').count(), s.mesh.positions.len());
    let first: Vec<f64> = colours
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap()
        .trim_end_matches(',')
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let c0 = s.mesh.attributes.colours.as_ref().unwrap()[0];
    for k in 0..3 {
        assert!((first[k] * 255.0 - c0[k] as f64).abs() < 0.5);
    }
    let faces = section("coordIndex [");
    assert_eq!(faces.matches("-1").count(), s.mesh.triangles.len());
}

#[test]
fn obj_names_its_material_and_texture() {
    let s = oliva();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shell.obj");
    obj::write_obj(&s.mesh, Some(&s.colouring.texture.image), &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mtl = std::fs::read_to_string(dir.path().join("shell.mtl")).unwrap();
    assert!(text.contains("mtllib shell.mtl\n"));
    assert!(text.contains("usemtl pattern\n"));
    assert!(mtl.contains("newmtl pattern\n") && mtl.contains("map_Kd shell.png\n"));
    let img = decode_png(&std::fs::read(dir.path().join("shell.png")).unwrap());
    assert_eq!(img.width, s.colouring.texture.image.width);
    let v = text.lines().filter(|l| l.starts_with("v ")).count();
    let f = text.lines().filter(|l| l.starts_with("f ")).count();
    assert_eq!((v, f), (s.mesh.positions.len(), s.mesh.triangles.len()));
    // Every face corner names a vertex and a texture coordinate, 1-based.
    let vt = text.lines().filter(|l| l.starts_with("vt ")).count();
    for l in text.lines().filter(|l| l.starts_with("f ")) {
        for c in l.split_whitespace().skip(1) {
            let (a, b) = c.split_once('/').unwrap();
            let (a, b): (usize, usize) = (a.parse().unwrap(), b.parse().unwrap());
            assert!(a >= 1 && a <= v && b >= 1 && b <= vt, "{l}");
        }
    }
}
