//! The formulas, in f64, written from Real-Time Rendering 4th ed. ch. 5
//! and the seed notes — not translated from the WGSL templates, so that a
//! mistake in either shows up as a difference.

use glam::DVec3;

/// x⁺ = max(x, 0)
pub fn pos(x: f64) -> f64 {
    x.max(0.0)
}

/// One light as a shading model sees it: the unit vector towards it and
/// its colour after falloff.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    pub l: DVec3,
    pub c_light: DVec3,
}

/// c_cool = (0, 0, 0.55) + 0.25 c_surface
pub fn gooch_cool(surface: DVec3) -> DVec3 {
    DVec3::new(0.0, 0.0, 0.55) + 0.25 * surface
}

/// c_warm = (0.3, 0.3, 0) + 0.25 c_surface
pub fn gooch_warm(surface: DVec3) -> DVec3 {
    DVec3::new(0.3, 0.3, 0.0) + 0.25 * surface
}

/// s = clamp(100 (r·v) − 97, 0, 1) with r = 2 (n·l) n − l.
pub fn gooch_s(n: DVec3, v: DVec3, l: DVec3) -> f64 {
    let r = 2.0 * n.dot(l) * n - l;
    (100.0 * r.dot(v) - 97.0).clamp(0.0, 1.0)
}

/// Multi-light Gooch:
/// c = ½ c_cool + Σ (l_i·n)⁺ c_light_i (s_i c_highlight + (1 − s_i) c_warm),
/// c_highlight = (2, 2, 2).
pub fn gooch(n: DVec3, v: DVec3, surface: DVec3, lights: &[LightSample]) -> DVec3 {
    let warm = gooch_warm(surface);
    let mut c = 0.5 * gooch_cool(surface);
    for li in lights {
        let s = gooch_s(n, v, li.l);
        c += pos(li.l.dot(n)) * li.c_light * (s * DVec3::splat(2.0) + (1.0 - s) * warm);
    }
    c
}

/// Classic single-light Gooch:
/// c = s c_highlight + (1 − s)(t c_warm + (1 − t) c_cool), t = (n·l + 1)/2,
/// c_highlight = (1, 1, 1). Uses the light's direction only.
pub fn gooch_classic(n: DVec3, v: DVec3, surface: DVec3, l: DVec3) -> DVec3 {
    let t = (n.dot(l) + 1.0) / 2.0;
    let s = gooch_s(n, v, l);
    s * DVec3::ONE + (1.0 - s) * (t * gooch_warm(surface) + (1.0 - t) * gooch_cool(surface))
}

/// Lambert: c = Σ (l_i·n)⁺ c_light_i c_surface.
pub fn lambert(n: DVec3, surface: DVec3, lights: &[LightSample]) -> DVec3 {
    lights
        .iter()
        .map(|li| pos(li.l.dot(n)) * li.c_light * surface)
        .sum()
}

/// The rim term of gooch-rim: c_rim (1 − (n·v)⁺)^power.
pub fn rim(n: DVec3, v: DVec3, rim_color: DVec3, power: f64) -> DVec3 {
    rim_color * (1.0 - pos(n.dot(v))).powf(power)
}

/// Directional light: `direction` is the way the light travels.
pub fn directional(direction: DVec3, color: DVec3) -> LightSample {
    LightSample {
        l: -direction.normalize(),
        c_light: color,
    }
}

/// Below this distance the inverse-square law is evaluated at R_FLOOR,
/// so that a point touching the light gets a finite value
/// (docs/numerics.md).
pub const R_FLOOR: f64 = 1e-4;

/// The parameters distance falloffs read.
#[derive(Clone, Copy, Debug, Default)]
pub struct FalloffParams {
    pub r0: f64,
    pub epsilon: f64,
    pub r_min: f64,
    pub r_max: f64,
}

/// c_light(r) = c_light0 (r0 / r)², with r taken as at least R_FLOOR.
pub fn inverse_square(r: f64, r0: f64) -> f64 {
    let q = r0 / r.max(R_FLOOR);
    q * q
}

/// f_win(r) = ((1 − (r / r_max)⁴)⁺)², the Unreal/Frostbite window.
pub fn window(r: f64, r_max: f64) -> f64 {
    pos(1.0 - (r / r_max).powi(4)).powi(2)
}

