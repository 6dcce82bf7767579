//! From a spec to a solid that may be written: build, check against a
//! printer profile, and — when asked — thicken the wall and rebuild, then
//! blunt the thin tips that are left with small balls. The
//! policy lives here, so every command that writes a shell applies the
//! same rules; the binary only prints what this returns.

use crate::check::{self, CheckOptions, Orient, Report, thickness};
use crate::error::Result;
use crate::mesh::beads;
use crate::mesh::build::{Solid, build_solid};
use crate::mesh::bvh::Bvh;
use crate::mesh::fuse::MERGE_REL;
use crate::mesh::repair;
use crate::mesh::tessellate::TessellationOptions;
use crate::printer::Profile;
use crate::shell::spec::ShellSpec;

/// Most rebuilds `fix` tries before giving up.
pub const FIX_ROUNDS: usize = 4;
/// `fix` thickens the wall to at most this many times the profile's
/// minimum: thinner spots that remain are the shape's own (a sharp apex).
pub const FIX_MAX_WALLS: f64 = 2.0;
/// Most rounds of beads `fix` unites with thin tips (each kept only if it
/// leaves less thin area; lyria on fdm-pla-0.4 took five, then one of
/// the second shape: 14.8, 5.7, 2.6, 1.2, 0.02, 0 mm² after each).
pub const BEAD_ROUNDS: usize = 6;
/// The collapse lengths a round's union is tried at in turn (shares of the
/// solid's size), while it comes back crossing itself.
const BEAD_MERGE_RELS: [f64; 2] = [MERGE_REL, 3.0 * MERGE_REL];
/// A spot the rays measure within this many chord tolerances is no wall at
/// all: surfaces meeting (the mesh may lose a chord tolerance on each).
pub const NO_WALL_CHORDS: f64 = 2.0;

/// `fit_to_profile` cuts the spire where it is this many times the
/// profile's minimum wall across: a solid tip of exactly the minimum
/// measures thinner than that at its rim, where the rays leave it slantwise.
pub const APEX_WIDTH_WALLS: f64 = 1.5;

/// `fit_to_profile` blunts spines so their tips are at least this many
/// times the profile's minimum wall across (as the apex, for the same
/// reason).
pub const SPINE_TIP_WALLS: f64 = APEX_WIDTH_WALLS;

/// What [`fit_to_profile`] may change.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ProfileFit {
    /// The user gave the wall thickness (command line): keep it as given,
    /// and let the check judge it.
    pub wall_given: bool,
    /// Keep the full spire, however fine its tip.
    pub keep_apex: bool,
}

/// The spec made for `profile` before anything is built: the wall at least
/// the profile's minimum (unless the user gave one), and the spire cut where
/// it is wide enough to print (unless `keep_apex`). Returns the spec and one
/// note per change. A thicker wall or wider cut in the spec wins.
pub fn fit_to_profile(
    mut spec: ShellSpec,
    profile: &Profile,
    fit: ProfileFit,
) -> Result<(ShellSpec, Vec<String>)> {
    let mut notes = Vec::new();
    let min_wall = profile.min_wall_mm;
    if spec.mesh.chord_tol_mm.is_none()
        && let Some(tol) = profile.default_chord_tol_mm()
    {
        let layer = profile.layer_mm().unwrap_or_default();
        let per = crate::printer::LAYER_PER_CHORD_TOL;
        let (lo, hi) = crate::printer::PROFILE_CHORD_TOL_RANGE_MM;
        let bounded = if tol == layer / per {
            String::new()
        } else {
            format!(", kept within {lo}–{hi} mm")
        };
        notes.push(format!(
            "chord tolerance {tol} mm: 1/{per} of {}'s {layer} mm layer{bounded} (--tolerance for another)",
            profile.name,
        ));
        spec.mesh.chord_tol_mm = Some(tol);
    }
    // The mesh may lie up to one chord tolerance inside each wall surface:
    // a wall of exactly the minimum would measure a hair under it.
    let wall = min_wall + 2.0 * spec.mesh.chord_tol();
    if !fit.wall_given && spec.wall.thickness_mm < min_wall {
        notes.push(format!(
            "wall {} mm raised to {wall:.2} mm: {}'s minimum of {min_wall} mm and twice the chord tolerance the mesh may lose",
            spec.wall.thickness_mm, profile.name
        ));
        spec.wall.thickness_mm = wall;
    }
    if !fit.keep_apex {
        let width = APEX_WIDTH_WALLS * min_wall;
        if spec.wall.apex_min_width_mm.is_none_or(|w| w < width) {
            spec.wall.apex_min_width_mm = Some(width);
        }
    }
    if let Some(relief) = spec.relief.as_mut() {
        let radius = 0.5 * SPINE_TIP_WALLS * min_wall;
        if relief.min_tip_radius_mm.is_none_or(|r| r < radius) {
            relief.min_tip_radius_mm = Some(radius);
        }
    }
    spec.validate()?;
    Ok((spec, notes))
}

