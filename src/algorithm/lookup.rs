//! A lookup: what the records already cached answer at a point, with the contrast rule and
//! brightness spacing.

use glam::Vec3;

use crate::brightness::{RECORD_MEAN_MIN_RECORDS, brightness_scale};
use crate::config::{CacheConfig, ReferenceIrradiance};
use crate::index::RecordIndex;
use crate::mode::CacheMode;
use crate::query::{Contributors, QueryPoint};
use crate::record::{GradientTerms, Record};
use crate::store::{Interpolation, RecordStore};
use crate::weight::{WeightFunction, WeightVisitor};

/// What a lookup found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Found {
    /// Records cover the point and agree.
    Hit(Interpolation),
    /// No record covers the point.
    Miss,
    /// Records cover it but disagree and none is the point's own ([`contrast`]): a miss
    /// of the first pass.
    Disagreement,
}

impl Found {
    /// The interpolation of a hit.
    pub(crate) fn hit(self) -> Option<Interpolation> {
        match self {
            Self::Hit(i) => Some(i),
            _ => None,
        }
    }
}

/// What `store` answers at `point` for a lookup at `accuracy` in `mode`, with the contrast
/// rule ([`CacheConfig::contrast_threshold`]): the records judged are those the second pass
/// will blend (at a · multiplier); in the first pass ([`CacheMode::Fill`]) their
/// disagreement makes a miss, and in every mode a point whose own record is among them is
/// answered by that record alone. The later passes never insert for it, so they stay
/// reproducible.
pub(crate) fn classify<W: WeightFunction, I: RecordIndex>(
    config: &CacheConfig<W>,
    store: &RecordStore<I>,
    point: &QueryPoint,
    accuracy: f32,
    mode: CacheMode,
) -> Found {
    let widest = config.max_lookup_accuracy();
    let mut accuracy = accuracy.min(widest);
    let contrast_rule = config.contrast_threshold.zip(point.projected_pixel_size);
    let brightness = mode == CacheMode::Fill && config.spacing.brightness.is_some();
    // The blend the second pass will make here (at a · multiplier), computed once: the
    // contrast rule judges its records, brightness spacing reads its irradiance.
    let wide = if contrast_rule.is_some() || brightness {
        blend(store, config, point, widest, contrast_rule.is_some())
    } else {
        None
    };
    if brightness {
        accuracy *= brightness_scale_at(config, store, wide.as_ref());
    }
    let Some((threshold, pixel)) = contrast_rule else {
        return interpolate(store, config, point, accuracy).map_or(Found::Miss, Found::Hit);
    };
    let narrow = if accuracy >= widest {
        wide
    } else {
        interpolate(store, config, point, accuracy)
    };
    let Some(interpolation) = narrow else {
        return Found::Miss;
    };
    let judged = wide.unwrap_or(interpolation);
    // The answer reports the records the rule judged.
    let answer = Interpolation {
        contributors: judged.contributors,
        ..interpolation
    };
    let verdict = judged
        .contributors
        .map_or(Contrast::Agree, |c| contrast(threshold, pixel, &c));
    match verdict {
        Contrast::Agree => Found::Hit(answer),
        Contrast::Nearest(own) => Found::Hit(Interpolation::single(own)),
        Contrast::Disagree if mode == CacheMode::Fill => Found::Disagreement,
        Contrast::Disagree => Found::Hit(answer),
    }
}

/// The first pass's scale on a under brightness spacing (`SpacingConfig::brightness`; 1
/// without it) at a point where the records already cached blend to `wide` at the second
/// pass's accuracy, never from a record about to be made.
fn brightness_scale_at<W, I: RecordIndex>(
    config: &CacheConfig<W>,
    store: &RecordStore<I>,
    wide: Option<&Interpolation>,
) -> f32 {
    let Some(spacing) = config.spacing.brightness else {
        return 1.0;
    };
    let reference = match spacing.reference {
        ReferenceIrradiance::Fixed(e) => e,
        ReferenceIrradiance::RecordMean if store.len() >= RECORD_MEAN_MIN_RECORDS => {
            store.mean_irradiance().unwrap_or(0.0)
        }
        ReferenceIrradiance::RecordMean => return 1.0,
    };
    wide.map_or(1.0, |wide| {
        brightness_scale(
            wide.irradiance.element_sum() / 3.0,
            reference,
            spacing.min_scale,
        )
    })
}

/// The answer to a miss whose `record` was just inserted: the interpolation at the point,
/// or, where the records around it disagreed, the point's own sample (a blend of both
/// sides of the change is what the disagreement rules out).
pub(crate) fn answer_miss<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
    record: &Record,
    disagreement: bool,
) -> Interpolation {
    let own = Interpolation::single(record.irradiance);
    if disagreement {
        return own;
    }
    interpolate(store, config, point, accuracy).unwrap_or(own)
}

/// What the contrast rule makes of an interpolation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Contrast {
    /// The records agree (or the rule does not apply): interpolate.
    Agree,
    /// They disagree, and the nearest lies within half a pixel: it is the point's own,
    /// answer with it alone (its irradiance extrapolated to the point).
    Nearest(Vec3),
    /// They disagree and none is the point's own: a miss.
    Disagree,
}

/// The contrast rule ([`CacheConfig::contrast_threshold`]) with threshold `threshold` at a
/// point of projected pixel size `pixel`: the records `c` describes disagree when the
/// brightest exceeds (1 + t) times the darkest. A blend of both sides of such a change is
/// wrong on both, so the point takes its own record, the nearest if it lies within half a
/// pixel, or gets one.
fn contrast(threshold: f32, pixel: f32, c: &Contributors) -> Contrast {
    if c.brightest <= (1.0 + threshold) * c.darkest {
        Contrast::Agree
    } else if c.nearest_distance <= 0.5 * pixel {
        Contrast::Nearest(c.nearest_irradiance)
    } else {
        Contrast::Disagree
    }
}

/// [`RecordStore::interpolate`] with the configured weight, dispatched once per lookup
/// (`WeightFunction::dispatch`) so the loop over candidates is compiled for the concrete
/// weight.
pub(crate) fn interpolate<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
) -> Option<Interpolation> {
    blend(store, config, point, accuracy, false)
}

/// [`interpolate`], also reporting the contributors if `contributors`.
fn blend<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
    contributors: bool,
) -> Option<Interpolation> {
    struct Interpolate<'a, I> {
        store: &'a RecordStore<I>,
        point: &'a QueryPoint,
        accuracy: f32,
        gradients: GradientTerms,
        contributors: bool,
    }
    impl<I: RecordIndex> WeightVisitor for Interpolate<'_, I> {
        type Output = Option<Interpolation>;
        fn visit<V: WeightFunction>(self, weight: &V) -> Self::Output {
            let (store, p, a, g) = (self.store, self.point, self.accuracy, self.gradients);
            if self.contributors {
                store.blend::<true, V>(p, a, weight, g)
            } else {
                store.blend::<false, V>(p, a, weight, g)
            }
        }
    }
    config.weighting.dispatch(Interpolate {
        store,
        point,
        accuracy,
        gradients: config.gradients,
        contributors,
    })
}
