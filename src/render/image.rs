//! Images and how triangles are coloured.

/// RGB image, row-major, 8 bits per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Image {
    /// An image filled with `background`.
    pub fn new(width: usize, height: usize, background: [u8; 3]) -> Image {
        Image {
            width,
            height,
            rgb: background.repeat(width * height),
        }
    }

    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let o = 3 * (y * self.width + x);
        [self.rgb[o], self.rgb[o + 1], self.rgb[o + 2]]
    }

    /// The image shrunk by `k` each way, each pixel the mean of a k × k
    /// block (antialiasing a picture drawn k times larger).
    pub fn downsample(&self, k: usize) -> Image {
        let k = k.max(1);
        let (w, h) = (self.width / k, self.height / k);
        let mut rgb = Vec::with_capacity(3 * w * h);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 3];
                for dy in 0..k {
                    for dx in 0..k {
                        let p = self.pixel(x * k + dx, y * k + dy);
                        for c in 0..3 {
                            sum[c] += p[c] as u32;
                        }
                    }
                }
                let n = (k * k) as u32;
                rgb.extend(sum.map(|s| ((s + n / 2) / n) as u8));
            }
        }
        Image {
            width: w,
            height: h,
            rgb,
        }
    }
}

/// How triangles are coloured.
#[derive(Debug, Clone, Copy)]
pub enum Colours<'a> {
    /// One colour per triangle (flat).
    PerTriangle(&'a [[u8; 3]]),
    /// One colour per vertex, interpolated across each triangle.
    PerVertex(&'a [[u8; 3]]),
}
