//! Reading meshes to check: STL (binary or ASCII) and 3MF (core mesh objects
//! of the build items, with their transforms and the model's unit).
//! Vertices with identical coordinates are welded, so topology is by index.

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use glam::{DAffine3, DMat3, DVec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

fn parse_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse {
        file: path.display().to_string(),
        message: message.into(),
    }
}

/// Loads an `.stl` or `.3mf` file (by extension; `.ply`, `.obj` and
/// `.wrl` are refused, any other extension is tried as STL).
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let mesh = match ext.as_deref() {
        Some("3mf") => read_3mf(path)?,
        // Formats shellprint writes but does not read: read as STL they
        // failed as a "truncated binary STL" header.
        Some(other @ ("ply" | "obj" | "wrl")) => {
            return Err(parse_err(
                path,
                format!("a .{other} file is not read here: give an .stl or a .3mf"),
            ));
        }
        _ => read_stl(path)?,
    };
    if mesh.triangles.is_empty() {
        return Err(parse_err(path, "contains no triangles"));
    }
    if let Some(bad) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(parse_err(
            path,
            format!("vertex {bad} has a coordinate that is not a finite number"),
        ));
    }
    Ok(mesh)
}

/// Welds triangle-soup corners with bit-identical coordinates (parallel sort).
pub fn weld(corners: &[[f32; 3]]) -> Mesh {
    let mut keyed: Vec<([u32; 3], u32)> = corners
        .par_iter()
        .enumerate()
        .map(|(i, c)| {
            // -0.0 and 0.0 are the same point.
            let k = c.map(|x| if x == 0.0 { 0u32 } else { x.to_bits() });
            (k, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    let mut index = vec![0u32; corners.len()];
    let mut positions = Vec::new();
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i;
        let id = positions.len() as u32;
        let c = corners[keyed[i].1 as usize];
        positions.push(DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64));
        while j < keyed.len() && keyed[j].0 == keyed[i].0 {
            index[keyed[j].1 as usize] = id;
            j += 1;
        }
        i = j;
    }
    let triangles = index.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    Mesh::new(positions, triangles)
}

fn read_stl(path: &Path) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        let expected = 84 + 50 * count;
        // A binary file whose size matches its header, whatever its first
        // bytes say (many exporters start binary headers with "solid").
        if bytes.len() == expected {
            return Ok(weld(&binary_corners(&bytes[84..], count)));
        }
        if !bytes.starts_with(b"solid") {
            return Err(parse_err(
                path,
                if bytes.len() < expected {
                    format!(
                        "truncated binary STL: the header announces {count} triangles ({expected} bytes), the file has {} bytes",
                        bytes.len()
                    )
                } else {
                    format!(
                        "binary STL with {} bytes after its {count} announced triangles",
                        bytes.len() - expected
                    )
                },
            ));
        }
    } else if !bytes.starts_with(b"solid") {
        return Err(parse_err(
            path,
            format!(
                "truncated STL: {} bytes, shorter than a binary STL header (84 bytes)",
                bytes.len()
            ),
        ));
    }
    // ASCII.
    let mut cursor = std::io::Cursor::new(&bytes);
    let reader =
        stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_err(path, format!("STL: {e}")))?;
    let mut corners = Vec::new();
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| parse_err(path, format!("ASCII STL, facet {}: {e}", i + 1)))?;
        corners.extend(t.vertices.iter().map(|v| [v[0], v[1], v[2]]));
    }
    if !std::str::from_utf8(&bytes)
        .map(|s| {
            s.trim_end()
                .lines()
                .last()
                .unwrap_or("")
                .trim_start()
                .starts_with("endsolid")
        })
        .unwrap_or(false)
    {
        return Err(parse_err(
            path,
            "truncated ASCII STL: it does not end with `endsolid`",
        ));
    }
    Ok(weld(&corners))
}

