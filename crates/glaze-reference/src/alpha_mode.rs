//! Why colours are premultiplied: a blended layer filtered (downsampled,
//! resolved) before it is composited. Filtering premultiplied colour
//! (c·α, α) gives the coverage-weighted layer, and its composite over a
//! uniform backdrop is exact; filtering straight colour (c, α) averages
//! the colours of transparent samples in at full weight — the key colour
//! of a chroma key (a bright fringe), or the zero of an empty sample (a
//! dark one).
//!
//! glaze itself never filters a straight layer (the GPU composites every
//! sample before it resolves); this is the measurement of what would go
//! wrong, for docs/transparency.md.

use glam::DVec3;
use glaze_material::MaterialSet;
use glaze_scene::Scene;
use rayon::prelude::*;

use crate::render::Sampler;
use crate::surface::ReferenceError;
use crate::transparency::column;

/// A scene's blended layers over its background, filtered over `n`×`n`
/// samples a pixel before compositing, both ways.
#[derive(Clone, Debug)]
pub struct FilteredLayer {
    pub width: u32,
    pub height: u32,
    /// The composite of every sample, then filtered: what the pixel shows.
    pub truth: Vec<DVec3>,
    /// The premultiplied layer filtered, then composited.
    pub premultiplied: Vec<DVec3>,
    /// The straight layer filtered, then composited.
    pub straight: Vec<DVec3>,
    /// Pixels where the layer's alpha varies among the samples (its
    /// edges, where filtering matters).
    pub edge: Vec<bool>,
}

/// The layers of `scene` (its opaque objects ignored: the backdrop is the
/// uniform background) filtered by an `n`×`n` box a pixel.
pub fn filtered_layer(
    scene: &Scene,
    materials: &MaterialSet,
    n: u32,
) -> Result<FilteredLayer, ReferenceError> {
    let s = Sampler::new(scene, materials)?;
    let (w, h) = (scene.output.width, scene.output.height);
    let bg = scene.output.background;
    let k = (n * n) as f64;
    type Px = (DVec3, DVec3, DVec3, bool);
    let rows: Result<Vec<Vec<Px>>, ReferenceError> = (0..h)
        .into_par_iter()
        .map(|y| {
            (0..w)
                .map(|x| {
                    let (mut truth, mut premul, mut straight) =
                        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
                    let (mut a_sum, mut a_min, mut a_max) = (0.0, f64::INFINITY, 0.0f64);
                    for j in 0..n {
                        for i in 0..n {
                            let px = x as f64 + (i as f64 + 0.5) / n as f64;
                            let py = y as f64 + (j as f64 + 0.5) / n as f64;
                            let (col, _) = column(&s, px, py)?;
                            // The layers front to back into one (C, A).
                            let (mut c, mut t) = (DVec3::ZERO, 1.0);
                            for l in &col.layers {
                                c += t * l.alpha * l.color;
                                t *= 1.0 - l.alpha;
                            }
                            let a = 1.0 - t;
                            // Its straight colour: C / A; a surface of
                            // alpha 0 keeps its own colour (the key), an
                            // empty sample is cleared to zero.
                            let cs = if a > 0.0 {
                                c / a
                            } else {
                                col.layers.first().map_or(DVec3::ZERO, |l| l.color)
                            };
                            truth += c + (1.0 - a) * bg;
                            premul += c;
                            straight += cs;
                            a_sum += a;
                            a_min = a_min.min(a);
                            a_max = a_max.max(a);
                        }
                    }
                    let a = a_sum / k;
                    Ok((
                        truth / k,
                        premul / k + (1.0 - a) * bg,
                        a * straight / k + (1.0 - a) * bg,
                        a_max > a_min,
                    ))
                })
                .collect()
        })
        .collect();
    let px: Vec<Px> = rows?.into_iter().flatten().collect();
    Ok(FilteredLayer {
        width: w,
        height: h,
        truth: px.iter().map(|p| p.0).collect(),
        premultiplied: px.iter().map(|p| p.1).collect(),
        straight: px.iter().map(|p| p.2).collect(),
        edge: px.iter().map(|p| p.3).collect(),
    })
}
