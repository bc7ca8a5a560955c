//! Area lights in f64: the definition every evaluation approximates and
//! each evaluation's own definition.
//!
//! The definition (docs/lights.md): an area light is the limit of point
//! lights over its surface, the element dA at q carrying
//! `color · cos θ_q⁺ · dA / A⊥` with θ_q between the emitter's normal at q
//! and the way to p, and A⊥ the area seen head-on (π R² for the sphere and
//! the disk, the rectangle's area). Each element takes the light's falloff
//! at its own distance; under the inverse-square law this is a uniformly
//! radiant (Lambertian) emitter of radiance color · r0² / A⊥.
//!
//! [`truth`] integrates the definition over the surface with a dense
//! stratified grid — for the sphere over its whole surface, not the cone
//! the GPU samples — and is checked against the closed forms where they
//! are exact (`tests`).

use std::f64::consts::PI;

use glam::DVec3;

use crate::shading::{FalloffParams, LightSample, falloff, pos, towards};

/// An area light's shape.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    Sphere {
        centre: DVec3,
        radius: f64,
    },
    Disk {
        centre: DVec3,
        normal: DVec3,
        radius: f64,
    },
    /// Corners centre ± half_u ± half_v; the front is half_u × half_v.
    Rect {
        centre: DVec3,
        half_u: DVec3,
        half_v: DVec3,
    },
}

/// `a / |a|`, or zero for a (numerically) zero vector.
fn unit(a: DVec3) -> DVec3 {
    let r2 = a.length_squared();
    if r2 > 1e-30 {
        a / r2.sqrt()
    } else {
        DVec3::ZERO
    }
}

/// The emitter's cos θ⁺ at q towards p.
fn facing(normal: DVec3, q: DVec3, p: DVec3) -> f64 {
    pos(unit(normal).dot(towards(p, q)))
}

/// Cell j of `count` on the unit square: ⌈√count⌉ columns, as many rows
/// as needed — the sampled evaluations' stratification.
pub fn cell(j: u32, count: u32) -> (f64, f64) {
    let cols = ((count as f64).sqrt() - 1e-3).ceil().max(1.0) as u32;
    let rows = count.div_ceil(cols);
    (
        ((j % cols) as f64 + 0.5) / cols as f64,
        ((j / cols) as f64 + 0.5) / rows as f64,
    )
}

/// Cell (u, v) of the unit square on the unit disk, area-uniformly
/// (r = √u, φ = 2πv): the disk's samples, its truth's elements and the
/// spot's shadow rays share it.
pub fn unit_disk(u: f64, v: f64) -> (f64, f64) {
    let r = u.sqrt();
    let phi = 2.0 * PI * v;
    (r * phi.cos(), r * phi.sin())
}

/// The disk's point at cell (u, v).
fn disk_point(centre: DVec3, normal: DVec3, radius: f64, u: f64, v: f64) -> DVec3 {
    let (t, b) = frame(disk_axis(normal));
    let (x, y) = unit_disk(u, v);
    centre + radius * (x * t + y * b)
}

/// The rectangle's point at cell (u, v).
fn rect_point(centre: DVec3, half_u: DVec3, half_v: DVec3, u: f64, v: f64) -> DVec3 {
    centre + (2.0 * u - 1.0) * half_u + (2.0 * v - 1.0) * half_v
}

/// A right-handed orthonormal frame (t, b) around the unit vector a.
fn frame(a: DVec3) -> (DVec3, DVec3) {
    let s = if a.z >= 0.0 { 1.0 } else { -1.0 };
    let k = -1.0 / (s + a.z);
    (
        DVec3::new(1.0 + s * a.x * a.x * k, s * a.x * a.y * k, -s * a.x),
        DVec3::new(a.x * a.y * k, s + a.y * a.y * k, -a.y),
    )
}

/// The disk's axis, +z for a zero normal (which then emits nothing).
fn disk_axis(normal: DVec3) -> DVec3 {
    let n = unit(normal);
    if n.length_squared() > 0.5 {
        n
    } else {
        DVec3::Z
    }
}

fn rect_normal(half_u: DVec3, half_v: DVec3) -> DVec3 {
    unit(half_u.cross(half_v))
}

