//! Brightness spacing: records closer together where the irradiance is high, so that the
//! image's *absolute* error, not only its relative error, is kept down.
//!
//! Ward's accuracy a bounds each record's relative error, so the absolute error of a pixel
//! grows with its irradiance E, and an image's squared error gathers where it is bright. For
//! a given number of records the squared error is least when a
//! falls as E^−½: a pixel's error is about E·a, records per area grow as 1/a², and minimising
//! Σ E²a² at fixed Σ 1/a² (Lagrange) gives a² ∝ 1/E.
//!
//! With [`BrightnessSpacing`], a first-pass lookup ([`crate::CacheMode::Fill`]) at a point
//! whose irradiance, interpolated from the records around it at the second pass's accuracy,
//! is E (mean of channels) is covered only at the accuracy
//!
//! a · s,   s = clamp(√(E_ref / E), s_min, 1)   ([`brightness_scale`]),
//!
//! so records are placed up to 1/s_min² times as densely where E > E_ref, and none
//! differently elsewhere. The second pass still blends at a · multiplier, so a pixel there
//! averages about 1/s² times the records and their noise shrinks by about s (the blend's
//! footprints, and so its interpolation error, stay as they were). The scale comes from the
//! records already cached, never from the record about to be made, so a record's own noise
//! cannot choose its footprint; what is left is a second-order bias (docs/design.md).

/// Records a [`ReferenceIrradiance::RecordMean`] waits for before it tightens anything.
pub(crate) const RECORD_MEAN_MIN_RECORDS: usize = 16;

/// The scale s = clamp(√(E_ref / E), `min_scale`, 1) on the first pass's accuracy at a point
/// of interpolated irradiance `irradiance` (mean of channels). 1 (no change) for an
/// irradiance or reference that is not positive and finite.
pub(crate) fn brightness_scale(irradiance: f32, reference: f32, min_scale: f32) -> f32 {
    let valid = |v: f32| v.is_finite() && v > 0.0;
    if !(valid(irradiance) && valid(reference)) {
        return 1.0;
    }
    (reference / irradiance)
        .sqrt()
        .clamp(min_scale.min(1.0), 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_is_the_square_root_of_the_ratio_between_its_clamps() {
        assert_eq!(brightness_scale(9.0, 1.0, 0.1), 1.0 / 3.0);
        assert_eq!(brightness_scale(1.0, 1.0, 0.1), 1.0);
        assert_eq!(brightness_scale(0.5, 1.0, 0.1), 1.0);
        assert_eq!(brightness_scale(1e6, 1.0, 0.1), 0.1);
        assert_eq!(brightness_scale(2.0, 4.0, 0.35), 1.0); // darker than E_ref: a as set
        assert_eq!(brightness_scale(16.0, 4.0, 0.35), 0.5); // 4 × E_ref: a / 2, 4 × the records
        assert_eq!(brightness_scale(400.0, 4.0, 0.35), 0.35); // capped at s_min
    }

    #[test]
    fn degenerate_inputs_leave_the_accuracy_alone() {
        for (e, r) in [
            (0.0, 1.0),
            (-1.0, 1.0),
            (f32::NAN, 1.0),
            (f32::INFINITY, 1.0),
            (1.0, 0.0),
            (1.0, f32::NAN),
        ] {
            assert_eq!(brightness_scale(e, r, 0.35), 1.0, "E = {e}, E_ref = {r}");
        }
    }

    proptest::proptest! {
        /// For any irradiance, reference and least scale, s lies in [min(s_min, 1), 1], is finite,
        /// and does not grow with the irradiance.
        #[test]
        fn the_scale_stays_in_its_range_and_falls_with_brightness(
            e in proptest::num::f32::ANY,
            f in 1.0f32..1e6,
            reference in proptest::num::f32::ANY,
            min_scale in 0.001f32..1.0,
        ) {
            let s = brightness_scale(e, reference, min_scale);
            proptest::prop_assert!(s.is_finite() && (min_scale..=1.0).contains(&s), "{s}");
            if e.is_finite() && e > 0.0 && (e * f).is_finite() {
                proptest::prop_assert!(brightness_scale(e * f, reference, min_scale) <= s);
            }
        }

        /// Whatever the least scale (the configuration refuses a bad one, the function does not
        /// rely on it): no panic, and a finite s in [0, 1].
        #[test]
        fn any_least_scale_gives_a_scale_in_the_unit_interval(
            e in proptest::num::f32::ANY,
            reference in proptest::num::f32::ANY,
            min_scale in proptest::num::f32::ANY,
        ) {
            let s = brightness_scale(e, reference, min_scale);
            proptest::prop_assert!(s.is_finite() && (0.0..=1.0).contains(&s), "{s}");
        }
    }
}
