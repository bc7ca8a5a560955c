//! The reference renderer: one f64 ray per sample through the same
//! triangles the GPU draws, with the position and normal interpolated
//! barycentrically, shaded by the f64 formulas. A *frame* samples every
//! pixel at the same fractional position, as the runtime's jittered
//! frames do.

use glam::DVec3;
use glaze_material::MaterialSet;
use glaze_scene::Scene;
use rayon::prelude::*;

use crate::program::Programs;
use crate::surface::{KNOWN, ReferenceError, shade_hit, stage_of};
use crate::trace::{Hit, Tracer};

/// A reference image: linear RGB per pixel, row 0 at the top, and which
/// pixels are safe to compare (not on a silhouette — or, for flat
/// shading, a triangle edge — where coverage by the rasteriser and by the
/// ray may differ).
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    pub comparable: Vec<bool>,
    /// Index of the object seen at each pixel, if any.
    pub object: Vec<Option<usize>>,
}

impl ReferenceImage {
    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.pixels[(y * self.width + x) as usize]
    }
}

/// One sample of the scene.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sampled {
    pub color: DVec3,
    /// What the sample sees: the object, and the triangle where a flat
    /// object's triangles differ.
    pub id: Option<(usize, usize)>,
    /// Nothing else is within 0.01 px of it.
    pub comparable: bool,
}

/// The scene's tracer with the scene and materials, to sample anywhere.
pub(crate) struct Sampler<'a> {
    pub scene: &'a Scene,
    pub materials: &'a MaterialSet,
    pub tracer: Tracer,
    /// Objects shaded by their variant's interpreted code.
    pub programs: Option<&'a Programs>,
}

impl<'a> Sampler<'a> {
    pub fn new(scene: &'a Scene, materials: &'a MaterialSet) -> Result<Self, ReferenceError> {
        Self::with_programs(scene, materials, None)
    }

    pub fn with_programs(
        scene: &'a Scene,
        materials: &'a MaterialSet,
        programs: Option<&'a Programs>,
    ) -> Result<Self, ReferenceError> {
        for (i, o) in scene.objects.iter().enumerate() {
            let interpreted = programs.is_some_and(|p| p.get(i).is_some());
            if !interpreted && !KNOWN.contains(&o.material.as_str()) {
                return Err(ReferenceError::NoFormula(o.material.clone()));
            }
        }
        Ok(Self {
            scene,
            materials,
            tracer: Tracer::new(scene),
            programs,
        })
    }

    /// The identity of a hit: flat shading gives each triangle its own
    /// colour, so for it an edge between two triangles counts like a
    /// silhouette.
    pub fn id(&self, hit: Option<&Hit>) -> Option<(usize, usize)> {
        hit.map(|h| {
            let o = self.tracer.tris[h.tri].object;
            if stage_of(self.scene, self.materials, o).0 == "flat" {
                (o, h.tri)
            } else {
                (o, 0)
            }
        })
    }

    /// Whether a hit is there: not cut away by its object's alpha test
    /// (glTF's MASK: absent where alpha < the cutoff, alpha read at the
    /// hit's uv as the generated shader reads it).
    pub fn kept(&self, h: &Hit) -> bool {
        let t = &self.tracer.tris[h.tri];
        let Some(cutoff) = self.scene.objects[t.object].alpha_cutoff else {
            return true;
        };
        // An interpreted object's alpha is its variant's (a shading it
        // cannot do is said when the hit is shaded).
        if let Ok(Some((_, alpha))) = self.shade_interpreted(h) {
            return alpha >= cutoff;
        }
        let b = h.bary;
        let p = t.p[0] * b.x + t.p[1] * b.y + t.p[2] * b.z;
        let uv = crate::texture::Attributes::interpolate(&t.at, b).uv;
        crate::surface::alpha_at(self.scene, self.materials, t.object, p, uv) >= cutoff
    }

    /// The nearest hit at (x, y) that its alpha test keeps.
    pub fn visible(&self, x: f64, y: f64) -> Option<Hit> {
        if self.scene.objects.iter().all(|o| o.alpha_cutoff.is_none()) {
            return self.tracer.trace(x, y);
        }
        self.tracer.hits(x, y).into_iter().find(|h| self.kept(h))
    }

    /// An interpreted object's colour and alpha at `hit` (`None`: the
    /// object has a hand formula).
    pub fn shade_interpreted(&self, h: &Hit) -> Result<Option<(DVec3, f64)>, ReferenceError> {
        let t = &self.tracer.tris[h.tri];
        match self.programs.and_then(|p| Some((p, p.get(t.object)?))) {
            Some((all, p)) => p
                .shade(all.precision, self.scene, t, h.bary)
                .map(|s| Some((s.color, s.alpha))),
            None => Ok(None),
        }
    }

