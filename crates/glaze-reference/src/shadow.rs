//! Shadows in f64: each shadow method's own definition — its map traced
//! texel by texel (one ray through each texel's centre, the nearest
//! opaque surface's depth along the light's axis over `far`, rounded to
//! f32 as the GPU stores it) and the same lookups the variant makes — and
//! the truth they approximate, by shadow rays: one to a point light's
//! position or along a directional light, or the fraction of many rays
//! that reach a light of the size PCSS assumes.

use glam::{DMat4, DVec3, DVec4};
use glaze_scene::{Scene, ShadowView};
use glaze_template::ShadowFilter;

/// The opaque objects' triangles in world space, with a bounding sphere
/// per object so that most rays test few triangles.
pub struct Occluders {
    objects: Vec<(DVec3, f64, Vec<[DVec3; 3]>)>,
}

impl Occluders {
    pub fn new(scene: &Scene) -> Self {
        let objects = scene
            .objects
            .iter()
            .filter(|o| o.casts_shadows())
            .map(|o| {
                let mesh = o.mesh_data();
                // The GPU's f32 matrix.
                let model = o.transform.as_mat4().as_dmat4();
                let tris: Vec<[DVec3; 3]> = mesh
                    .triangles()
                    .map(|t| t.map(|i| model.transform_point3(mesh.position(i))))
                    .collect();
                let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
                for t in &tris {
                    for p in t {
                        lo = lo.min(*p);
                        hi = hi.max(*p);
                    }
                }
                ((lo + hi) / 2.0, (hi - lo).length() / 2.0 + 1e-9, tris)
            })
            .collect();
        Self { objects }
    }

    /// The nearest hit along `dir` (unit) from `orig` within (`t_min`,
    /// `t_max`), either face.
    pub fn nearest(&self, orig: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        for (c, r, tris) in &self.objects {
            // Ray against the bounding sphere.
            let oc = orig - *c;
            let b = oc.dot(dir);
            let disc = b * b - (oc.length_squared() - r * r);
            if disc < 0.0 || -b + disc.sqrt() < t_min {
                continue;
            }
            for t in tris {
                if let Some(d) = hit(orig, dir, t)
                    && d > t_min
                    && d < t_max
                    && best.is_none_or(|b| d < b)
                {
                    best = Some(d);
                }
            }
        }
        best
    }

    /// Whether anything lies between `orig` and `orig + dir · t_max`.
    pub fn blocked(&self, orig: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> bool {
        self.nearest(orig, dir, t_min, t_max).is_some()
    }
}

/// Möller–Trumbore, both faces.
fn hit(orig: DVec3, dir: DVec3, t: &[DVec3; 3]) -> Option<f64> {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = orig - t[0];
    let u = s.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

/// One light's map: `size`² depths over `far` (f32-rounded), row 0 at the
/// top.
pub struct Map {
    pub view: ShadowView,
    pub depth: Vec<f32>,
}

/// The ray through the centre of texel (x, y) of a view.
fn texel_ray(v: &ShadowView, x: u32, y: u32) -> (DVec3, DVec3) {
    let inv: DMat4 = (v.proj * v.view).inverse();
    let n = v.size as f64;
    let ndc_x = (x as f64 + 0.5) / n * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f64 + 0.5) / n * 2.0;
    let a = inv * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
    let b = inv * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
    let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
    (a, (b - a).normalize())
}

impl Map {
    /// Traces every texel of the view (rows in parallel).
    pub fn trace(view: &ShadowView, occ: &Occluders) -> Self {
        use rayon::prelude::*;
        let n = view.size;
        let depth: Vec<f32> = (0..n)
            .into_par_iter()
            .flat_map_iter(|y| {
                (0..n).map(move |x| {
                    let (o, d) = texel_ray(view, x, y);
                    match occ.nearest(o, d, 0.0, f64::INFINITY) {
                        Some(t) => {
                            let p = o + d * t;
                            let z = -(view.view.transform_point3(p)).z;
                            ((z / view.far).clamp(0.0, 1.0)) as f32
                        }
                        None => 1.0,
                    }
                })
            })
            .collect();
        Self {
            view: view.clone(),
            depth,
        }
    }

