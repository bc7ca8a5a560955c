//! glaze-gltf on the test asset (`tests/scenes/models/quads.gltf`, every
//! accessor form glaze reads) and on broken files: conventions checked
//! per triangle, every mistake an error, never a panic.

use glam::DVec3;
use glaze_gltf::{GltfError, load};
use glaze_scene::Mesh;

fn asset() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/scenes/models/quads.gltf"
    ))
    .unwrap()
}

fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!("no file `{uri}` in this test"))
}

fn json() -> serde_json::Value {
    serde_json::from_slice(&asset()).unwrap()
}

fn load_json(v: &serde_json::Value) -> Result<Mesh, GltfError> {
    load(&serde_json::to_vec(v).unwrap(), &mut no_files).map(|m| m.mesh())
}

/// Every triangle faces +z (the asset's quads all do), winds
/// counter-clockwise around its normals, and its tangent frame follows
/// glTF: the tangent along +u, `cross(n, t) · w` along −v — through the
/// TRS node, the matrix node and the mirrored one (whose w is −1).
#[test]
fn every_node_s_triangles_keep_the_gltf_conventions() {
    let m = load(&asset(), &mut no_files).unwrap().mesh();
    assert_eq!(m.indices.len(), 18, "three quads");
    let mut handedness = Vec::new();
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]];
        let (pa, pb, pc) = (m.position(a), m.position(b), m.position(c));
        let face = (pb - pa).cross(pc - pa);
        let n = m.normal(a) + m.normal(b) + m.normal(c);
        assert!(
            face.dot(n) > 0.0 && n.z > 0.0,
            "triangle {t:?} winds against its normal"
        );
        let (ta, tb, tc) = (m.uv(a), m.uv(b), m.uv(c));
        let (e1, e2) = (pb - pa, pc - pa);
        let (du1, dv1, du2, dv2) = (tb[0] - ta[0], tb[1] - ta[1], tc[0] - ta[0], tc[1] - ta[1]);
        let det = du1 * dv2 - du2 * dv1;
        let dpdu = (e1 * dv2 - e2 * dv1) / det;
        let dpdv = (e2 * du1 - e1 * du2) / det;
        for i in [a, b, c] {
            let t4 = m.tangent(i);
            let t3 = DVec3::new(t4[0], t4[1], t4[2]);
            assert!(t3.dot(dpdu) > 0.0, "vertex {i}: tangent against +u");
            let bit = m.normal(i).cross(t3) * t4[3];
            assert!(bit.dot(-dpdv) > 0.0, "vertex {i}: bitangent against −v");
            handedness.push(t4[3]);
        }
    }
    assert!(
        handedness.contains(&1.0) && handedness.contains(&-1.0),
        "{handedness:?}"
    );
}

#[test]
fn the_sparse_accessor_moves_its_vertex_and_normalized_uvs_reach_one() {
    let m = load(&asset(), &mut no_files).unwrap().mesh();
    // The right quad: mirrored about its parent's x = 2.4, its lowered
    // corner (1, −1.2) at x = 2.4 − 1.
    assert!(
        m.positions
            .iter()
            .any(|p| (p[0] - 1.4).abs() < 1e-6 && (p[1] + 1.2).abs() < 1e-6)
    );
    // Normalized u16: 65535 is 1.
    assert!(m.uvs.iter().filter(|t| t[0] == 1.0).count() >= 4);
}

#[test]
fn broken_files_are_errors_naming_what_is_wrong() {
    let base = json();
    let mut cases: Vec<(&str, serde_json::Value, &str)> = Vec::new();
    let mut v = base.clone();
    v["meshes"][0]["primitives"][0]["mode"] = 1.into();
    cases.push(("lines", v, "triangle lists"));
    let mut v = base.clone();
    v["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    v["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    cases.push(("extension", v, "KHR_draco_mesh_compression"));
    let mut v = base.clone();
    v["buffers"][0]["uri"] = "quads.bin".into();
    cases.push(("missing buffer", v, "no file `quads.bin`"));
    let mut v = base.clone();
    v["accessors"][0]["count"] = 100000000.into();
    cases.push(("absurd count", v, "do not fit buffer view"));
    let mut v = base.clone();
    v["buffers"][0]["byteLength"] = 100000.into();
    cases.push(("short buffer", v, "declares 100000 bytes"));
    let mut v = base.clone();
    v["accessors"][2]["componentType"] = 5122.into();
    cases.push(("wrong type", v, "glaze reads"));
    for (what, v, says) in cases {
        match load_json(&v) {
            Ok(_) => panic!("{what}: loaded"),
            Err(e) => assert!(e.to_string().contains(says), "{what}: {e}"),
        }
    }
    // An index past the vertices: the u8 indices of mesh 1 (a view of
    // six bytes) rewritten in the buffer itself.
    let mut v = base.clone();
    let uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
    use base64::Engine;
    let (head, data) = uri.split_once(";base64,").unwrap();
    let mut bytes = base64::engine::general_purpose::STANDARD
        .decode(data)
        .unwrap();
    let ix_view = v["accessors"][8]["bufferView"].as_u64().unwrap() as usize;
    let at = v["bufferViews"][ix_view]["byteOffset"].as_u64().unwrap() as usize;
    bytes[at + 2] = 9;
    v["buffers"][0]["uri"] = format!(
        "{head};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    )
    .into();
    let e = load_json(&v).unwrap_err();
    assert!(
        e.to_string().contains("index 9 is past its 4 vertices"),
        "{e}"
    );
    // Truncated JSON: located.
    let text = asset();
    match load(&text[..text.len() / 2], &mut no_files) {
        Err(GltfError::Json { line, .. }) => assert!(line > 1),
        other => panic!("{other:?}"),
    }
}
