//! glTF 2.0's metallic-roughness BRDF in f64, written from the
//! specification's Appendix B and the papers each alternative comes from
//! (not from the template, whose D is rearranged against cancellation):
//! `materials/standard.toml`'s formula and its feature axes, and the
//! integrals that check them (GGX's normalisation, the white furnace).

use std::f64::consts::PI;

use glam::DVec3;

use crate::shading::{LightSample, pos};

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
        let e = energy_lookup(shipped_energy(), nv, rough);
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

/// E_ss(μ, roughness): the directional albedo of the specular lobe alone
/// with F = 1 and the height-correlated visibility — what a white metal
/// returns in the white furnace, single scattering only. Integrated over
/// half vectors (dω_l = 4 (v·h) dω_h) by the midpoint rule on `n` × `4n`
/// cells of (ψ, φ) with tan θ_h = α tan ψ: the cells crowd the lobe's
/// peak at its own width α and still reach the horizon, so every
/// roughness is resolved alike.
pub fn single_scatter_albedo(nv: f64, roughness: f64, n: usize) -> f64 {
    let rough = roughness.clamp(MIN_ROUGHNESS, 1.0);
    let a = rough * rough;
    let nv = nv.clamp(MIN_NV, 1.0);
    let v = DVec3::new((1.0 - nv * nv).sqrt(), 0.0, nv);
    let (dpsi, dphi) = (PI / 2.0 / n as f64, 2.0 * PI / (4 * n) as f64);
    let mut e = 0.0;
    for i in 0..n {
        let psi = (i as f64 + 0.5) * dpsi;
        let t = psi.tan();
        let theta = (a * t).atan();
        // dθ/dψ of θ = atan(α tan ψ).
        let jac = a * (1.0 + t * t) / (1.0 + a * a * t * t);
        let (st, ct) = theta.sin_cos();
        for j in 0..4 * n {
            let phi = (j as f64 + 0.5) * dphi;
            let h = DVec3::new(st * phi.cos(), st * phi.sin(), ct);
            let vh = v.dot(h);
            let l = 2.0 * vh * h - v;
            if l.z <= 0.0 || vh <= 0.0 {
                continue;
            }
            let vis = visibility(Visibility::SmithHeightCorrelated, l.z, nv, 0.0, a);
            let f = vis * ggx_d(ct, a) * l.z * 4.0 * vh;
            e += f * st * jac * dpsi * dphi;
        }
    }
    e
}

/// The table `multiscatter` reads: E_ss at `ENERGY_SIZE` values of √μ
/// (0 to 1, μ = n·v) by `ENERGY_SIZE` roughnesses (MIN_ROUGHNESS to 1),
/// row by roughness.
pub const ENERGY_SIZE: usize = 32;

/// The table's entries, row by roughness (`ENERGY_SIZE`² values).
pub fn energy_table() -> Vec<f64> {
    let mut t = Vec::with_capacity(ENERGY_SIZE * ENERGY_SIZE);
    for j in 0..ENERGY_SIZE {
        let r = MIN_ROUGHNESS + (1.0 - MIN_ROUGHNESS) * j as f64 / (ENERGY_SIZE - 1) as f64;
        for i in 0..ENERGY_SIZE {
            let x = i as f64 / (ENERGY_SIZE - 1) as f64;
            t.push(single_scatter_albedo(x * x, r, 256));
        }
    }
    t
}

