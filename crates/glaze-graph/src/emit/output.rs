//! What a variant's fragment stage writes: opaque colour, blended alpha
//! (premultiplied or straight), or the form a transparency method reads —
//! a coverage test (screen door, stochastic), a depth peel, the weighted
//! blended accumulation, an append to per-pixel fragment lists. The pass
//! that draws a variant chooses its form; the form is declared data, part
//! of the variant's key (`VariantKey::output`), and each form's epilogue
//! and extra bindings are written here from it.

use std::fmt::Write;

/// The weight function of weighted blended transparency.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Weight {
    /// McGuire & Bavoil 2013, eq. (7): α · clamp(10 / (10⁻⁵ + (z/5)² +
    /// (z/200)⁶), 10⁻², 3·10³), z the distance from the eye.
    McGuireBavoil,
    /// Meshkin 2007: the premultiplied colours summed, weight 1.
    Meshkin,
    /// Bavoil & Myers 2008: the weighted average, with the count.
    Average,
}

/// A fragment output form.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FragmentOutput {
    /// The colour with alpha 1: what every variant wrote before alpha.
    #[default]
    Opaque,
    /// (c·α, α), for blending with premultiplied operators.
    Premultiplied,
    /// (c, α): straight alpha.
    Straight,
    /// Kept where α exceeds the pixel's 4×4 Bayer threshold, else
    /// discarded; writes (c, 1).
    ScreenDoor,
    /// Kept where α exceeds a hash of the pixel, the sample frame
    /// (`frame.pass_params.x`) and the object (`object.seed.x`); writes (c, 1).
    Stochastic,
    /// Kept only behind the previous layer's depth and in front of the
    /// opaque surfaces' (group 3: two depth textures); writes (c·α, α).
    Peel,
    /// The weighted blended accumulation: `accum` (and `reveal` or the
    /// count, by weight function) at locations 0 and 1.
    Weighted(Weight),
    /// Appended to its pixel's fragment list (group 3: counts and
    /// fragments); writes no colour.
    List,
    /// An opaque object's alpha test (glTF's MASK): kept where α is at
    /// least the object's cutoff (`object.seed.z`, its f32 bits), else
    /// discarded; writes (c, 1).
    Cutout,
}

/// What a form binds at group 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassGroup {
    /// `glaze_peel_depth` and `glaze_opaque_depth` at bindings 0 and 1:
    /// depth textures read as `texture_2d<f32>` (GL's shading language
    /// cannot `textureLoad` a depth texture).
    PeelDepth,
    /// `glaze_counts: array<atomic<u32>>` at 0, `glaze_fragments:
    /// array<GlazeFragment>` at 1 (read-write storage), and the opaque
    /// depth at 2 (`texture_2d<f32>`, as the peel form's).
    Fragments,
}

impl FragmentOutput {
    /// In key order: a form's index is its place here, so new forms come
    /// last.
    pub const ALL: [Self; 11] = [
        Self::Opaque,
        Self::Premultiplied,
        Self::Straight,
        Self::ScreenDoor,
        Self::Stochastic,
        Self::Peel,
        Self::Weighted(Weight::McGuireBavoil),
        Self::Weighted(Weight::Meshkin),
        Self::Weighted(Weight::Average),
        Self::List,
        Self::Cutout,
    ];

    /// The form's number in a variant key.
    pub fn index(self) -> u16 {
        Self::ALL
            .iter()
            .position(|f| *f == self)
            .expect("every form is listed") as u16
    }

    pub fn from_index(i: u16) -> Option<Self> {
        Self::ALL.get(i as usize).copied()
    }

    /// As the manifest names it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Opaque => "opaque",
            Self::Premultiplied => "premultiplied",
            Self::Straight => "straight",
            Self::ScreenDoor => "screen_door",
            Self::Stochastic => "stochastic",
            Self::Peel => "peel",
            Self::Weighted(Weight::McGuireBavoil) => "weighted:mcguire_bavoil",
            Self::Weighted(Weight::Meshkin) => "weighted:meshkin",
            Self::Weighted(Weight::Average) => "weighted:average",
            Self::List => "list",
            Self::Cutout => "cutout",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether the form reads the material's alpha.
    pub fn reads_alpha(self) -> bool {
        self != Self::Opaque
    }

    /// Whether the fragment writes one `vec4<f32>` at location 0 for the
    /// frame's colour (weighted writes its own targets, lists none).
    pub fn writes_color(self) -> bool {
        !matches!(self, Self::Weighted(_) | Self::List)
    }

