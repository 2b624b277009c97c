//! Two-pass image sampling: the pixel orders of the first pass.
//!
//! The class (ch. 3) fills the cache in a first pass that produces no image, then renders
//! the image in a second pass that only interpolates (optionally with a larger a, see
//! [`crate::CacheMode`]). In one-pass scanline rendering, pixels rendered before a record
//! existed extrapolate from records that later neighbours would have outvoted, leaving
//! visible seams; the first pass removes them. Its *order* changes how many records are
//! made: a scanline order creates records at the leading edge of the covered area only,
//! coarse-to-fine orders spread them first and fill the holes later (the class reports
//! 7395 / 6167 / 6043 records for scanline / hierarchical / best-candidate at equal a).
//!
//! [`fill_first_pass`] runs the first pass from the renderer's camera paths (several per
//! pixel where the first diffuse vertex is stochastic), and [`render_two_pass`] both passes
//! around the renderer's per-pixel function, so a renderer writes no pass or wave loop.

mod two_pass;

pub use two_pass::{FirstPass, PassSettings, TwoPassImage, fill_first_pass, render_two_pass};

use crate::rng::Pcg32;

/// The order the first pass visits pixels in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PixelOrder {
    /// Row by row, left to right.
    Scanline,
    /// Coarse to fine: every 2ᴸ-th pixel of every 2ᴸ-th row, then halve the step, skipping
    /// pixels already visited.
    Hierarchical,
    /// Mitchell's best-candidate order (1991): each next pixel is the one, among a few random
    /// unvisited candidates, farthest from all visited pixels, so every prefix is well
    /// spread over the image.
    #[default]
    BestCandidate,
}

/// Every pixel of a `width` × `height` image exactly once, in `order`. `seed` fixes the
/// best-candidate order.
pub fn pixel_order(order: PixelOrder, width: u32, height: u32, seed: u64) -> Vec<[u32; 2]> {
    match order {
        PixelOrder::Scanline => (0..height)
            .flat_map(|y| (0..width).map(move |x| [x, y]))
            .collect(),
        PixelOrder::Hierarchical => hierarchical(width, height),
        PixelOrder::BestCandidate => best_candidate(width, height, seed),
    }
}

fn hierarchical(width: u32, height: u32) -> Vec<[u32; 2]> {
    let largest = width.max(height).max(1);
    let mut step = largest.next_power_of_two();
    let mut out = Vec::with_capacity((width * height) as usize);
    loop {
        let coarser = step * 2;
        for y in (0..height).step_by(step as usize) {
            for x in (0..width).step_by(step as usize) {
                // Visited at a coarser level iff both coordinates are multiples of 2·step.
                if step == largest.next_power_of_two() || x % coarser != 0 || y % coarser != 0 {
                    out.push([x, y]);
                }
            }
        }
        if step == 1 {
            return out;
        }
        step /= 2;
    }
}

/// Candidates per pick: enough for a well-spread prefix (Mitchell uses a number that grows
/// with the sample count; a constant is the usual compromise for incremental orders).
const CANDIDATES: usize = 8;

fn best_candidate(width: u32, height: u32, seed: u64) -> Vec<[u32; 2]> {
    let total = (width as usize) * (height as usize);
    let mut out = Vec::with_capacity(total);
    if total == 0 {
        return out;
    }
    let mut rng = Pcg32::new(seed, 0xbe57);
    // Unvisited pixels, removed by swap; `slot[i]` is the position of pixel i in `unvisited`.
    let mut unvisited: Vec<u32> = (0..total as u32).collect();
    let mut grid = PointGrid::new(width, height);
    while !unvisited.is_empty() {
        let mut best = (0usize, -1.0f32);
        for _ in 0..CANDIDATES.min(unvisited.len()) {
            let slot = (rng.next_u32() as usize) % unvisited.len();
            let p = unvisited[slot];
            let d = grid.nearest_distance_squared(p % width, p / width);
            if d > best.1 {
                best = (slot, d);
            }
        }
        let p = unvisited.swap_remove(best.0);
        let (x, y) = (p % width, p / width);
        grid.insert(x, y);
        out.push([x, y]);
    }
    out
}

