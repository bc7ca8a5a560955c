//! Antialiasing on the GPU, as the scene's `[output.antialias]` asks:
//! which sample frames are drawn, into which targets, and the pass that
//! turns them into the frame's one colour per pixel. Without
//! `[output.antialias]` nothing here runs or is allocated.

use glaze_sampling::Plan;
use glaze_scene::{AaMethod, Morphological, Scene};

use super::draws::FrameParams;
use super::graph::SamplingShape;
use wgpu::util::DeviceExt;

/// How a frame samples.
pub(super) enum Sampling {
    /// One sample at each pixel centre.
    Single,
    /// One frame per distinct sample position, all held in a texture array
    /// (`held`, SSAA) or summed into an accumulation buffer as each is
    /// drawn; resolved through the plan's taps.
    Frames {
        plan: Plan,
        held: bool,
        what: String,
    },
    /// A multisampled target, shaded once per pixel.
    Msaa { samples: u32 },
    /// The one-sample image, post-processed.
    Morphological(Morphological),
}

impl Sampling {
    pub fn of(scene: &Scene) -> Self {
        // Stochastic transparency renders frames of its own (it combines
        // with no supersampling; the scene checks that): each one random
        // coverage of every blended object, averaged by a box.
        if let glaze_scene::TransparencyMethod::Stochastic { samples, .. } =
            scene.output.transparency.method
            && scene
                .objects
                .iter()
                .any(|o| o.blend != glaze_scene::Blend::Opaque)
        {
            let n = samples as usize;
            let taps: Vec<glaze_sampling::Tap> = (0..samples)
                .map(|f| glaze_sampling::Tap {
                    frame: f,
                    dx: 0,
                    dy: 0,
                    offset: (0.0, 0.0),
                    weight: 1.0 / samples as f64,
                })
                .collect();
            return Self::Frames {
                plan: Plan {
                    frames: vec![(0.5, 0.5); n],
                    classes: [taps.clone(), taps.clone(), taps.clone(), taps],
                },
                held: false,
                what: format!("stochastic transparency, {samples} frames averaged"),
            };
        }
        let Some(aa) = &scene.output.antialias else {
            return Self::Single;
        };
        match &aa.method {
            AaMethod::Ssaa(ss) | AaMethod::Accumulation(ss) => {
                let filter = match ss.filter {
                    Some((f, r)) => format!(" through {} r={r}", f.name()),
                    None => " at its own weights".into(),
                };
                Self::Frames {
                    plan: ss.plan(),
                    held: matches!(aa.method, AaMethod::Ssaa(_)),
                    what: format!("{} {}{filter}", ss.pattern.name(), ss.samples),
                }
            }
            AaMethod::Msaa { samples } => Self::Msaa { samples: *samples },
            AaMethod::Morphological(m) => Self::Morphological(*m),
        }
    }

    /// Each sample frame drawn: its position and `frame.pass` (the
    /// stochastic frame's index; the image width and list capacity).
    pub fn frames(&self, scene: &Scene) -> Vec<FrameParams> {
        let list = match scene.output.transparency.method {
            glaze_scene::TransparencyMethod::PerPixelList { max_fragments } => max_fragments,
            _ => 0,
        };
        let offsets = match self {
            Self::Frames { plan, .. } => plan.frames.clone(),
            _ => vec![(0.5, 0.5)],
        };
        let stochastic = matches!(
            scene.output.transparency.method,
            glaze_scene::TransparencyMethod::Stochastic { .. }
        );
        offsets
            .into_iter()
            .enumerate()
            .map(|(i, offset)| FrameParams {
                offset,
                pass: if stochastic {
                    [i as u32, 0, 0, 0]
                } else {
                    [scene.output.width, list, 0, 0]
                },
            })
            .collect()
    }