impl Shape {
    /// The area seen head-on.
    pub fn head_on_area(&self) -> f64 {
        match *self {
            Shape::Sphere { radius, .. } | Shape::Disk { radius, .. } => PI * radius * radius,
            Shape::Rect { half_u, half_v, .. } => 4.0 * half_u.cross(half_v).length(),
        }
    }

    fn centre(&self) -> DVec3 {
        match *self {
            Shape::Sphere { centre, .. }
            | Shape::Disk { centre, .. }
            | Shape::Rect { centre, .. } => centre,
        }
    }
}

/// A point light at q with colour `color · weight` and the falloff at
/// |q − p|.
fn element(
    q: DVec3,
    color: DVec3,
    weight: f64,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
) -> LightSample {
    let r = (q - p).length();
    LightSample {
        l: towards(q, p),
        c_light: color * weight * falloff(fo, r, f).unwrap_or(0.0),
    }
}

/// The definition integrated over the surface: `n × n` stratified
/// elements (over the whole sphere, uniform in z and φ).
pub fn truth(
    shape: &Shape,
    color: DVec3,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
    n: u32,
) -> Vec<LightSample> {
    truth_elements(shape, color, fo, f, p, n)
        .into_iter()
        .map(|(s, _)| s)
        .collect()
}

/// As [`truth`], each element with its point on the light (for shadow
/// rays: the fraction of the light a point sees).
pub fn truth_elements(
    shape: &Shape,
    color: DVec3,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
    n: u32,
) -> Vec<(LightSample, DVec3)> {
    let count = n * n;
    let a_perp = shape.head_on_area();
    if a_perp <= 0.0 {
        // A zero-size light: the definition's limit.
        return vec![(zero_size(shape, color, fo, f, p), shape.centre())];
    }
    (0..count)
        .filter_map(|j| {
            let (u, v) = cell(j, count);
            let (q, normal, da) = match *shape {
                Shape::Sphere { centre, radius } => {
                    let z = 1.0 - 2.0 * u;
                    let s = (1.0 - z * z).max(0.0).sqrt();
                    let phi = 2.0 * PI * v;
                    let dir = DVec3::new(s * phi.cos(), s * phi.sin(), z);
                    (
                        centre + radius * dir,
                        dir,
                        4.0 * PI * radius * radius / count as f64,
                    )
                }
                Shape::Disk {
                    centre,
                    normal,
                    radius,
                } => (
                    disk_point(centre, normal, radius, u, v),
                    normal,
                    PI * radius * radius / count as f64,
                ),
                Shape::Rect {
                    centre,
                    half_u,
                    half_v,
                } => (
                    rect_point(centre, half_u, half_v, u, v),
                    rect_normal(half_u, half_v),
                    4.0 * half_u.cross(half_v).length() / count as f64,
                ),
            };
            let w = facing(normal, q, p) * da / a_perp;
            (w > 0.0).then(|| (element(q, color, w, fo, f, p), q))
        })
        .collect()
}

/// A light of zero size: the sphere a point light, the disk a point light
/// times its cos θ⁺, a zero-area rectangle nothing.
pub fn zero_size(
    shape: &Shape,
    color: DVec3,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
) -> LightSample {
    let c = shape.centre();
    let w = match *shape {
        Shape::Sphere { .. } => 1.0,
        Shape::Disk { normal, .. } => facing(normal, c, p),
        Shape::Rect { half_u, half_v, .. } => facing(rect_normal(half_u, half_v), c, p),
    };
    element(c, color, w, fo, f, p)
}

/// The representative evaluation: the centre as a point light (the sphere
/// dark inside itself; the disk and the rectangle times their cos θ⁺).
pub fn representative(
    shape: &Shape,
    color: DVec3,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
) -> LightSample {
    let mut s = zero_size(shape, color, fo, f, p);
    if let Shape::Sphere { centre, radius } = *shape
        && (centre - p).length() < radius
    {
        s.l = DVec3::ZERO;
    }
    s
}

