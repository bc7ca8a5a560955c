//! Sampling and reconstruction: where a pixel's samples lie, how a
//! resolve weighs them, and which rendered frames hold them — pure f64
//! math shared by the runtime (which renders and resolves) and the
//! reference (which traces the same samples), so both compute one
//! definition.
//!
//! Offsets are from the pixel centre, in pixels, x to the right and y
//! down the image. A pattern gives each pixel its samples; a pattern may
//! mirror in alternate pixels (FLIPQUAD), so samples are given per parity
//! class `(x % 2, y % 2)`.
//!
//! Samples are rendered as *frames*: one full-resolution image per
//! distinct fractional sample position, the projection shifted so that
//! pixel `k` of frame `f` holds the shade at image position `k + f`. A
//! [`Plan`] lists, for each parity class of output pixel, the taps of the
//! resolve — `(frame, pixel offset, weight)` — with every distinct sample
//! counted once even where pixels share it.
//!
//! ```
//! use glaze_sampling::{Filter, Pattern, plan, samples};
//! let set = samples(Pattern::Rgss, 4, 0).unwrap();
//! let p = plan(&set, Some((Filter::Box, 0.5))).unwrap();
//! assert_eq!(p.frames.len(), 4);
//! let w: f64 = p.classes[0].iter().map(|t| t.weight).sum();
//! assert!((w - 1.0).abs() < 1e-12);
//! ```

use std::collections::BTreeMap;

/// Where a pixel's samples lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    /// n × n regular grid: ((i + ½)/n − ½, (j + ½)/n − ½).
    Grid,
    /// The Vulkan/D3D standard 4× positions (rotated grid).
    Rgss,
    /// One uniform random point in each of n × n strata, from a seed.
    Jitter,
    /// The first N points of the Halton (2, 3) sequence, minus ½.
    Halton,
    /// The centre (weight ½) and the four corners (⅛ each), the corners
    /// shared with the neighbours.
    Quincunx,
    /// Four samples on the pixel's edges, shared with the neighbours, the
    /// pattern mirrored in alternate pixels (Akenine-Möller & Ström 2003).
    Flipquad,
}

impl Pattern {
    pub const NAMES: [&'static str; 6] =
        ["grid", "rgss", "jitter", "halton", "quincunx", "flipquad"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "grid" => Self::Grid,
            "rgss" => Self::Rgss,
            "jitter" => Self::Jitter,
            "halton" => Self::Halton,
            "quincunx" => Self::Quincunx,
            "flipquad" => Self::Flipquad,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether the pattern carries its own weights (and takes no filter).
    pub fn weighted(self) -> bool {
        self == Self::Quincunx
    }

    /// The sample counts the pattern takes, for messages.
    pub fn counts(self) -> &'static str {
        match self {
            Self::Grid | Self::Jitter => "a square: 1, 4, 9, 16, 25, 36, 49 or 64",
            Self::Halton => "1 to 64",
            Self::Rgss | Self::Flipquad => "4",
            Self::Quincunx => "5",
        }
    }
}

/// How a resolve weighs a sample by its offset from the output pixel's
/// centre (separable, normalised over the samples taken).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// 1 within `radius` on both axes.
    Box,
    /// (1 − |x|/r)(1 − |y|/r).
    Tent,
    /// exp(−(x² + y²) / 2σ²), σ = r/3, cut at r.
    Gaussian,
    /// sinc(x) sinc(x/r) sinc(y) sinc(y/r): negative lobes.
    Lanczos,
}

