//! The HTML report: the verdict, the figures, and the picture embedded as a
//! base64 PNG, in one self-contained file.

use super::picture::{COLOUR_INTERSECTING, COLOUR_OVERHANG, COLOUR_PART, COLOUR_THIN, picture};
use super::report::Report;
use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use std::fmt::Write as _;
use std::path::Path;

/// Standard base64 with padding (RFC 4648).
pub fn base64(data: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn swatch(c: [u8; 3]) -> String {
    format!(
        "<span style=\"display:inline-block;width:1em;height:1em;background:rgb({},{},{});vertical-align:middle\"></span>",
        c[0], c[1], c[2]
    )
}

/// The report as an HTML page, with the picture of `mesh`.
pub fn html(report: &Report, mesh: &Mesh) -> String {
    let img = picture(mesh, &report.detail, report.profile.min_wall_mm);
    let png = crate::render::png::to_bytes(&img);
    let mut h = String::new();
    let verdict = if report.pass { "PASS" } else { "FAIL" };
    let colour = if report.pass { "#1a7f37" } else { "#c62828" };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>shellprint check: {}</title>\
         <style>body{{font-family:sans-serif;max-width:1000px;margin:1em auto}}td,th{{padding:2px 10px;text-align:left}}\
         pre{{background:#f4f4f4;padding:8px;white-space:pre-wrap}}</style></head><body>\n",
        esc(&report.input)
    );
    let _ = writeln!(
        h,
        "<h1>{} — <span style=\"color:{colour}\">{verdict}</span></h1>\n<p>Profile <b>{}</b> ({}), minimum wall {} mm.</p>",
        esc(&report.input),
        esc(&report.profile.name),
        report.profile.process.label(),
        report.profile.min_wall_mm
    );
    if !report.failures.is_empty() {
        h.push_str("<h2>Failures</h2><ul>\n");
        for f in &report.failures {
            let _ = writeln!(h, "<li>{}</li>", esc(f));
        }
        h.push_str("</ul>\n");
    }
    if !report.warnings.is_empty() {
        h.push_str("<h2>Warnings</h2><ul>\n");
        for w in &report.warnings {
            let _ = writeln!(h, "<li>{}</li>", esc(w));
        }
        h.push_str("</ul>\n");
    }
    let _ = writeln!(
        h,
        "<h2>Picture</h2><p>{} part {} thinner than {} mm {} overhang {} self-intersection</p>\n\
         <img alt=\"two views of the part in its build orientation\" width=\"{}\" height=\"{}\" src=\"data:image/png;base64,{}\">",
        swatch(COLOUR_PART),
        swatch(COLOUR_THIN),
        report.profile.min_wall_mm,
        swatch(COLOUR_OVERHANG),
        swatch(COLOUR_INTERSECTING),
        img.width,
        img.height,
        base64(&png)
    );
    let _ = writeln!(h, "<h2>Summary</h2><pre>{}</pre>", esc(&report.summary()));
    let t = &report.thickness;
    if !t.regions.is_empty() {
        h.push_str(
            "<h2>Thin regions</h2><table><tr><th>#</th><th>area mm²</th><th>thinnest mm</th><th>at</th><th>centroid</th><th>vertices</th></tr>\n",
        );
        for (i, r) in t.regions.iter().enumerate() {
            let p = |a: [f64; 3]| format!("({:.2}, {:.2}, {:.2})", a[0], a[1], a[2]);
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{:.2}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                i + 1,
                r.area_mm2,
                r.min_mm,
                p(r.min_at_mm),
                p(r.centroid_mm),
                r.vertices
            );
        }
        h.push_str("</table>\n");
    }
    let _ = writeln!(
        h,
        "<h2>Figures (JSON, schema {})</h2><pre>{}</pre>\n</body></html>",
        report.schema,
        esc(&report.to_json())
    );
    h
}

/// Writes the HTML report atomically.
pub fn write_html(report: &Report, mesh: &Mesh, path: &Path) -> Result<()> {
    let page = html(report, mesh);
    write_atomic(path, |w| w.write_all(page.as_bytes()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(super::base64(plain.as_bytes()), coded);
        }
    }
}