    /// Reads `frame.pass` (the sample frame; the image width and list
    /// capacity).
    pub fn reads_frame_pass(self) -> bool {
        matches!(self, Self::Stochastic | Self::List)
    }

    /// Reads `object.seed` (the object's random seed, draw index and
    /// alpha cutoff).
    pub fn reads_object_seed(self) -> bool {
        matches!(self, Self::Stochastic | Self::List | Self::Cutout)
    }

    pub fn pass_group(self) -> Option<PassGroup> {
        match self {
            Self::Peel => Some(PassGroup::PeelDepth),
            Self::List => Some(PassGroup::Fragments),
            _ => None,
        }
    }

    /// Declarations the form needs before the entry points: its helper
    /// functions, output struct and group-3 bindings.
    pub(crate) fn declarations(self) -> String {
        let mut s = String::new();
        match self {
            Self::ScreenDoor => s.push_str(BAYER),
            Self::Stochastic => s.push_str(HASH),
            Self::Peel => s.push_str(
                "\n// The previous layer's depth and the opaque surfaces': only fragments\n// between them are kept.\n@group(3) @binding(0) var glaze_peel_depth: texture_2d<f32>;\n@group(3) @binding(1) var glaze_opaque_depth: texture_2d<f32>;\n",
            ),
            Self::Weighted(w) => {
                s.push_str("\nstruct GlazeWeighted {\n    @location(0) accum: vec4<f32>,\n");
                match w {
                    Weight::McGuireBavoil => s.push_str(
                        "    // α, blended (zero, 1 − src): the revealage Π(1 − α).\n    @location(1) reveal: vec4<f32>,\n",
                    ),
                    Weight::Average => s.push_str(
                        "    // 1, added: the number of fragments.\n    @location(1) count: vec4<f32>,\n",
                    ),
                    Weight::Meshkin => {}
                }
                s.push_str("}\n");
                if w == Weight::McGuireBavoil {
                    s.push_str(MCGUIRE_BAVOIL);
                }
            }
            Self::List => s.push_str(LIST),
            Self::Opaque | Self::Premultiplied | Self::Straight | Self::Cutout => {}
        }
        s
    }

    /// The fragment entry point's signature.
    pub(crate) fn signature(self) -> &'static str {
        match self {
            Self::Weighted(_) => "@fragment\nfn fs_main(in: VertexOutput) -> GlazeWeighted {\n",
            // No output: the fragment appends (its depth test against the
            // opaque surfaces is in the epilogue).
            Self::List => "@fragment\nfn fs_main(in: VertexOutput) {\n",
            _ => super::FRAGMENT_SIGNATURE,
        }
    }

    /// The end of the fragment entry point, from the straight colour `rgb`
    /// and the alpha `a` (WGSL expressions).
    pub(crate) fn epilogue(self, rgb: &str, a: &str) -> String {
        let mut s = String::new();
        let _ = match self {
            Self::Opaque => writeln!(s, "    return vec4<f32>({rgb}, 1.0);"),
            Self::Premultiplied => writeln!(s, "    return vec4<f32>({rgb} * {a}, {a});"),
            Self::Straight => writeln!(s, "    return vec4<f32>({rgb}, {a});"),
            Self::ScreenDoor => writeln!(
                s,
                "    if ({a} <= glaze_bayer4(vec2<u32>(in.clip.xy))) {{\n        discard;\n    }}\n    return vec4<f32>({rgb}, 1.0);"
            ),
            Self::Stochastic => writeln!(
                s,
                "    if ({a} <= glaze_coverage(vec2<u32>(in.clip.xy), frame.pass_params.x, object.seed.x)) {{\n        discard;\n    }}\n    return vec4<f32>({rgb}, 1.0);"
            ),
            Self::Cutout => writeln!(
                s,
                "    // The alpha test (glTF's MASK): object.seed.z holds the cutoff's f32 bits.\n    if ({a} < bitcast<f32>(object.seed.z)) {{\n        discard;\n    }}\n    return vec4<f32>({rgb}, 1.0);"
            ),
            Self::Peel => writeln!(
                s,
                "    let glaze_at = vec2<i32>(in.clip.xy);\n    if (in.clip.z <= textureLoad(glaze_peel_depth, glaze_at, 0).r || in.clip.z >= textureLoad(glaze_opaque_depth, glaze_at, 0).r) {{\n        discard;\n    }}\n    return vec4<f32>({rgb} * {a}, {a});"
            ),
            Self::Weighted(w) => {
                let mut t = format!(
                    "    let glaze_alpha = {a};\n    let glaze_c = vec4<f32>({rgb} * glaze_alpha, glaze_alpha);\n    var out: GlazeWeighted;\n"
                );
                match w {
                    Weight::McGuireBavoil => t.push_str(
                        "    out.accum = glaze_c * glaze_weight(glaze_alpha, distance(in.world_pos, frame.eye));\n    out.reveal = vec4<f32>(glaze_alpha);\n",
                    ),
                    Weight::Meshkin => t.push_str("    out.accum = glaze_c;\n"),
                    Weight::Average => {
                        t.push_str("    out.accum = glaze_c;\n    out.count = vec4<f32>(1.0);\n")
                    }
                }
                t.push_str("    return out;");
                writeln!(s, "{t}")
            }
            // A fragment hidden by an opaque surface must not append: with
            // storage writes the hardware's depth test may come after the
            // shader has run, so the shader tests first (WGSL has no way
            // to force the test early; naga's `@early_depth_test` is its
            // own extension, which Tint refuses).
            Self::List => writeln!(
                s,
                "    if (in.clip.z >= textureLoad(glaze_opaque_depth, vec2<i32>(in.clip.xy), 0).r) {{\n        discard;\n    }}\n    glaze_append(vec2<u32>(in.clip.xy), vec4<f32>({rgb} * {a}, {a}), in.clip.z);"
            ),
        };
        s.push_str("}\n");
        s
    }
}

