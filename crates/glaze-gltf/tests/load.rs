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

fn materials_asset() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/scenes/models/materials.gltf"
    ))
    .unwrap()
}

/// materials.gltf (make_materials.py): each material as the file writes
/// it, one part per material plus the primitive without one, the
/// extension glaze does not read a warning at its place in the JSON.
#[test]
fn materials_are_read_as_the_file_writes_them() {
    use glaze_gltf::{AlphaMode, ImageData, UvTransform};
    use glaze_material::{Address, Filter};
    let bytes = materials_asset();
    let m = load(&bytes, &mut no_files).unwrap();
    let parts: Vec<Option<usize>> = m.parts.iter().map(|p| p.material).collect();
    assert_eq!(parts, [None, Some(0), Some(1), Some(2), Some(3), Some(4)]);
    let [textured, mask, blend, double, stripes] = [0, 1, 2, 3, 4].map(|i| &m.materials[i]);
    assert_eq!(textured.name.as_deref(), Some("textured"));
    let t = textured.base_color_texture.as_ref().unwrap();
    assert_eq!((t.image, t.tex_coord), (0, 0));
    assert_eq!(
        (t.sampling.filter, t.sampling.address),
        (Filter::Nearest, Address::Repeat)
    );
    assert_eq!(
        t.transform,
        UvTransform {
            offset: [0.25, 0.0],
            rotation: 0.0,
            scale: [2.0, 2.0]
        }
    );
    assert_eq!(
        textured.emissive,
        // emissiveFactor × KHR_materials_emissive_strength 2 (f32 in the file).
        [0.1f32, 0.05, 0.0].map(|x| f64::from(x) * 2.0)
    );
    assert_eq!(
        mask.alpha_mode,
        AlphaMode::Mask {
            cutoff: 0.4f32 as f64
        }
    );
    assert_eq!(
        mask.base_color_texture.as_ref().unwrap().sampling.address,
        Address::Clamp
    );
    assert_eq!(blend.alpha_mode, AlphaMode::Blend);
    assert_eq!(blend.base_color[3], 0.5);
    assert!(double.double_sided && !textured.double_sided);
    // Two textures of one image; the image beside the file is its URI.
    assert_eq!(stripes.base_color_texture.as_ref().unwrap().image, 2);
    assert_eq!(
        stripes.metallic_roughness_texture.as_ref().unwrap().image,
        2
    );
    assert!(
        matches!(&m.images[2], Some(ImageData::Uri { uri, at: Some(_) }) if uri == "stripes.png")
    );
    assert!(matches!(&m.images[0], Some(ImageData::Bytes(b)) if b.starts_with(b"\x89PNG")));
    assert!(matches!(&m.images[1], Some(ImageData::Bytes(b)) if b.starts_with(b"\x89PNG")));
    // The default material: glTF's defaults.
    let d = m.material_of(&m.parts[0]);
    assert_eq!(
        (d.metallic, d.roughness, d.base_color),
        (1.0, 1.0, [1.0; 4])
    );
    // The optional extension: a warning at its name in extensionsUsed.
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    let w = &m.warnings[0];
    assert!(w.message.contains("KHR_materials_clearcoat"));
    let json = glaze_gltf::json_text(&bytes).unwrap();
    assert_eq!(&json[w.at.clone().unwrap()], "\"KHR_materials_clearcoat\"");
}

/// KHR_texture_transform's matrix, as its README writes it: translation ·
/// rotation · scale with rotation [[cos, sin], [−sin, cos]].
#[test]
fn the_texture_transform_is_the_extension_s_matrix() {
    let t = glaze_gltf::UvTransform {
        offset: [0.5, -0.25],
        rotation: std::f64::consts::FRAC_PI_2,
        scale: [2.0, 3.0],
    };
    // (1, 0) scaled to (2, 0), rotated to (0, −2), offset to (0.5, −2.25).
    let [u, v] = t.apply([1.0, 0.0]);
    assert!((u - 0.5).abs() < 1e-6 && (v + 2.25).abs() < 1e-6, "{u} {v}");
    // (0, 1) scaled to (0, 3), rotated to (3, 0), offset to (3.5, −0.25).
    let [u, v] = t.apply([0.0, 1.0]);
    assert!((u - 3.5).abs() < 1e-6 && (v + 0.25).abs() < 1e-6, "{u} {v}");
    assert_eq!(
        glaze_gltf::UvTransform::IDENTITY.apply([0.3, 0.7]),
        [0.3, 0.7]
    );
}

#[test]
fn broken_materials_are_errors_or_warnings_naming_what_is_wrong() {
    let base: serde_json::Value = serde_json::from_slice(&materials_asset()).unwrap();
    let load_v = |v: &serde_json::Value| load(&serde_json::to_vec(v).unwrap(), &mut no_files);
    let mut v = base.clone();
    v["images"][1] = serde_json::json!({});
    let e = load_v(&v).unwrap_err();
    assert!(
        e.to_string()
            .contains("image 1 cannot be read: it has neither a uri nor a bufferView"),
        "{e}"
    );
    let mut v = base.clone();
    let image_view = v["images"][0]["bufferView"].as_u64().unwrap() as usize;
    v["bufferViews"][image_view]["byteLength"] = 1_000_000.into();
    let e = load_v(&v).unwrap_err();
    assert!(
        e.to_string().contains("past its buffer"),
        "a view past its buffer: {e}"
    );
    // A texture's own transform and a second uv set: warnings.
    let mut v = base.clone();
    v["materials"][4]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] =
        serde_json::json!({"KHR_texture_transform": {"offset": [0.5, 0.0]}});
    v["materials"][4]["pbrMetallicRoughness"]["metallicRoughnessTexture"]["texCoord"] = 1.into();
    let m = load_v(&v).unwrap();
    let said: Vec<&str> = m.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(
        said.iter().any(|w| w.contains("reads TEXCOORD_1")),
        "{said:?}"
    );
    assert!(
        said.iter()
            .any(|w| w.contains("another KHR_texture_transform")),
        "{said:?}"
    );
}