/// A line saying where the spire was cut, if it was.
pub fn apex_note(spec: &ShellSpec, solid: &Solid) -> Option<String> {
    let full = spec.theta_range().ok()?.0;
    let (cut, _) = solid.body.theta_range();
    (cut > full).then(|| {
        format!(
            "apex cut at turn {:.2} of the spire, where it is {:.2} mm across (keep it: --keep-apex)",
            (cut - full) / std::f64::consts::TAU,
            solid.body.apex_width_mm()
        )
    })
}

/// Every line saying what making the shell changed: `fit_notes` (from
/// [`fit_to_profile`]), where the spire was cut, and what building the
/// surfaces changed (relief lowered, spines blunted). `generate`, `check`
/// and `slice` print the same lines.
pub fn build_notes(fit_notes: &[String], spec: &ShellSpec, solid: &Solid) -> Vec<String> {
    fit_notes
        .iter()
        .cloned()
        .chain(apex_note(spec, solid))
        .chain(solid.body.notes().iter().cloned())
        .collect()
}

/// What to do when the check fails.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Policy {
    /// Thicken thin walls and rebuild.
    pub fix: bool,
    /// With `fix`, also blunt the thin tips that are left
    /// ([`mend_thin_tips`]); off with `--keep-apex`, whose sharp spire is
    /// what was asked for.
    pub blunt_tips: bool,
    /// Write even when the check fails.
    pub force: bool,
}

/// Whether the solid may be written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    Pass,
    /// Fails, written anyway (`force`).
    Forced,
    /// Fails; `hint` says what might help.
    Refused {
        hint: String,
    },
}

/// The outcome of [`check_and_fix`].
#[derive(Debug, Clone)]
pub struct Checked {
    pub spec: ShellSpec,
    pub solid: Solid,
    pub report: Report,
    /// What was done to get here, one line each (e.g. the wall thickened).
    pub notes: Vec<String>,
    pub verdict: Verdict,
}

/// Builds the solid of a spec at its own settings.
pub fn build(spec: &ShellSpec) -> Result<Solid> {
    build_solid(spec, &TessellationOptions::from_spec(spec))
}

/// A label for the report: what was checked, its size and wall.
pub fn label(spec: &ShellSpec, what: &str) -> String {
    format!(
        "{what} ({} mm, wall {:.3} mm)",
        spec.size_mm, spec.wall.thickness_mm
    )
}

