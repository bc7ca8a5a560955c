//! Images of a frame: linear RGB read back from the GPU (written and
//! read as PFM) and 8-bit display codes after the encode pass (PNG).
//! Used by the renderer, the viewer and the tools; no GPU.

use std::io::Write;

/// Linear RGB, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

impl LinearImage {
    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y * self.width + x) as usize]
    }
}

/// 8-bit display codes (after the GPU's encode pass), row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DisplayImage {
    pub width: u32,
    pub height: u32,
    pub codes: Vec<[u8; 3]>,
}

impl DisplayImage {
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        self.codes[(y * self.width + x) as usize]
    }

    /// The codes of the `w` × `h` rectangle at (x0, y0), row by row.
    pub fn crop(&self, x0: u32, y0: u32, w: u32, h: u32) -> Vec<[u8; 3]> {
        (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| self.get(x, y)))
            .collect()
    }

    /// An 8-bit RGB PNG of the codes as they are.
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("PNG header writes to memory");
            let data: Vec<u8> = self.codes.iter().flatten().copied().collect();
            w.write_image_data(&data)
                .expect("PNG data writes to memory");
        }
        out
    }
}

/// Portable float map: `PF`, little-endian (scale −1.0), rows bottom to top.
pub fn write_pfm(img: &LinearImage, out: &mut impl Write) -> std::io::Result<()> {
    write!(out, "PF\n{} {}\n-1.0\n", img.width, img.height)?;
    let mut bytes = Vec::with_capacity(img.pixels.len() * 12);
    for y in (0..img.height).rev() {
        for x in 0..img.width {
            for c in img.get(x, y) {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    out.write_all(&bytes)
}

/// Reads a PFM written by [`write_pfm`] (or any little-endian colour PFM).
pub fn read_pfm(data: &[u8]) -> Option<LinearImage> {
    let mut fields = Vec::new();
    let mut pos = 0;
    while fields.len() < 4 {
        while pos < data.len() && data[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < data.len() && !data[pos].is_ascii_whitespace() {
            pos += 1;
        }
        fields.push(std::str::from_utf8(&data[start..pos]).ok()?.to_string());
    }
    pos += 1;
    if fields[0] != "PF" || fields[3].parse::<f32>().ok()? >= 0.0 {
        return None;
    }
    let (w, h): (u32, u32) = (fields[1].parse().ok()?, fields[2].parse().ok()?);
    let body = data.get(pos..pos + (w * h * 12) as usize)?;
    let mut pixels = vec![[0f32; 3]; (w * h) as usize];
    for (i, px) in body.chunks_exact(12).enumerate() {
        let (row, x) = (i as u32 / w, i as u32 % w);
        let y = h - 1 - row;
        let f = |k: usize| f32::from_le_bytes(px[k..k + 4].try_into().unwrap());
        pixels[(y * w + x) as usize] = [f(0), f(4), f(8)];
    }
    Some(LinearImage {
        width: w,
        height: h,
        pixels,
    })
}

/// Display-encodes to 8-bit RGB with `encode` (the exact sRGB curve, or
/// identity), clamping to [0, 1] first. Returns PNG bytes.
pub fn encode_png(img: &LinearImage, encode: impl Fn(f64) -> f64) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(img.pixels.len() * 3);
    for p in &img.pixels {
        for c in p {
            let x = if c.is_finite() {
                (*c as f64).clamp(0.0, 1.0)
            } else {
                0.0
            };
            rgb.push((encode(x) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8);
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.width, img.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().expect("PNG header");
        w.write_image_data(&rgb).expect("PNG data");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_round_trips_with_rows_bottom_to_top() {
        let img = LinearImage {
            width: 2,
            height: 2,
            pixels: vec![
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [0.5, 0.25, 0.125],
            ],
        };
        let mut bytes = Vec::new();
        write_pfm(&img, &mut bytes).unwrap();
        assert!(bytes.starts_with(b"PF\n2 2\n-1.0\n"));
        // The first row in the file is the bottom one.
        let first = f32::from_le_bytes(bytes[12..16].try_into().unwrap());
        assert_eq!(first, 0.0);
        assert_eq!(read_pfm(&bytes).unwrap(), img);
    }
}
