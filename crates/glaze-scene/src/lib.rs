//! Scene files: what to draw. A scene names objects (a built-in mesh, a
//! material, a transform, parameter and feature values), lights and a
//! camera. Parsing checks it against the project, so a scene that parses
//! can be drawn; its objects and lights decide which variants exist.
//!
//! All geometry is f64 here; the runtime rounds to f32 for the GPU and the
//! reference renders from these values directly.

// Errors are cold and carry locations and help text.
#![allow(clippy::result_large_err)]

mod antialias;
mod ctx;
mod error;
mod light;
mod mesh;
mod object;
mod parse;
mod shadow;
mod texture;
mod transparency;
mod variants;

use std::collections::BTreeMap;

use glam::{DMat4, DVec3};
use glaze_diag::Loc;

pub use antialias::{antialias_flag_fields, parse_antialias};
pub use ctx::{MAX_COORDINATE, SceneContext};
pub use error::SceneError;
pub use glaze_sampling::{Filter, Pattern};
pub use light::LIGHT_LIMITS;
pub use mesh::{Mesh, MeshKind};
pub use object::check_reach;
pub use parse::{MAX_IMAGE_SIDE, parse_scene};
pub use shadow::{PERSPECTIVE_MAP_HALF_ANGLE, ShadowView, casters_bounds, cube_axis, cube_face};
pub use texture::ObjectTexture;
pub use transparency::{
    AccumFormat, MAX_TRANSPARENCY_LAYERS, Transparency, TransparencyMethod, WeightFn,
    override_antialias,
};

/// Where a scene does its colour arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Workflow {
    /// Light sums in linear values, encoded once for display: correct.
    Linear,
    /// Each light's term encoded before it is summed (the mistake the
    /// seed warns of), so its artefacts can be seen and measured.
    Encoded,
}

#[derive(Clone, Debug)]
pub struct Output {
    pub width: u32,
    pub height: u32,
    /// The display encoding of 8-bit output: a name of library.toml's
    /// `[encodings]` (`srgb`, `gamma`, ...).
    pub encoding: String,
    /// The encoding's parameters from `[output]` fields of the same
    /// names, in the encoding function's order (`gamma`).
    pub encoding_params: Vec<f64>,
    pub workflow: Workflow,
    /// Linear RGB where nothing is drawn.
    pub background: DVec3,
    /// `[output.antialias]`; `None` draws one sample at each pixel centre.
    pub antialias: Option<Antialias>,
    /// `[output.transparency]`: how blended objects are resolved
    /// (default `sorted`; nothing runs without a blended object).
    pub transparency: Transparency,
}

/// A scene's antialiasing (docs/antialiasing.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Antialias {
    pub method: AaMethod,
    /// Where the scene chose it (its `samples` field, else its `method`),
    /// for errors the device finds: an MSAA count it lacks.
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AaMethod {
    /// Every sample of the pattern rendered, held at once, resolved.
    Ssaa(Supersampling),
    /// One frame per sample, summed into an f32 buffer as it is drawn
    /// (the seed's accumulation buffer).
    Accumulation(Supersampling),
    /// The target multisampled at the device's standard positions,
    /// shaded once per pixel at its centre, resolved by a box.
    Msaa { samples: u32 },
    /// A post-process on the one-sample image: luminance edges found and
    /// blended across (FXAA 3.11 quality, Lottes 2009).
    Morphological(Morphological),
}

/// The morphological pass's thresholds, in its perceptual luma
/// (√Y of the linear colour): a pixel is on an edge where the luma range
/// of its cross exceeds `max(threshold, relative × brightest)`;
/// `subpixel` scales the blend of single-pixel features.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Morphological {
    pub threshold: f64,
    pub relative: f64,
    pub subpixel: f64,
}

/// What a supersampling method samples and how it resolves.
#[derive(Clone, Debug, PartialEq)]
pub struct Supersampling {
    pub pattern: glaze_sampling::Pattern,
    pub samples: u32,
    /// `None` for a pattern with its own weights (quincunx).
    pub filter: Option<(glaze_sampling::Filter, f64)>,
    pub seed: u64,
}