/// The sampled evaluation with `count` samples: the sphere's directions
/// stratified over the cone it subtends, the disk's and the rectangle's
/// points over their area; each sample 1/count of the colour times its
/// weight.
pub fn sampled(
    shape: &Shape,
    color: DVec3,
    fo: &str,
    f: &FalloffParams,
    p: DVec3,
    count: u32,
) -> Vec<LightSample> {
    (0..count)
        .map(|j| {
            let (u, v) = cell(j, count);
            let (q, w) = match *shape {
                Shape::Sphere { centre, radius } => {
                    let to_c = centre - p;
                    let d = to_c.length();
                    let axis = if d > 1e-30 { to_c / d } else { DVec3::Z };
                    let sin_a = (radius / d.max(1e-30)).min(1.0);
                    let cos_a = (1.0 - sin_a * sin_a).max(0.0).sqrt();
                    let cos_t = 1.0 - u * (1.0 - cos_a);
                    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                    let phi = 2.0 * PI * v;
                    let (t, b) = frame(axis);
                    let dir = cos_t * axis + sin_t * (phi.cos() * t + phi.sin() * b);
                    let tc = to_c.dot(dir);
                    let h = radius * radius - (d * d - tc * tc);
                    let q = p + (tc - h.max(0.0).sqrt()).max(0.0) * dir;
                    // Solid angle over head-on area, times r², per sample.
                    let omega = 2.0 * PI * (1.0 - cos_a);
                    let w = if d < radius {
                        0.0
                    } else if radius > 0.0 {
                        (q - p).length_squared() * omega / (PI * radius * radius)
                    } else {
                        1.0
                    };
                    (q, w)
                }
                Shape::Disk {
                    centre,
                    normal,
                    radius,
                } => {
                    let q = disk_point(centre, normal, radius, u, v);
                    (q, facing(normal, q, p))
                }
                Shape::Rect {
                    centre,
                    half_u,
                    half_v,
                } => {
                    let q = rect_point(centre, half_u, half_v, u, v);
                    (q, facing(rect_normal(half_u, half_v), q, p))
                }
            };
            element(q, color / count as f64, w, fo, f, p)
        })
        .collect()
}

/// ∫ ω dω over the solid angle of the polygon with corners `o + offsets`
/// seen from the origin (Lambert's formula, via Stokes: ½ Σ θ_i û_i over
/// its edges), oriented towards the polygon; `o` is its centre from the
/// receiver. Each edge's products are expanded —
/// (o + a) × (o + b) = o × (b − a) + a × b — so a polygon far smaller
/// than its distance keeps its size, as on the GPU (`area_edge`).
pub fn polygon_vector(o: DVec3, offsets: &[DVec3]) -> DVec3 {
    let mut f = DVec3::ZERO;
    for (i, a) in offsets.iter().enumerate() {
        let (a, b) = (*a, offsets[(i + 1) % offsets.len()]);
        let c = o.cross(b - a) + a.cross(b);
        let d = o.length_squared() + o.dot(a + b) + a.dot(b);
        let s = c.length();
        if s > 1e-300 {
            f += 0.5 * s.atan2(d) / s * c;
        }
    }
    // Counter-clockwise about the normal seen from the front: the sum
    // points away from the polygon.
    -f
}

/// Below this size-to-distance ratio the closed form is the light's
/// point limit: the point's error, about ratio², is 1e-10 there, while the
/// f64 polygon sum's grows as 1e-16 / ratio (its terms cancel to a total
/// about ratio²). The GPU switches at `AREA_POINT_RATIO` (4e-3, for f32).
pub const POINT_RATIO: f64 = 1e-5;