impl Filter {
    pub const NAMES: [&'static str; 4] = ["box", "tent", "gaussian", "lanczos"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "box" => Self::Box,
            "tent" => Self::Tent,
            "gaussian" => Self::Gaussian,
            "lanczos" => Self::Lanczos,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The default support radius in pixels.
    pub fn default_radius(self) -> f64 {
        match self {
            Self::Box => 0.5,
            Self::Tent => 1.0,
            Self::Gaussian => 1.5,
            Self::Lanczos => 2.0,
        }
    }

    /// The filter's weight at offset (x, y), 0 outside its support.
    pub fn weight(self, radius: f64, x: f64, y: f64) -> f64 {
        let inside = x.abs() <= radius && y.abs() <= radius;
        if !inside {
            return 0.0;
        }
        let sinc = |t: f64| {
            if t.abs() < 1e-12 {
                1.0
            } else {
                let a = std::f64::consts::PI * t;
                a.sin() / a
            }
        };
        match self {
            Self::Box => 1.0,
            Self::Tent => (1.0 - x.abs() / radius) * (1.0 - y.abs() / radius),
            Self::Gaussian => {
                let s = radius / 3.0;
                (-(x * x + y * y) / (2.0 * s * s)).exp()
            }
            Self::Lanczos => sinc(x) * sinc(x / radius) * sinc(y) * sinc(y / radius),
        }
    }
}

/// One sample of a pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// From the pixel centre, in pixels (x right, y down).
    pub offset: (f64, f64),
    /// The pattern's own weight (1 unless the pattern is weighted).
    pub weight: f64,
}

/// Every pixel's samples, per parity class `(x % 2) + 2 (y % 2)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleSet {
    pub pattern: Pattern,
    pub classes: [Vec<Sample>; 4],
}

/// The most samples a pattern may take: 64 frames of the image (for SSAA
/// held at once: 64 × 16 bytes a pixel), and the resolve stays far inside
/// llvmpipe's loop limit.
pub const MAX_SAMPLES: u32 = 64;

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SamplingError {
    #[error("pattern `{pattern}` takes {counts} samples, not {samples}")]
    Count {
        pattern: &'static str,
        counts: &'static str,
        samples: u32,
    },
    #[error("a filter radius must be positive and at most 4 pixels, not {0}")]
    Radius(String),
    #[error("pattern `quincunx` weighs its own samples; it takes no filter")]
    WeightedFilter,
}

fn square_root(samples: u32) -> Option<u32> {
    let n = (samples as f64).sqrt().round() as u32;
    (n * n == samples && n >= 1).then_some(n)
}