impl Supersampling {
    /// The samples and the resolve (checked when the scene parsed).
    pub fn plan(&self) -> glaze_sampling::Plan {
        let set = glaze_sampling::samples(self.pattern, self.samples, self.seed)
            .expect("checked when the scene parsed");
        glaze_sampling::plan(&set, self.filter).expect("checked when the scene parsed")
    }
}

/// A pinhole camera, right-handed look-at.
#[derive(Clone, Debug)]
pub struct Camera {
    pub position: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub fov_y_degrees: f64,
    pub near: f64,
    pub far: f64,
}

impl Camera {
    pub fn view(&self) -> DMat4 {
        DMat4::look_at_rh(self.position, self.target, self.up)
    }

    /// Depth in [0, 1], as wgpu uses.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        DMat4::perspective_rh(self.fov_y_degrees.to_radians(), aspect, self.near, self.far)
    }
}

#[derive(Clone, Debug)]
pub struct Object {
    pub mesh: MeshKind,
    /// With `MeshKind::File`: the file, and its geometry once loaded.
    pub file_mesh: Option<FileMesh>,
    pub material: String,
    /// The material's index among the project's concrete materials (its
    /// variant keys' `material`).
    pub material_index: u32,
    pub material_loc: Loc,
    /// world = translate · Rz · Ry · Rx · scale.
    pub transform: DMat4,
    /// Parameter overrides, checked against the material.
    pub params: BTreeMap<String, Vec<f64>>,
    /// Every texture parameter of the material: its declaration with the
    /// object's overrides.
    pub textures: BTreeMap<String, ObjectTexture>,
    /// One value index per material feature (defaults, pins, overrides).
    pub features: Vec<usize>,
    /// How it is composited: opaque (default), `over` or `additive`.
    pub blend: Blend,
    /// Where the scene wrote `blend`, for errors the method finds.
    pub blend_loc: Option<Loc>,
    /// Premultiplied (default) or straight colour in blending.
    pub alpha_mode: AlphaMode,
    /// Where the scene wrote `alpha_mode`.
    pub alpha_mode_loc: Option<Loc>,
    /// An opaque object's alpha test (glTF's MASK): fragments with alpha
    /// below it are absent.
    pub alpha_cutoff: Option<f64>,
    /// The parameters, textures and features the scene itself set: what
    /// an imported glTF material leaves as they are.
    pub set_in_scene: std::collections::BTreeSet<String>,
    pub loc: Loc,
}

/// The material a glTF mesh's own materials are read into (glTF 2.0's
/// metallic-roughness model), and what a glTF mesh without a `material`
/// is shaded by.
pub const GLTF_MATERIAL: &str = "standard";

/// A mesh from a glTF or GLB file.
#[derive(Clone, Debug)]
pub struct FileMesh {
    /// As the scene wrote it, relative to the scene file `from`.
    pub path: String,
    pub from: glaze_diag::FileId,
    pub loc: Loc,
    /// Filled by the scene loader (glaze-compile's `load_scene`).
    pub mesh: Option<std::sync::Arc<Mesh>>,
}

impl Object {
    /// The object's geometry: a built-in mesh, or its file's once loaded
    /// (empty before: a scene parsed without the loader draws nothing of
    /// it).
    pub fn mesh_data(&self) -> std::sync::Arc<Mesh> {
        match self.file_mesh.as_ref().and_then(|f| f.mesh.clone()) {
            Some(m) => m,
            None => std::sync::Arc::new(Mesh::build(self.mesh)),
        }
    }

    /// Whether it imports its glTF file's materials: a file mesh shaded
    /// by [`GLTF_MATERIAL`].
    pub fn imports_materials(&self) -> bool {
        self.file_mesh.is_some() && self.material == GLTF_MATERIAL
    }

