//! Display encodings in f64, written from their definitions (IEC
//! 61966-2-1 for sRGB, a power law for gamma, the seed's square root),
//! and the 8-bit codes they give: the oracle of the GPU's encode pass.

use crate::ReferenceImage;
use crate::shading::{srgb_decode, srgb_encode};

/// A linear value, clamped to [0, 1], encoded by the library encoding
/// `name` (`srgb_target` is the exact sRGB curve, which the hardware
/// approximates); `None` for an encoding the reference does not know.
pub fn encode(name: &str, params: &[f64], x: f64) -> Option<f64> {
    let x = x.clamp(0.0, 1.0);
    Some(match name {
        "srgb" | "srgb_target" => srgb_encode(x),
        "gamma" => x.powf(1.0 / params.first().copied()?),
        "sqrt" => x.sqrt(),
        "linear" => x,
        _ => return None,
    })
}

/// The 8-bit code of an encoded value: round to nearest, as unorm
/// conversion does.
pub fn code(encoded: f64) -> u8 {
    (encoded.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The exact code of a linear value under the exact sRGB curve.
pub fn srgb_code(linear: f64) -> u8 {
    code(srgb_encode(linear.clamp(0.0, 1.0)))
}

/// The linear value where the exact sRGB code changes from `k` to `k + 1`
/// (k in 0..255): the decoding of (k + ½)/255.
pub fn srgb_boundary(k: u8) -> f64 {
    srgb_decode((k as f64 + 0.5) / 255.0)
}

/// Linear inputs for the exhaustive code table: `n` evenly spaced values
/// in [0, 1], and the 4 f32 values on each side of every boundary between
/// two exact sRGB codes.
pub fn exhaustive_inputs(n: usize) -> Vec<f32> {
    let mut v: Vec<f32> = (0..n).map(|i| (i as f64 / (n - 1) as f64) as f32).collect();
    for k in 0..255u8 {
        let b = srgb_boundary(k) as f32;
        let mut lo = b;
        let mut hi = b;
        v.push(b);
        for _ in 0..4 {
            lo = f32::from_bits(lo.to_bits() - 1);
            hi = f32::from_bits(hi.to_bits() + 1);
            v.push(lo);
            v.push(hi);
        }
    }
    v
}

/// A decoding of 8-bit codes back to linear: `"square"` (c², the seed's
/// cheap inverse), `"gamma"` with its exponent, `"srgb"` exact.
pub fn decode(name: &str, params: &[f64], code: u8) -> Option<f64> {
    let c = code as f64 / 255.0;
    Some(match name {
        "srgb" => srgb_decode(c),
        "square" => c * c,
        "gamma" => c.powf(params.first().copied()?),
        _ => return None,
    })
}

/// The codes of a reference image under an encoding.
pub fn display(img: &ReferenceImage, name: &str, params: &[f64]) -> Option<Vec<[u8; 3]>> {
    img.pixels
        .iter()
        .map(|p| {
            Some([
                code(encode(name, params, p.x)?),
                code(encode(name, params, p.y)?),
                code(encode(name, params, p.z)?),
            ])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_of_known_values() {
        // 50 % linear is sRGB code 188; encoded arithmetic gives 128.
        assert_eq!(srgb_code(0.5), 188);
        assert_eq!(code(encode("linear", &[], 0.5).unwrap()), 128);
        assert_eq!(srgb_code(0.0), 0);
        assert_eq!(srgb_code(1.0), 255);
        assert_eq!(code(encode("sqrt", &[], 0.25).unwrap()), 128);
        assert_eq!(code(encode("gamma", &[2.0], 0.25).unwrap()), 128);
        for k in 0..255u8 {
            let b = srgb_boundary(k);
            assert_eq!(srgb_code(b * (1.0 - 1e-9)), k, "below boundary {k}");
            assert_eq!(
                srgb_code(b * (1.0 + 1e-9) + 1e-15),
                k + 1,
                "above boundary {k}"
            );
        }
        assert_eq!(
            decode("square", &[], 128).unwrap(),
            (128.0f64 / 255.0).powi(2)
        );
        assert!(encode("unknown", &[], 0.5).is_none());
    }
}