/// The radical inverse of `i` in `base` (Halton).
fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// splitmix64: a deterministic stream from the seed.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The samples of a pattern.
pub fn samples(pattern: Pattern, count: u32, seed: u64) -> Result<SampleSet, SamplingError> {
    let bad = || SamplingError::Count {
        pattern: pattern.name(),
        counts: pattern.counts(),
        samples: count,
    };
    let plain = |offsets: Vec<(f64, f64)>| {
        let s: Vec<Sample> = offsets
            .into_iter()
            .map(|offset| Sample {
                offset,
                weight: 1.0,
            })
            .collect();
        [s.clone(), s.clone(), s.clone(), s]
    };
    let classes = match pattern {
        Pattern::Grid => {
            let n = square_root(count)
                .filter(|_| count <= MAX_SAMPLES)
                .ok_or_else(bad)?;
            let mut v = Vec::new();
            for j in 0..n {
                for i in 0..n {
                    v.push((
                        (i as f64 + 0.5) / n as f64 - 0.5,
                        (j as f64 + 0.5) / n as f64 - 0.5,
                    ));
                }
            }
            plain(v)
        }
        Pattern::Rgss => {
            if count != 4 {
                return Err(bad());
            }
            plain(vec![
                (-0.125, -0.375),
                (0.375, -0.125),
                (-0.375, 0.125),
                (0.125, 0.375),
            ])
        }
        Pattern::Jitter => {
            let n = square_root(count)
                .filter(|_| count <= MAX_SAMPLES)
                .ok_or_else(bad)?;
            let mut state = seed;
            let mut unit = || (splitmix(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            let mut v = Vec::new();
            for j in 0..n {
                for i in 0..n {
                    v.push((
                        (i as f64 + unit()) / n as f64 - 0.5,
                        (j as f64 + unit()) / n as f64 - 0.5,
                    ));
                }
            }
            plain(v)
        }
        Pattern::Halton => {
            if count == 0 || count > MAX_SAMPLES {
                return Err(bad());
            }
            // Halton index 0 is (0, 0); the sequence starts at 1.
            plain(
                (1..=count as u64)
                    .map(|i| (radical_inverse(i, 2) - 0.5, radical_inverse(i, 3) - 0.5))
                    .collect(),
            )
        }
        Pattern::Quincunx => {
            if count != 5 {
                return Err(bad());
            }
            let mut v = vec![Sample {
                offset: (0.0, 0.0),
                weight: 0.5,
            }];
            for (x, y) in [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)] {
                v.push(Sample {
                    offset: (x, y),
                    weight: 0.125,
                });
            }
            [v.clone(), v.clone(), v.clone(), v]
        }
        Pattern::Flipquad => {
            if count != 4 {
                return Err(bad());
            }
            // In pixel-corner coordinates [0, 1]²: (1/3, 0), (1, 1/3),
            // (2/3, 1), (0, 2/3) — one sample on each edge — mirrored in x
            // in odd columns and in y in odd rows, so that neighbours share
            // the samples on their common edge (Akenine-Möller & Ström,
            // "FLIPQUAD: Low-Cost Multisampling Rasterization", 2003).
            let base = [
                (1.0 / 3.0, 0.0),
                (1.0, 1.0 / 3.0),
                (2.0 / 3.0, 1.0),
                (0.0, 2.0 / 3.0),
            ];
            let class = |mx: bool, my: bool| -> Vec<Sample> {
                base.iter()
                    .map(|&(x, y)| {
                        let x = if mx { 1.0 - x } else { x };
                        let y = if my { 1.0 - y } else { y };
                        Sample {
                            offset: (x - 0.5, y - 0.5),
                            weight: 1.0,
                        }
                    })
                    .collect()
            };
            [
                class(false, false),
                class(true, false),
                class(false, true),
                class(true, true),
            ]
        }
    };
    Ok(SampleSet { pattern, classes })
}

/// The standard sample positions of a multisampled target with `count`
/// samples, as offsets from the pixel centre: Vulkan's
/// `standardSampleLocations` table (the same as Direct3D's standard
/// patterns), which lavapipe and llvmpipe use. `None` for other counts.
pub fn msaa_positions(count: u32) -> Option<Vec<(f64, f64)>> {
    // In sixteenths of a pixel from the top-left corner.
    let table: &[(u8, u8)] = match count {
        1 => &[(8, 8)],
        2 => &[(12, 12), (4, 4)],
        4 => &[(6, 2), (14, 6), (2, 10), (10, 14)],
        8 => &[
            (9, 5),
            (7, 11),
            (13, 9),
            (5, 3),
            (3, 13),
            (1, 7),
            (11, 15),
            (15, 1),
        ],
        16 => &[
            (9, 9),
            (7, 5),
            (5, 10),
            (12, 7),
            (3, 6),
            (10, 13),
            (13, 11),
            (11, 3),
            (6, 14),
            (8, 1),
            (4, 2),
            (2, 12),
            (0, 8),
            (15, 4),
            (14, 15),
            (1, 0),
        ],
        _ => return None,
    };
    Some(
        table
            .iter()
            .map(|&(x, y)| (x as f64 / 16.0 - 0.5, y as f64 / 16.0 - 0.5))
            .collect(),
    )
}

/// One term of a resolve: the sample in frame `frame` at pixel
/// `output + (dx, dy)`, times `weight`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tap {
    pub frame: u32,
    pub dx: i32,
    pub dy: i32,
    /// The sample's offset from the output pixel's centre.
    pub offset: (f64, f64),
    pub weight: f64,
}

/// Frames to render and, per parity class of output pixel, the taps of
/// its resolve.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Fractional sample positions, from the pixel's top-left corner, in
    /// [0, 1)²: frame `f` holds at pixel `k` the shade at `k + frames[f]`.
    pub frames: Vec<(f64, f64)>,
    pub classes: [Vec<Tap>; 4],
}

/// Exact fractions (samples sit on thirds, eighths, halves): positions
/// compared after rounding to 1e-9 px.
fn quantise(x: f64) -> i64 {
    (x * 1e9).round() as i64
}

