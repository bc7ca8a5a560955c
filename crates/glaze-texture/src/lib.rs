//! Texture images: what a `texture2d` parameter holds once read.
//!
//! - [`decode`]: PNG and JPEG (8-bit; 16-bit PNGs are rounded to 8 bits)
//!   to RGBA8, every image's size checked against [`MAX_DIMENSION`] from
//!   its header, before any pixel is allocated (a 40-byte PNG declaring
//!   100000 × 100000 is refused, not decoded).
//! - [`mip_chain`]: the levels a trilinear or anisotropic sampler reads,
//!   each a 2×2 box of the level above averaged in linear space (sRGB
//!   decoded first, encoded again and rounded).
//! - [`sample`]: WebGPU's sampling rules in f64 — texel centres at
//!   (i + ½)/size, the address mode applied to integer texel coordinates,
//!   sRGB decoded per texel before filtering — for the reference.
//!
//! No I/O: the bytes come from the caller (glaze-compile reads files).

mod mips;
pub mod sample;

use glaze_material::ColorSpace;
pub use mips::{mip_chain, mip_count};

/// The largest width or height accepted: WebGPU's `maxTextureDimension2D`
/// on desktop GPUs (8192 is the default; a device may offer less).
pub const MAX_DIMENSION: u32 = 16384;

/// An RGBA8 image, row 0 at the top (glTF's and PNG's order: uv (0, 0)
/// is the top-left corner).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Texels {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<[u8; 4]>,
}

impl Texels {
    /// A 1×1 texture of a linear colour, stored as the codes an image in
    /// `space` would hold.
    pub fn constant(linear: [f64; 4], space: ColorSpace) -> Self {
        let mut c = [0u8; 4];
        for (i, x) in linear.iter().enumerate() {
            c[i] = glaze_material::code_of(*x, space, i == 3);
        }
        Self {
            width: 1,
            height: 1,
            rgba: vec![c],
        }
    }

    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        self.rgba[(y as usize) * self.width as usize + x as usize]
    }

    /// Bytes of the image (without mips).
    pub fn bytes(&self) -> u64 {
        self.rgba.len() as u64 * 4
    }
}

/// What is wrong with an image; the caller adds the file's name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TextureError {
    #[error("not an image glaze reads (PNG or JPEG): {0}")]
    Format(String),
    #[error("the image declares {width} × {height} texels, above the limit of {limit} × {limit}")]
    TooLarge { width: u32, height: u32, limit: u32 },
    #[error("the image declares no texels ({width} × {height})")]
    Empty { width: u32, height: u32 },
    #[error("the image is truncated or corrupt: {0}")]
    Corrupt(String),
}

/// Decodes a PNG or JPEG to RGBA8 (grey, grey-alpha and RGB expanded;
/// a missing alpha is 255). The size is checked from the header first.
pub fn decode(bytes: &[u8]) -> Result<Texels, TextureError> {
    use image::ImageReader;
    use std::io::Cursor;
    let reader = || {
        ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| TextureError::Format(e.to_string()))
    };
    let r = reader()?;
    match r.format() {
        Some(image::ImageFormat::Png | image::ImageFormat::Jpeg) => {}
        Some(f) => {
            return Err(TextureError::Format(format!(
                "{f:?} images are not read (PNG and JPEG are)"
            )));
        }
        None => {
            return Err(TextureError::Format(
                "the bytes are no known image format".into(),
            ));
        }
    }
    let (width, height) = r
        .into_dimensions()
        .map_err(|e| TextureError::Corrupt(e.to_string()))?;
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(TextureError::TooLarge {
            width,
            height,
            limit: MAX_DIMENSION,
        });
    }
    if width == 0 || height == 0 {
        return Err(TextureError::Empty { width, height });
    }
    let mut r = reader()?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_DIMENSION);
    limits.max_image_height = Some(MAX_DIMENSION);
    // The RGBA8 result and one decoder's buffer of the largest accepted image.
    limits.max_alloc = Some(2 * 4 * u64::from(MAX_DIMENSION) * u64::from(MAX_DIMENSION));
    r.limits(limits);
    let img = r
        .decode()
        .map_err(|e| TextureError::Corrupt(e.to_string()))?
        .to_rgba8();
    Ok(Texels {
        width,
        height,
        rgba: img.pixels().map(|p| p.0).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(width: u32, height: u32, rgba: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
            .unwrap();
        out
    }
    use image::ImageEncoder;

    #[test]
    fn a_png_decodes_to_its_codes() {
        let data = [10, 20, 30, 255, 200, 100, 0, 128];
        let t = decode(&png(2, 1, &data)).unwrap();
        assert_eq!((t.width, t.height), (2, 1));
        assert_eq!(t.rgba, vec![[10, 20, 30, 255], [200, 100, 0, 128]]);
    }

    #[test]
    fn a_decompression_bomb_is_refused_from_its_header() {
        // A valid PNG header declaring 100000 × 100000, and nothing else.
        let mut bytes = png(1, 1, &[0, 0, 0, 255]);
        // IHDR's width and height are bytes 16..24, its CRC (of type and
        // data, bytes 12..29) bytes 29..33: a well-formed header.
        bytes[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        bytes[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        let crc = crc32fast::hash(&bytes[12..29]);
        bytes[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode(&bytes).unwrap_err();
        assert_eq!(
            e,
            TextureError::TooLarge {
                width: 100_000,
                height: 100_000,
                limit: MAX_DIMENSION
            }
        );
    }

    #[test]
    fn truncated_and_foreign_bytes_are_errors_not_panics() {
        let bytes = png(4, 4, &[7; 64]);
        // (A PNG without its closing IEND chunk still decodes: its data is whole.)
        for n in [0, 8, 20, 33, bytes.len() / 2] {
            assert!(decode(&bytes[..n]).is_err(), "{n} bytes decoded");
        }
        assert!(matches!(
            decode(b"GIF89a......"),
            Err(TextureError::Format(_))
        ));
    }

    #[test]
    fn a_constant_is_a_one_texel_image_in_its_colour_space() {
        let t = Texels::constant([0.5, 0.0, 1.0, 0.5], ColorSpace::Srgb);
        assert_eq!(t.rgba, vec![[188, 0, 255, 128]]);
    }
}