    /// The map's depth at texel t (clamped to the map), world units.
    fn at(&self, x: i64, y: i64) -> f64 {
        let n = self.view.size as i64;
        let (x, y) = (x.clamp(0, n - 1), y.clamp(0, n - 1));
        self.depth[(y * n + x) as usize] as f64 * self.view.far
    }

    /// Where p falls: its texel and depth along the axis, or `None`
    /// outside the map (lit).
    fn locate(&self, p: DVec3) -> Option<(i64, i64, f64)> {
        let v = self.view.view * DVec4::new(p.x, p.y, p.z, 1.0);
        let c = self.view.proj * v;
        if c.w <= 0.0 || -v.z <= 0.0 {
            return None;
        }
        let u = c.x / c.w * 0.5 + 0.5;
        let w = 0.5 - c.y / c.w * 0.5;
        if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&w) {
            return None;
        }
        let n = self.view.size as f64;
        Some(((u * n).floor() as i64, (w * n).floor() as i64, -v.z))
    }

    fn test(&self, x: i64, y: i64, d: f64, bias: f64) -> f64 {
        if d - bias <= self.at(x, y) { 1.0 } else { 0.0 }
    }

    fn boxed(&self, x: i64, y: i64, d: f64, bias: f64, k: i64) -> f64 {
        let mut sum = 0.0;
        for dy in -k..=k {
            for dx in -k..=k {
                sum += self.test(x + dx, y + dy, d, bias);
            }
        }
        let n = (2 * k + 1) as f64;
        sum / (n * n)
    }

    /// The method's visibility of p: 1 lit, 0 in shadow.
    pub fn visibility(&self, scene: &Scene, p: DVec3) -> f64 {
        let sh = scene.lights[self.view.light]
            .shadow
            .as_ref()
            .expect("a map is of a shadowed light");
        let Some((x, y, d)) = self.locate(p) else {
            return 1.0;
        };
        let k = sh.kernel as i64;
        match sh.filter {
            ShadowFilter::Nearest => self.test(x, y, d, sh.bias),
            ShadowFilter::Box => self.boxed(x, y, d, sh.bias, k),
            ShadowFilter::Pcss => {
                let (mut n, mut sum) = (0.0, 0.0);
                for dy in -k..=k {
                    for dx in -k..=k {
                        let m = self.at(x + dx, y + dy);
                        if d - sh.bias > m {
                            n += 1.0;
                            sum += m;
                        }
                    }
                }
                if n == 0.0 {
                    return 1.0;
                }
                let zb = sum / n;
                let v = &self.view;
                let perspective = v.lateral > 0.0;
                let size = light_size(scene, v);
                let width = size * (d - zb) / if perspective { zb.max(1e-6) } else { 1.0 };
                let texel = (v.lateral * d + v.extent) / v.size as f64;
                let r = (0.5 * width / texel.max(1e-30))
                    .round()
                    .clamp(0.0, k as f64);
                self.boxed(x, y, d, sh.bias, r as i64)
            }
        }
    }
}

/// PCSS's light size in the units its formula takes: a spot's diameter,
/// a directional light's 2 tan(θ/2).
pub fn light_size(scene: &Scene, v: &ShadowView) -> f64 {
    let sh = scene.lights[v.light].shadow.as_ref().expect("shadowed");
    if v.lateral > 0.0 {
        sh.light_size
    } else {
        2.0 * (sh.light_size.to_radians() / 2.0).tan()
    }
}

/// A scene's shadow maps, traced once.
pub struct Shadows {
    pub maps: Vec<Map>,
    pub occluders: Occluders,
    /// Visibility by shadow rays instead of the maps (the truth).
    pub traced: Option<u32>,
}

