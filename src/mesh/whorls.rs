//! Fusing a shell whose whorls reach into each other: cut it into pieces,
//! fill the columella, unite, and check what the boolean gave back.
//!
//! `boolmesh` (like the Manifold it ports) can hand back a union whose
//! triangles cross in a few places, though every operand was clean
//! (measured: achatina 64 pairs, tonna 4, with all pieces clean; Manifold's
//! own issue #970 traces such cases to its edge-collapse pass). The
//! union's crossings depend on where the cuts fall and on how short an
//! edge the boolean collapses, so a crossing union is made again, at most
//! [`ATTEMPTS`] times in all, and the cleanest kept.

use crate::error::Result;
use crate::mesh::bvh::Bvh;
use crate::mesh::columella::{self, Columella};
use crate::mesh::fuse::{MERGE_REL, unite_pieces};
use crate::mesh::io::ply::write_ply;
use crate::mesh::pieces::{Cut, CutPlan, crossing_pairs, cut_for_fusion};
use crate::mesh::repair;
use crate::mesh::strips::Assembly;
use crate::mesh::{Mesh, Sheet, VertexParam};
use crate::shell::body::ShellBody;
use glam::DVec3;

/// Pieces per whorl when a shell is cut for fusion: each piece must not
/// reach into itself, and whorls overlap a whorl apart, so a piece spans
/// less than one.
const PIECES_PER_WHORL: f64 = 2.0;
/// The unions tried in turn while the union comes back crossing itself
/// (each costs a whole union): the cuts' phase (a share of a piece further
/// along) and the edge length the boolean collapses (a share of the
/// solid's size). The second is the first cut again (its pieces kept),
/// collapsing edges up to three times as long: measured, oliva on
/// resin-msla kept 2 crossing pairs at every phase with 1e-6, none with
/// 3e-6; nautilus on resin-msla kept 3 with 3e-6 and none with 1e-6, so
/// neither is the better first.
const ATTEMPTS: [(f64, f64); 4] = [
    (0.0, MERGE_REL),
    (0.0, 3.0 * MERGE_REL),
    (1.0 / 3.0, MERGE_REL),
    (2.0 / 3.0, MERGE_REL),
];
/// A directory to write the first union's operands to, one PLY a piece:
/// for timing the boolean against another on the very same input
/// (BENCHMARKS.md, `scripts/bench_fusion_vs_manifold.sh`). Unset in normal use.
const PIECES_DIR_ENV: &str = "SHELLPRINT_FUSION_PIECES";
/// How far (in chord tolerances) a union's vertex may lie from the point its
/// sheet and (s, θ) name before it counts as misplaced: the chord's error
/// and as much again from interpolating across a face (measured worst 2.9
/// tolerances: tests/fuse.rs allows 3).
const MISPLACED_OF_TOLERANCE: f64 = 3.0;

/// What fusing did: the summary's note, and whether the mesh is now the
/// union (then it is already placed: [`ShellBody::placement`] added).
pub(crate) struct Fusion {
    pub note: Option<String>,
    pub fused: bool,
}

/// The shell as rows (its θ per row, where the cavity starts) and as
/// assembled strips.
pub(crate) struct Rows<'a> {
    pub theta: &'a [f64],
    pub cavity_row: Option<usize>,
    pub assembly: &'a Assembly<'a>,
    pub chord_tol_mm: f64,
}

/// Whether the shell is long enough to be cut at all.
pub(crate) fn may_reach_into_itself(body: &ShellBody, rows: &Rows) -> bool {
    !piece_cuts(body, rows, 0.0).is_empty()
}

