//! glTF 2.0's metallic-roughness BRDF in f64, written from the
//! specification's Appendix B and the papers each alternative comes from
//! (not from the template, whose D is rearranged against cancellation):
//! `materials/standard.toml`'s formula and its feature axes, and the
//! integrals that check them (GGX's normalisation, the white furnace);
//! the multiscatter axis's table of the lobe's albedo in `energy.rs`.

use std::f64::consts::PI;

use glam::DVec3;

use crate::shading::{LightSample, pos};

mod energy;

pub use energy::{
    ENERGY_SIZE, energy_lookup, energy_table, energy_wgsl, shipped_energy_table,
    single_scatter_albedo,
};

/// Roughness below this is evaluated as it (docs/pbr.md).
pub const MIN_ROUGHNESS: f64 = 0.03;
/// n·v below this is evaluated as it.
pub const MIN_NV: f64 = 1e-4;

/// One value per feature axis of `standard`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Axes {
    pub fresnel: Fresnel,
    pub visibility: Visibility,
    pub diffuse: Diffuse,
    /// The specular lobe scaled by 1 + F0 (1 / E_ss − 1), E_ss from the
    /// shipped table.
    pub multiscatter: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fresnel {
    Schlick,
    Exact,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visibility {
    SmithHeightCorrelated,
    SmithSeparable,
    Hammon,
    Kelemen,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Diffuse {
    Lambert,
    Burley,
}

impl Axes {
    /// The specification's choice: Schlick, height-correlated Smith,
    /// Lambert.
    pub const GLTF: Self = Self {
        fresnel: Fresnel::Schlick,
        visibility: Visibility::SmithHeightCorrelated,
        diffuse: Diffuse::Lambert,
        multiscatter: false,
    };

    /// From the material's feature values by name; `None` for a value
    /// this formula does not know.
    pub fn from_names(
        fresnel: &str,
        visibility: &str,
        diffuse: &str,
        multiscatter: &str,
    ) -> Option<Self> {
        Some(Self {
            multiscatter: match multiscatter {
                "true" => true,
                "false" => false,
                _ => return None,
            },
            fresnel: match fresnel {
                "schlick" => Fresnel::Schlick,
                "exact" => Fresnel::Exact,
                _ => return None,
            },
            visibility: match visibility {
                "smith_height_correlated" => Visibility::SmithHeightCorrelated,
                "smith_separable" => Visibility::SmithSeparable,
                "hammon" => Visibility::Hammon,
                "kelemen" => Visibility::Kelemen,
                _ => return None,
            },
            diffuse: match diffuse {
                "lambert" => Diffuse::Lambert,
                "burley" => Diffuse::Burley,
                _ => return None,
            },
        })
    }
}

/// The surface a light sees.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub base_color: DVec3,
    pub metallic: f64,
    /// Perceptual roughness, as given (clamped here).
    pub roughness: f64,
}

/// GGX: D(h) = α² / (π ((n·h)² (α² − 1) + 1)²), zero below the surface.
pub fn ggx_d(nh: f64, a: f64) -> f64 {
    if nh <= 0.0 {
        return 0.0;
    }
    let a2 = a * a;
    let t = nh * nh * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

/// Smith-GGX G1(x) = 2x / (x + √(α² + (1 − α²) x²)) (Walter et al. 2007).
pub fn smith_g1(x: f64, a: f64) -> f64 {
    let a2 = a * a;
    2.0 * x / (x + (a2 + (1.0 - a2) * x * x).sqrt())
}

/// The visibility V = G / (4 (n·l)(n·v)) of each axis value.
pub fn visibility(vis: Visibility, nl: f64, nv: f64, lh: f64, a: f64) -> f64 {
    let a2 = a * a;
    match vis {
        // Heitz 2014, eq. 99: G2 = 1 / (1 + Λ(l) + Λ(v)) with
        // Λ(x) = (√(1 + α² tan²) − 1) / 2, over 4 (n·l)(n·v).
        Visibility::SmithHeightCorrelated => {
            let lambda = |x: f64| ((1.0 + a2 * (1.0 - x * x) / (x * x)).sqrt() - 1.0) / 2.0;
            if nl <= 0.0 {
                // The limit as n·l → 0⁺: G2 → 2 n·l / (α √(…)) · …: V
                // tends to 0.5 / (n·v α); the light term multiplies by 0.
                return 0.5 / (nv * a);
            }
            let g2 = 1.0 / (1.0 + lambda(nl) + lambda(nv));
            g2 / (4.0 * nl * nv)
        }
        Visibility::SmithSeparable => {
            if nl <= 0.0 {
                return 1.0 / ((a) * (nv + (a2 + (1.0 - a2) * nv * nv).sqrt()));
            }
            smith_g1(nl, a) * smith_g1(nv, a) / (4.0 * nl * nv)
        }
        // Hammon 2017 as Filament: 0.5 / lerp(2 (n·l)(n·v), n·l + n·v, α).
        Visibility::Hammon => 0.5 / (2.0 * nl * nv * (1.0 - a) + (nl + nv) * a),
        // Kelemen and Szirmay-Kalos 2001.
        Visibility::Kelemen => 0.25 / (lh * lh).max(1e-8),
    }
}

/// Schlick: F0 + (1 − F0)(1 − c)⁵, c clamped into [0, 1].
pub fn schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c.clamp(0.0, 1.0)).powi(5)
}

