//! Transparency in the reference: every surface the pixel-centre ray
//! meets, shaded with its alpha; the exact composite (sorted by depth,
//! `over`, in f64) that every method's error is measured against; and each
//! deterministic method's own definition, so that a GPU image is checked
//! against what its method computes.

use glam::DVec3;
use glaze_material::MaterialSet;
use glaze_sampling::coverage;
use glaze_scene::{Blend, Scene, TransparencyMethod, WeightFn};
use rayon::prelude::*;

use crate::render::{ReferenceImage, Sampler};
use crate::surface::{ReferenceError, alpha_at};

/// One blended surface in front of the opaque one.
#[derive(Clone, Copy, Debug)]
pub struct Layer {
    pub object: usize,
    /// Distance along the ray.
    pub t: f64,
    /// Distance from the eye (weighted OIT's z).
    pub z: f64,
    /// Straight colour and alpha.
    pub color: DVec3,
    pub alpha: f64,
    pub additive: bool,
}

/// What a pixel-centre ray sees.
#[derive(Clone, Debug)]
pub struct Column {
    /// The opaque surface's colour, or the background.
    pub opaque: DVec3,
    pub opaque_t: f64,
    /// Blended surfaces nearer than it, nearest first (equal distances in
    /// drawing order).
    pub layers: Vec<Layer>,
}

pub(crate) fn column(
    s: &Sampler<'_>,
    x: f64,
    y: f64,
) -> Result<(Column, Vec<usize>), ReferenceError> {
    let hits = s.tracer.hits(x, y);
    let scene = s.scene;
    let blend = |tri: usize| scene.objects[s.tracer.tris[tri].object].blend;
    let opaque = hits
        .iter()
        .find(|h| blend(h.tri) == Blend::Opaque && s.kept(h))
        .copied();
    let opaque_t = opaque.map_or(f64::INFINITY, |h| h.t);
    let mut layers: Vec<Layer> = Vec::new();
    let mut ids = Vec::new();
    for h in hits
        .iter()
        .filter(|h| blend(h.tri) != Blend::Opaque && h.t < opaque_t)
    {
        let t = &s.tracer.tris[h.tri];
        // A ray through the edge two triangles of one surface share meets
        // both: it is one fragment.
        if layers
            .iter()
            .any(|l| l.object == t.object && (l.t - h.t).abs() <= 1e-9 * h.t.max(1.0))
        {
            continue;
        }
        let b = h.bary;
        let p = t.p[0] * b.x + t.p[1] * b.y + t.p[2] * b.z;
        // An interpreted object's alpha is its variant's own.
        let (color, alpha) = match s.shade_interpreted(h)? {
            Some(ca) => ca,
            None => (
                s.shade(Some(h))?,
                alpha_at(
                    scene,
                    s.materials,
                    t.object,
                    p,
                    crate::texture::Attributes::interpolate(&t.at, b).uv,
                ),
            ),
        };
        layers.push(Layer {
            object: t.object,
            t: h.t,
            z: (p - scene.camera.position).length(),
            color,
            alpha,
            additive: scene.objects[t.object].blend == Blend::Additive,
        });
        ids.push(t.object);
    }
    ids.extend(opaque.map(|h| s.tracer.tris[h.tri].object));
    Ok((
        Column {
            opaque: s.shade(opaque.as_ref())?,
            opaque_t,
            layers,
        },
        ids,
    ))
}

/// Front to back: Σ T·c·α (T the transmittance of the layers before),
/// then T·opaque; an additive layer adds without attenuating.
fn front_to_back<'a>(layers: impl Iterator<Item = &'a Layer>, opaque: DVec3) -> DVec3 {
    let (mut c, mut t) = (DVec3::ZERO, 1.0);
    for l in layers {
        c += t * l.alpha * l.color;
        if !l.additive {
            t *= 1.0 - l.alpha;
        }
    }
    c + t * opaque
}

/// The exact composite: every layer by depth (equal depths: the later
/// drawn in front), `over`.
pub fn exact(col: &Column) -> DVec3 {
    let mut order: Vec<&Layer> = col.layers.iter().collect();
    order.sort_by(|a, b| a.t.total_cmp(&b.t).then(b.object.cmp(&a.object)));
    front_to_back(order.into_iter(), col.opaque)
}

/// Back to front in `order` (object indices): each layer over what is
/// behind it.
fn back_to_front(col: &Column, order: &[usize]) -> DVec3 {
    let mut c = col.opaque;
    for &o in order {
        for l in col.layers.iter().filter(|l| l.object == o) {
            c = if l.additive {
                c + l.alpha * l.color
            } else {
                l.alpha * l.color + (1.0 - l.alpha) * c
            };
        }
    }
    c
}

