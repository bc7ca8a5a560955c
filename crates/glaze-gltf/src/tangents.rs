//! A primitive's missing attributes: flat normals where it has none (its
//! triangles unwelded, each corner the face's normal), zero uvs where it
//! has none, and MikkTSpace tangents where it has none (unwelded too:
//! MikkTSpace answers per face corner). A degenerate UV triangle gets the
//! tangent MikkTSpace gives it, or zero — which the shaders' tangent frame
//! replaces by its defined fallback.

/// A primitive as read.
pub(crate) struct Part {
    pub positions: Vec<[f32; 3]>,
    pub normals: Option<Vec<[f32; 3]>>,
    pub uvs: Option<Vec<[f32; 2]>>,
    pub tangents: Option<Vec<[f32; 4]>>,
    pub indices: Vec<u32>,
}

/// A primitive with every attribute.
pub(crate) struct Complete {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    pub tangents: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
}

fn pick<T: Copy>(v: &Option<Vec<T>>, idx: &[u32]) -> Option<Vec<T>> {
    v.as_ref()
        .map(|v| idx.iter().map(|&i| v[i as usize]).collect())
}

/// Every corner its own vertex.
fn unweld(p: Part) -> Part {
    Part {
        positions: p.indices.iter().map(|&i| p.positions[i as usize]).collect(),
        normals: pick(&p.normals, &p.indices),
        uvs: pick(&p.uvs, &p.indices),
        tangents: pick(&p.tangents, &p.indices),
        indices: (0..p.indices.len() as u32).collect(),
    }
}

fn face_normal(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [f32; 3] {
    let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        [n[0] / l, n[1] / l, n[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

struct Mikk<'a>(&'a mut Complete);

impl mikktspace::Geometry for Mikk<'_> {
    fn num_faces(&self) -> usize {
        self.0.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0.positions[self.0.indices[face * 3 + vert] as usize]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0.normals[self.0.indices[face * 3 + vert] as usize]
    }
    // v flipped: MikkTSpace's bitangent follows +v; glTF's normal-map +y
    // is up the image, towards decreasing v.
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let t = self.0.uvs[self.0.indices[face * 3 + vert] as usize];
        [t[0], 1.0 - t[1]]
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        let i = self.0.indices[face * 3 + vert] as usize;
        self.0.tangents[i] = tangent;
    }
}

pub(crate) fn complete(p: Part) -> Complete {
    let had_uvs = p.uvs.is_some();
    let p = if p.normals.is_none() || p.tangents.is_none() {
        unweld(p)
    } else {
        p
    };
    let n = p.positions.len();
    let normals = p.normals.unwrap_or_else(|| {
        let mut out = vec![[0.0; 3]; n];
        for t in p.indices.chunks_exact(3) {
            let f = face_normal(
                p.positions[t[0] as usize],
                p.positions[t[1] as usize],
                p.positions[t[2] as usize],
            );
            for &i in t {
                out[i as usize] = f;
            }
        }
        out
    });
    // MikkTSpace drops triangles with two equal corners; given none other
    // (every triangle degenerate) its C-derived code underflows a count,
    // so such a primitive keeps zero tangents (the shaders' fallback).
    let any_whole = p.indices.chunks_exact(3).any(|t| {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| p.positions[i as usize]);
        a != b && b != c && a != c
    });
    let generate = p.tangents.is_none() && had_uvs && any_whole;
    let mut c = Complete {
        tangents: p.tangents.unwrap_or_else(|| vec![[0.0; 4]; n]),
        uvs: p.uvs.unwrap_or_else(|| vec![[0.0; 2]; n]),
        positions: p.positions,
        normals,
        indices: p.indices,
    };
    if generate {
        mikktspace::generate_tangents(&mut Mikk(&mut c));
    }
    c
}
