//! Brightness spacing (`SpacingConfig::brightness`): the first pass places records
//! more densely where the irradiance is above the reference, by 1/s² with
//! s = clamp(√(E_ref/E), s_min, 1), and the image it interpolates stays unbiased.

use irradiance_cache::config::{BrightnessSpacing, ReferenceIrradiance};
use irradiance_cache::passes::{PixelOrder, pixel_order};
use irradiance_cache::sampler::mix64;
use irradiance_cache::{
    Aabb, CacheMode, ConfigError, HemisphereEstimate, IrradianceCache, QueryPoint, glam::Vec3,
};

/// Pixels per side of the unit square the queries cover; their projected size.
const SIDE: u32 = 160;
const PIXEL: f32 = 1.0 / SIDE as f32;

/// The irradiance on the plane z = 0: `dark` for x < ½, `bright` beyond.
fn truth(x: f32, dark: f32, bright: f32) -> f32 {
    if x < 0.5 { dark } else { bright }
}

fn query(x: u32, y: u32) -> QueryPoint {
    let at = |i: u32| (i as f32 + 0.5) * PIXEL;
    QueryPoint::new(Vec3::new(at(x), at(y), 0.0), Vec3::Z).with_pixel_size(PIXEL)
}

/// Fills a cache over the square in best-candidate order with a sampler that returns the
/// irradiance times (1 + `noise` · u), u uniform in [−1, 1] and independent per point, all
/// rays at distance 0.1; then looks every pixel up in the second pass.
/// Returns the cache and the mean of the looked-up irradiance over each half, leaving out
/// the band of 0.05 at the step, where pixels blend records of both sides.
fn render(
    brightness: Option<BrightnessSpacing>,
    dark: f32,
    bright: f32,
    noise: f32,
) -> (IrradianceCache, [f64; 2]) {
    let cache = IrradianceCache::builder(Aabb::new(Vec3::splat(-0.1), Vec3::new(1.1, 1.1, 0.1)))
        .accuracy(0.2)
        .brightness_spacing(brightness)
        .build()
        .unwrap();
    let mut sampler = |p: &QueryPoint| {
        let bits =
            mix64(u64::from(p.position.x.to_bits()) << 32 | u64::from(p.position.y.to_bits()));
        let u = (bits >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0;
        let e = truth(p.position.x, dark, bright) * (1.0 + noise * u);
        HemisphereEstimate::uniform(Vec3::splat(e), 0.1)
    };
    for [x, y] in pixel_order(PixelOrder::BestCandidate, SIDE, SIDE, 7) {
        cache
            .get_or_insert_with(&query(x, y), &mut sampler)
            .unwrap();
    }
    cache.set_mode(CacheMode::InterpolateAndSample);
    let (mut sums, mut counts) = ([0.0f64; 2], [0.0f64; 2]);
    for y in 0..SIDE {
        for x in 0..SIDE {
            let q = query(x, y);
            if (q.position.x - 0.5).abs() < 0.05 {
                continue;
            }
            let e = cache.get_or_insert_with(&q, &mut sampler).unwrap();
            let half = usize::from(x >= SIDE / 2);
            sums[half] += f64::from(e.irradiance().x);
            counts[half] += 1.0;
        }
    }
    (cache, [sums[0] / counts[0], sums[1] / counts[1]])
}

/// Records with x < ½ and beyond.
fn records_per_half(cache: &IrradianceCache) -> [usize; 2] {
    let mut n = [0; 2];
    for r in cache.records() {
        n[usize::from(r.position.x >= 0.5)] += 1;
    }
    n
}

fn fixed(reference: f32, min_scale: f32) -> Option<BrightnessSpacing> {
    Some(BrightnessSpacing {
        reference: ReferenceIrradiance::Fixed(reference),
        min_scale,
    })
}

#[test]
fn records_are_denser_by_the_ratio_of_irradiances_where_it_is_bright() {
    let (off, _) = render(None, 1.0, 16.0, 0.0);
    let (on, _) = render(fixed(1.0, 0.1), 1.0, 16.0, 0.0);
    let [dark_off, bright_off] = records_per_half(&off);
    let [dark_on, bright_on] = records_per_half(&on);
    // Without it both halves are alike; with it s = √(1/16) = ¼ on the bright half: about
    // 16 × the records there (the border's records aside), the dark half as before.
    let ratio_off = bright_off as f32 / dark_off as f32;
    assert!(
        (0.8..1.25).contains(&ratio_off),
        "{dark_off} / {bright_off}"
    );
    let ratio_on = bright_on as f32 / bright_off as f32;
    assert!(
        (10.0..22.0).contains(&ratio_on),
        "{bright_off} → {bright_on}"
    );
    let dark_ratio = dark_on as f32 / dark_off as f32;
    assert!((0.9..1.3).contains(&dark_ratio), "{dark_off} → {dark_on}");
}

#[test]
fn the_least_scale_caps_the_density() {
    let (off, _) = render(None, 1.0, 16.0, 0.0);
    let (capped, _) = render(fixed(1.0, 0.5), 1.0, 16.0, 0.0);
    let ratio = records_per_half(&capped)[1] as f32 / records_per_half(&off)[1] as f32;
    // s = max(¼, ½) = ½: about 4 ×.
    assert!((2.8..5.5).contains(&ratio), "{ratio}");
}

#[test]
fn darker_than_the_reference_changes_nothing() {
    let (off, _) = render(None, 1.0, 2.0, 0.0);
    let (on, _) = render(fixed(4.0, 0.1), 1.0, 2.0, 0.0);
    let (a, b) = (off.records(), on.records());
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(a, b)| a.position == b.position));
}

