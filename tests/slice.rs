//! Slicing: known answers for the mesh slicer, the G-code of simple solids
//! against independent figures (volume, layer count, bed, the lint), bad
//! input, supports, and `shellprint print` against the mock printer.

use glam::DVec3;
use shellprint::gcode::lint::lint;
use shellprint::mesh::Mesh;
use shellprint::slice::contours::slice_mesh;
use shellprint::slice::poly::{self, area_mm2, union_contours};
use std::f64::consts::{PI, TAU};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

// ----- meshes --------------------------------------------------------------

mod shapes;
use shapes::cuboid;

fn merge(mut a: Mesh, b: &Mesh) -> Mesh {
    a.append(b);
    a
}

/// A surface of revolution about z: the closed profile (r, z) counter-
/// clockwise in the (r, z) half-plane, `n` segments around.
fn revolve(profile: &[(f64, f64)], n: usize) -> Mesh {
    let m = profile.len();
    let mut positions = Vec::new();
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        for &(r, z) in profile {
            positions.push(DVec3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let id = |k: usize, j: usize| ((k % n) * m + (j % m)) as u32;
    let mut triangles = Vec::new();
    for k in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(k, j), id(k, j + 1), id(k + 1, j + 1), id(k + 1, j));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut mesh = Mesh::new(positions, triangles);
    if mesh.signed_volume() < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    mesh
}

fn write_stl(mesh: &Mesh, path: &Path) {
    shellprint::mesh::io::stl::write_stl(mesh, path).unwrap();
}

// ----- the mesh slicer: known answers --------------------------------------

#[test]
fn a_tessellated_tube_slices_to_its_exact_ring_area() {
    let (r_out, r_in, h) = (20.0, 17.0, 10.0);
    let n = 4000;
    let profile = [(r_in, 0.0), (r_out, 0.0), (r_out, h), (r_in, h)];
    let mesh = revolve(&profile, n);
    let zs: Vec<f64> = (0..50).map(|i| 0.1 + 0.2 * i as f64).collect();
    let (layers, stats) = slice_mesh(&mesh, &zs).unwrap();
    assert_eq!(stats.open_chains_closed, 0);
    let exact = PI * (r_out * r_out - r_in * r_in);
    // The chord error of n segments on radius R is R(1 − cos(π/n)).
    let tol_out = r_out * (1.0 - (PI / n as f64).cos()) + 1e-4;
    for (z, loops) in zs.iter().zip(&layers) {
        let a = area_mm2(&union_contours(loops));
        assert!((a / exact - 1.0).abs() < 1e-3, "z {z}: area {a} vs {exact}");
        assert_eq!(loops.len(), 2);
        for p in loops.iter().flatten() {
            let [x, y] = poly::xy_mm(*p);
            let r = x.hypot(y);
            let d = (r - r_out).abs().min((r - r_in).abs());
            assert!(d <= tol_out, "z {z}: point at r {r}");
        }
    }
}

#[test]
fn a_tessellated_spherical_shell_slices_to_exact_annuli() {
    let (ro, ri) = (15.0, 12.0);
    let (n, m) = (2000, 1000);
    // Profile: outer meridian up, inner meridian down (counter-clockwise in r, z).
    let mut profile = Vec::new();
    for j in 0..=m {
        let phi = -PI / 2.0 + PI * j as f64 / m as f64;
        profile.push((ro * phi.cos().max(0.0), ro * phi.sin()));
    }
    for j in 0..=m {
        let phi = PI / 2.0 - PI * j as f64 / m as f64;
        profile.push((ri * phi.cos().max(0.0), ri * phi.sin()));
    }
    let mesh = revolve(&profile, n);
    let zs: Vec<f64> = (0..29).map(|i| -14.0 + i as f64).collect();
    let (layers, _) = slice_mesh(&mesh, &zs).unwrap();
    for (z, loops) in zs.iter().zip(&layers) {
        let disc = |r: f64| PI * (r * r - z * z).max(0.0);
        let exact = disc(ro) - disc(ri);
        let a = area_mm2(&union_contours(loops));
        assert!((a / exact - 1.0).abs() < 1e-3, "z {z}: area {a} vs {exact}");
        // The axis between the poles is a degenerate (zero-radius) strip of
        // the revolved profile: its cut is a zero-area loop at the origin.
        for p in loops
            .iter()
            .filter(|l| poly::contour_area_mm2(l).abs() > 1e-9)
            .flatten()
        {
            let [x, y] = poly::xy_mm(*p);
            let rho = (x * x + y * y + z * z).sqrt();
            assert!(
                (rho - ro).abs().min((rho - ri).abs()) < 2e-3,
                "z {z}: |p| = {rho}"
            );
        }
    }
}

// ----- contours on the exact surface ------------------------------------------

/// Half a ring torus: centre circle of radius `big_r` about the z axis,
/// circular section of radius `r` in the meridional plane, θ from 0 to π.
struct HalfRing {
    big_r: f64,
    r: f64,
}

impl shellprint::shell::surface::Surface for HalfRing {
    fn eval(&self, s: f64, theta: f64) -> shellprint::shell::surface::SurfacePoint {
        let (st, ct) = theta.sin_cos();
        let (ss, cs) = s.sin_cos();
        let w = self.big_r + self.r * cs;
        shellprint::shell::surface::SurfacePoint {
            p: DVec3::new(w * ct, w * st, self.r * ss),
            ds: DVec3::new(-self.r * ss * ct, -self.r * ss * st, self.r * cs),
            dtheta: DVec3::new(-w * st, w * ct, 0.0),
        }
    }
    fn eval2(&self, s: f64, theta: f64) -> shellprint::shell::surface::SurfaceJet {
        shellprint::shell::surface::jet_by_differences(self, s, theta)
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, TAU)
    }
    fn theta_range(&self) -> (f64, f64) {
        (0.0, PI)
    }
    fn s_closed(&self) -> bool {
        true
    }
}

