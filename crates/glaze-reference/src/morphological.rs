//! The morphological antialiasing pass in f64: FXAA 3.11's quality path
//! (T. Lottes, "FXAA", NVIDIA white paper, 2009; FXAA 3.11 source, 2011)
//! with whole-pixel steps. It is the definition the GPU pass
//! (`glaze_pass::aa_pass(Morphological)`) implements, step for step:
//!
//! 1. luma `L = √max(Y, 0)`, `Y` the Rec. 709 luminance of the linear
//!    colour (√ as a cheap perceptual curve, as FXAA wants);
//! 2. the pixel is left alone unless the luma range of its cross (N, S,
//!    W, E and itself) is at least `max(threshold, relative × max)`;
//! 3. the edge is horizontal or vertical by which second differences of
//!    the 3×3 neighbourhood are larger;
//! 4. the edge's other side is the neighbour across it with the larger
//!    luma step; the search walks along the edge, one pixel a step, up to
//!    `SEARCH` pixels each way, until the mean luma of the pixel pair
//!    straddling the edge leaves the edge's mean by a quarter of its step;
//! 5. a pixel nearer one end of the span than the other blends towards
//!    the other side by `½ − distance/span`, where the luma at that end
//!    says the edge bends towards it;
//! 6. single-pixel features blend by `subpixel × smoothstep(…)²` of the
//!    contrast of the 3×3 average;
//! 7. reads beyond the image are clamped to its edge.

use glam::DVec3;
use glaze_scene::Morphological;

/// Pixels the edge search walks each way.
pub const SEARCH: i32 = 32;

fn luma(c: DVec3) -> f64 {
    c.dot(DVec3::new(0.2126, 0.7152, 0.0722)).max(0.0).sqrt()
}

/// Applies the pass to a `width` × `height` image, rows from the top.
pub fn morphological(width: u32, height: u32, image: &[DVec3], m: &Morphological) -> Vec<DVec3> {
    let (w, h) = (width as i32, height as i32);
    let at = |x: i32, y: i32| image[(y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize];
    let l = |x: i32, y: i32| luma(at(x, y));
    let mut out = Vec::with_capacity(image.len());
    for y in 0..h {
        for x in 0..w {
            out.push(pixel(x, y, &at, &l, m));
        }
    }
    out
}

fn pixel(
    x: i32,
    y: i32,
    at: &dyn Fn(i32, i32) -> DVec3,
    l: &dyn Fn(i32, i32) -> f64,
    m: &Morphological,
) -> DVec3 {
    let lm = l(x, y);
    let (ln, ls, lw, le) = (l(x, y - 1), l(x, y + 1), l(x - 1, y), l(x + 1, y));
    let hi = lm.max(ln).max(ls).max(lw).max(le);
    let lo = lm.min(ln).min(ls).min(lw).min(le);
    let range = hi - lo;
    if range <= 0.0 || range < m.threshold.max(m.relative * hi) {
        return at(x, y);
    }
    let (lnw, lne, lsw, lse) = (
        l(x - 1, y - 1),
        l(x + 1, y - 1),
        l(x - 1, y + 1),
        l(x + 1, y + 1),
    );
    let edge_h = (lnw + lsw - 2.0 * lw).abs()
        + 2.0 * (ln + ls - 2.0 * lm).abs()
        + (lne + lse - 2.0 * le).abs();
    let edge_v = (lnw + lne - 2.0 * ln).abs()
        + 2.0 * (lw + le - 2.0 * lm).abs()
        + (lsw + lse - 2.0 * ls).abs();
    let horizontal = edge_h >= edge_v;
    // Subpixel blend from the contrast of the 3×3 average.
    let average = (2.0 * (ln + ls + lw + le) + (lnw + lne + lsw + lse)) / 12.0;
    let sc = ((average - lm).abs() / range).clamp(0.0, 1.0);
    let sf = (3.0 - 2.0 * sc) * sc * sc;
    let subpix = sf * sf * m.subpixel;
    // Across the edge: the negative side (N or W) or the positive one.
    let (l1, l2) = if horizontal { (ln, ls) } else { (lw, le) };
    let (g1, g2) = (l1 - lm, l2 - lm);
    let negative = g1.abs() >= g2.abs();
    let gradient = g1.abs().max(g2.abs());
    let step = if negative { -1 } else { 1 };
    let pair = if negative { l1 } else { l2 };
    let local = 0.5 * (lm + pair);
    let scaled = 0.25 * gradient;
    let (along, across) = if horizontal {
        ((1, 0), (0, step))
    } else {
        ((0, 1), (step, 0))
    };
    // The mean luma of the pair straddling the edge, k pixels along,
    // relative to the edge's mean.
    let end = |k: i32| {
        let (px, py) = (x + k * along.0, y + k * along.1);
        0.5 * (l(px, py) + l(px + across.0, py + across.1)) - local
    };
    let mut dn = SEARCH;
    let mut en = end(-SEARCH);
    for k in 1..=SEARCH {
        let e = end(-k);
        if e.abs() >= scaled {
            dn = k;
            en = e;
            break;
        }
    }
    let mut dp = SEARCH;
    let mut ep = end(SEARCH);
    for k in 1..=SEARCH {
        let e = end(k);
        if e.abs() >= scaled {
            dp = k;
            ep = e;
            break;
        }
    }
    let below = lm - local < 0.0;
    let good_n = (en < 0.0) != below;
    let good_p = (ep < 0.0) != below;
    let (dst, good) = if dn < dp { (dn, good_n) } else { (dp, good_p) };
    let span = (dn + dp) as f64;
    let offset = if good { 0.5 - dst as f64 / span } else { 0.0 };
    let offset = offset.max(subpix);
    let me = at(x, y);
    let other = at(x + across.0, y + across.1);
    me + (other - me) * offset
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Morphological {
        Morphological {
            threshold: 0.0833,
            relative: 0.166,
            subpixel: 0.75,
        }
    }

    #[test]
    fn flat_images_and_zero_thresholds_stay_defined() {
        let img = vec![DVec3::splat(0.5); 16];
        let zero = Morphological {
            threshold: 0.0,
            relative: 0.0,
            subpixel: 1.0,
        };
        assert_eq!(morphological(4, 4, &img, &zero), img, "no range, no blend");
        let one = [DVec3::new(3.0e38, 0.0, 0.0)];
        let out = morphological(1, 1, &one, &params());
        assert_eq!(out, one, "a 1x1 image has no edge");
    }

    #[test]
    fn a_stair_step_edge_is_blended_and_stays_in_range() {
        // A nearly horizontal edge: dark below a line that rises one
        // pixel every 8 columns.
        let (w, h) = (32u32, 8u32);
        let img: Vec<DVec3> = (0..h)
            .flat_map(|y| {
                (0..w).map(move |x| {
                    if (y as i32) >= 4 - (x as i32) / 8 {
                        DVec3::ZERO
                    } else {
                        DVec3::ONE
                    }
                })
            })
            .collect();
        let out = morphological(w, h, &img, &params());
        let changed = out.iter().zip(&img).filter(|(a, b)| a != b).count();
        assert!(changed >= 8, "{changed} pixels blended");
        for c in &out {
            assert!(c.x >= 0.0 && c.x <= 1.0 && c.is_finite());
        }
        // Pixels far from the edge are untouched.
        assert_eq!(out[0], DVec3::ONE);
        assert_eq!(out[(7 * w) as usize], DVec3::ZERO);
    }
}
