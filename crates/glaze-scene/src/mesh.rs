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
}

/// Wedges of the star mesh.
pub const STAR_SPOKES: u32 = 24;

impl MeshKind {
    pub const NAMES: [&'static str; 4] = ["plane", "sphere", "cube", "star"];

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
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
}

impl Mesh {
    pub fn build(kind: MeshKind) -> Self {
        match kind {
            MeshKind::Plane => plane(),
            MeshKind::Sphere => sphere(32, 16),
            MeshKind::Cube => cube(),
            MeshKind::Star => star(STAR_SPOKES),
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
        }
        m.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_faces_wind_counter_clockwise_around_their_normals() {
        for kind in [
            MeshKind::Plane,
            MeshKind::Sphere,
            MeshKind::Cube,
            MeshKind::Star,
        ] {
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
