//! WebGPU's sampling rules in f64: what a texture read returns with a
//! perfect filter unit. Texel (i, j) is centred at ((i + ½)/W, (j + ½)/H);
//! the address mode is applied to integer texel coordinates; sRGB texels
//! are decoded to linear before they are weighted (WebGPU requires it);
//! alpha is never decoded.

use glaze_material::{Address, ColorSpace};

use crate::Texels;

/// Code 0..=255 of `space` to its linear value.
pub fn decode_code(code: u8, space: ColorSpace, alpha: bool) -> f64 {
    let x = f64::from(code) / 255.0;
    match space {
        ColorSpace::Srgb if !alpha => glaze_material::srgb::decode(x),
        _ => x,
    }
}

/// A linear value to its nearest code in `space`.
pub fn encode_code(linear: f64, space: ColorSpace, alpha: bool) -> u8 {
    glaze_material::code_of(linear, space, alpha)
}

/// Integer texel coordinate `i` on an axis of `n` texels under `address`.
pub fn address(i: i64, n: u32, mode: Address) -> u32 {
    let n = i64::from(n);
    let r = match mode {
        Address::Clamp => i.clamp(0, n - 1),
        Address::Repeat => i.rem_euclid(n),
        Address::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m >= n { 2 * n - 1 - m } else { m }
        }
    };
    r as u32
}

/// Texel (i, j) after addressing, linear RGBA.
pub fn texel(t: &Texels, i: i64, j: i64, mode: Address, space: ColorSpace) -> [f64; 4] {
    let c = t.get(address(i, t.width, mode), address(j, t.height, mode));
    std::array::from_fn(|k| decode_code(c[k], space, k == 3))
}

/// The nearest texel to uv (the one whose square contains it).
pub fn nearest(t: &Texels, uv: [f64; 2], mode: Address, space: ColorSpace) -> [f64; 4] {
    let i = (uv[0] * f64::from(t.width)).floor() as i64;
    let j = (uv[1] * f64::from(t.height)).floor() as i64;
    texel(t, i, j, mode, space)
}

/// The four texels around uv weighted by their distance to it (exact
/// weights: a GPU's are quantised, 8 bits of fraction on lavapipe).
pub fn bilinear(t: &Texels, uv: [f64; 2], mode: Address, space: ColorSpace) -> [f64; 4] {
    let x = uv[0] * f64::from(t.width) - 0.5;
    let y = uv[1] * f64::from(t.height) - 0.5;
    let (i, j) = (x.floor(), y.floor());
    let (fx, fy) = (x - i, y - j);
    let (i, j) = (i as i64, j as i64);
    let mut out = [0.0; 4];
    for (di, dj, w) in [
        (0, 0, (1.0 - fx) * (1.0 - fy)),
        (1, 0, fx * (1.0 - fy)),
        (0, 1, (1.0 - fx) * fy),
        (1, 1, fx * fy),
    ] {
        let c = texel(t, i + di, j + dj, mode, space);
        for k in 0..4 {
            out[k] += w * c[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn checker() -> Texels {
        Texels {
            width: 2,
            height: 2,
            rgba: vec![
                [0, 0, 0, 255],
                [255, 255, 255, 255],
                [255, 255, 255, 255],
                [0, 0, 0, 255],
            ],
        }
    }

    #[test]
    fn addresses_wrap_clamp_and_mirror_as_webgpu() {
        let got: Vec<u32> = (-4..8).map(|i| address(i, 3, Address::Mirror)).collect();
        assert_eq!(got, [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1]);
        assert_eq!(address(-1, 3, Address::Repeat), 2);
        assert_eq!(address(7, 3, Address::Clamp), 2);
    }

    #[test]
    fn texel_centres_read_their_texel_under_every_filter() {
        let t = checker();
        for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let uv = [(i as f64 + 0.5) / 2.0, (j as f64 + 0.5) / 2.0];
            let want = texel(&t, i, j, Address::Repeat, ColorSpace::Srgb);
            assert_eq!(nearest(&t, uv, Address::Repeat, ColorSpace::Srgb), want);
            assert_eq!(bilinear(&t, uv, Address::Repeat, ColorSpace::Srgb), want);
        }
        // Halfway between a black and a white texel: half the light.
        let mid = bilinear(&t, [0.5, 0.25], Address::Clamp, ColorSpace::Srgb);
        assert!((mid[0] - 0.5).abs() < 1e-12, "{mid:?}");
    }

    proptest! {
        #[test]
        fn filters_stay_within_the_texels_range(u in -1e6f64..1e6, v in -1e6f64..1e6) {
            let t = checker();
            for mode in [Address::Repeat, Address::Clamp, Address::Mirror] {
                for c in [nearest(&t, [u, v], mode, ColorSpace::Srgb), bilinear(&t, [u, v], mode, ColorSpace::Srgb)] {
                    for x in c {
                        prop_assert!(x.is_finite() && (-1e-12..=1.0 + 1e-12).contains(&x));
                    }
                }
            }
        }
    }
}