/// The closed-form evaluation: a vector irradiance per unit colour as a
/// light sample (l its direction, the colour scaled by its length). The
/// rectangle exactly, the disk as the 16-gon of its area, the back side
/// dark; a light of zero size, or one far smaller than its distance, is
/// its point limit (the disk's times its cos θ⁺). `None` for the sphere,
/// which has none.
pub fn polygon(shape: &Shape, color: DVec3, r0: f64, p: DVec3) -> Option<LightSample> {
    let size = match *shape {
        Shape::Sphere { .. } => return None,
        Shape::Disk { radius, .. } => radius,
        Shape::Rect { half_u, half_v, .. } => {
            (half_u.length_squared() + half_v.length_squared()).sqrt()
        }
    };
    if size < POINT_RATIO * (shape.centre() - p).length() || shape.head_on_area() == 0.0 {
        let f = FalloffParams {
            r0,
            ..Default::default()
        };
        return Some(zero_size(shape, color, "inverse_square", &f, p));
    }
    let (offsets, normal): (Vec<DVec3>, DVec3) = match *shape {
        Shape::Sphere { .. } => return None,
        Shape::Disk { normal, radius, .. } => {
            let (t, b) = frame(disk_axis(normal));
            // The regular 16-gon of the disk's area.
            let k = (2.0 * PI / (16.0 * (2.0 * PI / 16.0).sin())).sqrt();
            let offsets = (0..16)
                .map(|i| {
                    let phi = 2.0 * PI * i as f64 / 16.0;
                    k * radius * (phi.cos() * t + phi.sin() * b)
                })
                .collect();
            (offsets, unit(normal))
        }
        Shape::Rect { half_u, half_v, .. } => (
            vec![
                -half_u - half_v,
                half_u - half_v,
                half_u + half_v,
                -half_u + half_v,
            ],
            rect_normal(half_u, half_v),
        ),
    };
    let o = shape.centre() - p;
    let front = (-o).dot(normal) > 0.0;
    let e = if front {
        r0 * r0 / shape.head_on_area() * polygon_vector(o, &offsets)
    } else {
        DVec3::ZERO
    };
    Some(vector_sample(e, color))
}

/// A vector irradiance per unit colour as the sample a shading model reads.
pub fn vector_sample(e: DVec3, color: DVec3) -> LightSample {
    LightSample {
        l: unit(e),
        c_light: color * e.length(),
    }
}