/// The distance falloffs by name (the `falloff` of a scene's light).
pub fn falloff(name: &str, r: f64, f: &FalloffParams) -> Option<f64> {
    Some(match name {
        "none" => 1.0,
        "inverse_square" => inverse_square(r, f.r0),
        "inverse_square_epsilon" => f.r0 * f.r0 / (r * r + f.epsilon),
        "inverse_square_clamped" => (f.r0 / r.max(f.r_min)).powi(2),
        "windowed" => f.r0 * f.r0 / (r * r + f.epsilon) * window(r, f.r_max),
        "smooth" => pos(1.0 - (r / f.r_max).powi(2)).powi(2),
        _ => return None,
    })
}

/// The unit vector from p towards q; zero when p is (numerically) on q,
/// so a light adds nothing at its own position.
pub fn towards(q: DVec3, p: DVec3) -> DVec3 {
    let d = q - p;
    let r2 = d.length_squared();
    if r2 > 1e-30 {
        d / r2.sqrt()
    } else {
        DVec3::ZERO
    }
}

/// Point light at `position` with a distance falloff.
pub fn point(
    position: DVec3,
    color: DVec3,
    falloff_name: &str,
    f: &FalloffParams,
    p: DVec3,
) -> LightSample {
    let r = (position - p).length();
    LightSample {
        l: towards(position, p),
        c_light: color * falloff(falloff_name, r, f).unwrap_or(0.0),
    }
}

/// The point of the segment [a, b] closest to p (a for a zero-length
/// segment, which then is a point light).
pub fn closest_on_segment(a: DVec3, b: DVec3, p: DVec3) -> DVec3 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 1e-30 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + t * d
}

/// A capsule light evaluated at its representative point.
pub fn capsule_representative(
    a: DVec3,
    b: DVec3,
    color: DVec3,
    falloff_name: &str,
    f: &FalloffParams,
    p: DVec3,
) -> LightSample {
    point(closest_on_segment(a, b, p), color, falloff_name, f, p)
}

/// A capsule light as `n` point lights at the segment's midpoints, each
/// with 1/n of the colour: the samples of the integration along it.
pub fn capsule_samples(
    a: DVec3,
    b: DVec3,
    color: DVec3,
    falloff_name: &str,
    f: &FalloffParams,
    p: DVec3,
    n: u32,
) -> Vec<LightSample> {
    (0..n)
        .map(|j| {
            let t = (j as f64 + 0.5) / n as f64;
            point(a.lerp(b, t), color / n as f64, falloff_name, f, p)
        })
        .collect()
}

/// The spot cone's t = clamp((cos θs − cos θu) / (cos θp − cos θu), 0, 1)
/// with cos θs = s·(−l); with an empty band (θp = θu) a hard edge:
/// t = 1 where cos θs ≥ cos θu, else 0.
pub fn spot_t(axis: DVec3, l: DVec3, cos_umbra: f64, cos_penumbra: f64) -> f64 {
    let cos_s = axis.normalize().dot(-l);
    let band = cos_penumbra - cos_umbra;
    if band > 0.0 {
        ((cos_s - cos_umbra) / band).clamp(0.0, 1.0)
    } else if cos_s >= cos_umbra {
        1.0
    } else {
        0.0
    }
}

/// Angular falloffs: `frostbite` t², `smoothstep` t²(3 − 2t).
pub fn spot_falloff(name: &str, t: f64) -> Option<f64> {
    Some(match name {
        "frostbite" => t * t,
        "smoothstep" => t * t * (3.0 - 2.0 * t),
        _ => return None,
    })
}

