//! The stages in order, from a mesh to typed commands.

use super::contours;
use super::estimate;
use super::exact::{self, ExactSections, ExactStats};
use super::infill;
use super::layers::{self, Layer};
use super::options::SliceOptions;
use super::output;
use super::perimeters::{self, LayerPerimeters, PerimeterParams};
use super::place;
use super::poly::{self, Path, Shapes};
use super::regions;
use super::report::{GcodeStats, LayerShortfall, MAX_LISTED_SHORTFALLS, SliceReport, Sliced};
use super::supports::{self, SupportParams};
use super::toolpath::{LayerPaths, Role};
use super::travel::{self, EdgeGrid, IslandPaths, LayerItems, Seams, Widths};
use super::writer::{Writer, WriterSettings, line_spacing_mm};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::mesh::build::Solid;
use crate::printer::{InfillPattern, SupportPolicy};
use crate::shell::body::ShellBody;
use rayon::prelude::*;
use std::time::Instant;

/// Overhang areas below this (mm² per layer) are numerical slivers.
const MIN_OVERHANG_MM2: f64 = 0.5;
/// Outlines for coverage and overhangs are simplified to this share of a line width.
const COARSE_FRACTION: f64 = 0.1;
/// Progress callback: (stage, done, total).
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// Line geometry of one layer.
#[derive(Debug, Clone, Copy)]
struct LineGeom {
    width_mm: f64,
    spacing_mm: f64,
}

fn geom(opts: &SliceOptions, layer: &Layer) -> LineGeom {
    let f = &opts.fdm;
    let w = if layer.index == 0 {
        f.first_layer_extrusion_width_mm
    } else {
        f.extrusion_width_mm
    };
    LineGeom {
        width_mm: w,
        spacing_mm: line_spacing_mm(w, layer.height_mm),
    }
}

/// Slices `mesh` (model coordinates, outward triangles) into a job.
pub fn slice_mesh(mesh: &Mesh, opts: &SliceOptions, progress: Progress<'_>) -> Result<Sliced> {
    slice_with_body(mesh, None, opts, progress)
}

/// Slices a generated solid: the layers' contours are cut from its mesh
/// and moved onto the body's exact surface ([`exact`]).
pub fn slice_solid(solid: &Solid, opts: &SliceOptions, progress: Progress<'_>) -> Result<Sliced> {
    slice_with_body(&solid.mesh, Some(&solid.body), opts, progress)
}

