//! Shadow maps' views: one definition, in f64, for the runtime (which
//! renders and reads the maps) and the reference (which traces them).
//!
//! A shadowed light's map holds, per texel, the depth along the light's
//! axis of the nearest opaque surface through the texel's centre, over
//! `far`. Lights are ordered by configuration slot, then as the scene
//! lists them — the order of the variant's `glaze_shadows` entries.

use glam::{DMat4, DVec3};
use glaze_template::{Axis, Projection};

use crate::Scene;

/// One shadowed light's map.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowView {
    /// Index of the light in `Scene::lights`.
    pub light: usize,
    /// Its layer of the frame's map array and its entry of `glaze_shadows`.
    pub layer: u32,
    pub view: DMat4,
    pub proj: DMat4,
    /// The depth the map's 1 stands for (world units along the axis).
    pub far: f64,
    /// Perspective: the lateral extent per unit depth, 2 tan(fov/2); 0
    /// for an orthographic map.
    pub lateral: f64,
    /// Orthographic: the map's side in world units; 0 for perspective.
    pub extent: f64,
    /// The map's side in texels.
    pub size: u32,
    /// A cube's face (+x, −x, +y, −y, +z, −z: 0..6), for a light with a
    /// cube of maps; `None` for a light with one map.
    pub face: Option<u32>,
}

/// The cube face a direction from a cube's centre falls in: the axis of
/// its largest component (x before y before z on a tie), and its sign —
/// the rule the variants' `glaze_cube_face` applies in f32.
pub fn cube_face(d: DVec3) -> u32 {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        u32::from(d.x < 0.0)
    } else if a.y >= a.z {
        2 + u32::from(d.y < 0.0)
    } else {
        4 + u32::from(d.z < 0.0)
    }
}

/// The axis of cube face `f`.
pub fn cube_axis(f: u32) -> DVec3 {
    let sign = if f.is_multiple_of(2) { 1.0 } else { -1.0 };
    match f / 2 {
        0 => DVec3::X * sign,
        1 => DVec3::Y * sign,
        _ => DVec3::Z * sign,
    }
}

/// The bounding sphere of every opaque object (what casts shadows).
pub fn casters_bounds(scene: &Scene) -> (DVec3, f64) {
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    for o in scene.objects.iter().filter(|o| o.casts_shadows()) {
        let mesh = o.mesh_data();
        for p in &mesh.positions {
            let w = o
                .transform
                .transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    if lo.x > hi.x {
        return (DVec3::ZERO, 1.0);
    }
    let c = (lo + hi) / 2.0;
    (c, ((hi - lo).length() / 2.0).max(1e-3))
}

/// An up vector not parallel to `axis`.
fn up_for(axis: DVec3) -> DVec3 {
    if axis.cross(DVec3::Y).length_squared() > 1e-6 {
        DVec3::Y
    } else {
        DVec3::X
    }
}

/// Half-angles of a perspective map (a spot's cone, an emitter's front)
/// are kept within this range (degrees): a
/// single perspective map cannot cover a hemisphere.
pub const PERSPECTIVE_MAP_HALF_ANGLE: (f64, f64) = (1.0, 80.0);

impl Scene {
    /// The shadowed lights, in the order of their maps.
    pub fn shadowed(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.lights.len())
            .filter(|&i| self.lights[i].shadow.is_some())
            .collect();
        v.sort_by_key(|&i| (self.lights[i].slot, i));
        v
    }

    /// Every shadowed light's map, fitted to the casters' bounds.
    pub fn shadow_views(&self) -> Vec<ShadowView> {
        let shadowed = self.shadowed();
        if shadowed.is_empty() {
            // Every frame asks: a scene without shadows builds no meshes.
            return Vec::new();
        }
        let (c, r) = casters_bounds(self);
        let mut views = Vec::new();
        for i in shadowed {
            let l = &self.lights[i];
            let Some(sh) = l.shadow.as_ref() else {
                continue;
            };
            let layer = views.len() as u32;
            let size = sh.map_size;
            match &sh.projection {
                Projection::Orthographic { axis } => {
                    let dir = l.vec3(axis).normalize_or(DVec3::NEG_Z);
                    let margin = 0.05 * r;
                    let eye = c - dir * (r + margin);
                    let view = DMat4::look_at_rh(eye, c, up_for(dir));
                    let far = 2.0 * (r + margin);
                    views.push(ShadowView {
                        light: i,
                        layer,
                        view,
                        proj: DMat4::orthographic_rh(-r, r, -r, r, 0.0, far),
                        far,
                        lateral: 0.0,
                        extent: 2.0 * r,
                        size,
                        face: None,
                    });
                }
                Projection::Perspective { origin, axis, cone } => {
                    let eye = l.vec3(origin);
                    let dir = match axis {
                        Axis::Field(a) => l.vec3(a),
                        Axis::Cross(a, b) => l.vec3(a).cross(l.vec3(b)),
                    }
                    .normalize_or(DVec3::NEG_Z);
                    // Without a cone: the widest one view covers.
                    let cos = cone.as_ref().map_or(f64::NEG_INFINITY, |f| l.scalar(f));
                    let (lo, hi) = PERSPECTIVE_MAP_HALF_ANGLE;
                    let half = cos
                        .clamp(-1.0, 1.0)
                        .acos()
                        .to_degrees()
                        .clamp(lo, hi)
                        .to_radians();
                    views.push(perspective(i, layer, eye, dir, half, size, c, r, None));
                }
                Projection::Cube { origin } => {
                    let eye = l.vec3(origin);
                    // Each face's map reaches past its 90° by the filter's
                    // kernel and a texel, so that a lookup near an edge
                    // stays inside the face it chose: the central
                    // size − 2m texels span the face.
                    let m = f64::from(sh.kernel + 1);
                    let n = f64::from(size);
                    let t = if n > 2.0 * m { n / (n - 2.0 * m) } else { 1.0 };
                    let half = t.atan();
                    for f in 0..6 {
                        let layer = views.len() as u32;
                        views.push(perspective(
                            i,
                            layer,
                            eye,
                            cube_axis(f),
                            half,
                            size,
                            c,
                            r,
                            Some(f),
                        ));
                    }
                }
            }
        }
        views
    }
}

/// A perspective map from `eye` along `dir` over the half-angle `half`,
/// as deep as the casters' bounds (centre `c`, radius `r`) reach.
#[allow(clippy::too_many_arguments)]
fn perspective(
    light: usize,
    layer: u32,
    eye: DVec3,
    dir: DVec3,
    half: f64,
    size: u32,
    c: DVec3,
    r: f64,
    face: Option<u32>,
) -> ShadowView {
    let far = ((c - eye).length() + r).max(1e-3);
    let near = far * 1e-3;
    ShadowView {
        light,
        layer,
        view: DMat4::look_at_rh(eye, eye + dir, up_for(dir)),
        proj: DMat4::perspective_rh(2.0 * half, 1.0, near, far),
        far,
        lateral: 2.0 * half.tan(),
        extent: 0.0,
        size,
        face,
    }
}