/// A hollow half ring meshed coarsely (0.05 mm chords), sliced, its
/// contours moved onto the exact surface: every layer's area on the ring's
/// side of its end plane (y ≥ 0) is the closed form, every point there
/// lies on one of the exact surfaces (torus, cavity torus, the end plane,
/// the cavity's cap) within the contour tolerance, while the mesh's own cut
/// is more than five times further off. Past the end plane stand the apex
/// cap's low cone and the lip's folded band, which keep the mesh's points
/// (`slice::exact`) and are not what this test measures.
#[test]
fn contours_of_a_hollow_ring_lie_on_the_exact_surface() {
    use shellprint::mesh::build::mesh_body;
    use shellprint::mesh::tessellate::TessellationOptions;
    use shellprint::shell::body::ShellBody;
    use shellprint::slice::contours::slice_mesh_crossings;
    use shellprint::slice::exact::{CONTOUR_TOLERANCE_MM, ExactSections, ExactStats};
    use std::sync::Arc;

    let (big_r, r, t) = (20.0, 5.0, 1.5);
    let ring: Arc<dyn shellprint::shell::surface::Surface> = Arc::new(HalfRing { big_r, r });
    let body = ShellBody::new(ring.clone(), ring, t, None).unwrap();
    let theta_c = body.cavity().expect("a cavity").theta_start;
    let opts = TessellationOptions::DEFAULT.with_tolerance(0.05);
    let solid = mesh_body(&body, &opts).unwrap();
    let c = body.placement();
    let params = solid.mesh.attributes.params.as_deref().unwrap();
    let sections = ExactSections::new(
        &body,
        params,
        glam::DQuat::IDENTITY,
        DVec3::ZERO,
        CONTOUR_TOLERANCE_MM,
    );
    let hs: Vec<f64> = (0..23).map(|k| -4.4 + 0.4 * k as f64).collect();
    let zs: Vec<f64> = hs.iter().map(|h| h + c.z).collect();
    let (layers, _) = slice_mesh_crossings(&solid.mesh, &zs).unwrap();
    // Distance of a point (relative to the ring's centre) from the nearest
    // surface of the solid.
    let off_surface = |x: f64, y: f64, h: f64| {
        let rho = x.hypot(y);
        let tube = (rho - big_r).hypot(h);
        let (sc, cc) = theta_c.sin_cos();
        [
            (tube - r).abs(),
            (tube - (r - t)).abs(),
            y.abs(),
            (x * sc - y * cc).abs(),
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
    };
    let grid = 0.5 * poly::UNIT_MM * std::f64::consts::SQRT_2;
    let mut stats = ExactStats::default();
    let (mut worst_exact, mut worst_mesh) = (0.0f64, 0.0f64);
    for ((h, z), loops) in hs.iter().zip(&zs).zip(&layers) {
        let refined: Vec<_> = loops
            .iter()
            .map(|l| sections.refine_loop(l, *z, &mut stats))
            .collect();
        let w = |rad: f64| (rad * rad - h * h).max(0.0).sqrt();
        let exact_area = 2.0 * PI * big_r * w(r) - 2.0 * (PI - theta_c) * big_r * w(r - t);
        let ring_side = vec![vec![
            poly::pt(c.x - 2.0 * big_r, c.y),
            poly::pt(c.x + 2.0 * big_r, c.y),
            poly::pt(c.x + 2.0 * big_r, c.y + 2.0 * big_r),
            poly::pt(c.x - 2.0 * big_r, c.y + 2.0 * big_r),
        ]];
        let a = area_mm2(&poly::intersection(&union_contours(&refined), &[ring_side]));
        assert!(
            (a / exact_area - 1.0).abs() < 1e-3,
            "h {h}: area {a} vs {exact_area}"
        );
        for p in refined.iter().flatten() {
            let [x, y] = poly::xy_mm(*p);
            if y < c.y {
                continue; // the cone or the lip's band
            }
            let d = off_surface(x - c.x, y - c.y, *h);
            worst_exact = worst_exact.max(d);
        }
        for p in loops.iter().flatten() {
            let [x, y] = poly::xy_mm(p.point);
            if y < c.y {
                continue;
            }
            worst_mesh = worst_mesh.max(off_surface(x - c.x, y - c.y, *h));
        }
    }
    assert!(
        worst_exact <= CONTOUR_TOLERANCE_MM + grid,
        "a refined point is {worst_exact} mm off the surface"
    );
    assert!(
        worst_mesh > 5.0 * CONTOUR_TOLERANCE_MM,
        "the coarse mesh's own cut is only {worst_mesh} mm off"
    );
    assert!(
        stats.exact_points > 0 && stats.added_points > 0,
        "{stats:?}"
    );
}

// ----- through the binary ----------------------------------------------------

fn shellprint(args: &[&str], limit_s: u64) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shellprint"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run shellprint");
    let t0 = Instant::now();
    // Drain the pipes on threads so a chatty child never blocks.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let a = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut so, &mut s).ok();
        s
    });
    let b = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut se, &mut s).ok();
        s
    });
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let text = b.join().unwrap() + &a.join().unwrap();
            return (status.code().unwrap_or(-1), text);
        }
        if t0.elapsed() > Duration::from_secs(limit_s) {
            let _ = child.kill();
            panic!("shellprint {args:?} exceeded {limit_s} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Filament by `;TYPE:` (positive E of moves in X/Y), mm, from the text.
fn filament_by_type(text: &str) -> std::collections::BTreeMap<String, f64> {
    let mut by = std::collections::BTreeMap::new();
    let mut kind = String::new();
    for l in text.lines() {
        if let Some(t) = l.strip_prefix(";TYPE:") {
            kind = t.to_string();
            continue;
        }
        if !l.starts_with("G1 ") || !(l.contains(" X") || l.contains(" Y")) {
            continue;
        }
        if let Some(e) = l.split(' ').find_map(|w| w.strip_prefix('E')) {
            let e: f64 = e.parse().unwrap();
            if e > 0.0 {
                *by.entry(kind.clone()).or_insert(0.0) += e;
            }
        }
    }
    by
}

const FIL_AREA_MM2: f64 = PI * 1.75 * 1.75 / 4.0;

#[test]
fn a_solid_cube_fills_its_volume_centred_on_the_bed_and_the_lint_takes_it_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("cube.stl");
    write_stl(&cuboid(DVec3::ZERO, DVec3::new(20.0, 20.0, 10.0)), &stl);
    let out = dir.path().join("cube.gcode");
    let (code, text) = shellprint(
        &[
            "slice",
            stl.to_str().unwrap(),
            "--profile",
            "fdm-pla-0.4",
            "--infill",
            "1",
            "-o",
            out.to_str().unwrap(),
        ],
        120,
    );
    assert_eq!(code, 0, "{text}");
    let g = std::fs::read_to_string(&out).unwrap();
    // The lint of the sender takes it as it is: no problem, nothing rewritten.
    let limits = shellprint::printer::load("fdm-pla-0.4")
        .unwrap()
        .machine
        .unwrap();
    let r = lint(&g, &limits);
    assert!(
        r.problems.is_empty(),
        "{:?}",
        &r.problems[..r.problems.len().min(5)]
    );
    assert!(r.fixes.is_empty(), "{:?}", r.fixes);
    // 10 mm at 0.2 mm: 50 layers.
    assert_eq!(g.lines().filter(|l| l.starts_with(";LAYER:")).count(), 50);
    assert_eq!(r.job.layers, 50);
    // A solid cube: beads of cross-section h·s at spacing s fill it; the
    // extruded volume is the cube's 4000 mm³ (infill overlap adds ~2%).
    let by = filament_by_type(&g);
    let part: f64 = ["WALL-OUTER", "WALL-INNER", "SKIN", "FILL"]
        .iter()
        .filter_map(|k| by.get(*k))
        .sum();
    let v = part * FIL_AREA_MM2;
    assert!(
        (v / 4000.0 - 1.0).abs() < 0.04,
        "extruded {v} mm³ for a 4000 mm³ cube"
    );
    // Centred on the 250 × 210 bed: the outer walls span 115..135 × 95..115.
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    let mut kind = "";
    for l in g.lines() {
        if let Some(t) = l.strip_prefix(";TYPE:") {
            kind = t;
        }
        if kind == "WALL-OUTER" && l.starts_with("G1 X") {
            let x: f64 = l
                .split(' ')
                .find_map(|w| w.strip_prefix('X'))
                .unwrap()
                .parse()
                .unwrap();
            let y: f64 = l
                .split(' ')
                .find_map(|w| w.strip_prefix('Y'))
                .unwrap()
                .parse()
                .unwrap();
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
        }
    }
    let w = 0.25; // half the first layer's 0.5 mm line, the widest
    assert!(
        (lo[0] - 115.0).abs() <= w && (hi[0] - 135.0).abs() <= w,
        "{lo:?} {hi:?}"
    );
    assert!(
        (lo[1] - 95.0).abs() <= w && (hi[1] - 115.0).abs() <= w,
        "{lo:?} {hi:?}"
    );
    // The header states what the lines extrude.
    let total: f64 = by.values().sum();
    let head: f64 = g
        .lines()
        .find_map(|l| l.strip_prefix("; filament_used_mm = "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        head <= total + 1.0 && head > 0.95 * total,
        "{head} vs {total}"
    );
}

#[test]
fn overlapping_solids_fuse_into_one_wall_per_layer() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("two.stl");
    let a = cuboid(DVec3::ZERO, DVec3::new(10.0, 10.0, 4.0));
    let b = cuboid(DVec3::new(6.0, 3.0, 0.0), DVec3::new(16.0, 13.0, 4.0));
    write_stl(&merge(a, &b), &stl);
    let out = dir.path().join("two.gcode");
    let (code, text) = shellprint(
        &[
            "slice",
            stl.to_str().unwrap(),
            "--force",
            "-o",
            out.to_str().unwrap(),
        ],
        120,
    );
    assert_eq!(code, 0, "{text}");
    let g = std::fs::read_to_string(&out).unwrap();
    for layer in g.split(";LAYER:").skip(1) {
        assert_eq!(
            layer.matches(";TYPE:WALL-OUTER").count(),
            1,
            "{}",
            &layer[..20]
        );
    }
}

/// A T: a 10 mm post with a 30 × 10 mm slab on top.
fn tee() -> Mesh {
    let post = cuboid(DVec3::new(10.0, 0.0, 0.0), DVec3::new(20.0, 10.0, 10.0));
    let slab = cuboid(DVec3::new(0.0, 0.0, 10.0), DVec3::new(30.0, 10.0, 12.0));
    merge(post, &slab)
}

#[test]
fn an_overhang_gets_supports_clear_of_the_part_or_the_slice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("tee.stl");
    write_stl(&tee(), &stl);
    let out = dir.path().join("tee.gcode");
    let out_s = out.to_str().unwrap();
    let (code, text) = shellprint(
        &[
            "slice",
            stl.to_str().unwrap(),
            "--force",
            "--supports",
            "refuse",
            "-o",
            out_s,
        ],
        120,
    );
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("overhang") && text.contains("refuse"),
        "{text}"
    );
    assert!(!out.exists());

    let (code, text) = shellprint(
        &["slice", stl.to_str().unwrap(), "--force", "-o", out_s],
        120,
    );
    assert_eq!(code, 0, "{text}");
    let g = std::fs::read_to_string(&out).unwrap();
    // Placed centred: the slab spans x 110..140, the post 120..130, y 100..110.
    let mut kind = "";
    let mut layer = 0usize;
    let mut support_layers = std::collections::BTreeSet::new();
    for l in g.lines() {
        if let Some(t) = l.strip_prefix(";TYPE:") {
            kind = t;
        }
        if let Some(n) = l.strip_prefix(";LAYER:") {
            layer = n.parse().unwrap();
        }
        if kind == "SUPPORT" && l.starts_with("G1 X") {
            let x: f64 = l
                .split(' ')
                .find_map(|w| w.strip_prefix('X'))
                .unwrap()
                .parse()
                .unwrap();
            // Under the slab's wings, 0.6 mm clear of the post (less half a line).
            assert!((110.0..=140.0).contains(&x), "support at x {x}");
            assert!(
                !(119.6..=130.4).contains(&x),
                "support at x {x} touches the post"
            );
            support_layers.insert(layer);
        }
    }
    // Layers 0..=48 carry support; layer 49 is the z gap under the slab (layer 50).
    assert_eq!(support_layers.first(), Some(&0));
    assert_eq!(support_layers.last(), Some(&48), "{support_layers:?}");
}

