//! A render farm's workflow in four calls: the Cornell box's first pass as four regions
//! (each over its tile grown by the default margin), their cache files merged, the whole
//! image rendered read-only from the merged cache, and all of it compared with one process.

use irradiance_cache::IrradianceCache;
use irradiance_cache::persist::{self, CacheFile};
use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::render::{
    IntegratorKind, Region, RegionError, RenderOutput, RenderSettings, Silent, build_cache,
    cache_fingerprint, default_margin, render_region, render_with_cache,
};
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::{CORNELL_CAMERA, cornell};

const SIZE: u32 = 64;
const TILES: u32 = 4;
/// Box blur radius of the seam test: the difference is averaged over 5 × 5 pixels.
const BLUR: i64 = 2;

fn scene() -> Scene {
    Scene::build(
        cornell().expect("cornell-box.obj loads"),
        LightSelection::Power,
    )
}

fn camera() -> Camera {
    Camera::new(CORNELL_CAMERA, SIZE, SIZE)
}

fn settings(seed: u64) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.spp = 1;
    s.light_samples = 64;
    s.seed = seed;
    s
}

/// One process: the two-pass render.
fn single(scene: &Scene, seed: u64) -> RenderOutput {
    render_with_cache(scene, &camera(), &settings(seed), &Silent, None).0
}

/// Region `i` of the 2 × 2 grid, its first pass, as the bytes of its cache file.
fn region_file(scene: &Scene, i: u32) -> Vec<u8> {
    let s = settings(0);
    let region = Region::tile(&format!("{i}/{TILES}"), SIZE, SIZE).expect("a tile");
    let (out, cache) =
        render_region(scene, &camera(), &s, region, margin(&s), None).expect("renders");
    assert_eq!(out.cache_errors, 0);
    assert!(out.stats.inserts > 0, "region {i} made no records");
    let mut bytes = Vec::new();
    persist::write_to(&cache, &mut bytes, cache_fingerprint(scene, &s)).expect("writes");
    bytes
}

/// The regions' margin: the default, or `MARGIN` from the environment (docs/farm.md's table
/// of margins was measured with it).
fn margin(s: &RenderSettings) -> u32 {
    std::env::var("MARGIN")
        .ok()
        .and_then(|m| m.parse().ok())
        .unwrap_or_else(|| default_margin(s))
}

fn merged_bytes(files: &[&Vec<u8>]) -> Vec<u8> {
    let files = files
        .iter()
        .map(|b| persist::read_from(b.as_slice()).expect("reads"));
    let report = persist::merge(files).expect("merges");
    let mut bytes = Vec::new();
    report.file.write_to(&mut bytes).expect("writes");
    bytes
}

/// Every order of `items` (Heap's algorithm).
fn permutations<T: Clone>(items: &[T]) -> Vec<Vec<T>> {
    fn heap<T: Clone>(k: usize, a: &mut Vec<T>, out: &mut Vec<Vec<T>>) {
        if k <= 1 {
            out.push(a.clone());
            return;
        }
        for i in 0..k {
            heap(k - 1, a, out);
            let j = if k % 2 == 0 { i } else { 0 };
            a.swap(j, k - 1);
        }
    }
    let mut out = Vec::new();
    heap(items.len(), &mut items.to_vec(), &mut out);
    out
}

/// The final pass: the whole image from the merged cache, read-only.
fn final_pass(scene: &Scene, merged: &[u8]) -> (RenderOutput, IrradianceCache) {
    let mut s = settings(0);
    s.cache.readonly = true;
    let cache = build_cache(scene, &s);
    let file: CacheFile = persist::read_from(merged).expect("reads");
    file.insert_into(&cache, cache_fingerprint(scene, &s))
        .expect("the merged file is not stale");
    // The pass statistics count the render's work, not the loading.
    cache.reset_stats();
    let (out, cache) = render_with_cache(scene, &camera(), &s, &Silent, Some(cache));
    (out, cache.expect("ic has a cache"))
}

fn luminance(image: &Image, x: i64, y: i64) -> f64 {
    let (x, y) = (x.clamp(0, SIZE as i64 - 1), y.clamp(0, SIZE as i64 - 1));
    f64::from(
        image
            .get(x as u32, y as u32)
            .dot(irradiance_cache::glam::Vec3::splat(1.0 / 3.0)),
    )
}

/// |box blur of (a − b)| per pixel.
fn blurred_difference(a: &Image, b: &Image) -> Vec<f64> {
    let n = ((2 * BLUR + 1) * (2 * BLUR + 1)) as f64;
    let mut out = Vec::new();
    for y in 0..SIZE as i64 {
        for x in 0..SIZE as i64 {
            let mut sum = 0.0;
            for dy in -BLUR..=BLUR {
                for dx in -BLUR..=BLUR {
                    sum += luminance(a, x + dx, y + dy) - luminance(b, x + dx, y + dy);
                }
            }
            out.push((sum / n).abs());
        }
    }
    out
}

