//! Spatial index and cache throughput.
//!
//! `cargo bench --bench index` (add `-- lookup` etc. to filter). Groups:
//! * `lookup/<index>/<records>`: interpolations per second over the PBRT-style octree, the
//!   single-reference octree, the brute-force list and an rstar R*-tree, 1k–1M records;
//! * `insert/<clamping>`: building a 20k-record cache through the facade, neighbor
//!   clamping on and off;
//! * `threads/<lock>/<n>`: lookups from 1 and 2 threads at once through the facade's
//!   reader-sharded lock and through a plain `std::sync::RwLock`;
//! * `features/<case>`: lookups with features switched off and on.

mod common;

use std::sync::RwLock;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use irradiance_cache::__bench::RecordStore;
use irradiance_cache::__bench::{
    BruteForce, Octree, RecordIndex, SingleReferenceOctree, record_id,
};
use irradiance_cache::config::{TabellionLamorlette, WeightFunction, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::query::{NoMotion, Reprojection};
use irradiance_cache::record::{GradientTerms, RecordId};
use irradiance_cache::{Aabb, CacheMode, HemisphereEstimate, IrradianceCache, QueryPoint};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{AABB, RTree};
use std::hint::black_box;

const ACCURACY: f32 = 0.2;
const QUERIES: usize = 1000;

/// An R*-tree over the records' support boxes, behind the crate's index trait so that the
/// same interpolation code runs over it.
#[derive(Clone)]
struct RstarIndex {
    tree: RTree<GeomWithData<Rectangle<[f32; 3]>, u32>>,
}

impl RecordIndex for RstarIndex {
    fn with_bounds(_bounds: Aabb) -> Self {
        Self { tree: RTree::new() }
    }
    fn insert(&mut self, id: RecordId, center: Vec3, radius: f32) {
        let lo = (center - radius).to_array();
        let hi = (center + radius).to_array();
        self.tree.insert(GeomWithData::new(
            Rectangle::from_corners(lo, hi),
            id.index() as u32,
        ));
    }
    fn visit_point(&self, p: Vec3, mut visit: impl FnMut(RecordId)) {
        for item in self.tree.locate_all_at_point(p.to_array()) {
            visit(record_id(item.data));
        }
    }
    fn visit_sphere(&self, center: Vec3, radius: f32, mut visit: impl FnMut(RecordId)) {
        let envelope =
            AABB::from_corners((center - radius).to_array(), (center + radius).to_array());
        for item in self.tree.locate_in_envelope_intersecting(envelope) {
            visit(record_id(item.data));
        }
    }
    fn len(&self) -> usize {
        self.tree.size()
    }
}

fn lookups<I: RecordIndex>(store: &RecordStore<I>, queries: &[QueryPoint]) -> f32 {
    let weighting = TabellionLamorlette::default();
    let mut sum = 0.0;
    for q in queries {
        if let Some(hit) = store.interpolate(q, ACCURACY, &weighting, GradientTerms::BOTH) {
            sum += hit.irradiance.x;
        }
    }
    sum
}

fn bench_lookup(c: &mut Criterion) {
    let mut group = c.benchmark_group("lookup");
    group.throughput(Throughput::Elements(QUERIES as u64));
    group.sample_size(20);
    let queries = common::queries(QUERIES, 7);
    for count in [1_000, 10_000, 100_000, 1_000_000] {
        let records = common::records(count, 6.0, ACCURACY, 3);
        let octree = common::store::<Octree>(&records, ACCURACY);
        group.bench_function(BenchmarkId::new("octree", count), |b| {
            b.iter(|| black_box(lookups(&octree, &queries)))
        });
        drop(octree);
        let single = common::store::<SingleReferenceOctree>(&records, ACCURACY);
        group.bench_function(BenchmarkId::new("single_reference", count), |b| {
            b.iter(|| black_box(lookups(&single, &queries)))
        });
        drop(single);
        let rstar = common::store::<RstarIndex>(&records, ACCURACY);
        group.bench_function(BenchmarkId::new("rstar", count), |b| {
            b.iter(|| black_box(lookups(&rstar, &queries)))
        });
        drop(rstar);
        if count <= 100_000 {
            let brute = common::store::<BruteForce>(&records, ACCURACY);
            let few = &queries[..QUERIES / 10];
            group.throughput(Throughput::Elements(few.len() as u64));
            group.bench_function(BenchmarkId::new("brute_force", count), |b| {
                b.iter(|| black_box(lookups(&brute, few)))
            });
            group.throughput(Throughput::Elements(QUERIES as u64));
        }
    }
    group.finish();
}

fn bench_insert(c: &mut Criterion) {
    let mut group = c.benchmark_group("insert");
    group.sample_size(10);
    let count = 20_000;
    let points: Vec<(QueryPoint, f32)> = {
        let mut rng = irradiance_cache::sampler::Pcg32::new(5, 5);
        (0..count)
            .map(|_| {
                let (p, n) = common::surface_point(&mut rng);
                // Ray lengths spanning corners to open space.
                (
                    QueryPoint::new(p, n),
                    0.05 + 5.0 * rng.next_f32() * rng.next_f32(),
                )
            })
            .collect()
    };
    group.throughput(Throughput::Elements(count as u64));
    for clamping in [false, true] {
        group.bench_function(
            BenchmarkId::new(
                if clamping {
                    "neighbor_clamping"
                } else {
                    "no_clamping"
                },
                count,
            ),
            |b| {
                b.iter(|| {
                    let cache = IrradianceCache::builder(common::room_bounds())
                        .neighbor_clamping(clamping)
                        .limits(irradiance_cache::config::SpacingLimits::World {
                            min: 0.0005,
                            max: 0.05,
                        })
                        .build()
                        .unwrap();
                    for (q, d) in &points {
                        let e = HemisphereEstimate::uniform(Vec3::ONE, *d);
                        cache.insert(q, &e).unwrap();
                    }
                    black_box(cache.stats().reclamps)
                })
            },
        );
    }
    group.finish();
}

fn filled_cache(count: usize) -> IrradianceCache {
    let cache = IrradianceCache::builder(common::room_bounds())
        .accuracy(ACCURACY)
        .build()
        .unwrap();
    for r in common::records(count, 6.0, ACCURACY, 3) {
        cache.insert_record(r).unwrap();
    }
    cache.set_mode(CacheMode::Fill);
    cache
}

fn bench_threads(c: &mut Criterion) {
    let mut group = c.benchmark_group("threads");
    group.sample_size(20);
    let queries = common::queries(20_000, 9);
    let weighting = TabellionLamorlette::default();
    // A small cache (cheap lookups: the lock's share is largest) and a large one.
    for count in [1_000usize, 100_000] {
        let cache = filled_cache(count);
        let records = cache.records();
        // The same work behind one std RwLock: sanitise, interpolate with the concrete weight.
        let plain = RwLock::new(common::store::<Octree>(&records, ACCURACY * 1.5));
        for threads in [1usize, 2] {
            group.throughput(Throughput::Elements((queries.len() * threads) as u64));
            let id = |lock: &str| BenchmarkId::new(format!("{lock}/{count}"), threads);
            group.bench_function(id("sharded_lock"), |b| {
                b.iter(|| {
                    on_threads(threads, || {
                        let mut sum = 0.0;
                        for q in &queries {
                            if let Ok(Some(hit)) = cache.lookup(q) {
                                sum += hit.irradiance.x;
                            }
                        }
                        black_box(sum);
                    })
                })
            });
            group.bench_function(id("std_rwlock"), |b| {
                b.iter(|| {
                    on_threads(threads, || {
                        let mut sum = 0.0;
                        for q in &queries {
                            let Ok(point) = QueryPoint::from_query(q) else {
                                continue;
                            };
                            let store = plain.read().unwrap_or_else(|e| e.into_inner());
                            let hit = store.interpolate(
                                &point,
                                ACCURACY,
                                &weighting,
                                GradientTerms::BOTH,
                            );
                            if let Some(hit) = hit {
                                sum += hit.irradiance.x;
                            }
                        }
                        black_box(sum);
                    })
                })
            });
        }
    }
    group.finish();
}

/// Runs `work` on `threads` scoped threads at once and waits for all of them.
fn on_threads(threads: usize, work: impl Fn() + Sync) {
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(&work);
        }
    });
}

