//! The built-in meshes. Vertices are rounded to f32 once, here, so the GPU
//! and the f64 reference draw exactly the same triangles.

use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshKind {
    /// The square [-1, 1]² at z = 0, normal +z, front face towards +z.
    Plane,
    /// The unit sphere, 32 segments × 16 rings, smooth normals.
    Sphere,
    /// The cube [-1, 1]³, flat normals per face.
    Cube,
    /// A Siemens star in the unit disc at z = 0: `STAR_SPOKES` thin
    /// wedges meeting at the origin, each half of its sector, normal +z —
    /// edges at every angle and a centre finer than any pixel.
    Star,
    /// A glTF or GLB file (`Object::file_mesh` says which, and holds its
    /// geometry once the scene loader read it).
    File,
}

/// Wedges of the star mesh.
pub const STAR_SPOKES: u32 = 24;

impl MeshKind {
    pub const NAMES: [&'static str; 4] = ["plane", "sphere", "cube", "star"];
    /// The built-in meshes, in `NAMES` order.
    pub const BUILT_IN: [MeshKind; 4] = [Self::Plane, Self::Sphere, Self::Cube, Self::Star];

    /// Whether a scene's `mesh` names a file rather than a built-in mesh.
    pub fn is_file(s: &str) -> bool {
        let l = s.to_ascii_lowercase();
        l.ends_with(".gltf") || l.ends_with(".glb")
    }

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "plane" => Self::Plane,
            "sphere" => Self::Sphere,
            "cube" => Self::Cube,
            "star" => Self::Star,
            _ => return None,
        })
    }
}

/// An indexed triangle list, counter-clockwise front faces.
///
/// `uvs` follow glTF (origin top-left, v down) and `tangents` glTF's
/// TANGENT: xyz along increasing u, w the sign that makes
/// `cross(normal, xyz) * w` point along decreasing v (the normal map's +y).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    pub tangents: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
}

impl Mesh {
    pub fn build(kind: MeshKind) -> Self {
        match kind {
            MeshKind::Plane => plane(),
            MeshKind::Sphere => sphere(32, 16),
            MeshKind::Cube => cube(),
            MeshKind::Star => star(STAR_SPOKES),
            // A file's geometry is the loader's: `Object::mesh_data`.
            MeshKind::File => Mesh::default(),
        }
    }

    pub fn position(&self, i: u32) -> DVec3 {
        let p = self.positions[i as usize];
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    }

    pub fn normal(&self, i: u32) -> DVec3 {
        let n = self.normals[i as usize];
        DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64)
    }

    pub fn uv(&self, i: u32) -> [f64; 2] {
        let t = self.uvs[i as usize];
        [f64::from(t[0]), f64::from(t[1])]
    }

    pub fn tangent(&self, i: u32) -> [f64; 4] {
        self.tangents[i as usize].map(f64::from)
    }

    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]])
    }
}