#[test]
fn bad_input_exits_2_naming_it_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("cube.stl");
    write_stl(&cuboid(DVec3::ZERO, DVec3::new(10.0, 10.0, 5.0)), &stl);
    let stl_s = stl.to_str().unwrap();
    let out = dir.path().join("out.gcode");
    let out_s = out.to_str().unwrap();
    let empty = dir.path().join("empty.stl");
    let mut bytes = vec![0u8; 80];
    bytes.extend(0u32.to_le_bytes());
    std::fs::write(&empty, bytes).unwrap();
    let no_fdm = dir.path().join("no-fdm.toml");
    let text = std::fs::read_to_string("profiles/printers/fdm-pla-0.4.toml").unwrap();
    let cut = text.find("[fdm]").unwrap();
    std::fs::write(&no_fdm, &text[..cut]).unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["slice", stl_s, "--profile", "granite", "-o", out_s],
            "granite",
        ),
        (
            vec!["slice", stl_s, "--profile", "sandstone-cjp", "-o", out_s],
            "[fdm]",
        ),
        (
            vec![
                "slice",
                stl_s,
                "--profile",
                no_fdm.to_str().unwrap(),
                "-o",
                out_s,
            ],
            "[fdm]",
        ),
        (
            vec!["slice", stl_s, "--layer-height-mm", "0.5", "-o", out_s],
            "--layer-height-mm",
        ),
        (
            vec!["slice", empty.to_str().unwrap(), "-o", out_s],
            "empty.stl",
        ),
        (
            vec!["slice", stl_s, "--infill-pattern", "stars", "-o", out_s],
            "--infill-pattern",
        ),
        (
            vec![
                "print",
                stl_s,
                "--profile",
                "sandstone-cjp",
                "--port",
                "mock",
            ],
            "[fdm]",
        ),
    ];
    for (args, needle) in cases {
        let (code, text) = shellprint(&args, 60);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(needle), "{args:?}: {text}");
        assert_eq!(
            text.lines().filter(|l| l.starts_with("error:")).count(),
            1,
            "{text}"
        );
        assert!(!out.exists(), "{args:?} wrote a file");
    }
    // The message for a layer height says why.
    let (_, text) = shellprint(
        &["slice", stl_s, "--layer-height-mm", "0.5", "-o", out_s],
        60,
    );
    assert!(text.contains("nozzle"), "{text}");
}