    pub fn shade(&self, hit: Option<&Hit>) -> Result<DVec3, ReferenceError> {
        match hit {
            Some(h) => {
                let t = &self.tracer.tris[h.tri];
                match self.programs.and_then(|p| Some((p, p.get(t.object)?))) {
                    Some((all, p)) => p
                        .shade(all.precision, self.scene, t, h.bary)
                        .map(|s| s.color),
                    None => shade_hit(self.scene, self.materials, &self.tracer, h),
                }
            }
            None => Ok(self.scene.output.background),
        }
    }

    /// What covers image position (x, y), its identity, and whether
    /// nothing else lies within 0.01 px (checked when `check` is set).
    pub fn coverage(
        &self,
        x: f64,
        y: f64,
        check: bool,
    ) -> (Option<Hit>, Option<(usize, usize)>, bool) {
        let hit = self.visible(x, y);
        let id = self.id(hit.as_ref());
        let comparable = !check
            || [(-0.01, 0.0), (0.01, 0.0), (0.0, -0.01), (0.0, 0.01)]
                .iter()
                .all(|(dx, dy)| self.id(self.visible(x + dx, y + dy).as_ref()) == id);
        (hit, id, comparable)
    }

    /// The sample at image position (x, y), checked for comparability
    /// when `check` is set.
    pub fn sample(&self, x: f64, y: f64, check: bool) -> Result<Sampled, ReferenceError> {
        let (hit, id, comparable) = self.coverage(x, y, check);
        Ok(Sampled {
            color: self.shade(hit.as_ref())?,
            id,
            comparable,
        })
    }

    /// Every pixel sampled at `k + offset` (a frame).
    pub fn frame(&self, offset: (f64, f64)) -> Result<Vec<Sampled>, ReferenceError> {
        let (w, h) = (self.scene.output.width, self.scene.output.height);
        let rows: Result<Vec<Vec<Sampled>>, _> = (0..h)
            .into_par_iter()
            .map(|y| {
                (0..w)
                    .map(|x| self.sample(x as f64 + offset.0, y as f64 + offset.1, true))
                    .collect()
            })
            .collect();
        Ok(rows?.into_iter().flatten().collect())
    }

    pub fn image(&self, frame: &[Sampled]) -> ReferenceImage {
        ReferenceImage {
            width: self.scene.output.width,
            height: self.scene.output.height,
            pixels: frame.iter().map(|s| s.color).collect(),
            comparable: frame.iter().map(|s| s.comparable).collect(),
            object: frame.iter().map(|s| s.id.map(|i| i.0)).collect(),
        }
    }
}

/// As [`render`], with the objects `programs` holds shaded by their
/// variant's own code, interpreted (any material, formula or not).
pub fn render_with(
    scene: &Scene,
    materials: &MaterialSet,
    programs: &Programs,
) -> Result<ReferenceImage, ReferenceError> {
    let s = Sampler::with_programs(scene, materials, Some(programs))?;
    let frame = s.frame((0.5, 0.5))?;
    Ok(s.image(&frame))
}

/// Renders `scene` at pixel centres: one sample a pixel, whatever its
/// `[output.antialias]` says (`render_antialiased` follows it).
pub fn render(scene: &Scene, materials: &MaterialSet) -> Result<ReferenceImage, ReferenceError> {
    render_frame(scene, materials, (0.5, 0.5))
}

/// Renders `scene` at pixel centres with every shadowed light's
/// visibility from shadow rays — `n` × `n` over the light's size (1: one
/// ray to its centre) — instead of its shadow map: the truth the shadow
/// methods are measured against.
pub fn render_shadow_truth(
    scene: &Scene,
    materials: &MaterialSet,
    n: u32,
) -> Result<ReferenceImage, ReferenceError> {
    let mut s = Sampler::new(scene, materials)?;
    s.tracer.shadows = crate::shadow::traced_truth(scene, n);
    let frame = s.frame((0.5, 0.5))?;
    Ok(s.image(&frame))
}

/// Renders the frame whose pixel `k` holds the shade at image position
/// `k + offset` (offset from the pixel's top-left corner, in [0, 1)²).
pub fn render_frame(
    scene: &Scene,
    materials: &MaterialSet,
    offset: (f64, f64),
) -> Result<ReferenceImage, ReferenceError> {
    let s = Sampler::new(scene, materials)?;
    let frame = s.frame(offset)?;
    Ok(s.image(&frame))
}