/// The exact sRGB transfer function (IEC 61966-2-1) and its inverse: one
/// definition, glaze-material's, which decodes the colours materials and
/// scenes write in sRGB and the texels of sRGB textures.
pub use glaze_material::srgb::{decode as srgb_decode, encode as srgb_encode};

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn gooch_highlight_saturates_on_the_mirror_direction() {
        let n = DVec3::Z;
        // v on the mirror direction of l: r·v = 1, s = clamp(3) = 1.
        let l = DVec3::new(0.6, 0.0, 0.8);
        let v = DVec3::new(-0.6, 0.0, 0.8);
        assert_eq!(gooch_s(n, v, l), 1.0);
        let c = gooch(
            n,
            v,
            DVec3::ZERO,
            &[LightSample {
                l,
                c_light: DVec3::ONE,
            }],
        );
        // ½ (0, 0, 0.55) + 0.8 · (2, 2, 2)
        assert!((c - DVec3::new(1.6, 1.6, 0.275 + 1.6)).length() < 1e-12);
    }

    #[test]
    fn classic_gooch_blends_cool_to_warm_with_n_dot_l() {
        let s = DVec3::new(0.8, 0.3, 0.2);
        let v = DVec3::new(0.0, 1.0, 0.0);
        // Facing away (n·l = −1): t = 0, pure cool; no highlight.
        let c = gooch_classic(DVec3::Z, v, s, -DVec3::Z);
        assert!((c - gooch_cool(s)).length() < 1e-12);
    }

    #[test]
    fn falloffs_are_finite_at_the_light_and_zero_beyond_r_max() {
        let f = FalloffParams {
            r0: 1.0,
            epsilon: 1e-4,
            r_min: 0.01,
            r_max: 2.0,
        };
        for name in [
            "none",
            "inverse_square",
            "inverse_square_epsilon",
            "inverse_square_clamped",
            "windowed",
            "smooth",
        ] {
            for r in [0.0, 1e-6, 0.01, 1.0, 2.0, 3.0, 1e6] {
                let v = falloff(name, r, &f).unwrap();
                assert!(v.is_finite() && v >= 0.0, "{name}({r}) = {v}");
            }
        }
        assert_eq!(falloff("windowed", 2.0, &f), Some(0.0));
        assert_eq!(falloff("smooth", 3.0, &f), Some(0.0));
        assert_eq!(inverse_square(0.0, 1.0), 1e8);
        assert_eq!(falloff("inverse_square_clamped", 0.0, &f), Some(1e4));
    }

    #[test]
    fn n_dot_l_at_zero_and_one_and_the_highlight_edges() {
        let s = DVec3::new(0.8, 0.3, 0.2);
        let one = [LightSample {
            l: DVec3::Z,
            c_light: DVec3::ONE,
        }];
        let grazing = [LightSample {
            l: DVec3::X,
            c_light: DVec3::ONE,
        }];
        let behind = [LightSample {
            l: -DVec3::Z,
            c_light: DVec3::ONE,
        }];
        assert_eq!(lambert(DVec3::Z, s, &one), s);
        assert_eq!(lambert(DVec3::Z, s, &grazing), DVec3::ZERO);
        assert_eq!(lambert(DVec3::Z, s, &behind), DVec3::ZERO);
        // n·l = ±1 in classic Gooch: t = 1 and t = 0.
        let v = DVec3::new(0.0, 0.6, 0.8);
        assert!(gooch_classic(DVec3::Z, v, s, -DVec3::Z).is_finite());
        // 100 (r·v) − 97 exactly 0 and 1: r·v = 0.97 and 0.98.
        for (rv, want) in [(0.97, 0.0), (0.98, 1.0)] {
            let v = DVec3::new((1.0f64 - rv * rv).sqrt(), 0.0, rv);
            let s_at = gooch_s(DVec3::Z, v, DVec3::Z);
            assert!((s_at - want).abs() < 1e-9, "r·v = {rv}: s = {s_at}");
        }
    }

    #[test]
    fn a_degenerate_cone_has_a_hard_edge() {
        let axis = DVec3::NEG_Z;
        let c = 30f64.to_radians().cos();
        assert_eq!(spot_t(axis, DVec3::Z, c, c), 1.0);
        let outside = DVec3::new(0.9, 0.0, 0.1).normalize();
        assert_eq!(spot_t(axis, outside, c, c), 0.0);
        assert_eq!(towards(DVec3::ONE, DVec3::ONE), DVec3::ZERO);
    }

    #[test]
    fn srgb_curve_is_continuous_and_round_trips() {
        // The two pieces meet at the threshold (to the 1e-7 that the
        // standard's rounded constants allow).
        let linear_piece = 12.92 * 0.0031308;
        let power_piece = 1.055 * 0.0031308f64.powf(1.0 / 2.4) - 0.055;
        assert!((linear_piece - power_piece).abs() < 1e-7);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-15);
        assert!((srgb_encode(0.5) - 0.735357).abs() < 1e-6);
    }

    proptest! {
        #[test]
        fn srgb_decode_inverts_encode(x in 0.0f64..=1.0) {
            prop_assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-12);
        }

        #[test]
        fn lambert_is_never_negative(nx in -1.0f64..1.0, ny in -1.0f64..1.0, lx in -1.0f64..1.0, ly in -1.0f64..1.0) {
            let n = DVec3::new(nx, ny, 1.0).normalize();
            let l = DVec3::new(lx, ly, -0.5).normalize();
            let c = lambert(n, DVec3::ONE, &[LightSample { l, c_light: DVec3::ONE }]);
            prop_assert!(c.min_element() >= 0.0);
        }
    }
}