/// The resolve of a sample set: with a filter (`None` for a weighted
/// pattern), every distinct sample of the neighbourhood within the
/// filter's support, weighted by it and normalised; weighted patterns take
/// their own samples at their weights. Where a filter's weights sum to
/// nearly nothing (a lanczos lobe cancelling), the box weights of the
/// pixel's own samples stand in.
pub fn plan(set: &SampleSet, filter: Option<(Filter, f64)>) -> Result<Plan, SamplingError> {
    if set.pattern.weighted() && filter.is_some() {
        return Err(SamplingError::WeightedFilter);
    }
    if let Some((_, r)) = filter
        && !(r > 0.0 && r <= 4.0)
    {
        return Err(SamplingError::Radius(r.to_string()));
    }
    let mut frames: Vec<(f64, f64)> = Vec::new();
    let mut frame_of = |fx: f64, fy: f64| -> u32 {
        let key = (quantise(fx), quantise(fy));
        match frames
            .iter()
            .position(|f| (quantise(f.0), quantise(f.1)) == key)
        {
            Some(i) => i as u32,
            None => {
                frames.push((fx, fy));
                (frames.len() - 1) as u32
            }
        }
    };
    // A sample of pixel q (corner coordinates) at offset o lies at
    // q + ½ + o: frame frac(·), pixel floor(·).
    let locate = |qx: i32, qy: i32, o: (f64, f64), frame_of: &mut dyn FnMut(f64, f64) -> u32| {
        let (ax, ay) = (qx as f64 + 0.5 + o.0, qy as f64 + 0.5 + o.1);
        let (kx, ky) = ((ax + 1e-9).floor(), (ay + 1e-9).floor());
        let (fx, fy) = ((ax - kx).max(0.0), (ay - ky).max(0.0));
        (frame_of(fx, fy), kx as i32, ky as i32, (ax, ay))
    };
    let mut classes: [Vec<Tap>; 4] = Default::default();
    for (c, taps) in classes.iter_mut().enumerate() {
        // The output pixel: a representative of the class at (cx, cy).
        let (px, py) = ((c % 2) as i32, (c / 2) as i32);
        let centre = (px as f64 + 0.5, py as f64 + 0.5);
        let own = |frame_of: &mut dyn FnMut(f64, f64) -> u32| -> Vec<Tap> {
            set.classes[c]
                .iter()
                .map(|s| {
                    let (f, kx, ky, a) = locate(px, py, s.offset, frame_of);
                    Tap {
                        frame: f,
                        dx: kx - px,
                        dy: ky - py,
                        offset: (a.0 - centre.0, a.1 - centre.1),
                        weight: s.weight,
                    }
                })
                .collect()
        };
        let mut list: Vec<Tap> = match filter {
            None => own(&mut frame_of),
            Some((fil, r)) => {
                // Distinct samples of every pixel whose samples can reach
                // the support.
                let reach = r.ceil() as i32 + 1;
                let mut seen: BTreeMap<(u32, i32, i32), Tap> = BTreeMap::new();
                for qy in py - reach..=py + reach {
                    for qx in px - reach..=px + reach {
                        let class = (qx.rem_euclid(2) + 2 * qy.rem_euclid(2)) as usize;
                        for s in &set.classes[class] {
                            let (f, kx, ky, a) = locate(qx, qy, s.offset, &mut frame_of);
                            let off = (a.0 - centre.0, a.1 - centre.1);
                            let w = fil.weight(r, off.0, off.1);
                            if w != 0.0 {
                                seen.entry((f, kx, ky)).or_insert(Tap {
                                    frame: f,
                                    dx: kx - px,
                                    dy: ky - py,
                                    offset: off,
                                    weight: w,
                                });
                            }
                        }
                    }
                }
                let list: Vec<Tap> = seen.into_values().collect();
                let sum: f64 = list.iter().map(|t| t.weight).sum();
                if sum.abs() < 1e-6 {
                    own(&mut frame_of)
                } else {
                    list
                }
            }
        };
        let sum: f64 = list.iter().map(|t| t.weight).sum();
        for t in &mut list {
            t.weight /= sum;
        }
        *taps = list;
    }
    Ok(Plan { frames, classes })
}

