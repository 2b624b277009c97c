//! The hemisphere sampler's own cost: everything but the ray casts.
//!
//! `cargo bench --bench sampler`. The caster here returns a constant hit, so the time is
//! direction generation, the frame, bookkeeping and the gradient sums. Compare with the
//! time of one record in the example tracer (docs/benchmarks.md).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use irradiance_cache::QueryPoint;
use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::{
    HemisphereGrid, HemisphereSampler, Pcg32, SampleRay, SampleResult, StratifiedParams,
    StratifiedSampler,
};
use std::hint::black_box;

fn trivial_caster(ray: &SampleRay) -> SampleResult {
    // Cheap but direction-dependent, so nothing folds away.
    SampleResult::hit(1.0 + ray.direction.x.abs(), Vec3::splat(ray.direction.z))
}

fn bench_sampler(c: &mut Criterion) {
    let mut group = c.benchmark_group("stratified_sampler");
    for (m, n) in [(8u32, 25u32), (16, 50), (32, 100)] {
        let params = StratifiedParams {
            polar_cells: m,
            azimuthal_cells: n,
            ..StratifiedParams::default()
        };
        let mut sampler = StratifiedSampler::new(trivial_caster, params).unwrap();
        let mut x = 0.0f32;
        group.bench_with_input(
            BenchmarkId::new("sample", format!("{m}x{n}")),
            &(),
            |b, _| {
                b.iter(|| {
                    x += 1e-3;
                    black_box(sampler.sample(&QueryPoint::new(Vec3::new(x, 0.0, 0.0), Vec3::Z)))
                })
            },
        );
        let mut grid = HemisphereGrid::new(m, n).unwrap();
        let mut rng = Pcg32::new(1, 1);
        grid.jitter(&QueryPoint::new(Vec3::ZERO, Vec3::Z), &mut rng);
        for cell in grid.cells_mut() {
            let r = trivial_caster(&SampleRay {
                origin: Vec3::ZERO,
                direction: cell.direction,
                normal: Vec3::Z,
                geometric_normal: Vec3::Z,
                diffuse_only: true,
                seed: 0,
                depth: 1,
            });
            cell.radiance = r.radiance;
            cell.distance = r.distance;
        }
        group.bench_with_input(
            BenchmarkId::new("estimate_only", format!("{m}x{n}")),
            &(),
            |b, _| b.iter(|| black_box(grid.estimate(0.17))),
        );
    }
    group.finish();
}

criterion_group!(benches, bench_sampler);
criterion_main!(benches);
