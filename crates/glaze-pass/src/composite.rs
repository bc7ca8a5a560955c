//! Compositing passes of the transparency methods: a layer over the
//! opaque image (under, depth peeling), one peel added under the layers
//! before it, the weighted blended composite, and the resolve of
//! per-pixel fragment lists. Each reads the opaque image as the frame's
//! texels (`Source`) and writes them; layers and accumulations are float
//! textures. A scene without blended objects generates none.

use crate::Source;
use crate::compose::{Part, PassCode, part, texel};

/// The weight function whose accumulation a weighted composite reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum WeightedComposite {
    /// accum / max(accum.a, 10⁻⁵) · (1 − reveal) + opaque · reveal.
    McGuireBavoil,
    /// accum.rgb + opaque · max(1 − accum.a, 0).
    Meshkin,
    /// accum / max(accum.a, 10⁻⁵) · (1 − T) + opaque · T, T = (1 − accum.a/n)ⁿ.
    Average,
}

/// Which compositing pass to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CompositePass {
    /// A premultiplied layer over the opaque image: L + (1 − L.a) O.
    /// Bindings: 0 opaque, 1 layer (`texture_2d<f32>`).
    Layer,
    /// A layer copied out, for the pipeline's blending (a depth peel
    /// added under the peels before it). Binding 1: the layer; writes
    /// `vec4<f32>`.
    Copy,
    /// Bindings: 0 opaque, 1 accumulation, 2 revealage or count
    /// (`texture_2d<f32>`), 3 `glaze_limit` (uniform `max: f32`: the
    /// accumulation format's largest finite value).
    Weighted(WeightedComposite),
    /// Bindings: 0 opaque, 1 counts (`array<u32>`), 2 fragments, 3
    /// `glaze_lists` (uniform: `width`, `capacity`), 4 `glaze_overflow`
    /// (`atomic<u32>`: pixels whose fragments overflowed).
    List,
}

impl CompositePass {
    pub fn name(self) -> &'static str {
        match self {
            Self::Layer => "composite",
            Self::Copy => "peel",
            Self::Weighted(_) => "weighted composite",
            Self::List => "list resolve",
        }
    }
}

/// Slots the list resolve sorts a pixel's fragments in: the most a scene
/// may ask for (`glaze_scene::MAX_TRANSPARENCY_LAYERS`;
/// `GLAZE_LIST_CAPACITY` in `list_resolve.wgsl`, checked by a test).
pub const LIST_CAPACITY: u32 = 64;

/// A compositing pass reading the opaque image as `source`'s texels
/// (bindings as `CompositePass` lists them).
pub fn composite_pass(pass: CompositePass, source: Source) -> PassCode {
    let files: Vec<Part> = match pass {
        CompositePass::Layer => vec![part!("opaque"), part!("composite_layer")],
        CompositePass::Copy => vec![part!("composite_copy")],
        CompositePass::Weighted(w) => vec![
            part!("opaque"),
            part!("weighted"),
            match w {
                WeightedComposite::McGuireBavoil => part!("weighted_mcguire_bavoil"),
                WeightedComposite::Meshkin => part!("weighted_meshkin"),
                WeightedComposite::Average => part!("weighted_average"),
            },
        ],
        CompositePass::List => vec![part!("opaque"), part!("list_resolve")],
    };
    let mut all = vec![texel(source), part!("full_screen")];
    all.extend(files);
    PassCode::compose(&all, &[])
}