impl Shadows {
    /// `None` when no light casts shadows.
    pub fn of(scene: &Scene) -> Option<Self> {
        let views = scene.shadow_views();
        if views.is_empty() {
            return None;
        }
        let occluders = Occluders::new(scene);
        let maps = views.iter().map(|v| Map::trace(v, &occluders)).collect();
        Some(Self {
            maps,
            occluders,
            traced: None,
        })
    }

    /// The truth: shadow rays, `n` × `n` over a light of the size PCSS
    /// assumes (`n` = 1: one ray to its centre, the hard shadow's truth).
    pub fn traced(scene: &Scene, n: u32) -> Option<Self> {
        let views = scene.shadow_views();
        if views.is_empty() {
            return None;
        }
        let occluders = Occluders::new(scene);
        Some(Self {
            maps: views
                .into_iter()
                .map(|view| Map {
                    view,
                    depth: Vec::new(),
                })
                .collect(),
            occluders,
            traced: Some(n.max(1)),
        })
    }

    /// The visibility of light `li` from p (1 for an unshadowed light).
    pub fn visibility(&self, scene: &Scene, li: usize, p: DVec3, normal: DVec3) -> f64 {
        let Some(first) = self.maps.iter().find(|m| m.view.light == li) else {
            return 1.0;
        };
        // A cube: the face p is seen in from the light (the rule the
        // variants apply).
        let m = match first.view.face {
            None => first,
            Some(_) => {
                let eye = first.view.view.inverse().w_axis.truncate();
                let face = glaze_scene::cube_face(p - eye);
                self.maps
                    .iter()
                    .find(|m| m.view.light == li && m.view.face == Some(face))
                    .unwrap_or(first)
            }
        };
        match self.traced {
            None => m.visibility(scene, p),
            Some(n) => self.ray_fraction(scene, m, p, normal, n),
        }
    }

    /// The fraction of n × n rays from p (lifted off its surface by a
    /// hair) that reach the light: a spot's disk of diameter
    /// `light_size` facing its axis, a directional light's cone of
    /// angular diameter `light_size_degrees`.
    fn ray_fraction(&self, scene: &Scene, m: &Map, p: DVec3, normal: DVec3, n: u32) -> f64 {
        let v = &m.view;
        let l = &scene.lights[v.light];
        let sh = l.shadow.as_ref().expect("shadowed");
        let eps = 1e-5 * (1.0 + p.length());
        let orig = p + normal * eps;
        // The light's frame: its axis (the way light travels) and two
        // perpendiculars, from the view matrix.
        let inv = v.view.inverse();
        let (right, up, back) = (
            inv.x_axis.truncate(),
            inv.y_axis.truncate(),
            inv.z_axis.truncate(),
        );
        let eye = inv.w_axis.truncate();
        let count = n * n;
        let mut reach = 0u32;
        for j in 0..count {
            let (a, b) = if n == 1 {
                (0.0, 0.0)
            } else {
                // Equal-area polar cells over the unit disk.
                let (u, w) = crate::area::cell(j, count);
                crate::area::unit_disk(u, w)
            };
            let (dir, dist) = if v.lateral > 0.0 {
                let q = eye + (right * a + up * b) * (sh.light_size / 2.0);
                let d = q - orig;
                (d.normalize_or_zero(), d.length())
            } else {
                let t = (sh.light_size.to_radians() / 2.0).tan();
                ((back + (right * a + up * b) * t).normalize(), f64::INFINITY)
            };
            if dist > 0.0 && !self.occluders.blocked(orig, dir, eps, dist - eps) {
                reach += 1;
            }
        }
        reach as f64 / count as f64
    }
}

/// The scene's shadows as the truth sees them: every shadowed light's
/// visibility by `n` × `n` shadow rays (1: the hard shadow's one ray).
pub fn traced_truth(scene: &Scene, n: u32) -> Option<Shadows> {
    Shadows::traced(scene, n)
}