/// The nearest of the opaque surface and the layers that `keep`.
fn nearest_kept(col: &Column, keep: &dyn Fn(&Layer) -> bool) -> DVec3 {
    // Equal depths: the first drawn wins (the depth test is `less`).
    let mut best: Option<&Layer> = None;
    for l in col.layers.iter().filter(|l| keep(l)) {
        if best.is_none_or(|b| l.t < b.t || (l.t == b.t && l.object < b.object)) {
            best = Some(l);
        }
    }
    best.map_or(col.opaque, |l| l.color)
}

/// McGuire & Bavoil 2013, eq. (7), z the distance from the eye.
pub fn mcguire_bavoil_weight(a: f64, z: f64) -> f64 {
    let (q, r) = (z / 5.0, z / 200.0);
    a * (10.0 / (1e-5 + q * q + r.powi(6))).clamp(1e-2, 3e3)
}

/// Weighted blended transparency with weight function `w`, as the
/// composite pass computes it from the accumulation.
pub fn weighted(col: &Column, w: WeightFn) -> DVec3 {
    let o = col.opaque;
    let premul = |l: &Layer| l.color * l.alpha;
    match w {
        WeightFn::McGuireBavoil => {
            let (mut rgb, mut a, mut reveal) = (DVec3::ZERO, 0.0, 1.0);
            for l in &col.layers {
                let wt = mcguire_bavoil_weight(l.alpha, l.z);
                rgb += premul(l) * wt;
                a += l.alpha * wt;
                reveal *= 1.0 - l.alpha;
            }
            rgb / a.max(1e-5) * (1.0 - reveal) + o * reveal
        }
        WeightFn::Meshkin => {
            let rgb: DVec3 = col.layers.iter().map(premul).sum();
            let a: f64 = col.layers.iter().map(|l| l.alpha).sum();
            rgb + o * (1.0 - a).max(0.0)
        }
        WeightFn::Average => {
            let n = col.layers.len() as f64;
            if n == 0.0 {
                return o;
            }
            let rgb: DVec3 = col.layers.iter().map(premul).sum();
            let a: f64 = col.layers.iter().map(|l| l.alpha).sum();
            let t = (1.0 - a / n).max(0.0).powf(n);
            rgb / a.max(1e-5) * (1.0 - t) + o * t
        }
    }
}

/// A transparency reference image and the truth beside it.
#[derive(Clone, Debug)]
pub struct TransparencyImage {
    /// The scene's method as it defines its result (for alpha to
    /// coverage, whose coverage pattern the device chooses, the exact
    /// composite).
    pub method: ReferenceImage,
    /// The exact composite.
    pub exact: Vec<DVec3>,
    /// Blended layers each pixel's centre ray meets.
    pub depth_complexity: Vec<u32>,
}

/// The scene's transparency method and the exact composite, at pixel
/// centres. A pixel is comparable where the surfaces hit within 0.01 px
/// of its centre are the same.
pub fn render_transparency(
    scene: &Scene,
    materials: &MaterialSet,
) -> Result<TransparencyImage, ReferenceError> {
    render_transparency_with(scene, materials, None)
}