/// The pipeline; with `body`, `mesh` is the body's (its vertex parameters
/// say where each vertex lies on it).
fn slice_with_body(
    mesh: &Mesh,
    body: Option<&ShellBody>,
    opts: &SliceOptions,
    progress: Progress<'_>,
) -> Result<Sliced> {
    let f = &opts.fdm;
    let mut report = SliceReport {
        perimeters: f.perimeters,
        layer_height_mm: f.layer_height_mm,
        first_layer_height_mm: f.first_layer_height_mm,
        ..SliceReport::default()
    };
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, report: &mut SliceReport| {
        report.stage_s.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };

    let (placed, placement) = place::place(mesh, opts.up, opts.bed_mm, opts.build_volume_mm)?;
    let plan = layers::plan(
        placement.size_mm.z,
        f.first_layer_height_mm,
        f.layer_height_mm,
    )?;
    let zs: Vec<f64> = plan.iter().map(|l| l.slice_z_mm).collect();
    let params = mesh.attributes.params.as_deref();
    let (raw, mesh_stats) = match (body, params) {
        (Some(body), Some(params)) => {
            let (loops, st) = contours::slice_mesh_crossings(&placed, &zs)?;
            let sections = ExactSections::new(
                body,
                params,
                placement.rotation,
                placement.translation,
                exact::CONTOUR_TOLERANCE_MM,
            );
            let refined: Vec<(Vec<poly::Contour>, ExactStats)> = loops
                .par_iter()
                .zip(zs.par_iter())
                .map(|(layer, &h)| {
                    let mut st = ExactStats::default();
                    let c = layer
                        .iter()
                        .map(|l| sections.refine_loop(l, h, &mut st))
                        .collect();
                    (c, st)
                })
                .collect();
            let mut contours = Vec::with_capacity(refined.len());
            for (c, st) in refined {
                report.exact.add(&st);
                contours.push(c);
            }
            (contours, st)
        }
        _ => contours::slice_mesh(&placed, &zs)?,
    };
    drop(placed);
    report.mesh = mesh_stats;
    // The toolpaths follow the contours to the G-code resolution; the
    // polygon stages need no finer ones (half of it leaves the other half
    // for the loops' own simplification).
    let tol = 0.5 * f.gcode_resolution_mm;
    let slices: Vec<Shapes> = raw
        .par_iter()
        .map(|c| {
            let simple: Vec<_> = c.iter().map(|c| poly::simplify_closed(c, tol)).collect();
            poly::union_contours(&simple)
        })
        .collect();
    drop(raw);
    lap("contours", &mut report);
    // Trailing empty layers (a part whose top is a point) are not printed.
    let keep = slices
        .iter()
        .rposition(|s| !s.is_empty())
        .map_or(0, |i| i + 1);
    if keep == 0 {
        return Err(Error::Geometry(format!(
            "{}: no layer has any material to print (a flat or open mesh?)",
            opts.label
        )));
    }
    let plan = &plan[..keep];
    let slices = &slices[..keep];
    report.layers = keep;
    report.height_mm = plan[keep - 1].print_z_mm;
    progress("slicing", keep, keep);

    let res = f.gcode_resolution_mm;
    let spacing = line_spacing_mm(f.extrusion_width_mm, f.layer_height_mm);
    // Which layers cover which, and where the part overhangs, need no
    // finer outlines than a tenth of a line: coarser polygons, fewer points.
    let coarse: Vec<Shapes> = slices
        .par_iter()
        .map(|s| poly::simplify_shapes(s, COARSE_FRACTION * f.extrusion_width_mm))
        .collect();
    let heights: Vec<f64> = plan.iter().map(|l| l.height_mm).collect();
    // Supports need only the coarse outlines, and their top-down pass is
    // sequential: it runs beside the perimeters and regions.
    let ((perims, split, walls_s), (supported, supports_s)) = rayon::join(
        || {
            let t = Instant::now();
            let perims: Vec<LayerPerimeters> = plan
                .par_iter()
                .zip(slices.par_iter())
                .map(|(l, s)| {
                    let g = geom(opts, l);
                    let p = PerimeterParams {
                        loops: f.perimeters,
                        width_mm: g.width_mm,
                        spacing_mm: g.spacing_mm,
                        infill_overlap: f.infill_overlap_fraction,
                    };
                    perimeters::generate(s, &p, res)
                })
                .collect();
            let fills: Vec<Shapes> = perims
                .par_iter()
                .map(|p| poly::union_all(p.islands.iter().map(|i| &i.fill)))
                .collect();
            let split = regions::classify(
                &coarse,
                &fills,
                f.top_layers as usize,
                f.bottom_layers as usize,
                spacing,
            );
            (perims, split, t.elapsed().as_secs_f64())
        },
        || {
            let t = Instant::now();
            let s = support_stage(&coarse, &heights, plan, opts);
            (s, t.elapsed().as_secs_f64())
        },
    );
    for (l, p) in plan.iter().zip(&perims) {
        report.uncovered_mm2 += p.uncovered_mm2;
        report.shortfall_count += p.shortfalls.len();
        for s in &p.shortfalls {
            if report.shortfalls.len() < MAX_LISTED_SHORTFALLS {
                report.shortfalls.push(LayerShortfall {
                    layer: l.index,
                    z_mm: l.print_z_mm,
                    shortfall: *s,
                });
            }
        }
    }
    let supported = supported?;
    report.overhang_mm2 = supported.overhang_mm2;
    report.overhang_layers = supported.overhang_layers;
    report.supports_built = supported.built;
    let support_regions = supported.regions;
    report.support_layers = support_regions.iter().filter(|s| !s.is_empty()).count();
    report.stage_s.push(("perimeters + regions", walls_s));
    report.stage_s.push(("supports (beside them)", supports_s));
    lap("walls and supports", &mut report);

    // Infill lines per island, support lines, skirt.
    let density = f.infill_fraction;
    let items: Vec<LayerItems> = (0..keep)
        .into_par_iter()
        .map(|i| {
            let l = &plan[i];
            let g = geom(opts, l);
            let mut islands = Vec::with_capacity(perims[i].islands.len());
            for ip in &perims[i].islands {
                let mut paths = IslandPaths {
                    loops: ip.loops.clone(),
                    ..IslandPaths::default()
                };
                if !ip.fill.is_empty() {
                    let solid = poly::intersection(&ip.fill, &split[i].solid);
                    let sparse = poly::intersection(&ip.fill, &split[i].sparse);
                    paths.skin = infill::rectilinear(&solid, g.spacing_mm, infill::solid_angle(i));
                    if density >= 0.999 {
                        paths.infill =
                            infill::rectilinear(&sparse, g.spacing_mm, infill::solid_angle(i));
                    } else if density > 0.0 {
                        paths.infill = match f.infill_pattern {
                            InfillPattern::Rectilinear => infill::rectilinear(
                                &sparse,
                                g.spacing_mm / density,
                                infill::sparse_angle(i),
                            ),
                            InfillPattern::Gyroid => {
                                let p = infill::gyroid_period_mm(g.spacing_mm, density);
                                infill::gyroid(&sparse, p, l.print_z_mm)
                                    .into_iter()
                                    .map(|c| poly::simplify_open(&c, res))
                                    .collect()
                            }
                        };
                    }
                }
                islands.push(paths);
            }
            let mut support: Vec<Path> = Vec::new();
            if !support_regions[i].is_empty() {
                for angle in [0.0, std::f64::consts::FRAC_PI_2] {
                    support.extend(infill::rectilinear(
                        &support_regions[i],
                        f.support_spacing_mm,
                        angle,
                    ));
                }
            }
            LayerItems {
                skirt: Vec::new(),
                support,
                islands,
            }
        })
        .collect();
    let mut items = items;
    let (skirt, dropped) =
        skirt_and_brim(opts, &slices[0], &support_regions[0], geom(opts, &plan[0]));
    report.skirt_loops_dropped = dropped;
    items[0].skirt = skirt;
    lap("infill", &mut report);

    // Print order, then commands.
    let rear = poly::pt(0.5 * opts.bed_mm[0], opts.bed_mm[1]);
    let mut seams = Seams {
        position: f.seam,
        rear,
        previous: None,
    };
    let mut at = poly::pt(0.0, 0.0);
    let mut ordered = Vec::with_capacity(keep);
    for (i, it) in items.into_iter().enumerate() {
        let g = geom(opts, &plan[i]);
        let w = Widths {
            perimeter_mm: g.width_mm,
            fill_mm: g.width_mm,
        };
        let extrusions = travel::order_layer(it, &mut at, &mut seams, w);
        ordered.push(LayerPaths {
            index: i,
            print_z_mm: plan[i].print_z_mm,
            height_mm: plan[i].height_mm,
            extrusions,
        });
    }
    check_inside_bed(&ordered, opts)?;
    lap("order", &mut report);

    let ws = writer_settings(opts);
    let mut w = Writer::new(&ws);
    output::start(&mut w, opts)?;
    report.purge_line = output::purge(&mut w, opts, &ordered);
    for (i, layer) in ordered.iter().enumerate() {
        let grid = EdgeGrid::new(&slices[i]);
        w.layer_change(i, layer.print_z_mm);
        for x in &layer.extrusions {
            w.extrude(x, layer.height_mm, i == 0, &grid);
        }
        progress("writing", i + 1, keep);
    }
    output::end(&mut w, opts)?;
    let time_s = estimate::total_time_s(&w.blocks, f.junction_deviation_mm);
    let lower: f64 = w.blocks.iter().map(|b| b.length_mm / b.speed_mm_s).sum();
    let filament_area = std::f64::consts::PI * 0.25 * f.filament_diameter_mm.powi(2);
    let volume = w.filament_mm * filament_area;
    let stats = GcodeStats {
        filament_mm: w.filament_mm,
        filament_volume_mm3: volume,
        filament_weight_g: volume / 1000.0 * f.filament_density_g_cm3,
        time_s,
        time_lower_bound_s: lower,
        retractions: w.retractions,
        moves: w.blocks.len(),
        by_role: Role::ALL.iter().copied().zip(w.filament_by_role).collect(),
    };
    let commands = std::mem::take(&mut w.commands);
    lap("gcode", &mut report);
    let header = output::header(opts, &report, &stats);
    Ok(Sliced {
        layers: ordered,
        commands,
        stats,
        report,
        placement,
        header,
    })
}

