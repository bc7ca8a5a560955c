//! Transparency on the GPU, as the scene's `[output.transparency]` says:
//! which form each object's variant writes, the pipeline state each draw
//! uses, and the passes of each method. A scene without a blended object
//! draws exactly what it always did: one opaque pass.

use glaze_graph::FragmentOutput;
use glaze_pass::{CompositePass, WeightedComposite};
use glaze_sampling::coverage;
use glaze_scene::{AccumFormat, AlphaMode, Blend, Scene, TransparencyMethod, WeightFn};

use super::pipeline::{BlendMode, ColorTarget, PipelineState};

/// How a frame composites its blended objects.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Compositing {
    pub method: Method,
    /// Blended objects, in the order they are drawn.
    pub order: Vec<usize>,
    /// Every object's random seed (stochastic) — 0 elsewhere.
    pub seeds: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Method {
    /// No blended object: the opaque pass alone.
    None,
    /// In the opaque pass after the opaque objects, blended over
    /// (sorted, unsorted).
    Blended,
    /// Front to back into a layer with under, composited over the opaque
    /// image.
    Under,
    /// In the opaque pass, depth-tested and written like opaque surfaces,
    /// where their coverage test keeps them (screen door, stochastic).
    Coverage(FragmentOutput),
    /// In the multisampled opaque pass, coverage from alpha.
    AlphaToCoverage,
    Peel {
        layers: u32,
    },
    Weighted {
        weight: WeightFn,
        format: wgpu::TextureFormat,
        second: Option<wgpu::TextureFormat>,
    },
    List {
        capacity: u32,
    },
}

impl Compositing {
    pub fn of(scene: &Scene) -> Self {
        let blended: Vec<usize> = (0..scene.objects.len())
            .filter(|&i| scene.objects[i].blend != Blend::Opaque)
            .collect();
        let seeds = vec![0; scene.objects.len()];
        if blended.is_empty() {
            return Self {
                method: Method::None,
                order: blended,
                seeds,
            };
        }
        let sorted = scene.blended_back_to_front();
        let m = scene.output.transparency.method;
        let (method, order) = match m {
            TransparencyMethod::Sorted => (Method::Blended, sorted),
            TransparencyMethod::Unsorted => (Method::Blended, blended),
            TransparencyMethod::Under => (Method::Under, sorted.into_iter().rev().collect()),
            TransparencyMethod::ScreenDoor => {
                (Method::Coverage(FragmentOutput::ScreenDoor), blended)
            }
            TransparencyMethod::Stochastic { .. } => {
                (Method::Coverage(FragmentOutput::Stochastic), blended)
            }
            TransparencyMethod::AlphaToCoverage => (Method::AlphaToCoverage, blended),
            TransparencyMethod::DepthPeeling { layers } => (Method::Peel { layers }, blended),
            TransparencyMethod::Weighted { weight, format } => {
                let (f, r) = match format {
                    AccumFormat::Rgba16Float => (
                        wgpu::TextureFormat::Rgba16Float,
                        wgpu::TextureFormat::R16Float,
                    ),
                    AccumFormat::Rgba32Float => (
                        wgpu::TextureFormat::Rgba32Float,
                        wgpu::TextureFormat::R32Float,
                    ),
                };
                let second = (weight != WeightFn::Meshkin).then_some(r);
                (
                    Method::Weighted {
                        weight,
                        format: f,
                        second,
                    },
                    blended,
                )
            }
            TransparencyMethod::PerPixelList { max_fragments } => (
                Method::List {
                    capacity: max_fragments,
                },
                blended,
            ),
        };
        let seeds = match m {
            TransparencyMethod::Stochastic { seed, .. } => (0..scene.objects.len() as u32)
                .map(|i| coverage::object_seed(i, seed))
                .collect(),
            _ => seeds,
        };
        Self {
            method,
            order,
            seeds,
        }
    }

