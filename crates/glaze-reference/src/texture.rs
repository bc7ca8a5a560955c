//! Texture reads and the tangent frame at a shaded point, in f64, by the
//! rules the GPU follows: the object's texels (level 0, the footprint left
//! to the reference's own supersampling), reconstructed as the filter
//! says — `nearest` as constant squares, every other filter bilinearly
//! between texel centres (what trilinear and anisotropic filters are
//! under magnification) — sRGB decoded per texel before weighting.

use glam::{DVec3, DVec4};
use glaze_material::Filter;
use glaze_scene::Object;

use crate::error::ReferenceError;

/// The mesh attributes a point interpolates: uv and the world tangent
/// (xyz unit, w the handedness) before it is made orthonormal to n.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Attributes {
    pub uv: [f64; 2],
    pub tangent: DVec4,
}

impl Attributes {
    /// Barycentric interpolation of three vertices' attributes.
    pub(crate) fn interpolate(a: &[Attributes; 3], b: DVec3) -> Self {
        Self {
            uv: [
                a[0].uv[0] * b.x + a[1].uv[0] * b.y + a[2].uv[0] * b.z,
                a[0].uv[1] * b.x + a[1].uv[1] * b.y + a[2].uv[1] * b.z,
            ],
            tangent: a[0].tangent * b.x + a[1].tangent * b.y + a[2].tangent * b.z,
        }
    }
}

/// The tangent frame's tangent: t made orthogonal to n and unit, its sign
/// ±1; where t is zero or parallel to n, Duff et al.'s basis around n
/// (the fallback the shaders use).
pub fn tangent_frame(n: DVec3, t: DVec4) -> DVec4 {
    let t3 = t.truncate();
    let o = t3 - n * n.dot(t3);
    let sign = if t.w < 0.0 { -1.0 } else { 1.0 };
    let unit = if o.length_squared() > 1e-12 {
        o.normalize()
    } else {
        let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
        let a = -1.0 / (s + n.z);
        DVec3::new(1.0 + s * n.x * n.x * a, s * n.x * n.y * a, -s * n.x)
    };
    unit.extend(sign)
}

/// The object's texture `name` at uv, linear RGBA.
pub fn read(o: &Object, name: &str, uv: [f64; 2]) -> Result<[f64; 4], ReferenceError> {
    let t = o.textures.get(name).ok_or_else(|| {
        ReferenceError::NoFormula(format!("{} without texture `{name}`", o.material))
    })?;
    let texels = t.texels.as_ref().ok_or_else(|| {
        ReferenceError::NoFormula(format!(
            "texture `{name}` of {} was never read (load the scene with glaze_compile::load_scene)",
            o.material
        ))
    })?;
    let (mode, space) = (t.sampling.address, t.color_space);
    Ok(match t.sampling.filter {
        Filter::Nearest => glaze_texture::sample::nearest(texels, uv, mode, space),
        _ => glaze_texture::sample::bilinear(texels, uv, mode, space),
    })
}

/// glTF's tangent-space normal map, as the `normal_from_map` template
/// computes it: m = 2 texel − 1, xy scaled by `strength`, through (t, b,
/// n), renormalised; a zero result keeps n.
pub fn normal_from_map(n: DVec3, t: DVec4, texel: DVec3, strength: f64) -> DVec3 {
    let b = n.cross(t.truncate()) * t.w;
    let m = texel * 2.0 - DVec3::ONE;
    let w = t.truncate() * (m.x * strength) + b * (m.y * strength) + n * m.z;
    if w.length_squared() > 1e-12 {
        w.normalize()
    } else {
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tangent_frame_is_orthonormal_for_every_input() {
        for n in [DVec3::Z, -DVec3::Z, DVec3::X, DVec3::new(0.6, 0.0, -0.8)] {
            for t in [DVec4::ZERO, n.extend(1.0), DVec4::new(1.0, 2.0, 3.0, -1.0)] {
                let f = tangent_frame(n, t);
                assert!((f.truncate().length() - 1.0).abs() < 1e-12, "{n} {t}");
                assert!(f.truncate().dot(n).abs() < 1e-12, "{n} {t}");
                assert!(f.w.abs() == 1.0);
            }
        }
    }

    #[test]
    fn a_flat_normal_map_texel_keeps_the_normal() {
        let n = DVec3::new(0.0, 0.6, 0.8);
        let t = tangent_frame(n, DVec4::new(1.0, 0.0, 0.0, 1.0));
        let got = normal_from_map(n, t, DVec3::new(0.5, 0.5, 1.0), 1.0);
        assert!((got - n).length() < 1e-12);
        // A zero texel with zero strength: m = (-1, -1, -1) → -n scaled... still unit.
        let z = normal_from_map(n, t, DVec3::ZERO, 0.0);
        assert!((z.length() - 1.0).abs() < 1e-12);
    }
}