/// `templates/shading/standard_energy.wgsl`: the table as WGSL, each
/// entry at f32's nine significant digits (regenerate with `cargo test
/// --release -p glaze-reference -- --ignored write_the_energy_table`).
pub fn energy_wgsl(table: &[f64]) -> String {
    let mut s = String::from(
        "// E_ss(μ, roughness) of `standard`'s specular lobe: GGX with the\n\
         // height-correlated Smith visibility and F = 1, integrated in f64 by\n\
         // glaze-reference (`standard::single_scatter_albedo`, 256 × 1024\n\
         // cells). Row j is roughness 0.03 + 0.97 j / 31, column i is\n\
         // n·v = (i / 31)². Generated: `cargo test --release -p glaze-reference\n\
         // -- --ignored write_the_energy_table`; a test checks entries against\n\
         // the integral.\n",
    );
    s.push_str(&format!(
        "const STANDARD_ENERGY: array<f32, {}> = array<f32, {}>(\n",
        table.len(),
        table.len()
    ));
    for row in table.chunks(ENERGY_SIZE) {
        let cells: Vec<String> = row.iter().map(|e| format!("{:.9}", *e as f32)).collect();
        s.push_str("    ");
        s.push_str(&cells.join(", "));
        s.push_str(",\n");
    }
    s.push_str(");\n");
    s.push_str(ENERGY_FUNCTIONS);
    s
}

/// The template functions that read the table, written with it (a
/// template sees only its own file's declarations): the lookup, and the
/// compensation `standard`'s `ms` node calls.
const ENERGY_FUNCTIONS: &str = r#"
// E_ss(n·v, roughness), bilinear in (√(n·v), roughness), n·v taken as at
// least 1e-4 and roughness as at least 0.03, as standard.wgsl does.
fn standard_single_scatter(nv: f32, rough: f32) -> f32 {
    let x = sqrt(clamp(nv, 1e-4, 1.0)) * 31.0;
    let y = (clamp(rough, 0.03, 1.0) - 0.03) / 0.97 * 31.0;
    let i = min(u32(x), 30u);
    let j = min(u32(y), 30u);
    let fx = x - f32(i);
    let fy = y - f32(j);
    // One value of the table, indexed four times: a backend that copies
    // a constant array into memory before indexing it copies it once.
    let e = STANDARD_ENERGY;
    let top = mix(e[j * 32u + i], e[j * 32u + i + 1u], fx);
    let bottom = mix(e[(j + 1u) * 32u + i], e[(j + 1u) * 32u + i + 1u], fx);
    return mix(top, bottom, fy);
}

// Energy compensation for multiple scattering (Fdez-Agüera 2019; Turquin
// 2019, as Filament applies it): the specular lobe scaled by
// 1 + F0 (1 / E_ss(n·v) − 1), F0 = mix(0.04, c, metallic), so a white
// metal returns E_ss · (1 / E_ss) = 1 in the white furnace.
fn standard_multiscatter(n: vec3<f32>, v: vec3<f32>, rough: f32, base_color: vec3<f32>, metallic: f32) -> vec3<f32> {
    let e = standard_single_scatter(max(dot(n, v), 1e-4), rough);
    let f0 = mix(vec3<f32>(0.04), base_color, vec3<f32>(metallic));
    return vec3<f32>(1.0) + f0 * (1.0 / e - 1.0);
}
"#;

/// E_ss from the table, bilinear in (√(n·v), roughness) as the template
/// reads it: the value `multiscatter` divides by.
pub fn energy_lookup(table: &[f64], nv: f64, roughness: f64) -> f64 {
    let last = (ENERGY_SIZE - 1) as f64;
    let x = nv.clamp(MIN_NV, 1.0).sqrt() * last;
    let y = (roughness.clamp(MIN_ROUGHNESS, 1.0) - MIN_ROUGHNESS) / (1.0 - MIN_ROUGHNESS) * last;
    let (i, j) = (
        (x.floor() as usize).min(ENERGY_SIZE - 2),
        (y.floor() as usize).min(ENERGY_SIZE - 2),
    );
    let (fx, fy) = (x - i as f64, y - j as f64);
    let at = |i: usize, j: usize| table[j * ENERGY_SIZE + i];
    let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
    let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// The committed table, parsed once.
fn shipped_energy() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(shipped_energy_table)
}