impl Plan {
    /// The resolve of one output pixel from `sample(frame, x, y)`, with
    /// coordinates clamped to the image, and negative results (a lanczos
    /// lobe) clamped to zero.
    pub fn resolve(
        &self,
        width: u32,
        height: u32,
        x: u32,
        y: u32,
        sample: &mut dyn FnMut(u32, u32, u32) -> [f64; 3],
    ) -> [f64; 3] {
        let class = ((x % 2) + 2 * (y % 2)) as usize;
        let mut c = [0.0; 3];
        for t in &self.classes[class] {
            let sx = (x as i64 + t.dx as i64).clamp(0, width as i64 - 1) as u32;
            let sy = (y as i64 + t.dy as i64).clamp(0, height as i64 - 1) as u32;
            let s = sample(t.frame, sx, sy);
            for k in 0..3 {
                c[k] += t.weight * s[k];
            }
        }
        c.map(|v| v.max(0.0))
    }

    /// Taps across all classes.
    pub fn taps(&self) -> usize {
        self.classes.iter().map(Vec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_match_their_definitions() {
        let g = samples(Pattern::Grid, 4, 0).unwrap();
        let offs: Vec<_> = g.classes[0].iter().map(|s| s.offset).collect();
        assert_eq!(
            offs,
            [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)]
        );
        let h = samples(Pattern::Halton, 2, 0).unwrap();
        assert_eq!(h.classes[0][0].offset, (0.0, 1.0 / 3.0 - 0.5));
        assert_eq!(h.classes[0][1].offset, (-0.25, 2.0 / 3.0 - 0.5));
        let j1 = samples(Pattern::Jitter, 9, 7).unwrap();
        let j2 = samples(Pattern::Jitter, 9, 7).unwrap();
        let j3 = samples(Pattern::Jitter, 9, 8).unwrap();
        assert_eq!(j1, j2, "deterministic");
        assert_ne!(j1, j3);
        for (i, s) in j1.classes[0].iter().enumerate() {
            let (ix, iy) = (i % 3, i / 3);
            assert!(
                (s.offset.0 + 0.5) * 3.0 >= ix as f64 && (s.offset.0 + 0.5) * 3.0 < ix as f64 + 1.0
            );
            assert!(
                (s.offset.1 + 0.5) * 3.0 >= iy as f64 && (s.offset.1 + 0.5) * 3.0 < iy as f64 + 1.0
            );
        }
        assert!(samples(Pattern::Grid, 5, 0).is_err());
        assert!(samples(Pattern::Grid, 81, 0).is_err());
        assert!(samples(Pattern::Rgss, 8, 0).is_err());
    }

    #[test]
    fn msaa_positions_are_the_standard_ones() {
        // 4×: the rotated grid, the same as RGSS.
        let rgss: Vec<_> = samples(Pattern::Rgss, 4, 0).unwrap().classes[0]
            .iter()
            .map(|s| s.offset)
            .collect();
        assert_eq!(msaa_positions(4).unwrap(), rgss);
        for n in [1, 2, 4, 8, 16] {
            let p = msaa_positions(n).unwrap();
            assert_eq!(p.len(), n as usize);
            // Inside the pixel, all distinct, centred on average.
            for &(x, y) in &p {
                assert!((-0.5..0.5).contains(&x) && (-0.5..0.5).contains(&y));
            }
            let mx: f64 = p.iter().map(|s| s.0).sum::<f64>() / n as f64;
            assert!(mx.abs() <= 1.0 / 16.0, "{n}: {mx}");
        }
        assert!(msaa_positions(3).is_none());
    }

    #[test]
    fn shared_samples_are_rendered_and_counted_once() {
        // Quincunx: the centre frame and the corner frame; the corners are
        // shared, and each pixel weighs its own five.
        let q = plan(&samples(Pattern::Quincunx, 5, 0).unwrap(), None).unwrap();
        assert_eq!(q.frames.len(), 2);
        assert_eq!(q.classes[0].len(), 5);
        // FLIPQUAD: edge samples; the box of radius ½ takes exactly the
        // pixel's own four, each shared with one neighbour.
        let f = plan(
            &samples(Pattern::Flipquad, 4, 0).unwrap(),
            Some((Filter::Box, 0.5)),
        )
        .unwrap();
        for c in &f.classes {
            assert_eq!(c.len(), 4, "{c:?}");
            for t in c {
                assert!((t.weight - 0.25).abs() < 1e-12);
            }
        }
        // Two samples per pixel on average: four frames (1/3 and 2/3
        // along each edge family).
        assert_eq!(f.frames.len(), 4);
    }

    #[test]
    fn filters_normalise_and_lanczos_has_negative_lobes() {
        let set = samples(Pattern::Grid, 16, 0).unwrap();
        for (fil, r) in [
            (Filter::Box, 0.5),
            (Filter::Tent, 1.0),
            (Filter::Gaussian, 1.5),
            (Filter::Lanczos, 2.0),
        ] {
            let p = plan(&set, Some((fil, r))).unwrap();
            for c in &p.classes {
                let s: f64 = c.iter().map(|t| t.weight).sum();
                assert!((s - 1.0).abs() < 1e-9, "{fil:?}");
            }
            if fil == Filter::Lanczos {
                assert!(p.classes[0].iter().any(|t| t.weight < 0.0));
            }
            if fil == Filter::Box {
                assert_eq!(p.classes[0].len(), 16);
            }
        }
        // A negative resolve is clamped to zero.
        let p = plan(&set, Some((Filter::Lanczos, 2.0))).unwrap();
        let mut dark_next_to_bright =
            |_f: u32, x: u32, _y: u32| if x == 2 { [1.0; 3] } else { [0.0; 3] };
        let v = p.resolve(8, 8, 4, 4, &mut dark_next_to_bright);
        assert!(v.iter().all(|c| *c >= 0.0));
        assert!(plan(&set, Some((Filter::Box, 0.0))).is_err());
        assert!(
            plan(
                &samples(Pattern::Quincunx, 5, 0).unwrap(),
                Some((Filter::Box, 0.5))
            )
            .is_err()
        );
    }
}

/// Coverage thresholds of the transparency methods that test coverage
/// per pixel: one definition for the runtime's shaders
/// (`glaze_graph::FragmentOutput`) and the reference.
pub mod coverage {
    /// The 4×4 Bayer (ordered dither) matrix.
    const BAYER4: [u32; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];