    /// Opaque objects cast shadows; blended ones (a glass, a smoke
    /// layer) do not: a shadow map holds one depth per texel.
    pub fn casts_shadows(&self) -> bool {
        self.blend == Blend::Opaque
    }
}

/// How an object's colour meets what is behind it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Blend {
    /// Drawn first, depth-tested and written; its alpha is ignored.
    Opaque,
    /// Porter–Duff over: c·α + (1 − α)·behind.
    Over,
    /// Added: c·α + behind.
    Additive,
}

impl Blend {
    pub const NAMES: [&'static str; 3] = ["opaque", "over", "additive"];
    pub const ALL: [Self; 3] = [Self::Opaque, Self::Over, Self::Additive];
}

/// How a blended object's colour is carried.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AlphaMode {
    /// (c·α, α): what blending and filtering want.
    Premultiplied,
    /// (c, α), multiplied in the blend: the same in direct compositing,
    /// fringes once a layer is filtered (docs/transparency.md).
    Straight,
}

impl AlphaMode {
    pub const NAMES: [&'static str; 2] = ["premultiplied", "straight"];
    pub const ALL: [Self; 2] = [Self::Premultiplied, Self::Straight];
}

#[derive(Clone, Debug)]
pub struct Light {
    /// Index of the light kind in the library (its slot in a variant key).
    pub kind: usize,
    /// Its configuration (kind × falloff × options): its slot in a key.
    pub slot: usize,
    pub kind_name: String,
    /// The distance falloff, for kinds with one.
    pub falloff: Option<String>,
    /// `(option, value)` for every option of the kind.
    pub options: Vec<(String, String)>,
    /// A sampled evaluation (`None`: the representative point).
    pub evaluation: Option<String>,
    /// Its sample count, from library.toml.
    pub samples: Option<u32>,
    /// Its shadow map and lookup, when it casts shadows.
    pub shadow: Option<Shadow>,
    /// The light struct's fields by name (`color`, `direction`, ...).
    pub values: BTreeMap<String, Vec<f64>>,
    pub loc: Loc,
}

pub use glaze_key::MAX_SHADOWED_LIGHTS;

/// The largest shadow map side a scene may ask for; the runtime also
/// checks it against the adapter's largest 2D texture.
pub const MAX_SHADOW_MAP: u32 = 16384;

/// The widest box a PCF or PCSS lookup filters over: (2·8 + 1)² texels.
pub const MAX_SHADOW_KERNEL: u32 = 8;

/// A light's shadow: `shadows = METHOD` and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Shadow {
    /// The library's shadow method (`hard`, `pcf`, `pcss`).
    pub method: String,
    pub filter: glaze_template::ShadowFilter,
    /// How the kind's map sees the scene (library.toml's `shadow`).
    pub projection: glaze_template::Projection,
    /// The map's side in texels (`shadow_map_size`, default 1024).
    pub map_size: u32,
    /// World units a receiver must lie behind the map's depth to be in
    /// shadow (`shadow_bias`, default 0.01): against acne.
    pub bias: f64,
    /// PCF's k: (2k + 1)² texels (`shadow_kernel`, default 1); PCSS's
    /// largest radius.
    pub kernel: u32,
    /// PCSS: the light's size — a spot's diameter in world units
    /// (`light_size`), a directional light's angular diameter in degrees
    /// (`light_size_degrees`); default 0.1 and 2.
    pub light_size: f64,
}

impl Light {
    pub fn vec3(&self, field: &str) -> DVec3 {
        let v = &self.values[field];
        DVec3::new(v[0], v[1], v[2])
    }

