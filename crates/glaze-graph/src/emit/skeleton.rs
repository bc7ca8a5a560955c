//! glaze's own part of every variant: the interface structs, the helper
//! functions and the vertex entry points. Structs are declared as data
//! and written by one writer, so a stage that needs another varying adds
//! a field rather than patching text.

use std::fmt::Write;

/// A member of a generated struct.
pub(crate) struct Field {
    pub attr: Option<&'static str>,
    pub name: &'static str,
    pub ty: &'static str,
    /// A comment line written above the field.
    pub doc: Option<&'static str>,
}

const fn field(name: &'static str, ty: &'static str) -> Field {
    Field {
        attr: None,
        name,
        ty,
        doc: None,
    }
}

const fn located(attr: &'static str, name: &'static str, ty: &'static str) -> Field {
    Field {
        attr: Some(attr),
        name,
        ty,
        doc: None,
    }
}

pub(crate) fn write_struct(out: &mut String, name: &str, fields: &[Field]) {
    let _ = writeln!(out, "struct {name} {{");
    for f in fields {
        if let Some(d) = f.doc {
            let _ = writeln!(out, "    // {d}");
        }
        match f.attr {
            Some(a) => {
                let _ = writeln!(out, "    {a} {}: {},", f.name, f.ty);
            }
            None => {
                let _ = writeln!(out, "    {}: {},", f.name, f.ty);
            }
        }
    }
    out.push_str("}\n");
}

/// The mesh attributes beyond position and normal that a variant reads:
/// vertex buffer slot 2 holds them (`uv`, then `tangent`; 24 bytes a
/// vertex), bound only by variants that read one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SurfaceAttributes {
    /// TEXCOORD_0, `vec2<f32>` at location 10.
    pub uv: bool,
    /// TANGENT (xyz and the handedness sign), `vec4<f32>` at location 11.
    pub tangent: bool,
}

impl SurfaceAttributes {
    /// Vertex buffer slot 2's locations and its stride.
    pub const UV_LOCATION: u32 = 10;
    pub const TANGENT_LOCATION: u32 = 11;
    pub const STRIDE: u64 = 24;
    pub const TANGENT_OFFSET: u64 = 8;

    pub fn any(self) -> bool {
        self.uv || self.tangent
    }
}

/// The vertex-to-fragment varyings of a stage.
pub(crate) fn vertex_output(vertex_color: bool, attributes: SurfaceAttributes) -> Vec<Field> {
    let mut v = vec![
        located("@builtin(position)", "clip", "vec4<f32>"),
        located("@location(0)", "world_pos", "vec3<f32>"),
        located("@location(1)", "normal", "vec3<f32>"),
    ];
    if vertex_color {
        // Vertex lighting: the shaded colour is the varying.
        v.push(located("@location(2)", "color", "vec4<f32>"));
    }
    if attributes.uv {
        v.push(located("@location(3)", "uv", "vec2<f32>"));
    }
    if attributes.tangent {
        v.push(located("@location(4)", "tangent", "vec4<f32>"));
    }
    v
}

/// What the generated structs hold beyond their fixed prefix.
pub(crate) struct Shape {
    /// Vertex lighting: the shade is a varying.
    pub vertex_color: bool,
    /// `Frame.encode`: the encoding's parameters (the encoded workflow).
    pub encode: bool,
    /// `Frame.pass_params`: the sample frame, the image width and list capacity.
    pub pass: bool,
    /// `Object.seed`: the object's seed and draw index.
    pub seed: bool,
    /// The surface attributes read.
    pub attributes: SurfaceAttributes,
}