/// The committed table's entries, parsed from the template.
pub fn shipped_energy_table() -> Vec<f64> {
    let text = include_str!("../../../templates/shading/standard_energy.wgsl");
    let body = text
        .split("array<f32, 1024>(")
        .nth(1)
        .and_then(|b| b.split(");").next())
        .unwrap_or("");
    body.split([',', ')'])
        .filter_map(|t| t.trim().parse::<f64>().ok())
        .collect()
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

    /// The GGX-drawn integral of E_ss agrees with the plain (θ, φ)
    /// quadrature of the furnace where that resolves the lobe, and with
    /// the closed form 1 − ln 2 at roughness 1, n·v = 1.
    #[test]
    fn the_single_scatter_albedo_is_the_furnace_of_a_white_metal() {
        let e = single_scatter_albedo(1.0, 1.0, 256);
        assert!((e - (1.0 - 2f64.ln())).abs() < 1e-4, "{e}");
        let white_metal = Surface {
            base_color: DVec3::ONE,
            metallic: 1.0,
            roughness: 0.5,
        };
        for nv in [0.2, 0.5, 0.9] {
            let furnace = white_furnace(Axes::GLTF, &white_metal, nv, 400).x;
            let drawn = single_scatter_albedo(nv, 0.5, 256);
            assert!((furnace - drawn).abs() < 2e-3, "{nv}: {furnace} vs {drawn}");
        }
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

    /// The committed table is the integral it states: every 37th entry
    /// recomputed (at 128 × 512 cells, within 2e-3 of 256 × 1024), and
    /// all 1024 in (0, 1.001].
    #[test]
    fn the_energy_table_is_the_integral_it_states() {
        let t = shipped_energy_table();
        assert_eq!(t.len(), ENERGY_SIZE * ENERGY_SIZE);
        assert!(t.iter().all(|&e| e > 0.0 && e <= 1.001), "{t:?}");
        // The file is what the generator writes for these entries.
        let text = include_str!("../../../templates/shading/standard_energy.wgsl");
        assert_eq!(text, energy_wgsl(&t), "regenerate: write_the_energy_table");
        for k in (0..t.len()).step_by(37) {
            let (i, j) = (k % ENERGY_SIZE, k / ENERGY_SIZE);
            let r = MIN_ROUGHNESS + (1.0 - MIN_ROUGHNESS) * j as f64 / (ENERGY_SIZE - 1) as f64;
            let x = i as f64 / (ENERGY_SIZE - 1) as f64;
            let e = single_scatter_albedo(x * x, r, 128);
            assert!(
                (e - t[k]).abs() < 2e-3,
                "entry {k} (n·v {}, roughness {r}): {} vs {e}",
                x * x,
                t[k]
            );
        }
    }

    #[test]
    #[ignore = "writes templates/shading/standard_energy.wgsl (release: ~1 min)"]
    fn write_the_energy_table() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../templates/shading/standard_energy.wgsl"
        );
        std::fs::write(path, energy_wgsl(&energy_table())).unwrap();
    }

    /// `multiscatter` brings a white metal's white furnace within 3 % of
    /// 1 at every roughness and view angle: measured between the table's
    /// entries (where bilinear reading is worst), against the integral
    /// itself. Returns the worst deviation, printed.
    #[test]
    fn multiscatter_brings_the_white_furnace_within_three_percent_of_one() {
        let t = shipped_energy();
        let mut worst: (f64, f64, f64) = (0.0, 0.0, 0.0);
        for j in 0..ENERGY_SIZE - 1 {
            let r =
                MIN_ROUGHNESS + (1.0 - MIN_ROUGHNESS) * (j as f64 + 0.5) / (ENERGY_SIZE - 1) as f64;
            for i in (0..ENERGY_SIZE - 1).step_by(3) {
                let x = (i as f64 + 0.5) / (ENERGY_SIZE - 1) as f64;
                let nv = (x * x).max(MIN_NV);
                // A white metal: F = 1, so the compensated furnace is
                // E_ss(nv) / E_table(nv).
                let furnace = single_scatter_albedo(nv, r, 96) / energy_lookup(t, nv, r);
                if (furnace - 1.0).abs() > worst.0.abs() {
                    worst = (furnace - 1.0, nv, r);
                }
            }
        }
        eprintln!(
            "worst: {:+.4} at n·v {:.4}, roughness {:.3}",
            worst.0, worst.1, worst.2
        );
        assert!(worst.0.abs() < 0.03, "{worst:?}");
    }
}