/// The Fresnel equations for unpolarised light from a medium of index 1
/// into one of index `eta` (Born and Wolf): the mean of the s and p
/// reflectances, from Snell's law directly.
pub fn fresnel_exact(eta: f64, c: f64) -> f64 {
    let ci = c.clamp(0.0, 1.0);
    let si2 = 1.0 - ci * ci;
    let st2 = si2 / (eta * eta);
    let ct = (1.0 - st2).sqrt();
    let rs = (ci - eta * ct) / (ci + eta * ct);
    let rp = (eta * ci - ct) / (eta * ci + ct);
    0.5 * (rs * rs + rp * rp)
}

/// The dielectric's Fresnel for an axis value: F0 = 0.04 is η = 1.5.
pub fn fresnel_dielectric(f: Fresnel, vh: f64) -> f64 {
    match f {
        Fresnel::Schlick => schlick(0.04, vh),
        Fresnel::Exact => fresnel_exact(1.5, vh),
    }
}

/// The half vector; the normal where l and v are opposite.
pub fn half(l: DVec3, v: DVec3, n: DVec3) -> DVec3 {
    let s = l + v;
    if s.length_squared() > 1e-12 {
        s.normalize()
    } else {
        n
    }
}

/// π f(l, v) of `standard` for one light direction (unit l, n, v).
pub fn lit(axes: Axes, s: &Surface, n: DVec3, v: DVec3, l: DVec3) -> DVec3 {
    let rough = s.roughness.clamp(MIN_ROUGHNESS, 1.0);
    let a = rough * rough;
    let h = half(l, v, n);
    let nl = pos(n.dot(l));
    let nv = n.dot(v).max(MIN_NV);
    let (nh, vh, lh) = (n.dot(h), v.dot(h), l.dot(h));
    let ms = if axes.multiscatter {
        let f0 = DVec3::splat(0.04).lerp(s.base_color, s.metallic);
        let e = energy_lookup(energy::shipped(), nv, rough);
        DVec3::ONE + f0 * (1.0 / e - 1.0)
    } else {
        DVec3::ONE
    };
    let spec = PI * visibility(axes.visibility, nl, nv, lh, a) * ggx_d(nh, a) * ms;
    let diffuse = match axes.diffuse {
        Diffuse::Lambert => s.base_color,
        Diffuse::Burley => {
            let fd90 = 0.5 + 2.0 * rough * lh.clamp(0.0, 1.0).powi(2);
            let w = |x: f64| 1.0 + (fd90 - 1.0) * (1.0 - x).powi(5);
            s.base_color * w(nl) * w(nv)
        }
    };
    let f = fresnel_dielectric(axes.fresnel, vh);
    let dielectric = (1.0 - f) * diffuse + f * spec;
    let w = (1.0 - vh.clamp(0.0, 1.0)).powi(5);
    let f_metal = s.base_color + (DVec3::ONE - s.base_color) * w;
    let metal = f_metal * spec;
    dielectric * (1.0 - s.metallic) + metal * s.metallic
}