/// Checks `solid` (built from `spec`) against `profile` and applies the
/// policy.
pub fn check_and_fix(
    spec: ShellSpec,
    solid: Solid,
    profile: &Profile,
    policy: Policy,
) -> Result<Checked> {
    let name = spec.name.clone().unwrap_or_else(|| "shell".into());
    let opts = |spec: &ShellSpec| CheckOptions {
        input: label(spec, &name),
        orient: Orient::AsIs,
    };
    let mut spec = spec;
    let mut solid = solid;
    let mut notes = Vec::new();
    let mut report = check::check_solid(&solid, profile, &opts(&spec))?;
    let no_wall_mm = NO_WALL_CHORDS * solid.chord_tol_mm;
    let original = spec.wall.thickness_mm;
    // The thinner walls the fix rebuilt from, thinnest first: balls may
    // mend one of them where the thickest is left thin at its tips or its
    // thicker wall makes its whorls cross.
    let mut thinner: Vec<(ShellSpec, Solid, Report)> = Vec::new();
    if !report.pass
        && policy.fix
        && !report.thickness.ok()
        && unmendable(&report, no_wall_mm).is_none()
    {
        let cap = original.max(FIX_MAX_WALLS * profile.min_wall_mm);
        for _ in 0..FIX_ROUNDS {
            if report.thickness.ok() || spec.wall.thickness_mm >= cap {
                break;
            }
            // Up to the next micrometre, so float noise does not add one.
            let next = thicker_wall(&spec, profile, &report).min(cap);
            let mut thicker = spec.clone();
            thicker.wall.thickness_mm = ((next * 1000.0 - 1e-6).ceil()) / 1000.0;
            thicker.validate()?;
            let rebuilt = build(&thicker)?;
            let rebuilt_report = check::check_solid(&rebuilt, profile, &opts(&thicker))?;
            thinner.push((
                std::mem::replace(&mut spec, thicker),
                std::mem::replace(&mut solid, rebuilt),
                std::mem::replace(&mut report, rebuilt_report),
            ));
        }
    }
    if policy.fix && policy.blunt_tips {
        let thickest_wall = spec.wall.thickness_mm;
        let mut mended = mend_thin_tips(&solid, &report, profile, &opts(&spec))?;
        // The thickest wall tried first, as the fix leaves it; then each
        // thinner one, thickest first, until balls make one pass.
        if !mended.as_ref().map_or(report.pass, |m| m.report.pass) {
            for (thin_spec, thin_solid, thin_report) in thinner.into_iter().rev() {
                let Some(m) =
                    mend_thin_tips(&thin_solid, &thin_report, profile, &opts(&thin_spec))?
                else {
                    continue;
                };
                if m.report.pass {
                    notes.push(format!(
                        "--fix: at {thickest_wall:.3} mm balls did not make the shell pass (thin, or its whorls crossing); at {:.3} mm they did",
                        thin_spec.wall.thickness_mm
                    ));
                    spec = thin_spec;
                    mended = Some(m);
                    break;
                }
            }
        }
        if let Some(mended) = mended {
            notes.push(mended.note);
            solid = mended.solid;
            report = mended.report;
        }
    }
    if spec.wall.thickness_mm > original {
        notes.insert(
            0,
            format!(
                "--fix: wall thickened from {original} mm to {:.3} mm (+{:.3} mm) for {} (min wall {} mm)",
                spec.wall.thickness_mm,
                spec.wall.thickness_mm - original,
                profile.name,
                profile.min_wall_mm
            ),
        );
    }
    let verdict = if report.pass {
        Verdict::Pass
    } else if policy.force {
        Verdict::Forced
    } else {
        let hint = if report.thickness.ok() {
            ""
        } else if !policy.fix {
            " (--fix thickens thin walls; it is the default unless --thickness-mm gave the wall)"
        } else {
            unmendable(&report, no_wall_mm).unwrap_or(
                " (what is still thin is thinner than the wall: the shape itself, e.g. a sharp apex)",
            )
        };
        Verdict::Refused { hint: hint.into() }
    };
    Ok(Checked {
        spec,
        solid,
        report,
        notes,
        verdict,
    })
}

/// A solid with beads on its thin tips, its check, and a line saying so.
pub struct Mended {
    pub solid: Solid,
    pub report: Report,
    pub note: String,
}

