//! A small 3MF reader for the tests, written from the 3MF core and
//! Materials specs (not from the writer): the model's vertices and
//! triangles with their properties and paint attributes, colour groups,
//! texture groups and the texture images, plus the package's parts.

use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::HashMap;
use std::io::Read;

#[derive(Debug, Clone, Default)]
pub struct Triangle {
    pub v: [u32; 3],
    pub pid: Option<u32>,
    pub p: Option<[u32; 3]>,
    pub attrs: HashMap<String, String>,
}

#[derive(Debug, Default)]
pub struct Package {
    pub parts: HashMap<String, Vec<u8>>,
    pub unit: Option<String>,
    pub metadata: Vec<(String, String)>,
    /// Order in which resources appear: ("colorgroup", id), ("object", id), …
    pub resource_order: Vec<(String, u32)>,
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<Triangle>,
    pub colour_groups: HashMap<u32, Vec<[u8; 3]>>,
    pub texture_groups: HashMap<u32, (u32, Vec<[f64; 2]>)>,
    /// Texture id → (path, tilestyleu).
    pub textures: HashMap<u32, (String, String)>,
    pub object_pid: Option<u32>,
}

fn attr(e: &quick_xml::events::BytesStart<'_>, name: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == name.as_bytes())
        .map(|a| {
            a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                .unwrap()
                .into_owned()
        })
}

fn hex(s: &str) -> [u8; 3] {
    let h = s.trim_start_matches('#');
    let b = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).unwrap();
    [b(0), b(2), b(4)]
}

pub fn read(bytes: &[u8]) -> Package {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).expect("a zip archive");
    let mut pkg = Package::default();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).unwrap();
        let mut data = Vec::new();
        f.read_to_end(&mut data).unwrap();
        pkg.parts.insert(f.name().to_string(), data);
    }
    let model = pkg.parts["3D/3dmodel.model"].clone();
    let mut reader = Reader::from_reader(model.as_slice());
    let mut buf = Vec::new();
    let mut group: Option<(String, u32)> = None;
    let mut meta_name: Option<String> = None;
    let mut text = String::new();
    loop {
        let ev = reader.read_event_into(&mut buf).expect("well-formed XML");
        match ev {
            Event::Eof => break,
            Event::Start(ref e) | Event::Empty(ref e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let id = attr(e, "id").map(|s| s.parse::<u32>().unwrap());
                match name.as_str() {
                    "model" => pkg.unit = attr(e, "unit"),
                    "metadata" => {
                        meta_name = attr(e, "name");
                        text.clear();
                    }
                    "vertex" => pkg
                        .vertices
                        .push(["x", "y", "z"].map(|k| attr(e, k).unwrap().parse::<f64>().unwrap())),
                    "triangle" => {
                        let num = |k: &str| attr(e, k).map(|s| s.parse::<u32>().unwrap());
                        let mut t = Triangle {
                            v: ["v1", "v2", "v3"].map(|k| num(k).unwrap()),
                            pid: num("pid"),
                            ..Triangle::default()
                        };
                        if let (Some(a), Some(b), Some(c)) = (num("p1"), num("p2"), num("p3")) {
                            t.p = Some([a, b, c]);
                        }
                        for a in e.attributes().flatten() {
                            let k = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                            if !["v1", "v2", "v3", "pid", "p1", "p2", "p3"].contains(&k.as_str()) {
                                t.attrs.insert(
                                    k,
                                    a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                                        .unwrap()
                                        .into_owned(),
                                );
                            }
                        }
                        pkg.triangles.push(t);
                    }
                    "m:colorgroup" => {
                        let id = id.unwrap();
                        pkg.resource_order.push(("colorgroup".into(), id));
                        pkg.colour_groups.insert(id, Vec::new());
                        group = Some(("colorgroup".into(), id));
                    }
                    "m:color" => {
                        let (_, id) = group.clone().unwrap();
                        pkg.colour_groups
                            .get_mut(&id)
                            .unwrap()
                            .push(hex(&attr(e, "color").unwrap()));
                    }
                    "m:texture2d" => {
                        let id = id.unwrap();
                        pkg.resource_order.push(("texture2d".into(), id));
                        pkg.textures.insert(
                            id,
                            (
                                attr(e, "path").unwrap(),
                                attr(e, "tilestyleu").unwrap_or_else(|| "wrap".into()),
                            ),
                        );
                    }
                    "m:texture2dgroup" => {
                        let id = id.unwrap();
                        let texid = attr(e, "texid").unwrap().parse().unwrap();
                        pkg.resource_order.push(("texture2dgroup".into(), id));
                        pkg.texture_groups.insert(id, (texid, Vec::new()));
                        group = Some(("texture2dgroup".into(), id));
                    }
                    "m:tex2coord" => {
                        let (_, id) = group.clone().unwrap();
                        pkg.texture_groups
                            .get_mut(&id)
                            .unwrap()
                            .1
                            .push(["u", "v"].map(|k| attr(e, k).unwrap().parse::<f64>().unwrap()));
                    }
                    "object" => {
                        pkg.resource_order.push(("object".into(), id.unwrap()));
                        pkg.object_pid = attr(e, "pid").map(|s| s.parse().unwrap());
                    }
                    _ => {}
                }
            }
            Event::Text(t) => text.push_str(&t.decode().unwrap()),
            Event::GeneralRef(r) => {
                let name = r.decode().unwrap();
                text.push_str(match name.as_ref() {
                    "amp" => "&",
                    "lt" => "<",
                    "gt" => ">",
                    "quot" => "\"",
                    "apos" => "'",
                    other => panic!("entity {other}"),
                });
            }
            Event::End(_) => {
                if let Some(n) = meta_name.take() {
                    pkg.metadata.push((n, std::mem::take(&mut text)));
                }
                text.clear();
            }
            _ => {}
        }
        buf.clear();
    }
    pkg
}