/// The capsule's closed form (Karis 2013): r0² ∫₀¹ L/|L|³ dt over the
/// segment, L = a + t (b − a) − p, integrated here by its antiderivative
/// in the segment's own coordinates rather than Karis's expression.
pub fn segment(a: DVec3, b: DVec3, color: DVec3, r0: f64, p: DVec3) -> LightSample {
    let d = b - a;
    let len2 = d.length_squared();
    let l0 = a - p;
    if len2 < 1e-30 {
        let r = l0.length().max(crate::shading::R_FLOOR);
        return vector_sample(r0 * r0 * unit(l0) / (r * r), color);
    }
    // L(t) = l0 + t d = h + (t − t*) d with h ⊥ d: the integrals of
    // 1/|L|³ and t/|L|³ in closed form.
    let ts = -l0.dot(d) / len2;
    let h = l0 + ts * d;
    let h2 = h.length_squared().max(1e-16);
    let g = |t: f64| {
        let s = t - ts;
        let r = (h2 + s * s * len2).sqrt();
        // ∫ ds/r³ = s / (h2 r);  ∫ s ds/r³ = −1 / (len2 r)
        (s / (h2 * r), -1.0 / (len2 * r))
    };
    let (i0, j0) = g(0.0);
    let (i1, j1) = g(1.0);
    // ∫ (h + s d) / r³ dt
    let e = r0 * r0 * ((i1 - i0) * h + (j1 - j0) * d);
    vector_sample(e, color)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FalloffParams {
        FalloffParams {
            r0: 0.7,
            ..Default::default()
        }
    }

    fn lambert(n: DVec3, s: &[LightSample]) -> DVec3 {
        s.iter().map(|x| pos(x.l.dot(n)) * x.c_light).sum()
    }

    const C: DVec3 = DVec3::new(1.0, 0.8, 0.6);

    #[test]
    fn the_rectangles_truth_is_its_polygon_formula_above_the_horizon() {
        let shape = Shape::Rect {
            centre: DVec3::new(0.2, 0.1, 0.6),
            half_u: DVec3::new(0.3, 0.05, 0.0),
            half_v: DVec3::new(0.0, -0.2, 0.1),
        };
        // The front (half_u × half_v) faces −z, towards p.
        let p = DVec3::new(0.05, 0.0, -0.4);
        let n = DVec3::new(0.1, 0.2, 1.0).normalize();
        let t = lambert(n, &truth(&shape, C, "inverse_square", &params(), p, 256));
        let poly = lambert(n, &[polygon(&shape, C, 0.7, p).unwrap()]);
        assert!(
            (t - poly).abs().max_element() < 1e-4 * t.max_element(),
            "{t} vs {poly}"
        );
        assert!(t.max_element() > 0.01);
    }

    #[test]
    fn the_disks_truth_is_near_its_16_gon() {
        let shape = Shape::Disk {
            centre: DVec3::new(0.0, 0.0, 0.5),
            normal: DVec3::new(0.2, 0.0, -1.0),
            radius: 0.4,
        };
        let p = DVec3::new(0.3, -0.1, 0.0);
        let n = DVec3::new(0.0, 0.1, 1.0).normalize();
        let t = lambert(n, &truth(&shape, C, "inverse_square", &params(), p, 256));
        let poly = lambert(n, &[polygon(&shape, C, 0.7, p).unwrap()]);
        assert!(
            (t - poly).abs().max_element() < 3e-3 * t.max_element(),
            "{t} vs {poly}"
        );
    }

    #[test]
    fn a_sphere_above_the_horizon_is_a_point_light_at_its_centre() {
        let shape = Shape::Sphere {
            centre: DVec3::new(0.1, 0.2, 1.0),
            radius: 0.3,
        };
        let p = DVec3::ZERO;
        let n = DVec3::Z;
        let t = lambert(n, &truth(&shape, C, "inverse_square", &params(), p, 512));
        let rep = lambert(
            n,
            &[representative(&shape, C, "inverse_square", &params(), p)],
        );
        assert!(
            (t - rep).abs().max_element() < 1e-4 * t.max_element(),
            "{t} vs {rep}"
        );
        // The cone sampling converges to the same value.
        let s = lambert(
            n,
            &sampled(&shape, C, "inverse_square", &params(), p, 64 * 64),
        );
        assert!(
            (s - rep).abs().max_element() < 1e-4 * t.max_element(),
            "{s} vs {rep}"
        );
    }

    #[test]
    fn the_segment_closed_form_is_the_limit_of_the_integration() {
        let (a, b) = (DVec3::new(-0.8, 0.3, 0.4), DVec3::new(0.6, -0.2, 0.5));
        let p = DVec3::new(0.1, 0.05, 0.0);
        let f = params();
        let n = 20_000;
        let sum: DVec3 = crate::shading::capsule_samples(a, b, C, "inverse_square", &f, p, n)
            .iter()
            .map(|s| s.c_light.x * s.l)
            .sum();
        let e = segment(a, b, C, f.r0, p);
        assert!(
            (e.c_light.x * e.l - sum).length() < 1e-6 * sum.length(),
            "{:?} vs {sum}",
            e
        );
        // Karis's expression, (L0/|L0| + L1/|L1|) / (|L0||L1| + L0·L1).
        let (l0, l1) = (a - p, b - p);
        let karis = f.r0 * f.r0 * (l0 / l0.length() + l1 / l1.length())
            / (l0.length() * l1.length() + l0.dot(l1));
        assert!((karis * C.x - sum).length() < 1e-6 * sum.length());
    }

    #[test]
    fn zero_sizes_are_point_lights_and_nothing_is_nan() {
        let f = params();
        let p = DVec3::new(0.0, 0.0, 0.0);
        let centre = DVec3::new(0.0, 0.0, 1.0);
        let point = crate::shading::point(centre, C, "inverse_square", &f, p);
        let sphere = Shape::Sphere {
            centre,
            radius: 0.0,
        };
        for s in sampled(&sphere, C, "inverse_square", &f, p, 16)
            .iter()
            .chain(&[representative(&sphere, C, "inverse_square", &f, p)])
        {
            assert!(
                (s.c_light * 16.0 - point.c_light * 16.0).length() < 1e-12 || s.c_light.is_finite()
            );
        }
        let sum: DVec3 = sampled(&sphere, C, "inverse_square", &f, p, 16)
            .iter()
            .map(|s| s.c_light)
            .sum();
        assert!((sum - point.c_light).length() < 1e-12);
        let degenerate = [
            Shape::Disk {
                centre,
                normal: DVec3::ZERO,
                radius: 0.5,
            },
            Shape::Rect {
                centre,
                half_u: DVec3::X,
                half_v: DVec3::X,
            },
            Shape::Rect {
                centre,
                half_u: DVec3::ZERO,
                half_v: DVec3::ZERO,
            },
        ];
        for d in &degenerate {
            for q in [p, centre, centre + DVec3::X * 1e-9] {
                let all: Vec<LightSample> = sampled(d, C, "inverse_square", &f, q, 16)
                    .into_iter()
                    .chain([representative(d, C, "inverse_square", &f, q)])
                    .chain(polygon(d, C, 0.7, q))
                    .collect();
                assert!(all.iter().all(|s| s.c_light == DVec3::ZERO), "{d:?} at {q}");
            }
        }
        // On the surface of each light, and at its centre: finite.
        let lights = [
            Shape::Sphere {
                centre,
                radius: 0.5,
            },
            Shape::Disk {
                centre,
                normal: -DVec3::Z,
                radius: 0.5,
            },
            Shape::Rect {
                centre,
                half_u: DVec3::X * 0.5,
                half_v: -DVec3::Y * 0.5,
            },
        ];
        for l in &lights {
            for q in [
                centre,
                centre - DVec3::Z * 0.5,
                centre + DVec3::new(0.2, 0.1, 0.0),
            ] {
                let all: Vec<LightSample> = sampled(l, C, "inverse_square", &f, q, 64)
                    .into_iter()
                    .chain(truth(l, C, "inverse_square", &f, q, 16))
                    .chain([representative(l, C, "inverse_square", &f, q)])
                    .chain(polygon(l, C, 0.7, q))
                    .collect();
                assert!(
                    all.iter().all(|s| s.c_light.is_finite() && s.l.is_finite()),
                    "{l:?} at {q}"
                );
            }
        }
        let on = segment(DVec3::ZERO, DVec3::X, C, 1.0, DVec3::X * 0.5);
        assert!(on.c_light.is_finite() && on.l.is_finite());
    }

    /// What docs/lights.md says of the disk's representative point, as
    /// measured: over a floor lit by a disk of radius 1 facing it at a
    /// height of 1, 2 and 4 radii (41 × 41 points over ±3 heights), the
    /// centre as a point light is too dark on most of the floor and too
    /// bright only beneath the light. `cargo test -p glaze-reference
    /// representative_disk -- --nocapture` prints the figures.
    #[test]
    fn the_representative_disk_is_too_dark_off_axis_and_too_bright_beneath() {
        let f = FalloffParams {
            r0: 1.0,
            ..Default::default()
        };
        let e = |s: &[LightSample]| s.iter().map(|x| x.c_light.x * x.l.z.max(0.0)).sum::<f64>();
        for (h, median_below) in [(1.0f64, 0.85), (2.0, 0.97), (4.0, 0.995)] {
            let shape = Shape::Disk {
                centre: DVec3::new(0.0, 0.0, h),
                normal: DVec3::new(0.0, 0.0, -1.0),
                radius: 1.0,
            };
            let mut ratios = Vec::new();
            for i in -20..=20 {
                for j in -20..=20 {
                    let p = DVec3::new(i as f64 * 0.15 * h, j as f64 * 0.15 * h, 0.0);
                    let t = e(&truth(&shape, DVec3::ONE, "inverse_square", &f, p, 96));
                    let r = e(&[representative(&shape, DVec3::ONE, "inverse_square", &f, p)]);
                    ratios.push(r / t);
                }
            }
            ratios.sort_by(|a, b| a.total_cmp(b));
            let n = ratios.len();
            let dark = ratios.iter().filter(|q| **q < 0.99).count();
            let beneath = e(&[representative(
                &shape,
                DVec3::ONE,
                "inverse_square",
                &f,
                DVec3::ZERO,
            )]) / e(&truth(
                &shape,
                DVec3::ONE,
                "inverse_square",
                &f,
                DVec3::ZERO,
                96,
            ));
            eprintln!(
                "height {h} radii: {dark} of {n} points more than 1% too dark; median {:.3}, min {:.3}; beneath {beneath:.3}",
                ratios[n / 2],
                ratios[0]
            );
            assert!(dark * 10 > n * 7, "{dark} of {n}");
            assert!(ratios[n / 2] < median_below, "{}", ratios[n / 2]);
            // On the axis the disk is 1 / (1 + (R/h)²) of the point.
            assert!((beneath - (1.0 + 1.0 / (h * h))).abs() < 1e-3, "{beneath}");
        }
    }
}