#[test]
fn print_raup_on_the_mock_completes_with_every_line_acknowledged_once() {
    let dir = tempfile::tempdir().unwrap();
    let gcode = dir.path().join("raup.gcode");
    // The mock runs 5000× faster than real time; the watchdog only 20×, so
    // a loaded test machine's scheduling delays are not taken for silence.
    // --force: the preset's sharp apex is thinner than the minimum wall.
    let (code, text) = shellprint(
        &[
            "print",
            "--preset",
            "raup",
            "--profile",
            "fdm-pla-0.4",
            "--port",
            "mock",
            "--force",
            "--mock-time-scale",
            "5000",
            "--timeout-scale",
            "20",
            "--plain",
            "--gcode",
            gcode.to_str().unwrap(),
        ],
        900,
    );
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("sent completely"), "{text}");
    assert!(!text.contains("lint: fixed"), "{text}");
    let g = std::fs::read_to_string(&gcode).unwrap();
    let commands = g
        .lines()
        .filter(|l| !l.is_empty() && !l.starts_with(';'))
        .count();
    // Every job line went once: no resends; the handshake adds M110, M115, M155.
    let sent: usize = text
        .lines()
        .find_map(|l| l.strip_prefix("lines sent "))
        .and_then(|r| r.split(',').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(text.contains("resent 0 "), "{text}");
    assert!(
        (commands..=commands + 5).contains(&sent),
        "sent {sent}, file has {commands}"
    );
}

/// Slicing a preset slices the shell `generate` writes: conus's thin tips
/// are blunted with balls first (its siphonal tip reads 0.07 mm unmended,
/// and the check before slicing refused it).
#[test]
fn a_preset_is_sliced_with_its_thin_tips_blunted() {
    let dir = tempfile::tempdir().unwrap();
    let gcode = dir.path().join("conus.gcode");
    let args = [
        "slice",
        "--preset",
        "conus",
        "--profile",
        "fdm-pla-0.4",
        "-o",
    ];
    let (code, text) = shellprint(&[&args[..], &[gcode.to_str().unwrap()]].concat(), 600);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("thin tips mended: "), "{text}");
    assert!(gcode.exists());
}
