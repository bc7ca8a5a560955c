//! Antialiasing in the reference: every method evaluated at exactly the
//! sample positions the runtime's method uses (so a GPU image can be
//! checked against it), and the ground truth — the box-filtered integral
//! of each pixel — that each method's error is measured against.

use glam::DVec3;
use glaze_material::MaterialSet;
use glaze_sampling::Plan;
use glaze_scene::{AaMethod, Scene};
use rayon::prelude::*;

use crate::morphological::morphological;
use crate::render::{ReferenceImage, Sampled, Sampler};
use crate::surface::ReferenceError;

/// The scene as its `[output.antialias]` renders it, at the method's own
/// sample positions. A pixel is comparable when every sample it resolves
/// is; for the morphological pass, when its 3×3 neighbourhood of the
/// one-sample image is (the pass reads further along edges: compare it
/// on the GPU's own one-sample image with [`morphological`] instead).
pub fn render_antialiased(
    scene: &Scene,
    materials: &MaterialSet,
) -> Result<ReferenceImage, ReferenceError> {
    let s = Sampler::new(scene, materials)?;
    let Some(aa) = &scene.output.antialias else {
        let frame = s.frame((0.5, 0.5))?;
        return Ok(s.image(&frame));
    };
    match &aa.method {
        AaMethod::Ssaa(ss) | AaMethod::Accumulation(ss) => supersampled(&s, &ss.plan()),
        AaMethod::Msaa { samples } => msaa(&s, *samples),
        AaMethod::Morphological(m) => {
            let one = s.image(&s.frame((0.5, 0.5))?);
            let (w, h) = (one.width as i32, one.height as i32);
            let pixels = morphological(one.width, one.height, &one.pixels, m);
            let comparable = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| {
                    (-1..=1).all(|dy| {
                        (-1..=1).all(|dx| {
                            let (px, py) = ((x + dx).clamp(0, w - 1), (y + dy).clamp(0, h - 1));
                            one.comparable[(py * w + px) as usize]
                        })
                    })
                })
                .collect();
            Ok(ReferenceImage {
                pixels,
                comparable,
                ..one
            })
        }
    }
}

/// A resolved pixel: its colour, whether it is comparable (or an edge),
/// the object it shows.
type Px = (DVec3, bool, Option<usize>);

/// Every frame of the plan sampled, resolved through its taps.
fn supersampled(s: &Sampler<'_>, plan: &Plan) -> Result<ReferenceImage, ReferenceError> {
    let (w, h) = (s.scene.output.width, s.scene.output.height);
    let frames: Vec<Vec<Sampled>> = plan
        .frames
        .iter()
        .map(|&f| s.frame(f))
        .collect::<Result<_, _>>()?;
    let at = |f: u32, x: u32, y: u32| &frames[f as usize][(y * w + x) as usize];
    let mut img = ReferenceImage {
        width: w,
        height: h,
        pixels: Vec::with_capacity((w * h) as usize),
        comparable: Vec::with_capacity((w * h) as usize),
        object: Vec::with_capacity((w * h) as usize),
    };
    for y in 0..h {
        for x in 0..w {
            let c = plan.resolve(w, h, x, y, &mut |f, sx, sy| at(f, sx, sy).color.to_array());
            img.pixels.push(DVec3::from_array(c));
            let mut ok = true;
            plan.resolve(w, h, x, y, &mut |f, sx, sy| {
                ok &= at(f, sx, sy).comparable;
                [0.0; 3]
            });
            img.comparable.push(ok);
            img.object.push(at(0, x, y).id.map(|i| i.0));
        }
    }
    Ok(img)
}