/// What the support stage found and built.
struct Supported {
    regions: Vec<Shapes>,
    overhang_mm2: f64,
    overhang_layers: Option<(usize, usize)>,
    built: bool,
}

/// Overhangs past the profile's limit and, as its policy says, the support
/// regions of every layer (or the refusal).
fn support_stage(
    coarse: &[Shapes],
    heights: &[f64],
    plan: &[Layer],
    opts: &SliceOptions,
) -> Result<Supported> {
    let f = &opts.fdm;
    let keep = coarse.len();
    let mut out = Supported {
        regions: vec![Vec::new(); keep],
        overhang_mm2: 0.0,
        overhang_layers: None,
        built: false,
    };
    let Some(limit) = opts.overhang_max_rad else {
        return Ok(out);
    };
    let sp = SupportParams {
        overhang_max_rad: limit,
        xy_gap_mm: f.support_xy_gap_mm,
        z_gap_layers: f.support_z_gap_layers as usize,
        min_width_mm: f.extrusion_width_mm,
    };
    let over = supports::overhangs(coarse, heights, &sp);
    for (i, o) in over.iter().enumerate() {
        if o.area_mm2 >= MIN_OVERHANG_MM2 {
            out.overhang_mm2 += o.area_mm2;
            out.overhang_layers = Some(out.overhang_layers.map_or((i, i), |(a, _)| (a, i)));
        }
    }
    match f.supports {
        SupportPolicy::Refuse if out.overhang_layers.is_some() => {
            let (a, b) = out.overhang_layers.unwrap_or((0, 0));
            Err(Error::Geometry(format!(
                "{}: {:.0} mm² overhang past {:.0}° on layers {a}–{b} (z {:.2}–{:.2} mm), and {} says supports = \"refuse\"",
                opts.label,
                out.overhang_mm2,
                limit.to_degrees(),
                plan[a].print_z_mm,
                plan[b].print_z_mm,
                opts.profile_name
            )))
        }
        SupportPolicy::Auto => {
            out.built = true;
            out.regions =
                supports::regions(coarse, &over, &sp, COARSE_FRACTION * f.extrusion_width_mm);
            Ok(out)
        }
        _ => Ok(out),
    }
}