/// Fuses `mesh` (the assembled shell in model coordinates, over its `bvh`)
/// where its whorls cross: replaces it by the union, placed for printing,
/// or leaves it and says why not.
pub(crate) fn fuse_whorls(
    mesh: &mut Mesh,
    bvh: &Bvh,
    body: &ShellBody,
    rows: &Rows,
) -> Result<Fusion> {
    if crossing_pairs(mesh, bvh) == 0 {
        return Ok(Fusion {
            note: None,
            fused: false,
        });
    }
    let turn = |row: u32| (rows.theta[row as usize] - rows.theta[0]) / body.outer().whorl_period();
    let clock = std::time::Instant::now();
    let triangles_in = mesh.triangles.len();
    let mut columella: Option<(Columella, String)> = None;
    let mut best: Option<(Mesh, usize, usize)> = None;
    let mut first_crossing = 0;
    let mut attempts = 0;
    let mut boolean_s = 0.0;
    let mut collapsed = 0;
    // The last cut's phase, its placed pieces (the columella's cores
    // among them) and how many pieces it made: kept while the next union
    // tries the same cut at another collapse length.
    let mut placed: Option<(f64, Vec<Mesh>, usize)> = None;
    for (attempt, &(phase, merge_rel)) in ATTEMPTS.iter().enumerate() {
        attempts = attempt + 1;
        if placed.as_ref().is_none_or(|(p, ..)| *p != phase) {
            let plan = cut_plan(mesh, body, rows, phase);
            let mut pieces = match cut_for_fusion(mesh, rows.assembly, &plan, body.sigma() < 0.0) {
                Cut::Pieces(pieces) => pieces,
                Cut::PieceCrosses {
                    piece,
                    pieces,
                    rows: (first, last),
                    pairs,
                    inner,
                } => {
                    if best.is_some() {
                        break; // this cut's pieces cross: keep the union made
                    }
                    let why = if inner {
                        "the inner wall folds or crosses the wall within a whorl"
                    } else {
                        "the outer wall or its chord sweeps over itself within a whorl, where the aperture reaches across the axis"
                    };
                    return Ok(Fusion {
                        note: Some(format!(
                            "whorls not fused: piece {} of {pieces} (turns {:.2}–{:.2} from the printed apex) crosses itself in {pairs} triangle pairs — {why} (a limitation of this version)",
                            piece + 1,
                            turn(first),
                            turn(last)
                        )),
                        fused: false,
                    });
                }
            };
            let n = pieces.len();
            let (cores, _) = columella.get_or_insert_with(|| {
                let c = columella::cores(mesh, bvh, body.thickness_mm());
                let note = core_note(&c, body, rows);
                (c, note)
            });
            if let Columella::Filled(cores) = cores {
                pieces.extend(cores.iter().map(|c| c.mesh.clone()));
            }
            // United where the shell is printed, so the crossing test below is
            // that of the final mesh: moving the union afterwards rounds its
            // coordinates again, and a union clean in the model's coordinates
            // crossed itself in 3 pairs once placed (argonauta, hp-mjf-color).
            let lift = body.placement();
            for piece in &mut pieces {
                piece.positions.iter_mut().for_each(|q| *q += lift);
            }
            if attempt == 0 {
                write_pieces_if_asked(&pieces)?;
            }
            placed = Some((phase, pieces, n));
        }
        let Some((_, pieces, n)) = placed.as_ref() else {
            unreachable!("placed above");
        };
        let n = *n;
        let boolean_clock = std::time::Instant::now();
        let mut united = unite_pieces(pieces, merge_rel)?;
        boolean_s += boolean_clock.elapsed().as_secs_f64();
        // Its slivers collapsed (`repair`), and judged as its file will
        // hold it too.
        let mend = repair::collapse_flawed_edges(
            &mut united,
            repair::SLIVER_OF_TOLERANCE * rows.chord_tol_mm,
        );
        collapsed += mend.collapsed;
        let crossing = mend.flaws_left;
        if attempt == 0 {
            first_crossing = crossing;
        }
        if best.as_ref().is_none_or(|b| crossing < b.1) {
            best = Some((united, crossing, n));
        }
        if crossing == 0 {
            break;
        }
    }
    let Some((mut united, crossing, n)) = best else {
        unreachable!("the first attempt either unites or returns");
    };
    let misplaced = match demote_misplaced(&mut united, body, rows.chord_tol_mm) {
        0 => String::new(),
        k => format!(
            "; {k} of the boolean's new vertices carried a neighbour's (s, θ), marked derived"
        ),
    };
    let core_note = columella.map(|c| c.1).unwrap_or_default();
    let slivers = match collapsed {
        0 => String::new(),
        k => format!("; {k} sliver edges of crossing triangles collapsed"),
    };
    let retried = match (attempts, crossing) {
        (1, _) => String::new(),
        (_, 0) => format!(
            " (united {} times: the boolean's first union had {first_crossing} crossing triangle pairs or edges its file welds, slivers collapsed)",
            attempts
        ),
        (_, k) => format!(
            " (united {attempts} times; the best union still has {k} crossing triangle pairs or edges its file welds, first {first_crossing}: a limitation of the boolean on this shell)"
        ),
    };
    let note = format!(
        "whorls fused: {n} pieces united, {triangles_in} → {} triangles, in {:.1} s ({boolean_s:.1} s of it the boolean){retried}{slivers}{misplaced}; {core_note}",
        united.triangles.len(),
        clock.elapsed().as_secs_f64()
    );
    *mesh = united;
    Ok(Fusion {
        note: Some(note),
        fused: true,
    })
}