    /// The screen door's threshold at pixel (x, y): (M + ½)/16. A
    /// fragment survives where α exceeds it.
    pub fn bayer4(x: u32, y: u32) -> f64 {
        (BAYER4[((y % 4) * 4 + x % 4) as usize] as f64 + 0.5) / 16.0
    }

    /// PCG's output permutation of one LCG step (O'Neill 2014), as a hash.
    pub fn pcg(v: u32) -> u32 {
        let s = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
        let w = ((s >> ((s >> 28) + 4)) ^ s).wrapping_mul(277_803_737);
        (w >> 22) ^ w
    }

    /// Stochastic coverage at pixel (x, y) in sample frame `frame` for an
    /// object of seed `seed`: a number in [0, 1) with 24 bits. A fragment
    /// survives where α exceeds it.
    pub fn stochastic(x: u32, y: u32, frame: u32, seed: u32) -> f64 {
        let h = pcg(x ^ pcg(y ^ pcg(frame ^ pcg(seed))));
        (h >> 8) as f64 / 16_777_216.0
    }

    /// An object's seed: its index in the scene mixed with the scene's
    /// seed.
    pub fn object_seed(object: u32, scene_seed: u64) -> u32 {
        pcg(object ^ pcg(scene_seed as u32 ^ (scene_seed >> 32) as u32))
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn thresholds_cover_the_unit_interval() {
            let mut t: Vec<f64> = (0..16).map(|i| bayer4(i % 4, i / 4)).collect();
            t.sort_by(f64::total_cmp);
            for (k, v) in t.iter().enumerate() {
                assert_eq!(*v, (k as f64 + 0.5) / 16.0);
            }
            // Stochastic coverage is uniform: the mean of many is ½.
            let n = 1 << 14;
            let mean: f64 = (0..n)
                .map(|i| stochastic(i % 128, i / 128, 3, 7))
                .sum::<f64>()
                / n as f64;
            assert!((mean - 0.5).abs() < 0.01, "{mean}");
            assert!((0..n).all(|i| (0.0..1.0).contains(&stochastic(i, 0, 0, 0))));
        }
    }
}