fn writer_settings(opts: &SliceOptions) -> WriterSettings {
    let f = &opts.fdm;
    WriterSettings {
        mode: f.extrusion_mode,
        filament_diameter_mm: f.filament_diameter_mm,
        travel_speed_mm_s: f.travel_speed_mm_s,
        perimeter_speed_mm_s: f.perimeter_speed_mm_s,
        print_speed_mm_s: f.print_speed_mm_s,
        first_layer_speed_mm_s: f.first_layer_speed_mm_s,
        retract_length_mm: f.retract_length_mm,
        retract_speed_mm_s: f.retract_speed_mm_s,
        retract_before_travel_mm: f.retract_before_travel_mm,
        z_hop_mm: f.z_hop_mm,
        fan_fraction: f.fan_fraction,
        fan_off_layers: f.fan_off_layers,
        hotend_temp_c: f.hotend_temp_c,
        first_layer_hotend_temp_c: f.first_layer_hotend_temp_c,
        bed_temp_c: f.bed_temp_c,
        first_layer_bed_temp_c: f.first_layer_bed_temp_c,
        accel_mm_s2: f.acceleration_mm_s2,
        travel_accel_mm_s2: f.travel_acceleration_mm_s2,
        bed_mm: opts.bed_mm,
    }
}

/// Skirt loops around the first layer (and its supports) and brim loops
/// against it, outermost first; loops that would leave the bed are dropped.
fn skirt_and_brim(
    opts: &SliceOptions,
    first: &Shapes,
    support: &Shapes,
    g: LineGeom,
) -> (Vec<Path>, usize) {
    let f = &opts.fdm;
    let footprint = poly::union(first, support);
    let mut loops: Vec<Path> = Vec::new();
    let brim_loops = (f.brim_width_mm / g.spacing_mm).floor() as u32;
    for k in (0..f.skirt_loops).rev() {
        let d =
            f.brim_width_mm + f.skirt_distance_mm + 0.5 * g.width_mm + f64::from(k) * g.spacing_mm;
        for s in poly::offset_round(&footprint, d) {
            loops.push(s[0].clone());
        }
    }
    for k in (0..brim_loops).rev() {
        let d = 0.5 * g.width_mm + f64::from(k) * g.spacing_mm;
        for s in poly::offset(first, d) {
            loops.push(s[0].clone());
        }
    }
    let (bx, by) = (opts.bed_mm[0], opts.bed_mm[1]);
    let before = loops.len();
    loops.retain(|c| {
        c.iter().all(|p| {
            let [x, y] = poly::xy_mm(*p);
            (0.0..=bx).contains(&x) && (0.0..=by).contains(&y)
        })
    });
    let dropped = before - loops.len();
    let loops = loops
        .into_iter()
        .map(|c| poly::simplify_closed(&c, f.gcode_resolution_mm))
        .collect();
    (loops, dropped)
}

/// Every extrusion point must lie on the bed.
fn check_inside_bed(layers: &[LayerPaths], opts: &SliceOptions) -> Result<()> {
    let (bx, by) = (opts.bed_mm[0], opts.bed_mm[1]);
    for l in layers {
        for x in &l.extrusions {
            for p in &x.points {
                let [px, py] = poly::xy_mm(*p);
                if !((0.0..=bx).contains(&px) && (0.0..=by).contains(&py)) {
                    return Err(Error::Geometry(format!(
                        "{}: a {} line of layer {} reaches x {px:.2} y {py:.2} mm, off the {bx} × {by} mm bed",
                        opts.label,
                        x.role.label(),
                        l.index
                    )));
                }
            }
        }
    }
    Ok(())
}