/// The shade: emissive + Σ (l·n)⁺ c_light π f.
pub fn shade(
    axes: Axes,
    s: &Surface,
    emissive: DVec3,
    n: DVec3,
    v: DVec3,
    lights: &[LightSample],
) -> DVec3 {
    let mut c = emissive;
    for li in lights {
        if li.l == DVec3::ZERO {
            continue;
        }
        c += pos(li.l.dot(n)) * li.c_light * lit(axes, s, n, v, li.l);
    }
    c
}

/// Directions on the hemisphere about +z by the midpoint rule in (θ, φ):
/// `rings` rings of θ by `4 rings` segments, each with its weight
/// sin θ Δθ Δφ. Uniform in θ, so a lobe as narrow as α radians about the
/// pole is resolved with rings ≫ π / (2α).
pub fn hemisphere(rings: usize) -> impl Iterator<Item = (DVec3, f64)> {
    let segments = 4 * rings;
    let (dt, dp) = (PI / 2.0 / rings as f64, 2.0 * PI / segments as f64);
    (0..rings).flat_map(move |i| {
        let theta = (i as f64 + 0.5) * dt;
        let (st, ct) = theta.sin_cos();
        (0..segments).map(move |j| {
            let phi = (j as f64 + 0.5) * dp;
            (DVec3::new(st * phi.cos(), st * phi.sin(), ct), st * dt * dp)
        })
    })
}

