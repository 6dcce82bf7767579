//! The `generate` and `presets` commands as a user runs them.

use std::path::Path;
use std::process::{Command, Output};

fn shellprint(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellprint"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn generate_writes_an_stl_that_reads_back_closed() {
    let dir = tempfile::tempdir().unwrap();
    let out = shellprint(
        &[
            "generate",
            "--preset",
            "nautilus",
            "--tolerance",
            "0.01",
            "-o",
            "n.stl",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut f = std::fs::File::open(dir.path().join("n.stl")).unwrap();
    let mesh = stl_io::read_stl(&mut f).unwrap();
    assert!(
        stdout.contains(&format!("{} triangles", mesh.faces.len())),
        "{stdout}"
    );
    // stl_io welds vertices by position: the welded mesh must still be closed.
    let m = shellprint::mesh::Mesh {
        positions: mesh
            .vertices
            .iter()
            .map(|v| glam::Vec3::from(v.0).as_dvec3())
            .collect(),
        triangles: mesh
            .faces
            .iter()
            .map(|f| f.vertices.map(|i| i as u32))
            .collect(),
        ..Default::default()
    };
    let topo = m.topology();
    assert!(topo.is_closed_oriented(), "{topo:?}");
    assert!(m.signed_volume() > 0.0);
    // Longest side as asked (preset default 80 mm).
    let (lo, hi) = m.bounds().unwrap();
    assert!(
        ((hi - lo).max_element() - 80.0).abs() < 0.5,
        "{:?}",
        hi - lo
    );
    // No temporary file left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn bad_specs_exit_2_naming_the_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let base =
        "[model]\nkind = \"raup\"\nr0 = 1.0\nz0 = -1.0\nk = 2.0\ntheta_turns = [-2.0, 2.0]\n";
    let cases = [
        (format!("{base}colour = 3\n"), "unknown field"),
        (base.replace("k = 2.0", "k = nan"), "model.k"),
        (format!("size_mm = -5\n{base}"), "size_mm"),
        (base.replace("[-2.0, 2.0]", "[1.0, 1.0]"), "model.theta_turns"),
        ("[model]\nkind = \"cortie\"\nalpha_deg = 80\nbeta_deg = 0\nphi_deg = 0\ns_deg = [10, 10]\ntheta_turns = [0, 3]\nA = 1\na = 1\nb = 1\n".to_string(), "model.s_deg"),
        (format!("{base}[wall]\nthickness_mm = 0\n"), "wall.thickness_mm"),
        ("not toml [".to_string(), "bad.toml"),
    ];
    for (text, field) in cases {
        std::fs::write(dir.path().join("bad.toml"), &text).unwrap();
        let out = shellprint(&["generate", "bad.toml", "-o", "out.stl"], dir.path());
        assert_eq!(out.status.code(), Some(2), "{text}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains(field), "{text}: {err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.path().join("out.stl").exists());
    }
    let out = shellprint(
        &["generate", "--preset", "nosuchshell", "-o", "out.stl"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("unknown preset `nosuchshell`"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_existing_output_is_not_overwritten_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("keep.stl"), b"precious").unwrap();
    let args = [
        "generate",
        "--preset",
        "patella",
        "--tolerance",
        "0.02",
        "-o",
        "keep.stl",
    ];
    let out = shellprint(&args, dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--overwrite"), "{}", stderr(&out));
    assert_eq!(
        std::fs::read(dir.path().join("keep.stl")).unwrap(),
        b"precious"
    );
    let mut args = args.to_vec();
    args.push("--overwrite");
    assert!(shellprint(&args, dir.path()).status.success());
    assert!(
        std::fs::metadata(dir.path().join("keep.stl"))
            .unwrap()
            .len()
            > 1000
    );
}

#[test]
fn presets_lists_every_shell() {
    let dir = tempfile::tempdir().unwrap();
    let out = shellprint(&["presets"], dir.path());
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in shellprint::shell::presets::shell_preset_names() {
        assert!(text.contains(name), "{name} missing from\n{text}");
    }
}

#[test]
fn shell_presets_name_patterns_that_grow_on_them() {
    let named: Vec<_> = shellprint::shell::presets::shell_preset_names()
        .into_iter()
        .filter(|n| {
            shellprint::shell::presets::shell_preset(n)
                .unwrap()
                .pattern
                .is_some()
        })
        .collect();
    assert!(named.contains(&"oliva"), "{named:?}");
    let dir = tempfile::tempdir().unwrap();
    let out = shellprint(&["pattern", "--shell", "oliva", "-o", "o.png"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let png = std::fs::read(dir.path().join("o.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // A shell without a pattern is a clear error.
    let out = shellprint(
        &["pattern", "--shell", "nautilus", "-o", "n.png"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--shell"), "{}", stderr(&out));
    // A bad pattern inside a shell spec names the field.
    let text = "[model]\nkind = \"raup\"\nr0 = 1.0\nz0 = -1.0\nk = 2.0\ntheta_turns = [-2.0, 2.0]\n[pattern]\npreset = \"oliva-porphyria\"\ncolour_typo = 1\n";
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let out = shellprint(&["generate", "s.toml", "-o", "s.stl"], dir.path());
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("colour_typo"), "{}", stderr(&out));
}

/// Outputs get the permissions of any new file (the umask's), not the
/// private 0600 of the temporary file they were written to.
#[cfg(unix)]
#[test]
fn outputs_have_ordinary_file_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let out = shellprint(
        &[
            "generate",
            "--preset",
            "patella",
            "--tolerance",
            "0.02",
            "-o",
            "p.stl",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::File::create(dir.path().join("plain")).unwrap();
    let mode = |name: &str| {
        std::fs::metadata(dir.path().join(name))
            .unwrap()
            .permissions()
            .mode()
            & 0o777
    };
    assert_eq!(mode("p.stl"), mode("plain"));
}

/// Runs the command with stdout into a pipe whose reader has already gone
/// away (as `| head -c 0` leaves it): every write meets a broken pipe.
fn into_closed_pipe(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_shellprint"))
        .args(args)
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .expect("runs")
}

#[test]
fn a_reader_that_goes_away_ends_the_command_quietly() {
    for args in [
        &["presets"][..],
        &["check", "--preset", "raup", "--json"][..],
        &["check", "--preset", "raup"][..],
    ] {
        let out = into_closed_pipe(args);
        let err = stderr(&out);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn a_write_past_the_file_size_limit_fails_with_code_3_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // 64 blocks of 512 bytes: far less than the STL needs.
    let script = format!(
        "ulimit -f 64; exec '{}' generate --preset raup --tolerance 0.01 -o raup.stl",
        env!("CARGO_BIN_EXE_shellprint")
    );
    let out = Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("raup.stl"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