/// Sums the x channel of the interpolations at `queries` with weight `w`.
fn interpolate_all<W: WeightFunction>(
    store: &RecordStore<Octree>,
    queries: &[QueryPoint],
    w: &W,
    gradients: GradientTerms,
) -> f32 {
    let mut sum = 0.0;
    for q in queries {
        if let Some(hit) = store.interpolate(q, ACCURACY, w, gradients) {
            sum += hit.irradiance.x;
        }
    }
    sum
}

fn bench_features(c: &mut Criterion) {
    let mut group = c.benchmark_group("features");
    group.sample_size(30);
    group.throughput(Throughput::Elements(QUERIES as u64));
    let queries = common::queries(QUERIES, 11);
    let records = common::records(100_000, 6.0, ACCURACY, 3);
    let store = common::store::<Octree>(&records, ACCURACY);
    let concrete = TabellionLamorlette::default();
    let runtime = Weighting::default();
    // The weight as a runtime enum matched per candidate, against the concrete type (what
    // the facade's dispatch compiles the loop for).
    group.bench_function("store/enum_per_record", |b| {
        b.iter(|| {
            black_box(interpolate_all(
                &store,
                &queries,
                &runtime,
                GradientTerms::BOTH,
            ))
        })
    });
    group.bench_function("store/concrete_weight", |b| {
        b.iter(|| {
            black_box(interpolate_all(
                &store,
                &queries,
                &concrete,
                GradientTerms::BOTH,
            ))
        })
    });
    // Gradients switched off.
    group.bench_function("store/gradients_off", |b| {
        b.iter(|| {
            black_box(interpolate_all(
                &store,
                &queries,
                &concrete,
                GradientTerms::NONE,
            ))
        })
    });
    // Through the facade; motion reprojection switched off (the identity hook) against not
    // calling it at all.
    let cache = filled_cache(100_000);
    let facade = |reproject: bool| {
        let mut sum = 0.0;
        for q in &queries {
            let hit = if reproject {
                cache.lookup(&NoMotion.to_reference(q))
            } else {
                cache.lookup(q)
            };
            if let Ok(Some(hit)) = hit {
                sum += hit.irradiance.x;
            }
        }
        sum
    };
    group.bench_function("facade/plain", |b| b.iter(|| black_box(facade(false))));
    group.bench_function("facade/static_reprojection", |b| {
        b.iter(|| black_box(facade(true)))
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_lookup,
    bench_insert,
    bench_threads,
    bench_features
);
criterion_main!(benches);
