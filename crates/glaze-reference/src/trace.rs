//! Rays through the scene's triangles: the same triangles the GPU draws
//! (one-sided, nearest hit), binned in screen space so that many rays per
//! pixel (the box-filtered truth) stay affordable.

use glam::{DMat3, DMat4, DVec3, DVec4};
use glaze_scene::Scene;

pub struct Tri {
    pub p: [DVec3; 3],
    pub n: [DVec3; 3],
    /// uv and the world tangent at each vertex.
    pub at: [crate::texture::Attributes; 3],
    pub object: usize,
}

/// The nearest front face along a ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    pub t: f64,
    pub bary: DVec3,
    pub tri: usize,
}

/// x / |x|, or zero for a zero x, scaled by its largest component first
/// (as the shaders define it), so tiny and huge vectors keep their
/// direction.
pub fn unit(x: DVec3) -> DVec3 {
    let m = x.abs().max_element();
    if m > 0.0 {
        (x / m).normalize()
    } else {
        DVec3::ZERO
    }
}

fn world_triangles(scene: &Scene) -> Vec<Tri> {
    let mut tris = Vec::new();
    for (oi, o) in scene.objects.iter().enumerate() {
        let mesh = o.mesh_data();
        // The GPU receives f32 matrices: round them as it does.
        let model = o.transform.as_mat4().as_dmat4();
        let normal_m = DMat3::from_mat4(o.transform.inverse().transpose())
            .as_mat3()
            .as_dmat3();
        for [a, b, c] in mesh.triangles() {
            let p = [a, b, c].map(|i| model.transform_point3(mesh.position(i)));
            let n = [a, b, c].map(|i| unit(normal_m * mesh.normal(i)));
            // A tangent lies in the surface: it transforms by `model`.
            let at = [a, b, c].map(|i| {
                let t = mesh.tangent(i);
                crate::texture::Attributes {
                    uv: mesh.uv(i),
                    tangent: unit(model.transform_vector3(DVec3::new(t[0], t[1], t[2])))
                        .extend(t[3]),
                }
            });
            tris.push(Tri {
                p,
                n,
                at,
                object: oi,
            });
        }
    }
    tris
}

/// Möller–Trumbore, front faces only (counter-clockwise seen by the ray):
/// the distance and the barycentric coordinates, which lie outside [0, 1]
/// when `inside` is false and the ray meets the plane beside the triangle.
fn intersect(orig: DVec3, dir: DVec3, t: &Tri, inside: bool) -> Option<(f64, DVec3)> {
    let e1 = t.p[1] - t.p[0];
    let e2 = t.p[2] - t.p[0];
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    // det = −dir·(e1 × e2): positive when the counter-clockwise face
    // looks back at the ray.
    if det <= 1e-300 {
        return None; // back face or edge-on: culled, as on the GPU
    }
    let inv = 1.0 / det;
    let tv = orig - t.p[0];
    let u = tv.dot(pv) * inv;
    let qv = tv.cross(e1);
    let v = dir.dot(qv) * inv;
    let dist = e2.dot(qv) * inv;
    if (inside && (u < 0.0 || v < 0.0 || u + v > 1.0)) || dist <= 0.0 || !dist.is_finite() {
        return None;
    }
    Some((dist, DVec3::new(1.0 - u - v, u, v)))
}

/// Screen cells of this many pixels a side hold the triangles that may
/// cover them.
const CELL: f64 = 4.0;

pub(crate) struct Tracer {
    pub tris: Vec<Tri>,
    /// The scene's shadow maps (or traced shadows), when a light casts them.
    pub shadows: Option<crate::shadow::Shadows>,
    inv: DMat4,
    width: f64,
    height: f64,
    cols: usize,
    cells: Vec<Vec<u32>>,
}