/// A vertex of the union that claims a sheet is on it: its (s, θ) put it
/// where it is, within the chord tolerance and what interpolating across
/// a face adds. The boolean's edge collapses can leave a new vertex with a
/// neighbour's parameters instead (terebra: a vertex where a whorl's
/// rounded suture corner crosses the previous whorl carried those of a
/// vertex 0.17 mm away, and lay 0.22 mm off their point). Such a vertex is
/// [`Sheet::Derived`]: its (s, θ) still serve colour, but the slicer does
/// not put it back on the surface at the wrong place. Returns how many
/// were.
fn demote_misplaced(mesh: &mut Mesh, body: &ShellBody, chord_tol_mm: f64) -> usize {
    let lift = body.placement();
    let reach = MISPLACED_OF_TOLERANCE * chord_tol_mm;
    let Some(params) = mesh.attributes.params.as_mut() else {
        return 0;
    };
    let mut demoted = 0;
    for (p, q) in params.iter_mut().zip(&mesh.positions) {
        if let Some(exact) = body.sheet_point(p.sheet, p.s, p.theta)
            && (exact + lift).distance(*q) > reach
        {
            p.sheet = Sheet::Derived;
            demoted += 1;
        }
    }
    demoted
}

/// Writes the union's operands where [`PIECES_DIR_ENV`] says, if it is set.
fn write_pieces_if_asked(pieces: &[Mesh]) -> Result<()> {
    // Set but empty is unset: an empty path would write into the current
    // directory (it did, into this repository's root, once).
    let Some(dir) = std::env::var_os(PIECES_DIR_ENV).filter(|d| !d.is_empty()) else {
        return Ok(());
    };
    let dir = std::path::Path::new(&dir);
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::io(dir, e))?;
    for (k, piece) in pieces.iter().enumerate() {
        write_ply(piece, &dir.join(format!("piece-{k:02}.ply")))?;
    }
    Ok(())
}

/// The cuts at `phase` (a share of a piece's span past the regular cuts),
/// with a fan centre appended to `mesh` for each cut section that has no
/// cavity.
fn cut_plan(mesh: &mut Mesh, body: &ShellBody, rows: &Rows, phase: f64) -> CutPlan {
    let cuts = piece_cuts(body, rows, phase);
    let no_cavity = |i: usize| rows.cavity_row.is_none_or(|i0| i < i0);
    let s_mid = {
        let (s0, s1) = body.outer().s_range();
        0.5 * (s0 + s1)
    };
    let mut centre = |i: usize| -> Option<u32> {
        if !no_cavity(i) {
            return None;
        }
        let theta = rows.theta[i];
        mesh.positions.push(body.cap_centre(theta, false));
        let a = &mut mesh.attributes;
        if let Some(n) = a.normals.as_mut() {
            n.push(DVec3::ZERO);
        }
        if let Some(p) = a.params.as_mut() {
            p.push(VertexParam {
                sheet: Sheet::Cut,
                s: s_mid,
                theta,
            });
        }
        Some((mesh.positions.len() - 1) as u32)
    };
    let centres = cuts.iter().map(|&c| (centre(c), centre(c + 1))).collect();
    CutPlan {
        rows: cuts.iter().map(|&c| c as u32).collect(),
        centres,
        shift_mm: cut_shift_mm(rows.chord_tol_mm, body.thickness_mm()),
    }
}

