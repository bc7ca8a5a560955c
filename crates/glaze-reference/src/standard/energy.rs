//! E_ss(μ, roughness), the directional albedo of `standard`'s specular
//! lobe: integrated in f64, written as the template
//! `templates/shading/standard_energy.wgsl` that `multiscatter` reads,
//! read back from it, and looked up as the template looks it up.

use std::f64::consts::PI;

use glam::DVec3;

use super::{MIN_NV, MIN_ROUGHNESS, Visibility, ggx_d, visibility};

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

/// The roughness of row `j` (between rows for a fractional `j`).
fn row_roughness(j: f64) -> f64 {
    MIN_ROUGHNESS + (1.0 - MIN_ROUGHNESS) * j / (ENERGY_SIZE - 1) as f64
}

/// √(n·v) of column `i` (between columns for a fractional `i`).
fn column_x(i: f64) -> f64 {
    i / (ENERGY_SIZE - 1) as f64
}

/// The table's entries, row by roughness (`ENERGY_SIZE`² values).
pub fn energy_table() -> Vec<f64> {
    let mut t = Vec::with_capacity(ENERGY_SIZE * ENERGY_SIZE);
    for j in 0..ENERGY_SIZE {
        let r = row_roughness(j as f64);
        for i in 0..ENERGY_SIZE {
            let x = column_x(i as f64);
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
pub(super) fn shipped() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(shipped_energy_table)
}

/// The committed table's entries, parsed from the template.
pub fn shipped_energy_table() -> Vec<f64> {
    let text = include_str!("../../../../templates/shading/standard_energy.wgsl");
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
    use super::super::{Axes, Surface, white_furnace};
    use super::*;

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

    /// The committed table is the integral it states: every 37th entry
    /// recomputed (at 128 × 512 cells, within 2e-3 of 256 × 1024), and
    /// all 1024 in (0, 1.001].
    #[test]
    fn the_energy_table_is_the_integral_it_states() {
        let t = shipped_energy_table();
        assert_eq!(t.len(), ENERGY_SIZE * ENERGY_SIZE);
        assert!(t.iter().all(|&e| e > 0.0 && e <= 1.001), "{t:?}");
        // The file is what the generator writes for these entries.
        let text = include_str!("../../../../templates/shading/standard_energy.wgsl");
        assert_eq!(text, energy_wgsl(&t), "regenerate: write_the_energy_table");
        for k in (0..t.len()).step_by(37) {
            let (i, j) = (k % ENERGY_SIZE, k / ENERGY_SIZE);
            let r = row_roughness(j as f64);
            let x = column_x(i as f64);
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
    #[ignore = "writes templates/shading/standard_energy.wgsl (release: ~5 s)"]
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
    /// itself. The worst deviation is printed.
    #[test]
    fn multiscatter_brings_the_white_furnace_within_three_percent_of_one() {
        let t = shipped();
        let mut worst: (f64, f64, f64) = (0.0, 0.0, 0.0);
        for j in 0..ENERGY_SIZE - 1 {
            let r = row_roughness(j as f64 + 0.5);
            for i in (0..ENERGY_SIZE - 1).step_by(3) {
                let x = column_x(i as f64 + 0.5);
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
