//! Embeds the shell presets (profiles/shells/*.toml) in the library, so the
//! binary works from any folder.

use std::fmt::Write;
use std::path::Path;

fn main() {
    let dir = Path::new("profiles/shells");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("profiles/shells exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap();
    let mut out = String::from("pub const SHELL_PRESETS: &[(&str, &str)] = &[\n");
    for n in &names {
        println!("cargo:rerun-if-changed=profiles/shells/{n}.toml");
        writeln!(
            out,
            "    ({n:?}, include_str!({:?})),",
            format!("{root}/profiles/shells/{n}.toml")
        )
        .unwrap();
    }
    out.push_str("];\n");
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("shell_presets.rs");
    std::fs::write(dest, out).unwrap();
}