/// The visited pixels, for nearest-neighbour distances by ring search.
///
/// The nearest visited pixel at Chebyshev distance r is between r and r√2 away, so scanning
/// square rings r = 1, 2, … and stopping once r² exceeds the best squared distance found is
/// exact. With i pixels visited the nearest is about √(n/i) away, so the whole order costs
/// about n ln n ring cells, not n² comparisons.
struct PointGrid {
    width: u32,
    height: u32,
    visited: Vec<bool>,
    count: usize,
}

impl PointGrid {
    fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            visited: vec![false; (width as usize) * (height as usize)],
            count: 0,
        }
    }

    fn insert(&mut self, x: u32, y: u32) {
        self.visited[(y as usize) * (self.width as usize) + x as usize] = true;
        self.count += 1;
    }

    fn is_visited(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && x < i64::from(self.width)
            && y < i64::from(self.height)
            && self.visited[(y as usize) * (self.width as usize) + x as usize]
    }

    /// Squared distance to the nearest visited pixel (`f32::MAX` if none).
    fn nearest_distance_squared(&self, x: u32, y: u32) -> f32 {
        if self.count == 0 {
            return f32::MAX;
        }
        let (x, y) = (i64::from(x), i64::from(y));
        let mut best = i64::MAX;
        let max_ring = i64::from(self.width.max(self.height));
        for r in 0..=max_ring {
            if r * r > best {
                break;
            }
            let mut check = |px: i64, py: i64| {
                if self.is_visited(px, py) {
                    let (dx, dy) = (px - x, py - y);
                    best = best.min(dx * dx + dy * dy);
                }
            };
            if r == 0 {
                check(x, y);
                continue;
            }
            for d in -r..=r {
                check(x + d, y - r);
                check(x + d, y + r);
            }
            for d in (-r + 1)..r {
                check(x - r, y + d);
                check(x + r, y + d);
            }
        }
        best as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_permutation(order: &[[u32; 2]], w: u32, h: u32) -> bool {
        let mut seen = vec![false; (w * h) as usize];
        for &[x, y] in order {
            if x >= w || y >= h || std::mem::replace(&mut seen[(y * w + x) as usize], true) {
                return false;
            }
        }
        seen.into_iter().all(|s| s)
    }

    #[test]
    fn every_order_visits_every_pixel_once() {
        for (w, h) in [(1, 1), (7, 3), (16, 16), (33, 20)] {
            for order in [
                PixelOrder::Scanline,
                PixelOrder::Hierarchical,
                PixelOrder::BestCandidate,
            ] {
                assert!(
                    is_permutation(&pixel_order(order, w, h, 1), w, h),
                    "{order:?} {w}x{h}"
                );
            }
        }
    }

    /// The smallest distance between any two of the first `n` pixels.
    fn min_spacing(order: &[[u32; 2]], n: usize) -> f32 {
        let mut best = f32::MAX;
        for (i, a) in order[..n].iter().enumerate() {
            for b in &order[..i] {
                let dx = a[0] as f32 - b[0] as f32;
                let dy = a[1] as f32 - b[1] as f32;
                best = best.min((dx * dx + dy * dy).sqrt());
            }
        }
        best
    }

    #[test]
    fn coarse_to_fine_prefixes_are_spread() {
        let (w, h) = (64, 64);
        let scan = pixel_order(PixelOrder::Scanline, w, h, 0);
        let hier = pixel_order(PixelOrder::Hierarchical, w, h, 0);
        let best = pixel_order(PixelOrder::BestCandidate, w, h, 3);
        // 64 pixels over a 64×64 image: ideally 8 apart.
        assert_eq!(min_spacing(&scan, 64), 1.0);
        assert!(min_spacing(&hier, 64) >= 8.0);
        assert!(min_spacing(&best, 64) >= 3.0, "{}", min_spacing(&best, 64));
        assert!(min_spacing(&best, 256) >= 1.5);
    }
}