/// What filling the columella did, for the fusion's note: heights as
/// printed, and the turns of the printed spire (from the cut apex) whose
/// loops' centres lie at those heights.
fn core_note(columella: &Columella, body: &ShellBody, rows: &Rows) -> String {
    match columella {
        Columella::Filled(cores) => {
            let lift = body.placement().z;
            let spans: Vec<String> = cores
                .iter()
                .map(|c| {
                    let turns = match turns_at_heights(body, rows, c.z_range) {
                        Some((a, b)) => format!("turns {a:.1}–{b:.1} from the printed apex, "),
                        None => String::new(),
                    };
                    format!(
                        "{turns}heights {:.1}–{:.1} mm",
                        c.z_range.0 + lift,
                        c.z_range.1 + lift
                    )
                })
                .collect();
            format!(
                "columella filled solid about the axis ({})",
                spans.join("; ")
            )
        }
        Columella::Umbilicus => "columella left as modelled (the axis runs inside the shell for less than half its height: an umbilicus)".into(),
        Columella::NothingToFill => "columella left as modelled (no height where rays from the axis meet solid all around)".into(),
    }
}

/// Loops sampled per turn to say which turns a core spans.
const TURN_SAMPLES_PER_WHORL: f64 = 64.0;

/// The first and last turn (from the first row) whose loop's centre lies
/// between heights `z` (model coordinates), sampled
/// [`TURN_SAMPLES_PER_WHORL`] times a turn; `None` if none does.
fn turns_at_heights(body: &ShellBody, rows: &Rows, z: (f64, f64)) -> Option<(f64, f64)> {
    let (t0, t1) = (*rows.theta.first()?, *rows.theta.last()?);
    let period = body.outer().whorl_period();
    let turns = (t1 - t0) / period;
    let n = ((turns * TURN_SAMPLES_PER_WHORL).ceil() as usize).clamp(1, 1 << 16);
    (0..=n)
        .map(|k| turns * k as f64 / n as f64)
        .filter(|&turn| (z.0..=z.1).contains(&body.loop_centroid(t0 + turn * period).z))
        .fold(None, |span, turn| {
            Some(span.map_or((turn, turn), |(a, _)| (a, turn)))
        })
}

/// How far a cut's caps are pulled inside the wall, in chord tolerances.
/// The union's surface dips by half this across the cut's strip, so it
/// stays within the tolerance; and the two pieces' walls cross at the
/// angle of this over the strip's width (a row apart), so the larger it
/// is, the better the boolean resolves that crossing. Measured at a
/// quarter tolerance, the walls crossed at about 0.5° (0.0025 mm over a
/// 0.3 mm strip) and the union kept crossing pairs along the inner wall
/// at the cuts, at every phase tried and collapsing edges up to three
/// times [`MERGE_REL`] (periwinkle on resin-msla 5–45 pairs, epitonium
/// 5–65 on resin-msla and 10–45 on hp-mjf-color; ten times cleared the
/// periwinkle but left epitonium 78 and 102); at half a tolerance, none on
/// any of them, at the first union.
const CUT_SHIFT_OF_TOLERANCE: f64 = 0.5;

/// How far a cut's caps are pulled inside the wall:
/// [`CUT_SHIFT_OF_TOLERANCE`], and well within the wall.
fn cut_shift_mm(chord_tol_mm: f64, thickness_mm: f64) -> f64 {
    (CUT_SHIFT_OF_TOLERANCE * chord_tol_mm).min(0.05 * thickness_mm)
}

/// The rows a shell is cut at for fusion: about every half whorl (shifted
/// by `phase` of that), never at the first row, the last two, nor where
/// the cavity starts.
fn piece_cuts(body: &ShellBody, rows: &Rows, phase: f64) -> Vec<usize> {
    let theta = rows.theta;
    let nt = theta.len() - 1;
    let step = body.outer().whorl_period() / PIECES_PER_WHORL;
    let (t0, t1) = (theta[0], theta[nt]);
    let count = ((t1 - t0) / step).ceil() as usize;
    let mut cuts: Vec<usize> = (1..count + 1)
        .map(|k| t0 + (k as f64 - 1.0 + phase.clamp(0.0, 1.0)) * step)
        .filter(|&t| t > t0 && t < t1)
        .map(|t| theta.partition_point(|&x| x < t).min(nt))
        .map(|i| if Some(i) == rows.cavity_row { i + 1 } else { i })
        .filter(|&i| i > 0 && i + 1 < nt)
        .collect();
    cuts.dedup();
    cuts
}
