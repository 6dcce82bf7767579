//! The one PNG encoder: 8-bit RGB, fixed settings, so the same pixels give
//! the same bytes everywhere.

use super::Image;
use std::io::Write;

/// Encodes `width × height` RGB bytes as PNG into `w`.
pub fn encode_rgb(
    w: &mut dyn Write,
    width: usize,
    height: usize,
    rgb: &[u8],
) -> std::io::Result<()> {
    let mut enc = png::Encoder::new(w, width as u32, height as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Balanced);
    enc.set_filter(png::Filter::Adaptive);
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    writer
        .write_image_data(rgb)
        .map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}

/// Encodes an image as PNG into `w`.
pub fn encode(w: &mut dyn Write, img: &Image) -> std::io::Result<()> {
    encode_rgb(w, img.width, img.height, &img.rgb)
}

/// An image as PNG bytes in memory (for embedding).
pub fn to_bytes(img: &Image) -> Vec<u8> {
    let mut out = Vec::new();
    // Writing into a Vec fails only for an image whose buffer does not
    // match its size, which `Image::new` rules out.
    let _ = encode(&mut out, img);
    out
}