fn binary_corners(body: &[u8], count: usize) -> Vec<[f32; 3]> {
    (0..count)
        .into_par_iter()
        .flat_map_iter(|t| {
            let rec = &body[t * 50..t * 50 + 50];
            let f =
                move |o: usize| f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]);
            (0..3).map(move |k| [f(12 + 12 * k), f(16 + 12 * k), f(20 + 12 * k)])
        })
        .collect()
}

/// One `<object>` of a 3MF model.
#[derive(Default)]
struct Object {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    components: Vec<(String, DAffine3)>,
}

fn read_3mf(path: &Path) -> Result<Mesh> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| parse_err(path, format!("not a readable 3MF (zip) package: {e}")))?;
    let model_name = start_part(&mut zip).unwrap_or_else(|| "3D/3dmodel.model".to_string());
    let mut xml = String::new();
    zip.by_name(model_name.trim_start_matches('/'))
        .map_err(|e| {
            parse_err(
                path,
                format!("3MF package has no model part `{model_name}`: {e}"),
            )
        })?
        .read_to_string(&mut xml)
        .map_err(|e| parse_err(path, format!("3MF model part `{model_name}`: {e}")))?;
    parse_model(&xml).map_err(|m| parse_err(path, format!("{model_name}: {m}")))
}

/// The model part named by the package's start-part relationship.
fn start_part(zip: &mut zip::ZipArchive<std::fs::File>) -> Option<String> {
    let mut rels = String::new();
    zip.by_name("_rels/.rels")
        .ok()?
        .read_to_string(&mut rels)
        .ok()?;
    let mut reader = quick_xml::Reader::from_str(&rels);
    loop {
        match reader.read_event().ok()? {
            quick_xml::events::Event::Empty(e) | quick_xml::events::Event::Start(e)
                if e.local_name().as_ref() == b"Relationship" =>
            {
                let a = attrs(&e).ok()?;
                if a.get("Type").is_some_and(|t| t.ends_with("/3dmodel")) {
                    return a.get("Target").cloned();
                }
            }
            quick_xml::events::Event::Eof => return None,
            _ => {}
        }
    }
}

fn attrs(
    e: &quick_xml::events::BytesStart,
) -> std::result::Result<HashMap<String, String>, String> {
    let mut m = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| e.to_string())?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|e| e.to_string())?
            .into_owned();
        m.insert(key, value);
    }
    Ok(m)
}

fn num(a: &HashMap<String, String>, key: &str, what: &str) -> std::result::Result<f64, String> {
    let v = a
        .get(key)
        .ok_or_else(|| format!("{what} without `{key}`"))?;
    v.trim()
        .parse::<f64>()
        .map_err(|_| format!("{what}: `{key}=\"{v}\"` is not a number"))
}

/// 3MF transform "m00 m01 m02 m10 m11 m12 m20 m21 m22 m30 m31 m32"
/// (row vectors: p' = p · M).
fn transform(s: Option<&String>) -> std::result::Result<DAffine3, String> {
    let Some(s) = s else {
        return Ok(DAffine3::IDENTITY);
    };
    let v: Vec<f64> = s
        .split_whitespace()
        .map(|x| x.parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("transform `{s}` is not 12 numbers"))?;
    if v.len() != 12 {
        return Err(format!("transform `{s}` is not 12 numbers"));
    }
    Ok(DAffine3 {
        matrix3: DMat3::from_cols(
            DVec3::new(v[0], v[1], v[2]),
            DVec3::new(v[3], v[4], v[5]),
            DVec3::new(v[6], v[7], v[8]),
        ),
        translation: DVec3::new(v[9], v[10], v[11]),
    })
}

