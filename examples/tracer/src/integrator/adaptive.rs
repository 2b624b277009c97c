//! Adaptive light samples at a primary hit: a pilot's spread sets how many more a pixel
//! takes.

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;

use super::Integrator;
use super::direct::Nee;
use crate::sampling::{Kronecker, luminance};

/// The spread σ/μ of one light sample at which `Integrator::direct_adaptive` takes its
/// nominal count (¾ of the budget after the pilot): a penumbra takes more, a lit wall fewer.
/// At 0.5 the Cornell box's pixels take 0.72 of the budget on average.
pub const ADAPTIVE_SPREAD: f32 = 0.5;

/// The smallest budget `Integrator::direct_adaptive` adapts: below it the pilot (a quarter
/// of the budget) is too short to tell a penumbra from its own noise, and a fixed count of
/// low-discrepancy samples does better (docs/benchmarks.md).
pub const ADAPTIVE_MIN_BUDGET: u32 = 128;

/// The light samples `Integrator::direct_adaptive` takes in all for a `budget` (at least
/// [`ADAPTIVE_MIN_BUDGET`]) when its pilot of budget/4 samples measured `spread` = σ/μ:
/// n = n₁ + ¾·budget · spread/[`ADAPTIVE_SPREAD`], clamped to \[n₁ + budget/8, 4·budget\].
pub fn adaptive_sample_count(budget: u32, spread: f32) -> u32 {
    let pilot = budget / 4;
    // `max` also maps a NaN spread to 0: the minimum.
    let more = ((budget - pilot) as f32 * spread.max(0.0) / ADAPTIVE_SPREAD)
        .clamp((budget / 8) as f32, (4 * budget - pilot) as f32);
    pilot + more.round() as u32
}

impl Integrator<'_> {
    /// Next-event estimation at a primary hit: [`Self::direct_adaptive`] or [`Self::direct`],
    /// as [`Self::adaptive_light_samples`] says.
    pub(super) fn primary_direct(&self, nee: Nee<'_>, samples: u32, rng: &mut Pcg32) -> Vec3 {
        if self.adaptive_light_samples {
            self.direct_adaptive(nee, samples, rng)
        } else {
            self.direct(nee, samples, rng)
        }
    }

    /// Next-event estimation with a sample count that follows the light's variance at the
    /// point, for an average of about `budget` samples.
    ///
    /// Budgets below [`ADAPTIVE_MIN_BUDGET`] take the fixed count. A pilot of
    /// n₁ = budget/4 samples gives the spread s = σ/μ of one sample's luminance.
    /// A lit wall under a large emitter has s ≈ 0.3, a penumbra or a point beside several
    /// emitters s ≈ 1–3, full shadow s = 0. The same low-discrepancy sequence then runs on to
    /// n = n₁ + ¾·budget · s/[`ADAPTIVE_SPREAD`] samples, clamped to
    /// \[n₁ + budget/8, 4·budget\], and the estimate is their mean. Strictly the count
    /// depends on the pilot's values, so the mean is not exactly unbiased; on the Cornell box
    /// its whole-image mean matches the fixed count's to 0.01 %.
    pub(super) fn direct_adaptive(&self, nee: Nee<'_>, budget: u32, rng: &mut Pcg32) -> Vec3 {
        if budget < ADAPTIVE_MIN_BUDGET || nee.lights.is_empty() {
            return self.direct(nee, budget, rng);
        }
        let sequence = Kronecker::<4>::new(rng);
        let pilot = budget / 4;
        let (sum, square_sum) = self.light_samples(nee, &sequence, 0..pilot);
        let n1 = f64::from(pilot);
        let mean = f64::from(luminance(sum)) / n1;
        let spread = if mean > 0.0 {
            (square_sum / n1 - mean * mean).max(0.0).sqrt() / mean
        } else {
            0.0
        };
        let n = adaptive_sample_count(budget, spread as f32);
        let (rest, _) = self.light_samples(nee, &sequence, pilot..n);
        (sum + rest) / n as f32
    }
}