/// As [`render_transparency`], with the objects `programs` holds shaded —
/// colour and alpha — by their interpreted variants.
pub fn render_transparency_with(
    scene: &Scene,
    materials: &MaterialSet,
    programs: Option<&crate::program::Programs>,
) -> Result<TransparencyImage, ReferenceError> {
    let s = Sampler::with_programs(scene, materials, programs)?;
    let (w, h) = (scene.output.width, scene.output.height);
    let sorted = scene.blended_back_to_front();
    let file: Vec<usize> = (0..scene.objects.len())
        .filter(|&i| scene.objects[i].blend != Blend::Opaque)
        .collect();
    let method = scene.output.transparency.method;
    let seeds: Vec<u32> = (0..scene.objects.len() as u32)
        .map(|i| match method {
            TransparencyMethod::Stochastic { seed, .. } => coverage::object_seed(i, seed),
            _ => 0,
        })
        .collect();
    type Px = (DVec3, DVec3, bool, Option<usize>, u32);
    let rows: Result<Vec<Vec<Px>>, ReferenceError> = (0..h)
        .into_par_iter()
        .map(|y| {
            (0..w)
                .map(|x| {
                    let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                    let (col, ids) = column(&s, cx, cy)?;
                    let comparable = [(-0.01, 0.0), (0.01, 0.0), (0.0, -0.01), (0.0, 0.01)]
                        .iter()
                        .map(|(dx, dy)| column(&s, cx + dx, cy + dy).map(|(_, i)| i == ids))
                        .collect::<Result<Vec<bool>, _>>()?
                        .into_iter()
                        .all(|b| b);
                    let value = match method {
                        TransparencyMethod::Sorted | TransparencyMethod::Under => {
                            back_to_front(&col, &sorted)
                        }
                        TransparencyMethod::Unsorted => back_to_front(&col, &file),
                        TransparencyMethod::ScreenDoor => {
                            nearest_kept(&col, &|l| l.alpha > coverage::bayer4(x, y))
                        }
                        TransparencyMethod::Stochastic { samples, .. } => {
                            (0..samples)
                                .map(|f| {
                                    nearest_kept(&col, &|l| {
                                        l.alpha > coverage::stochastic(x, y, f, seeds[l.object])
                                    })
                                })
                                .sum::<DVec3>()
                                / samples as f64
                        }
                        TransparencyMethod::DepthPeeling { layers } => {
                            // Each peel takes the nearest fragment behind
                            // the last: equal depths peel once.
                            let mut peeled: Vec<&Layer> = Vec::new();
                            let mut order: Vec<&Layer> = col.layers.iter().collect();
                            order.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.object.cmp(&b.object)));
                            for l in order {
                                if peeled.len() as u32 == layers {
                                    break;
                                }
                                if peeled.last().is_none_or(|p| l.t > p.t) {
                                    peeled.push(l);
                                }
                            }
                            front_to_back(peeled.into_iter(), col.opaque)
                        }
                        TransparencyMethod::Weighted { weight, .. } => weighted(&col, weight),
                        TransparencyMethod::PerPixelList { max_fragments } => {
                            // Fragments arrive in drawing order; past the
                            // capacity they are dropped.
                            let mut kept: Vec<&Layer> = col.layers.iter().collect();
                            kept.sort_by_key(|l| l.object);
                            kept.truncate(max_fragments as usize);
                            kept.sort_by(|a, b| a.t.total_cmp(&b.t).then(b.object.cmp(&a.object)));
                            front_to_back(kept.into_iter(), col.opaque)
                        }
                        TransparencyMethod::AlphaToCoverage => exact(&col),
                    };
                    Ok((
                        value,
                        exact(&col),
                        comparable,
                        ids.last().copied(),
                        col.layers.len() as u32,
                    ))
                })
                .collect()
        })
        .collect();
    let px: Vec<Px> = rows?.into_iter().flatten().collect();
    Ok(TransparencyImage {
        method: ReferenceImage {
            width: w,
            height: h,
            pixels: px.iter().map(|p| p.0).collect(),
            comparable: px.iter().map(|p| p.2).collect(),
            object: px.iter().map(|p| p.3).collect(),
        },
        exact: px.iter().map(|p| p.1).collect(),
        depth_complexity: px.iter().map(|p| p.4).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(object: usize, t: f64, color: DVec3, alpha: f64) -> Layer {
        Layer {
            object,
            t,
            z: t,
            color,
            alpha,
            additive: false,
        }
    }

    #[test]
    fn red_over_green_over_blue_is_the_known_answer() {
        // Each α = 0.45: (0.45, 0.45·0.55, 0.55²) = (0.45, 0.2475, 0.3025).
        let col = Column {
            opaque: DVec3::new(0.0, 0.0, 1.0),
            opaque_t: 10.0,
            layers: vec![layer(0, 1.0, DVec3::X, 0.45), layer(1, 2.0, DVec3::Y, 0.45)],
        };
        let want = DVec3::new(0.45, 0.2475, 0.3025);
        assert!((exact(&col) - want).abs().max_element() < 1e-12);
        assert!((back_to_front(&col, &[1, 0]) - want).abs().max_element() < 1e-12);
        // Unsorted (green over red) is another answer.
        assert!((back_to_front(&col, &[0, 1]) - want).abs().max_element() > 0.1);
    }

    #[test]
    fn four_quarter_layers_over_grey() {
        // Four layers of α = 0.25 leave (3/4)⁴ of the background.
        let grey = DVec3::splat(0.25);
        let col = Column {
            opaque: DVec3::ONE,
            opaque_t: 10.0,
            layers: (0..4)
                .map(|i| layer(i, 1.0 + i as f64, grey, 0.25))
                .collect(),
        };
        let t = 0.75f64.powi(4);
        let want = DVec3::splat(0.25 * (1.0 - t) + t);
        assert!((exact(&col) - want).abs().max_element() < 1e-12);
    }

    #[test]
    fn zero_and_full_alpha_stay_defined_in_weighted_blending() {
        let col = Column {
            opaque: DVec3::splat(0.5),
            opaque_t: 10.0,
            layers: vec![layer(0, 1.0, DVec3::X, 0.0), layer(1, 2.0, DVec3::Y, 0.0)],
        };
        for w in WeightFn::ALL {
            let c = weighted(&col, w);
            assert!(c.is_finite());
            assert!(
                (c - col.opaque).abs().max_element() < 1e-12,
                "{w:?}: α = 0 adds nothing"
            );
        }
        // α = 1 in front: exact gives the front colour; weighted blends by
        // weight, which is what it measures.
        let opaque_front = Column {
            layers: vec![layer(0, 1.0, DVec3::X, 1.0), layer(1, 2.0, DVec3::Y, 1.0)],
            ..col
        };
        assert_eq!(exact(&opaque_front), DVec3::X);
        let mb = weighted(&opaque_front, WeightFn::McGuireBavoil);
        assert!(mb.x > mb.y && mb.y > 0.0, "{mb}");
    }
}