/// `Frame`, `Object`, `VertexInput`, `VertexOutput` and `glaze_unit`.
/// Every variant's `Frame` and `Object` are prefixes of the runtime's
/// buffers, which always have room for every field (`Frame.pass` comes
/// after `encode`, so `encode` is declared wherever `pass_params` is).
pub(crate) fn types(shape: &Shape) -> String {
    let mut s = String::new();
    let mut frame = vec![field("view_proj", "mat4x4<f32>"), field("eye", "vec3<f32>")];
    if shape.encode || shape.pass {
        frame.push(Field {
            doc: Some("The display encoding's parameters (the encoded workflow)."),
            ..field("encode", "vec4<f32>")
        });
    }
    if shape.pass {
        frame.push(Field {
            doc: Some("The pass: sample frame (x); image width (x) and list capacity (y)."),
            ..field("pass_params", "vec4<u32>")
        });
    }
    write_struct(&mut s, "Frame", &frame);
    s.push('\n');
    let mut object = vec![
        field("model", "mat4x4<f32>"),
        Field {
            doc: Some("Inverse transpose of `model`: normals transform by it."),
            ..field("normal_matrix", "mat4x4<f32>")
        },
    ];
    if shape.seed {
        object.push(Field {
            doc: Some("The object's random seed (x) and draw index (y)."),
            ..field("seed", "vec4<u32>")
        });
    }
    write_struct(&mut s, "Object", &object);
    s.push('\n');
    let mut input = vec![
        located("@location(0)", "position", "vec3<f32>"),
        located("@location(1)", "normal", "vec3<f32>"),
    ];
    if shape.attributes.uv {
        input.push(located("@location(10)", "uv", "vec2<f32>"));
    }
    if shape.attributes.tangent {
        input.push(located("@location(11)", "tangent", "vec4<f32>"));
    }
    write_struct(&mut s, "VertexInput", &input);
    s.push('\n');
    s.push_str(INSTANCE);
    s.push('\n');
    write_struct(
        &mut s,
        "VertexOutput",
        &vertex_output(shape.vertex_color, shape.attributes),
    );
    s.push('\n');
    s.push_str(UNIT);
    s
}

/// The per-instance vertex buffer (slot 1): each object's `model` and
/// `normal_matrix`, column by column — the first 128 bytes of its
/// `Object`. The vertex stage reads the transform from here, so identical
/// objects draw as one instanced draw.
const INSTANCE: &str = include_str!("../wgsl/instance.wgsl");

const UNIT: &str = include_str!("../wgsl/unit.wgsl");

/// For sampled light evaluations: the unit vector from p to a sample
/// point q, zero when p is on it.
pub(crate) const TOWARDS: &str = concat!("\n", include_str!("../wgsl/towards.wgsl"));

/// Flat shading: the triangle's own normal from screen-space derivatives
/// of the position, turned to the side of the interpolated normal.
pub(crate) const FACE_NORMAL: &str = concat!("\n", include_str!("../wgsl/face_normal.wgsl"));

/// The tangent frame's helper: the interpolated tangent made orthonormal
/// to the shading normal, with a fallback where it is undefined.
pub(crate) const TANGENT: &str = concat!("\n", include_str!("../wgsl/tangent.wgsl"));

/// `vs_main`: the transform from the instance buffer, the surface
/// attributes read, and where the vertex stage shades (`vertex_lit`)
/// `glaze_shade` — the fragment stage then returns the interpolated colour.
pub(crate) fn vertex_main(attributes: SurfaceAttributes, vertex_lit: bool) -> String {
    let mut s = String::from(
        "\
@vertex
fn vs_main(in: VertexInput, instance: Instance) -> VertexOutput {
    let model = mat4x4<f32>(instance.model_0, instance.model_1, instance.model_2, instance.model_3);
    let normal_matrix = mat4x4<f32>(instance.normal_0, instance.normal_1, instance.normal_2, instance.normal_3);
    let world = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
",
    );
    if attributes.uv {
        s.push_str("    out.uv = in.uv;\n");
    }
    if attributes.tangent {
        // A tangent lies in the surface: it transforms by `model` (normals
        // by its inverse transpose). The sign is a handedness, kept.
        s.push_str(
            "    out.tangent = vec4<f32>(glaze_unit((model * vec4<f32>(in.tangent.xyz, 0.0)).xyz), in.tangent.w);\n",
        );
    }
    if vertex_lit {
        s.push_str("    out.color = glaze_shade(out);\n");
    }
    s.push_str("    return out;\n}\n");
    s
}

/// The shading stage a variant uses: the `stage` feature, when the
/// material declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Interpolated normal, shaded per pixel.
    Pixel,
    /// The whole shade per vertex, interpolated (Gouraud).
    Vertex,
    /// One normal per triangle, shaded per pixel.
    Flat,
}

impl Stage {
    pub const NAMES: [&'static str; 3] = ["pixel", "vertex", "flat"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "pixel" => Self::Pixel,
            "vertex" => Self::Vertex,
            "flat" => Self::Flat,
            _ => return None,
        })
    }
}