    pub fn scalar(&self, field: &str) -> f64 {
        self.values[field][0]
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub output: Output,
    pub camera: Camera,
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    /// What the loader found that a caller should say: a model's
    /// extension glaze does not read, a texture transform it cannot
    /// honour (glaze-compile's `scene_warnings` adds the objects out of
    /// view).
    pub warnings: Vec<glaze_diag::Diagnostic>,
}

impl Scene {
    /// The blended objects back to front: by the distance of their
    /// centres (the transform's origin) from the eye, far first, equal
    /// distances in file order — the order `sorted` draws them in (`under`
    /// the reverse).
    pub fn blended_back_to_front(&self) -> Vec<usize> {
        let eye = self.camera.position;
        let mut order: Vec<usize> = (0..self.objects.len())
            .filter(|&i| self.objects[i].blend != Blend::Opaque)
            .collect();
        let d = |i: usize| (self.objects[i].transform.w_axis.truncate() - eye).length();
        order.sort_by(|&a, &b| d(b).total_cmp(&d(a)).then(a.cmp(&b)));
        order
    }
}

impl Scene {
    /// Every object of `material` at these feature values, by name (the
    /// other axes and objects as they are): one scene rendered at each of
    /// a material's feature combinations. An axis or value the material
    /// does not have is an error naming it.
    pub fn set_features(
        &mut self,
        material: &glaze_material::Material,
        values: &[(&str, &str)],
    ) -> Result<(), String> {
        let mut set = Vec::with_capacity(values.len());
        for &(axis, value) in values {
            let (i, f) = material
                .feature(axis)
                .ok_or_else(|| format!("`{}` has no feature `{axis}`", material.name))?;
            let v =
                f.values.iter().position(|x| x == value).ok_or_else(|| {
                    format!("`{axis}` of `{}` has no value `{value}`", material.name)
                })?;
            set.push((i, v));
        }
        for o in self
            .objects
            .iter_mut()
            .filter(|o| o.material == material.name)
        {
            for &(i, v) in &set {
                o.features[i] = v;
            }
        }
        Ok(())
    }

    pub fn aspect(&self) -> f64 {
        self.output.width as f64 / self.output.height as f64
    }

    /// `(slot, count)` for each light configuration with lights, in
    /// slot order (`Library::configs`).
    pub fn light_counts(&self) -> Vec<(usize, u32)> {
        let mut counts: std::collections::BTreeMap<usize, u32> = Default::default();
        for l in &self.lights {
            *counts.entry(l.slot).or_default() += 1;
        }
        counts.into_iter().collect()
    }

    /// Objects that lie entirely outside the camera's view (all of their
    /// bounding box beyond one side of the view frustum, e.g. past the far
    /// plane): the image cannot show them, which a caller should say.
    pub fn out_of_view(&self) -> Vec<usize> {
        let view_proj = self.camera.projection(self.aspect()) * self.camera.view();
        let mut out = Vec::new();
        for (i, o) in self.objects.iter().enumerate() {
            let mesh = o.mesh_data();
            let (mut lo, mut hi) = (glam::DVec3::splat(f64::MAX), glam::DVec3::splat(f64::MIN));
            for p in &mesh.positions {
                let p = glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                lo = lo.min(p);
                hi = hi.max(p);
            }
            let m = view_proj * o.transform;
            let corners: Vec<glam::DVec4> = (0..8)
                .map(|c| {
                    let pick = |bit: u32, a: f64, b: f64| if c & (1 << bit) == 0 { a } else { b };
                    m * glam::DVec4::new(
                        pick(0, lo.x, hi.x),
                        pick(1, lo.y, hi.y),
                        pick(2, lo.z, hi.z),
                        1.0,
                    )
                })
                .collect();
            // Outside one plane of the clip volume (depth in [0, w]).
            let planes: [fn(glam::DVec4) -> bool; 6] = [
                |c| c.x < -c.w,
                |c| c.x > c.w,
                |c| c.y < -c.w,
                |c| c.y > c.w,
                |c| c.z < 0.0,
                |c| c.z > c.w,
            ];
            if planes.iter().any(|out| corners.iter().all(|c| out(*c))) {
                out.push(i);
            }
        }
        out
    }

    /// The option value a light uses, its default when not given.
    pub fn option_of<'a>(light: &'a Light, option: &str) -> Option<&'a str> {
        light
            .options
            .iter()
            .find(|(o, _)| o == option)
            .map(|(_, v)| v.as_str())
    }
}