    /// The form object `i`'s variant writes (the scene's: one
    /// definition for the renderer and `glaze build --scene`).
    pub fn form(&self, scene: &Scene, i: usize) -> FragmentOutput {
        scene.fragment_output(i)
    }

    /// Whether blended objects blend in the frame's own target (which
    /// then must be blendable).
    pub fn blends_in_frame(&self) -> bool {
        self.method == Method::Blended
    }

    /// The state object `i` is drawn with in the frame's main pass or
    /// its own pass, `frame` the frame target's kind, `samples` its count.
    pub fn state(
        &self,
        scene: &Scene,
        i: usize,
        frame: ColorTarget,
        blend_format: wgpu::TextureFormat,
        samples: u32,
    ) -> PipelineState {
        let o = &scene.objects[i];
        let opaque = PipelineState {
            target: frame,
            ..PipelineState::opaque(samples)
        };
        if o.blend == Blend::Opaque || self.method == Method::None {
            return opaque;
        }
        let straight = o.alpha_mode == AlphaMode::Straight;
        let blended = |blend| PipelineState {
            blend,
            depth_write: false,
            ..opaque
        };
        match self.method {
            Method::None => opaque,
            Method::Blended => blended(match (o.blend, straight) {
                (Blend::Additive, false) => BlendMode::Additive,
                (Blend::Additive, true) => BlendMode::AdditiveStraight,
                (_, false) => BlendMode::Over,
                (_, true) => BlendMode::OverStraight,
            }),
            Method::Under => PipelineState {
                target: ColorTarget::Blend(blend_format),
                ..blended(if o.blend == Blend::Additive {
                    BlendMode::UnderAdditive
                } else {
                    BlendMode::Under
                })
            },
            Method::Coverage(_) => opaque,
            Method::AlphaToCoverage => PipelineState {
                alpha_to_coverage: true,
                ..opaque
            },
            Method::Peel { .. } => PipelineState {
                target: ColorTarget::Blend(blend_format),
                ..opaque
            },
            Method::Weighted {
                weight,
                format,
                second,
            } => PipelineState {
                target: ColorTarget::Weighted(format, second),
                ..blended(BlendMode::Weighted {
                    reveal: weight == WeightFn::McGuireBavoil,
                })
            },
            Method::List { .. } => PipelineState {
                target: ColorTarget::None,
                ..blended(BlendMode::Replace)
            },
        }
    }

    /// For `glaze render -v`.
    pub fn describe(&self, scene: &Scene) -> Option<String> {
        let n = self.order.len();
        Some(match self.method {
            Method::None => return None,
            Method::Blended => format!(
                "blended: {n} object(s) {} over the opaque ones, in the opaque pass",
                scene.output.transparency.method.name()
            ),
            Method::Under => format!("under: {n} object(s) front to back into a layer, composited"),
            Method::Coverage(f) => format!(
                "{}: {n} object(s) coverage-tested in the opaque pass",
                f.name()
            ),
            Method::AlphaToCoverage => {
                format!("alpha to coverage: {n} object(s) in the multisampled pass")
            }
            Method::Peel { layers } => {
                format!("depth peeling: {layers} peels of {n} object(s), composited")
            }
            Method::Weighted { weight, format, .. } => format!(
                "weighted ({}): {n} object(s) into {format:?} accumulation, composited",
                WeightFn::NAMES[WeightFn::ALL
                    .iter()
                    .position(|w| *w == weight)
                    .expect("listed")]
            ),
            Method::List { capacity } => {
                format!(
                    "per-pixel lists: {n} object(s), {capacity} fragments a pixel, sorted and resolved"
                )
            }
        })
    }
}

/// The weighted blended composite of a weight function.
pub(crate) fn weighted_composite(w: WeightFn) -> CompositePass {
    CompositePass::Weighted(match w {
        WeightFn::McGuireBavoil => WeightedComposite::McGuireBavoil,
        WeightFn::Meshkin => WeightedComposite::Meshkin,
        WeightFn::Average => WeightedComposite::Average,
    })
}