fn parse_model(xml: &str) -> std::result::Result<Mesh, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut objects: HashMap<String, Object> = HashMap::new();
    let mut items: Vec<(String, DAffine3)> = Vec::new();
    let mut current: Option<(String, Object)> = None;
    let mut scale = 1.0;
    let mut saw_model = false;
    loop {
        let ev = reader
            .read_event()
            .map_err(|e| format!("XML error at byte {}: {e}", reader.buffer_position()))?;
        let (e, empty) = match ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                if e.local_name().as_ref() == b"object"
                    && let Some((id, o)) = current.take()
                {
                    objects.insert(id, o);
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        {
            {
                let a = attrs(&e)?;
                match e.local_name().as_ref() {
                    b"model" => {
                        saw_model = true;
                        scale = match a.get("unit").map(String::as_str).unwrap_or("millimeter") {
                            "micron" => 0.001,
                            "millimeter" => 1.0,
                            "centimeter" => 10.0,
                            "inch" => 25.4,
                            "foot" => 304.8,
                            "meter" => 1000.0,
                            u => return Err(format!("unknown unit `{u}`")),
                        };
                    }
                    b"object" => {
                        let id = a.get("id").cloned().ok_or("object without `id`")?;
                        current = Some((id, Object::default()));
                    }
                    b"vertex" => {
                        let (_, o) = current.as_mut().ok_or("vertex outside an object")?;
                        o.positions.push(DVec3::new(
                            num(&a, "x", "vertex")?,
                            num(&a, "y", "vertex")?,
                            num(&a, "z", "vertex")?,
                        ));
                    }
                    b"triangle" => {
                        let (_, o) = current.as_mut().ok_or("triangle outside an object")?;
                        let mut t = [0u32; 3];
                        for (k, key) in ["v1", "v2", "v3"].iter().enumerate() {
                            let v = a
                                .get(*key)
                                .ok_or_else(|| format!("triangle without `{key}`"))?;
                            t[k] = v.trim().parse().map_err(|_| {
                                format!("triangle: `{key}=\"{v}\"` is not an index")
                            })?;
                        }
                        o.triangles.push(t);
                    }
                    b"component" => {
                        let (_, o) = current.as_mut().ok_or("component outside an object")?;
                        let id = a
                            .get("objectid")
                            .cloned()
                            .ok_or("component without `objectid`")?;
                        o.components.push((id, transform(a.get("transform"))?));
                    }
                    b"item" => {
                        let id = a
                            .get("objectid")
                            .cloned()
                            .ok_or("item without `objectid`")?;
                        items.push((id, transform(a.get("transform"))?));
                    }
                    _ => {}
                }
                if empty
                    && e.local_name().as_ref() == b"object"
                    && let Some((id, o)) = current.take()
                {
                    objects.insert(id, o);
                }
            }
        }
    }
    if !saw_model {
        return Err("no <model> element".into());
    }
    if items.is_empty() {
        return Err("no build <item>".into());
    }
    let mut mesh = Mesh::default();
    for (id, tf) in &items {
        append_object(&objects, id, *tf, scale, &mut mesh, 0)?;
    }
    Ok(mesh)
}

fn append_object(
    objects: &HashMap<String, Object>,
    id: &str,
    tf: DAffine3,
    scale: f64,
    out: &mut Mesh,
    depth: usize,
) -> std::result::Result<(), String> {
    if depth > 16 {
        return Err(format!("components nested too deep at object {id}"));
    }
    let o = objects
        .get(id)
        .ok_or_else(|| format!("build item or component refers to missing object {id}"))?;
    let base = out.positions.len() as u32;
    let n = o.positions.len() as u32;
    for t in &o.triangles {
        if let Some(bad) = t.iter().find(|&&v| v >= n) {
            return Err(format!(
                "object {id}: triangle index {bad} is out of range ({n} vertices)"
            ));
        }
        out.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
    }
    out.positions
        .extend(o.positions.iter().map(|&p| tf.transform_point3(p) * scale));
    for (cid, ctf) in &o.components {
        // Component transform applies first, then the parent's.
        append_object(objects, cid, tf * *ctf, scale, out, depth + 1)?;
    }
    Ok(())
}