/// A decoded RGB image (from the package's PNG part).
pub struct Rgb {
    pub width: usize,
    pub height: usize,
    pub px: Vec<u8>,
}

pub fn decode_png(bytes: &[u8]) -> Rgb {
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().unwrap();
    let mut px = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut px).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    px.truncate(info.buffer_size());
    Rgb {
        width: info.width as usize,
        height: info.height as usize,
        px,
    }
}

/// Bilinear sample at (u, v) per the Materials spec §6: (0, 0) the
/// lower-left corner, texel centres at half-texel offsets, `wrap` or
/// `clamp` across u, clamp across v.
pub fn sample(img: &Rgb, u: f64, v: f64, wrap_u: bool) -> [u8; 3] {
    let x = u * img.width as f64 - 0.5;
    // Image rows are stored top first; v runs up.
    let y = (1.0 - v) * img.height as f64 - 0.5;
    let xi = x.floor() as i64;
    let yi = y.floor() as i64;
    let (fx, fy) = (x - xi as f64, y - yi as f64);
    let w = img.width as i64;
    let h = img.height as i64;
    let cx = |x: i64| -> usize {
        if wrap_u {
            x.rem_euclid(w) as usize
        } else {
            x.clamp(0, w - 1) as usize
        }
    };
    let cy = |y: i64| -> usize { y.clamp(0, h - 1) as usize };
    let get = |x: usize, y: usize, c: usize| img.px[3 * (y * img.width + x) + c] as f64;
    let mut out = [0u8; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let a = get(cx(xi), cy(yi), c) * (1.0 - fx) + get(cx(xi + 1), cy(yi), c) * fx;
        let b = get(cx(xi), cy(yi + 1), c) * (1.0 - fx) + get(cx(xi + 1), cy(yi + 1), c) * fx;
        *o = (a * (1.0 - fy) + b * fy).round() as u8;
    }
    out
}
