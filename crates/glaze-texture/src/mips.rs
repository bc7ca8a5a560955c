//! Mip chains: level k is ⌊size / 2^k⌋ (at least 1) on each axis, as
//! WebGPU counts them, each texel the mean of the 2×2 texels above it
//! in linear space. On an odd axis the last row or column of the level
//! above is read by no texel below (the box does not widen): a stated
//! simplification, measured by the texture family.

use glaze_material::ColorSpace;

use crate::Texels;
use crate::sample::{decode_code, encode_code};

/// The number of levels of a full chain of a `width × height` image.
pub fn mip_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Every level of `base`'s chain, `base` first.
pub fn mip_chain(base: &Texels, space: ColorSpace) -> Vec<Texels> {
    let mut levels = vec![base.clone()];
    while let Some(last) = levels.last() {
        if last.width == 1 && last.height == 1 {
            break;
        }
        let next = half(last, space);
        levels.push(next);
    }
    levels
}

fn half(t: &Texels, space: ColorSpace) -> Texels {
    let w = (t.width / 2).max(1);
    let h = (t.height / 2).max(1);
    let mut rgba = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0f64; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let sx = (2 * x + dx).min(t.width - 1);
                let sy = (2 * y + dy).min(t.height - 1);
                let c = t.get(sx, sy);
                for i in 0..4 {
                    sum[i] += decode_code(c[i], space, i == 3);
                }
            }
            let mut c = [0u8; 4];
            for i in 0..4 {
                c[i] = encode_code(sum[i] / 4.0, space, i == 3);
            }
            rgba.push(c);
        }
    }
    Texels {
        width: w,
        height: h,
        rgba,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_counts_levels_as_webgpu_does() {
        assert_eq!(mip_count(1, 1), 1);
        assert_eq!(mip_count(256, 256), 9);
        assert_eq!(mip_count(300, 7), 9);
        let t = Texels {
            width: 5,
            height: 3,
            rgba: vec![[255; 4]; 15],
        };
        let chain = mip_chain(&t, ColorSpace::Linear);
        let sizes: Vec<(u32, u32)> = chain.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        assert_eq!(chain.len() as u32, mip_count(5, 3));
    }

    #[test]
    fn srgb_levels_average_light_not_codes() {
        // Black and white texels: the mean light is 0.5, sRGB code 188,
        // where averaging codes would give 128 (a darker grey).
        let t = Texels {
            width: 2,
            height: 1,
            rgba: vec![[0, 0, 0, 255], [255, 255, 255, 255]],
        };
        let l1 = &mip_chain(&t, ColorSpace::Srgb)[1];
        assert_eq!(l1.rgba, vec![[188, 188, 188, 255]]);
        let l1 = &mip_chain(&t, ColorSpace::Linear)[1];
        assert_eq!(l1.rgba, vec![[128, 128, 128, 255]]);
    }
}