/// The screen door's threshold: the 4×4 Bayer (ordered dither) matrix,
/// (M + ½)/16.
const BAYER: &str = "
fn glaze_bayer4(p: vec2<u32>) -> f32 {
    let m = array<u32, 16>(0u, 8u, 2u, 10u, 12u, 4u, 14u, 6u, 3u, 11u, 1u, 9u, 15u, 7u, 13u, 5u);
    return (f32(m[(p.y % 4u) * 4u + p.x % 4u]) + 0.5) / 16.0;
}
";

/// Stochastic coverage: a PCG hash of the pixel, the sample frame and the
/// object, as a number in [0, 1) with 24 bits.
const HASH: &str = "
fn glaze_pcg(v: u32) -> u32 {
    let s = v * 747796405u + 2891336453u;
    let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

fn glaze_coverage(p: vec2<u32>, frame_index: u32, seed: u32) -> f32 {
    let h = glaze_pcg(p.x ^ glaze_pcg(p.y ^ glaze_pcg(frame_index ^ glaze_pcg(seed))));
    return f32(h >> 8u) / 16777216.0;
}
";

/// McGuire & Bavoil 2013, eq. (7), z the distance from the eye.
const MCGUIRE_BAVOIL: &str = "
fn glaze_weight(a: f32, z: f32) -> f32 {
    let q = z / 5.0;
    let r = z / 200.0;
    let r3 = r * r * r;
    return a * clamp(10.0 / (1e-5 + q * q + r3 * r3), 1e-2, 3e3);
}
";

/// Per-pixel fragment lists: a count per pixel and `frame.pass_params.y` slots;
/// a fragment past them is counted and dropped.
const LIST: &str = "
struct GlazeFragment {
    color: vec4<f32>,
    depth: f32,
    // The draw's index: equal depths resolve in draw order.
    order: u32,
}

@group(3) @binding(0) var<storage, read_write> glaze_counts: array<atomic<u32>>;
@group(3) @binding(1) var<storage, read_write> glaze_fragments: array<GlazeFragment>;
// The opaque surfaces' depth, read as floats (the peel form's binding).
@group(3) @binding(2) var glaze_opaque_depth: texture_2d<f32>;

fn glaze_append(p: vec2<u32>, color: vec4<f32>, depth: f32) {
    let pixel = p.y * frame.pass_params.x + p.x;
    let slot = atomicAdd(&glaze_counts[pixel], 1u);
    if (slot < frame.pass_params.y) {
        glaze_fragments[pixel * frame.pass_params.y + slot] = GlazeFragment(color, depth, object.seed.y);
    }
}
";

#[cfg(test)]
mod tests {
    use super::*;

    /// A form's index is in every built key and manifest: the forms that
    /// existed keep theirs, and every form round-trips its name.
    #[test]
    fn form_indices_are_stable_and_names_round_trip() {
        assert_eq!(FragmentOutput::Opaque.index(), 0);
        assert_eq!(FragmentOutput::List.index(), 9);
        assert_eq!(FragmentOutput::Cutout.index(), 10);
        for f in FragmentOutput::ALL {
            assert_eq!(FragmentOutput::from_index(f.index()), Some(f));
            assert_eq!(FragmentOutput::parse(f.name()), Some(f));
        }
    }
}