#[test]
fn the_record_mean_follows_the_cache() {
    // The records' mean of a 1 | 16 square lies between the two: the bright half gets denser.
    let (off, _) = render(None, 1.0, 16.0, 0.0);
    let (on, _) = render(Some(BrightnessSpacing::default()), 1.0, 16.0, 0.0);
    let ratio = records_per_half(&on)[1] as f32 / records_per_half(&off)[1] as f32;
    assert!(ratio > 1.5, "{ratio}");
}

#[test]
fn noisy_records_interpolate_without_bias() {
    // Records ±20 % noisy (σ = 11.5 %): the mean of the image over each half stays within its
    // noise of the truth with the scale on, as without it. (The scale comes from the records
    // around a point, not from the record made there; at σ = 23 % a second-order bias of
    // about −1 % shows in the dark half, docs/design.md.)
    for brightness in [None, fixed(1.0, 0.25)] {
        let (cache, [dark, bright]) = render(brightness, 1.0, 16.0, 0.2);
        let [n_dark, n_bright] = records_per_half(&cache);
        // Each record weighs about equally in its half's mean: σ/√n, and 4 σ of slack.
        let slack = |n: usize| 4.0 * 0.115 / (n as f64).sqrt();
        assert!(
            (dark - 1.0).abs() < slack(n_dark),
            "{brightness:?}: dark {dark}, {n_dark} records"
        );
        assert!(
            (bright / 16.0 - 1.0).abs() < slack(n_bright),
            "{brightness:?}: bright {bright}, {n_bright} records"
        );
    }
}

#[test]
fn a_bad_brightness_spacing_is_a_config_error() {
    let build = |b| {
        IrradianceCache::builder(Aabb::cube(Vec3::ZERO, 1.0))
            .brightness_spacing(Some(b))
            .build()
            .err()
    };
    let bad = [
        BrightnessSpacing {
            min_scale: 0.0,
            ..BrightnessSpacing::default()
        },
        BrightnessSpacing {
            reference: ReferenceIrradiance::Fixed(f32::NAN),
            ..BrightnessSpacing::default()
        },
    ];
    for b in bad {
        assert_eq!(
            build(b),
            Some(ConfigError::InvalidBrightnessSpacing),
            "{b:?}"
        );
    }
}