/// The white furnace: what the surface returns towards v in a uniform
/// environment of radiance 1, (1/π) ∫ π f (n·l)⁺ dl over the hemisphere
/// (glaze's convention, so a white Lambertian surface returns 1),
/// integrated in the frame where the lobe's peak is sampled densely
/// enough: `rings` rings.
pub fn white_furnace(axes: Axes, s: &Surface, nv: f64, rings: usize) -> DVec3 {
    let n = DVec3::Z;
    let v = DVec3::new((1.0 - nv * nv).max(0.0).sqrt(), 0.0, nv);
    hemisphere(rings)
        .map(|(l, w)| w * l.z * lit(axes, s, n, v, l) / PI)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_axes() -> Vec<Axes> {
        let mut out = Vec::new();
        for fresnel in [Fresnel::Schlick, Fresnel::Exact] {
            for visibility in [
                Visibility::SmithHeightCorrelated,
                Visibility::SmithSeparable,
                Visibility::Hammon,
                Visibility::Kelemen,
            ] {
                for diffuse in [Diffuse::Lambert, Diffuse::Burley] {
                    for multiscatter in [false, true] {
                        out.push(Axes {
                            fresnel,
                            visibility,
                            diffuse,
                            multiscatter,
                        });
                    }
                }
            }
        }
        out
    }

    /// ∫ D(h) (n·h) dh = 1 over the hemisphere: GGX is normalised at
    /// every α the material evaluates (by the clamp, α ≥ 9e-4).
    #[test]
    fn ggx_is_normalised_over_the_hemisphere() {
        for rough in [0.2, 0.5, 1.0] {
            let a: f64 = rough * rough;
            let total: f64 = hemisphere(800).map(|(h, w)| w * ggx_d(h.z, a) * h.z).sum();
            assert!((total - 1.0).abs() < 2e-3, "roughness {rough}: {total}");
        }
    }

    /// The exact Fresnel equations agree with Schlick's at normal
    /// incidence (0.04 for η = 1.5) and at grazing (1), and the closed
    /// form of the template's (Walter et al.'s g form) at every angle.
    #[test]
    fn the_fresnel_equations_meet_schlick_at_their_ends() {
        assert!((fresnel_exact(1.5, 1.0) - 0.04).abs() < 1e-12);
        assert!((fresnel_exact(1.5, 0.0) - 1.0).abs() < 1e-12);
        for i in 0..=100 {
            let c = i as f64 / 100.0;
            let g = (1.5f64 * 1.5 - 1.0 + c * c).sqrt();
            let a = (g - c) / (g + c);
            let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
            let walter = 0.5 * a * a * (1.0 + b * b);
            assert!((fresnel_exact(1.5, c) - walter).abs() < 1e-12, "{c}");
        }
    }

    /// The height-correlated visibility in Heitz's Λ form equals glTF's
    /// closed form 0.5 / (n·l √(…) + n·v √(…)), and the separable one
    /// bounds it from below (G1 G1 ≤ G2: correlation only adds).
    #[test]
    fn smith_forms_agree_with_their_closed_forms() {
        for (nl, nv, a) in [(0.3, 0.7, 0.25), (0.9, 0.1, 0.04), (0.5, 0.5, 1.0)] {
            let a2: f64 = a * a;
            let gltf = 0.5
                / (nl * (nv * nv * (1.0 - a2) + a2).sqrt()
                    + nv * (nl * nl * (1.0 - a2) + a2).sqrt());
            let hc = visibility(Visibility::SmithHeightCorrelated, nl, nv, 1.0, a);
            assert!((hc - gltf).abs() < 1e-12 * gltf, "{nl} {nv} {a}");
            let sep = visibility(Visibility::SmithSeparable, nl, nv, 1.0, a);
            assert!(sep <= hc * (1.0 + 1e-12), "{nl} {nv} {a}");
        }
    }

    /// A white metal's furnace returns at most 1 (within the quadrature's
    /// error) at every roughness and view angle with each Smith-based
    /// visibility — Kelemen's V is no masking function and is reported,
    /// not asserted; nor is glTF's dielectric mix, whose (1 − F(v·h))
    /// weighting of the diffuse lobe returns up to 1.35 at grazing view
    /// (docs/pbr.md) — and every surface keeps more than a fifth.
    #[test]
    fn the_white_furnace_never_gains_energy() {
        for axes in all_axes() {
            let bounded = axes.visibility != Visibility::Kelemen;
            for metallic in [0.0, 1.0] {
                for rough in [0.25, 0.5, 1.0] {
                    for nv in [0.1, 0.5, 1.0] {
                        let s = Surface {
                            base_color: DVec3::ONE,
                            metallic,
                            roughness: rough,
                        };
                        let e = white_furnace(axes, &s, nv, 400).x;
                        eprintln!(
                            "{axes:?} metallic {metallic} roughness {rough} n·v {nv}: {e:.4}"
                        );
                        if metallic == 1.0 && bounded {
                            assert!(e <= 1.01, "{axes:?} m {metallic} r {rough} nv {nv}: {e}");
                        }
                        assert!(e > 0.2, "{axes:?} m {metallic} r {rough} nv {nv}: {e}");
                    }
                }
            }
        }
    }

    /// The hard cases of docs/pbr.md: every one finite, and the limits
    /// what the docs say.
    #[test]
    fn hard_cases_are_finite_and_as_defined() {
        let n = DVec3::Z;
        let surfaces = [
            (DVec3::ONE, 0.0, 0.0),
            (DVec3::ONE, 1.0, 0.0),
            (DVec3::ZERO, 1.0, 0.5),
            (DVec3::splat(0.5), 0.5, 1.0),
        ];
        let dirs = [
            DVec3::Z,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.6, 0.0, 0.8),
            DVec3::new(-0.6, 0.0, 0.8),
            DVec3::new(0.0, 0.6, -0.8),
        ];
        for axes in all_axes() {
            for &(base_color, metallic, roughness) in &surfaces {
                let s = Surface {
                    base_color,
                    metallic,
                    roughness,
                };
                for l in dirs {
                    for v in dirs {
                        let c = shade(
                            axes,
                            &s,
                            DVec3::ZERO,
                            n,
                            v,
                            &[LightSample {
                                l,
                                c_light: DVec3::splat(1e20),
                            }],
                        );
                        assert!(c.is_finite(), "{axes:?} {s:?} l {l} v {v}: {c}");
                        assert!(c.min_element() >= 0.0, "{axes:?} {s:?} l {l} v {v}: {c}");
                    }
                }
            }
        }
        // A black metal reflects nothing but its Fresnel rise.
        let black = Surface {
            base_color: DVec3::ZERO,
            metallic: 1.0,
            roughness: 0.5,
        };
        let head_on = lit(Axes::GLTF, &black, n, n, n);
        assert_eq!(head_on, DVec3::ZERO);
        // Roughness 0 is roughness MIN_ROUGHNESS.
        let mirror = |r| Surface {
            base_color: DVec3::ONE,
            metallic: 1.0,
            roughness: r,
        };
        assert_eq!(
            lit(Axes::GLTF, &mirror(0.0), n, n, n),
            lit(Axes::GLTF, &mirror(MIN_ROUGHNESS), n, n, n)
        );
    }
}