impl Tracer {
    pub fn new(scene: &Scene) -> Self {
        let (w, h) = (scene.output.width as f64, scene.output.height as f64);
        let view_proj: DMat4 = scene.camera.projection(scene.aspect()) * scene.camera.view();
        let tris = world_triangles(scene);
        let cols = (w / CELL).ceil() as usize;
        let rows = (h / CELL).ceil() as usize;
        let mut cells = vec![Vec::new(); cols * rows];
        for (i, t) in tris.iter().enumerate() {
            // The triangle's image-space bounds; a triangle reaching
            // behind the eye may cover anything.
            let mut lo = DVec3::splat(f64::INFINITY);
            let mut hi = DVec3::splat(f64::NEG_INFINITY);
            let mut all = false;
            for p in t.p {
                let c = view_proj * DVec4::new(p.x, p.y, p.z, 1.0);
                if c.w <= 1e-9 {
                    all = true;
                    break;
                }
                let img = DVec3::new(
                    (c.x / c.w + 1.0) * 0.5 * w,
                    (1.0 - c.y / c.w) * 0.5 * h,
                    0.0,
                );
                lo = lo.min(img);
                hi = hi.max(img);
            }
            // A margin of a pixel: rays a hair outside still test it.
            let (x0, x1, y0, y1) = if all {
                (0, cols - 1, 0, rows - 1)
            } else {
                let cell = |v: f64, n: usize| ((v / CELL).floor().max(0.0) as usize).min(n - 1);
                if hi.x < -1.0 || hi.y < -1.0 || lo.x > w + 1.0 || lo.y > h + 1.0 {
                    continue;
                }
                (
                    cell(lo.x - 1.0, cols),
                    cell(hi.x + 1.0, cols),
                    cell(lo.y - 1.0, rows),
                    cell(hi.y + 1.0, rows),
                )
            };
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    cells[cy * cols + cx].push(i as u32);
                }
            }
        }
        Self {
            tris,
            shadows: crate::shadow::Shadows::of(scene),
            inv: view_proj.inverse(),
            width: w,
            height: h,
            cols,
            cells,
        }
    }

    /// The ray through image position (x, y) (pixels, y down).
    pub fn ray(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        let ndc_x = 2.0 * x / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * y / self.height;
        let a = self.inv * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
        let b = self.inv * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
        let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
        (a, (b - a).normalize())
    }

    /// The nearest front face at image position (x, y). Of two faces at
    /// the same distance (a sample on a shared edge) the first drawn
    /// wins: every sample is counted once.
    pub fn trace(&self, x: f64, y: f64) -> Option<Hit> {
        let cx = ((x / CELL).floor().max(0.0) as usize).min(self.cols - 1);
        let rows = self.cells.len() / self.cols;
        let cy = ((y / CELL).floor().max(0.0) as usize).min(rows - 1);
        let (o, d) = self.ray(x, y);
        let mut best: Option<Hit> = None;
        for &i in &self.cells[cy * self.cols + cx] {
            let i = i as usize;
            if let Some((t, bary)) = intersect(o, d, &self.tris[i], true)
                && best.as_ref().is_none_or(|b| t < b.t)
            {
                best = Some(Hit { t, bary, tri: i });
            }
        }
        best
    }

    /// Every front face along the ray through (x, y), nearest first
    /// (equal distances in drawing order).
    pub fn hits(&self, x: f64, y: f64) -> Vec<Hit> {
        let cx = ((x / CELL).floor().max(0.0) as usize).min(self.cols - 1);
        let rows = self.cells.len() / self.cols;
        let cy = ((y / CELL).floor().max(0.0) as usize).min(rows - 1);
        let (o, d) = self.ray(x, y);
        let mut all: Vec<Hit> = self.cells[cy * self.cols + cx]
            .iter()
            .filter_map(|&i| {
                let i = i as usize;
                intersect(o, d, &self.tris[i], true).map(|(t, bary)| Hit { t, bary, tri: i })
            })
            .collect();
        all.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.tri.cmp(&b.tri)));
        all
    }

    /// Where the ray through (x, y) meets the plane of triangle `tri`
    /// (barycentrics outside [0, 1] beside it): how a rasteriser
    /// interpolates a triangle's attributes at a pixel centre it does not
    /// cover. `None` edge-on.
    pub fn on_plane(&self, tri: usize, x: f64, y: f64) -> Option<Hit> {
        let (o, d) = self.ray(x, y);
        intersect(o, d, &self.tris[tri], false).map(|(t, bary)| Hit { t, bary, tri })
    }
}