fn plane() -> Mesh {
    Mesh {
        positions: vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        // u = (x + 1)/2, v = (1 - y)/2.
        uvs: vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
        tangents: vec![[1.0, 0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

fn sphere(segments: u32, rings: u32) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..=segments {
            let phi = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
            let p = [
                (theta.sin() * phi.cos()) as f32,
                theta.cos() as f32,
                (-theta.sin() * phi.sin()) as f32,
            ];
            m.positions.push(p);
            m.normals.push(p);
            // Equirectangular: u = φ/2π around +y, v = θ/π from the top;
            // the seam's column is duplicated (u = 0 and u = 1).
            m.uvs
                .push([s as f32 / segments as f32, r as f32 / rings as f32]);
            // ∂p/∂φ, unit (defined at the poles too).
            m.tangents
                .push([(-phi.sin()) as f32, 0.0, (-phi.cos()) as f32, 1.0]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            // Degenerate triangles at the poles are skipped.
            if r != 0 {
                m.indices.extend([a, b, a + 1]);
            }
            if r != rings - 1 {
                m.indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    m
}

fn star(spokes: u32) -> Mesh {
    let mut m = Mesh::default();
    let sector = 2.0 * std::f64::consts::PI / spokes as f64;
    for k in 0..spokes {
        let (a, b) = (k as f64 * sector, (k as f64 + 0.5) * sector);
        let base = m.positions.len() as u32;
        m.positions.push([0.0, 0.0, 0.0]);
        m.positions.push([a.cos() as f32, a.sin() as f32, 0.0]);
        m.positions.push([b.cos() as f32, b.sin() as f32, 0.0]);
        m.normals.extend([[0.0, 0.0, 1.0]; 3]);
        for p in &m.positions[base as usize..] {
            m.uvs.push([(p[0] + 1.0) / 2.0, (1.0 - p[1]) / 2.0]);
        }
        m.tangents.extend([[1.0, 0.0, 0.0, 1.0]; 3]);
        // Counter-clockwise seen from +z: the angle grows from a to b.
        m.indices.extend([base, base + 1, base + 2]);
    }
    m
}

fn cube() -> Mesh {
    let mut m = Mesh::default();
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (n, u, v) in faces {
        // u × v = n, so (u, v) corners run counter-clockwise seen from n.
        let base = m.positions.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push([
                n[0] + a * u[0] + b * v[0],
                n[1] + a * u[1] + b * v[1],
                n[2] + a * u[2] + b * v[2],
            ]);
            m.normals.push(n);
            // Each face [0, 1]²: u along `u`, v down along `v`.
            m.uvs.push([(a + 1.0) / 2.0, (1.0 - b) / 2.0]);
            m.tangents.push([u[0], u[1], u[2], 1.0]);
        }
        m.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per triangle, the tangent runs along ∂p/∂u and `cross(n, t) * w`
    /// along −∂p/∂v (glTF's v runs down, the map's +y up): what a normal
    /// map's texels mean on every built-in mesh.
    #[test]
    fn tangents_follow_increasing_u_and_bitangents_decreasing_v() {
        for kind in MeshKind::BUILT_IN {
            let m = Mesh::build(kind);
            assert_eq!(m.uvs.len(), m.positions.len());
            assert_eq!(m.tangents.len(), m.positions.len());
            for [a, b, c] in m.triangles() {
                let (pa, pb, pc) = (m.position(a), m.position(b), m.position(c));
                let (ta, tb, tc) = (m.uv(a), m.uv(b), m.uv(c));
                let (e1, e2) = (pb - pa, pc - pa);
                let (du1, dv1, du2, dv2) =
                    (tb[0] - ta[0], tb[1] - ta[1], tc[0] - ta[0], tc[1] - ta[1]);
                let det = du1 * dv2 - du2 * dv1;
                if det.abs() < 1e-12 {
                    continue; // the star's centre: no uv area
                }
                let dpdu = (e1 * dv2 - e2 * dv1) / det;
                let dpdv = (e2 * du1 - e1 * du2) / det;
                let t = m.tangent(a);
                let t3 = DVec3::new(t[0], t[1], t[2]);
                assert!(t3.dot(dpdu) > 0.0, "{kind:?} {a}: tangent against +u");
                let bit = m.normal(a).cross(t3) * t[3];
                assert!(bit.dot(-dpdv) > 0.0, "{kind:?} {a}: bitangent against -v");
            }
        }
    }

    #[test]
    fn front_faces_wind_counter_clockwise_around_their_normals() {
        for kind in MeshKind::BUILT_IN {
            let m = Mesh::build(kind);
            for [a, b, c] in m.triangles() {
                let (pa, pb, pc) = (m.position(a), m.position(b), m.position(c));
                let face = (pb - pa).cross(pc - pa);
                let n = m.normal(a) + m.normal(b) + m.normal(c);
                assert!(face.dot(n) > 0.0, "{kind:?} triangle {a} {b} {c}");
            }
        }
    }
}