/// A multisampled target resolved by a box over the pixel's own
/// samples: coverage and depth at the standard positions, each covering
/// triangle shaded once, at the pixel centre (its attributes extrapolated
/// there when the centre lies outside it, as rasterisers interpolate
/// without `centroid`).
fn msaa(s: &Sampler<'_>, count: u32) -> Result<ReferenceImage, ReferenceError> {
    let positions = glaze_sampling::msaa_positions(count)
        .ok_or_else(|| ReferenceError::NoFormula(format!("MSAA with {count} samples")))?;
    let (w, h) = (s.scene.output.width, s.scene.output.height);
    let rows: Result<Vec<Vec<Px>>, ReferenceError> = (0..h)
        .into_par_iter()
        .map(|y| {
            (0..w)
                .map(|x| {
                    let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                    let mut shaded: Vec<(usize, DVec3)> = Vec::new();
                    let mut sum = DVec3::ZERO;
                    let mut ok = true;
                    let mut first = None;
                    for (i, &(ox, oy)) in positions.iter().enumerate() {
                        let (hit, id, comparable) = s.coverage(cx + ox, cy + oy, true);
                        ok &= comparable;
                        if i == 0 {
                            first = id.map(|i| i.0);
                        }
                        sum += match hit {
                            None => s.scene.output.background,
                            Some(hit) => match shaded.iter().find(|(t, _)| *t == hit.tri) {
                                Some((_, c)) => *c,
                                None => {
                                    let at_centre =
                                        s.tracer.on_plane(hit.tri, cx, cy).unwrap_or(hit);
                                    let c = s.shade(Some(&at_centre))?;
                                    shaded.push((hit.tri, c));
                                    c
                                }
                            },
                        };
                    }
                    Ok((sum / count as f64, ok, first))
                })
                .collect()
        })
        .collect();
    let px: Vec<_> = rows?.into_iter().flatten().collect();
    Ok(ReferenceImage {
        width: w,
        height: h,
        pixels: px.iter().map(|p| p.0).collect(),
        comparable: px.iter().map(|p| p.1).collect(),
        object: px.iter().map(|p| p.2).collect(),
    })
}

/// The ground truth of a scene: each pixel's box-filtered integral,
/// estimated with `n` × `n` stratified samples (one uniform point per
/// stratum, the same points for every run).
#[derive(Clone, Debug)]
pub struct Truth {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    /// Pixels whose samples see more than one surface (or a surface and
    /// the background): the edge pixels.
    pub edge: Vec<bool>,
    /// The object most of a pixel's samples see.
    pub object: Vec<Option<usize>>,
    pub samples_per_pixel: u32,
}

/// One uniform number in [0, 1) from a pixel, a stratum and an axis.
fn hash01(x: u32, y: u32, k: u32) -> f64 {
    let mut z = (x as u64) << 40 ^ (y as u64) << 20 ^ k as u64;
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

pub fn truth(scene: &Scene, materials: &MaterialSet, n: u32) -> Result<Truth, ReferenceError> {
    truth_with(scene, materials, n, None)
}

/// As [`truth`], with the objects `programs` holds shaded by their
/// interpreted variants (any material's box-filtered truth).
pub fn truth_with(
    scene: &Scene,
    materials: &MaterialSet,
    n: u32,
    programs: Option<&crate::program::Programs>,
) -> Result<Truth, ReferenceError> {
    let s = Sampler::with_programs(scene, materials, programs)?;
    let (w, h) = (scene.output.width, scene.output.height);
    let rows: Result<Vec<Vec<Px>>, ReferenceError> = (0..h)
        .into_par_iter()
        .map(|y| {
            (0..w)
                .map(|x| {
                    let mut sum = DVec3::ZERO;
                    let mut ids: Vec<(Option<(usize, usize)>, u32)> = Vec::new();
                    for j in 0..n {
                        for i in 0..n {
                            let k = 2 * (j * n + i);
                            let sx = x as f64 + (i as f64 + hash01(x, y, k)) / n as f64;
                            let sy = y as f64 + (j as f64 + hash01(x, y, k + 1)) / n as f64;
                            let sample = s.sample(sx, sy, false)?;
                            sum += sample.color;
                            match ids.iter_mut().find(|(id, _)| *id == sample.id) {
                                Some((_, c)) => *c += 1,
                                None => ids.push((sample.id, 1)),
                            }
                        }
                    }
                    let most = ids
                        .iter()
                        .max_by_key(|(_, c)| *c)
                        .and_then(|(id, _)| id.map(|i| i.0));
                    Ok((sum / (n * n) as f64, ids.len() > 1, most))
                })
                .collect()
        })
        .collect();
    let px: Vec<_> = rows?.into_iter().flatten().collect();
    Ok(Truth {
        width: w,
        height: h,
        pixels: px.iter().map(|p| p.0).collect(),
        edge: px.iter().map(|p| p.1).collect(),
        object: px.iter().map(|p| p.2).collect(),
        samples_per_pixel: n * n,
    })
}
