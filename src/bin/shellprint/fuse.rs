//! `shellprint fuse`: the overlapping closed parts of a mesh file united
//! into one solid (see `shellprint::mesh::fuse`).

use crate::outln;
use crate::slice::output_path;
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct FuseArgs {
    /// STL (binary or ASCII) or 3MF file whose closed parts overlap.
    pub input: PathBuf,
    /// The fused solid, as binary STL.
    #[arg(short, long, value_name = "OUT.stl")]
    pub output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub overwrite: bool,
}

pub fn run(args: &FuseArgs) -> Result<ExitCode> {
    output_path(&args.output, &["stl"], "--output", args.overwrite)?;
    if args.output == args.input {
        bail!(shellprint::Error::spec(
            "--output",
            "would overwrite the input"
        ));
    }
    let clock = std::time::Instant::now();
    let mesh = shellprint::mesh::io::read::load_mesh(&args.input)?;
    let fused = shellprint::mesh::fuse::unite_parts(&mesh)
        .with_context(|| args.input.display().to_string())?;
    let fuse_s = clock.elapsed().as_secs_f64();
    shellprint::mesh::io::stl::write_stl(&fused.mesh, &args.output)?;
    if fused.parts == 1 {
        outln!(
            "{}: one part ({} triangles), nothing to unite; written as it is → {}",
            args.input.display(),
            fused.triangles_in,
            args.output.display()
        );
    } else {
        outln!(
            "{}: {} parts ({} triangles) united into {} triangles, volume {:.1} mm³ → {} ({:.2} s)",
            args.input.display(),
            fused.parts,
            fused.triangles_in,
            fused.mesh.triangles.len(),
            fused.mesh.signed_volume(),
            args.output.display(),
            fuse_s
        );
    }
    Ok(ExitCode::SUCCESS)
}