    /// The sampling as the frame's pass graph sees it: `hardware`, the
    /// device resolves MSAA itself (GL).
    pub fn shape(&self, hardware: bool) -> SamplingShape {
        match self {
            Self::Single | Self::Msaa { samples: 1 } => SamplingShape::Single,
            Self::Morphological(m) => SamplingShape::Morphological([
                m.threshold as f32,
                m.relative as f32,
                m.subpixel as f32,
            ]),
            Self::Frames {
                plan, held: true, ..
            } => SamplingShape::Held {
                frames: plan.frames.len(),
            },
            Self::Frames {
                plan, held: false, ..
            } => SamplingShape::Accumulated {
                frames: plan.frames.len(),
            },
            Self::Msaa { samples } if hardware => SamplingShape::MsaaHardware { samples: *samples },
            Self::Msaa { samples } => SamplingShape::Msaa { samples: *samples },
        }
    }

    /// The plan whose taps the resolve reads, for frame sampling.
    pub fn plan(&self) -> Option<&Plan> {
        match self {
            Self::Frames { plan, .. } => Some(plan),
            _ => None,
        }
    }
}

/// The taps of a plan as the resolve passes read them (`GlazeTap`: layer,
/// dx, dy, weight — 16 bytes), ordered by `order`, and per group of
/// `order`'s first key the ranges of each parity class.
pub(super) struct TapBuffers {
    pub taps: wgpu::Buffer,
    /// One `GlazeRanges` uniform per frame (accumulation) or one for all
    /// (SSAA).
    pub ranges: Vec<wgpu::Buffer>,
}

impl TapBuffers {
    /// For SSAA: every tap, grouped by class.
    pub fn all(device: &wgpu::Device, plan: &Plan) -> Self {
        let mut bytes = Vec::new();
        let mut ranges = [[0u32; 4]; 4];
        let mut n = 0u32;
        for (c, taps) in plan.classes.iter().enumerate() {
            ranges[c][0] = n;
            for t in taps {
                push_tap(&mut bytes, t);
                n += 1;
            }
            ranges[c][1] = n;
        }
        Self {
            taps: storage(device, &bytes),
            ranges: vec![ranges_buffer(device, &ranges)],
        }
    }

    /// For accumulation: per frame, its taps grouped by class; the last
    /// frame's ranges flag the final clamp.
    pub fn per_frame(device: &wgpu::Device, plan: &Plan) -> Self {
        let mut bytes = Vec::new();
        let mut all_ranges = Vec::new();
        let mut n = 0u32;
        let frames = plan.frames.len() as u32;
        for f in 0..frames {
            let mut ranges = [[0u32; 4]; 4];
            for (c, taps) in plan.classes.iter().enumerate() {
                ranges[c][0] = n;
                for t in taps.iter().filter(|t| t.frame == f) {
                    push_tap(&mut bytes, t);
                    n += 1;
                }
                ranges[c][1] = n;
            }
            ranges[0][2] = u32::from(f + 1 == frames);
            all_ranges.push(ranges_buffer(device, &ranges));
        }
        Self {
            taps: storage(device, &bytes),
            ranges: all_ranges,
        }
    }
}

fn push_tap(bytes: &mut Vec<u8>, t: &glaze_sampling::Tap) {
    bytes.extend(t.frame.to_le_bytes());
    bytes.extend(t.dx.to_le_bytes());
    bytes.extend(t.dy.to_le_bytes());
    bytes.extend((t.weight as f32).to_le_bytes());
}

fn storage(device: &wgpu::Device, bytes: &[u8]) -> wgpu::Buffer {
    // A class may have no taps in a frame; the buffer is never empty.
    let mut b = bytes.to_vec();
    b.resize(b.len().max(16), 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("taps"),
        contents: &b,
        usage: wgpu::BufferUsages::STORAGE,
    })
}

fn ranges_buffer(device: &wgpu::Device, ranges: &[[u32; 4]; 4]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("tap ranges"),
        contents: bytemuck::cast_slice(ranges),
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// A small uniform of f32 or u32 values, padded to 16 bytes.
pub(super) fn uniform(device: &wgpu::Device, words: &[[u8; 4]]) -> wgpu::Buffer {
    let mut bytes: Vec<u8> = words.iter().flatten().copied().collect();
    bytes.resize(bytes.len().div_ceil(16).max(1) * 16, 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("antialias params"),
        contents: &bytes,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}