/// Unites beads ([`beads`]) with `solid` where the check of its written
/// file (area-weighted normals) or `report` (its own check) finds it thin,
/// and checks it again, for up to [`BEAD_ROUNDS`] rounds: a ball can leave
/// a thin rim where it meets a wedge further on. A round is kept only if it
/// leaves less thin area, one closed solid with no crossing pairs, within
/// the solid's triangle budget and [`beads::MAX_ADDED_VOLUME_SHARE`] more
/// volume than it had; `None` if none was, or if the solid passes, is not
/// thin, or crosses itself (a bug of the fusion that balls must not hide).
/// `generate` (unless the wall was given or `--keep-apex`), `check
/// --preset`, `slice` and `print` mend the same way.
pub fn mend_thin_tips(
    solid: &Solid,
    report: &Report,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Option<Mended>> {
    if report.pass || report.thickness.ok() || report.watertight.self_intersections > 0 {
        return Ok(None);
    }
    let before = report.thickness.below_min_area_mm2;
    Ok(unite_tip_beads(solid, report, profile, opts)?.map(|kept| {
        let TipRounds {
            solid,
            report,
            balls: beads,
            across_mm: (least, most),
        } = kept;
        let sizes = if most > least {
            format!("{least:.2}–{most:.2}")
        } else {
            format!("{most:.2}")
        };
        let note = format!(
            "thin tips mended: {beads} balls {sizes} mm across united where walls read under {} mm ({before:.2} mm² → {:.2} mm² thin){}",
            profile.min_wall_mm,
            report.thickness.below_min_area_mm2,
            if report.pass { "" } else { "; what is left is thin elsewhere" },
        );
        Mended { solid, report, note }
    }))
}

/// What the rounds of balls kept: the last solid and its check, the balls
/// united in all, and the least and most across of them.
struct TipRounds {
    solid: Solid,
    report: Report,
    balls: usize,
    across_mm: (f64, f64),
}

/// The rounds of [`mend_thin_tips`]; `None` if none was kept. A round
/// tries the balls' shapes in turn ([`beads::BEAD_SHAPES`]) until one
/// leaves less thin area.
fn unite_tip_beads(
    solid: &Solid,
    report: &Report,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Option<TipRounds>> {
    let min_wall = profile.min_wall_mm;
    let mut best: Option<(Solid, Report, usize)> = None;
    let (mut balls, mut least, mut most) = (0, f64::INFINITY, 0.0f64);
    let volume_cap = (1.0 + beads::MAX_ADDED_VOLUME_SHARE) * solid.mesh.signed_volume();
    for _ in 0..BEAD_ROUNDS {
        let (current, current_report) = best.as_ref().map_or((solid, report), |m| (&m.0, &m.1));
        if current_report.pass {
            break;
        }
        let mesh = &current.mesh;
        let bvh = Bvh::build(mesh);
        let vf = thickness::VertexFaces::build(mesh);
        let (_, per_vertex) = thickness::measure(mesh, &bvh, &vf, None, min_wall, false);
        // The thinner of the two readings (the file's, the solid's own).
        let exact = &current_report.detail.thickness;
        let read: Vec<f64> = per_vertex
            .iter()
            .enumerate()
            .map(|(v, &a)| match exact.get(v) {
                Some(&e) if e.is_finite() && (a.is_nan() || e < a) => e,
                _ => a,
            })
            .collect();
        let thin: Vec<bool> = read
            .iter()
            .map(|t| t.is_finite() && thickness::is_thin(*t, min_wall))
            .collect();
        if !thin.contains(&true) {
            break;
        }
        let normals = thickness::vertex_normals(mesh);
        let mut kept = None;
        for shape in beads::BEAD_SHAPES {
            let Some(placed) = beads::place_beads(mesh, &thin, &normals, min_wall, shape) else {
                continue;
            };
            if placed.is_empty() {
                continue;
            }
            let Some((next, next_report)) =
                unite_round(current, &placed, profile, opts, volume_cap)?
            else {
                continue;
            };
            if next_report.thickness.below_min_area_mm2
                < current_report.thickness.below_min_area_mm2
            {
                kept = Some((next, next_report, placed.len()));
                let across = 2.0 * shape.radius_walls * min_wall;
                (least, most) = (least.min(across), most.max(across));
                break;
            }
        }
        let Some((next, next_report, placed)) = kept else {
            break;
        };
        balls += placed;
        best = Some((next, next_report, balls));
    }
    Ok(best.map(|(solid, report, balls)| TipRounds {
        solid,
        report,
        balls,
        across_mm: (least, most),
    }))
}

/// `current` united with the balls `placed`, set on the bed, its slivers
/// collapsed, and its check; `None` if the union would pass the triangle
/// budget or `volume_cap`, or comes back crossing itself or not one closed
/// solid at every collapse length tried.
fn unite_round(
    current: &Solid,
    placed: &[beads::Bead],
    profile: &Profile,
    opts: &CheckOptions,
    volume_cap: f64,
) -> Result<Option<(Solid, Report)>> {
    // The union again at a longer collapse length while it comes back
    // crossing itself, as the fusion's is.
    for merge_rel in BEAD_MERGE_RELS {
        let Ok(united) = beads::unite_beads(&current.mesh, placed, current.chord_tol_mm, merge_rel)
        else {
            continue;
        };
        // Within the triangle budget and the volume they may add, before
        // the check is run.
        if united.triangles.len() as u64 > current.max_triangles
            || united.signed_volume() > volume_cap
        {
            return Ok(None);
        }
        let mut next = current.clone();
        next.mesh = united;
        next.rest_on_bed();
        // The boolean's slivers collapsed, as the fusion's are, where the
        // solid now lies (moving it rounds its points again).
        repair::collapse_flawed_edges(
            &mut next.mesh,
            repair::SLIVER_OF_TOLERANCE * current.chord_tol_mm,
        );
        // Judged as its file will hold it (`check_solid` rounds and welds):
        // balls meeting the wall at a shallow angle can leave points so
        // close that single precision moves them across each other
        // (terebra and oxystele on resin-msla: 2–8 crossing pairs in the
        // STL, none in the mesh).
        let report = check::check_solid(&next, profile, opts)?;
        if report.watertight.ok && report.watertight.self_intersections == 0 {
            return Ok(Some((next, report)));
        }
    }
    Ok(None)
}

/// Why a thicker wall would not mend what `report` found, if it would not:
/// a shell that crosses itself (a thicker one crosses too), or a spot where
/// the rays find no wall at all (within `no_wall_mm`: surfaces meeting at a
/// suture or an edge). Neither is rebuilt for nothing.
fn unmendable(report: &Report, no_wall_mm: f64) -> Option<&'static str> {
    if report.watertight.self_intersections > 0 {
        Some(" (its triangles cross where whorls meet unfused: a thicker wall would not mend that)")
    } else if report.thickness.min_mm.is_some_and(|m| m <= no_wall_mm) {
        Some(
            " (the rays find no wall at all where surfaces meet: a thicker wall would not mend that)",
        )
    } else {
        None
    }
}

/// The next wall thickness to try: at least the profile's minimum, and
/// more by the deficit where the measured wall is thinner than the nominal
/// one (tapered ends, lips).
fn thicker_wall(spec: &ShellSpec, profile: &Profile, report: &Report) -> f64 {
    let nominal = spec.wall.thickness_mm;
    let target = profile.min_wall_mm;
    let deficit = report
        .thickness
        .min_mm
        .map_or(0.0, |m| (target - m).max(0.0));
    if nominal < target {
        target.max(nominal + deficit)
    } else {
        nominal + deficit.max(0.1 * profile.min_wall_mm)
    }
}