/// The pixels within 2 of a border between the grid's tiles (x or y = 32).
fn on_border(i: usize) -> bool {
    let (x, y) = ((i as u32 % SIZE) as i64, (i as u32 / SIZE) as i64);
    let half = i64::from(SIZE / 2);
    (x - half).abs() <= 2 || (y - half).abs() <= 2
}

/// Mean of the border's pixels minus the other pixels', and three standard errors of the
/// border's mean, from the other pixels' spread, with (2·BLUR+1)² blurred pixels counted as
/// one independent sample. Of two seeds' renders, that is the tolerance the noise sets.
fn seam(blurred: &[f64]) -> (f64, f64) {
    let (border, rest): (Vec<f64>, Vec<f64>) = {
        let (b, r): (Vec<_>, Vec<_>) = blurred.iter().enumerate().partition(|(i, _)| on_border(*i));
        (
            b.into_iter().map(|(_, v)| *v).collect(),
            r.into_iter().map(|(_, v)| *v).collect(),
        )
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mb, mr) = (mean(&border), mean(&rest));
    let sd = (rest.iter().map(|v| (v - mr).powi(2)).sum::<f64>() / rest.len() as f64).sqrt();
    let independent = border.len() as f64 / ((2 * BLUR + 1) * (2 * BLUR + 1)) as f64;
    (mb - mr, 3.0 * sd / independent.sqrt())
}

#[test]
fn four_regions_merged_match_one_process() {
    let scene = scene();
    let files: Vec<Vec<u8>> = (0..TILES).map(|i| region_file(&scene, i)).collect();

    // The merge is the same file, bit for bit, in every one of the 24 orders.
    let refs: Vec<&Vec<u8>> = files.iter().collect();
    let merged = merged_bytes(&refs);
    for order in permutations(&refs) {
        assert!(merged_bytes(&order) == merged, "merge depends on the order");
    }

    let (farm, _) = final_pass(&scene, &merged);
    let one = single(&scene, 0);
    let other_seed = single(&scene, 1);
    let stats = farm.image_pass_stats.expect("image pass stats");
    assert_eq!(stats.inserts, 0, "a read-only final pass inserts nothing");
    assert_eq!(farm.image.non_finite_count(), 0);

    // Within the noise: the farm's image is no further from the one-process render than
    // another seed of the one-process render is.
    let noise = other_seed.image.rmse(&one.image);
    let farm_error = farm.image.rmse(&one.image);
    assert!(
        farm_error <= 1.25 * noise,
        "farm vs one process {farm_error:.5}, one process's noise {noise:.5}"
    );
    let mean_ratio = farm.image.mean() / one.image.mean();
    assert!((mean_ratio - 1.0).abs() < 0.01, "mean ratio {mean_ratio}");

    // No seam: along the tiles' borders the blurred difference is no larger than elsewhere.
    let (excess, _) = seam(&blurred_difference(&farm.image, &one.image));
    let (null_excess, tolerance) = seam(&blurred_difference(&other_seed.image, &one.image));
    println!(
        "farm vs one process {farm_error:.5} (noise {noise:.5}), mean ratio {mean_ratio:.4}, \
         seam excess {excess:.5} (tolerance {tolerance:.5}; two seeds {null_excess:.5})"
    );
    assert!(
        excess <= tolerance,
        "seam: border excess {excess:.5} > tolerance {tolerance:.5} (two seeds: {null_excess:.5})"
    );
}

#[test]
fn bad_regions_are_typed_errors() {
    assert!(matches!(
        Region::parse("1,2,3"),
        Err(RegionError::Syntax(_))
    ));
    assert!(matches!(
        Region::parse("a,b,c,d"),
        Err(RegionError::Syntax(_))
    ));
    assert!(matches!(
        Region::tile("4/4", 64, 64),
        Err(RegionError::Tile(_))
    ));
    assert!(matches!(
        Region::tile("0/0", 64, 64),
        Err(RegionError::Tile(_))
    ));
    let outside = Region::parse("0,0,65,10").expect("parses");
    assert!(matches!(
        outside.check(64, 64),
        Err(RegionError::OutsideImage { .. })
    ));
    // The n tiles of a grid cover the image once, for full grids and others.
    for n in [1, 3, 4, 5, 7] {
        let tiles: Vec<Region> = (0..n)
            .map(|i| Region::tile(&format!("{i}/{n}"), 63, 50).expect("a tile"))
            .collect();
        assert!(tiles.iter().all(|t| t.check(63, 50).is_ok()), "{tiles:?}");
        for y in 0..50 {
            for x in 0..63 {
                assert_eq!(
                    tiles.iter().filter(|t| t.contains([x, y])).count(),
                    1,
                    "n = {n}"
                );
            }
        }
    }
    let mut path = settings(0);
    path.integrator = IntegratorKind::Path;
    let region = Region::whole(SIZE, SIZE);
    assert!(matches!(
        render_region(&scene(), &camera(), &path, region, 0, None),
        Err(RegionError::NotCached)
    ));
}
