//! Numerical stress: extreme scales, coincident records, grazing normals, escaping rays,
//! corners, huge radiance and black scenes. Nothing may produce a NaN or an infinity — in a
//! record, a lookup, a pixel or a statistic — and extrapolation must stay bounded, with both
//! error controls. The bounds and why they hold are in `docs/robustness.md`.
//!
//! Two kinds of scenes: the example tracer's (Cornell box, `corner`), rendered by a small
//! two-pass loop over the tracer's pieces ([`render_ic`]), and analytic ray casters driven
//! through the library's API.

use irradiance_cache::config::{ErrorControl, Ward, WeightFunction, Weighting};
use irradiance_cache::glam::{DVec3, Vec2, Vec3};
use irradiance_cache::passes::{PixelOrder, pixel_order};
use irradiance_cache::record::Record;
use irradiance_cache::sampler::mix64;
use irradiance_cache::sampler::occlusion_derivatives;
use irradiance_cache::sampler::{HemisphereGrid, Pcg32, TangentHessian};
use irradiance_cache::{
    Aabb, CacheMode, HemisphereEstimate, HemisphereSampler, IrradianceCache, QueryPoint, RayCaster,
    SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};
use irradiance_cache_tracer::camera::{Camera, CameraPose};
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::integrator::{Integrator, RecordCaster};
use irradiance_cache_tracer::light::{LightSelection, Sky};
use irradiance_cache_tracer::material::Material;
use irradiance_cache_tracer::ray::{Offset, Ray};
use irradiance_cache_tracer::render::{IntegratorKind, RenderSettings, build_cache, render};
use irradiance_cache_tracer::scene::procedural::{cornell, corner};
use irradiance_cache_tracer::scene::{Scene, SceneData, Triangle};
use proptest::prelude::*;
use rayon::prelude::*;

const CONTROLS: [ErrorControl; 2] = [ErrorControl::SplitSphere, ErrorControl::Hessian];

// ---------------------------------------------------------------------------------------
// The invariants every test checks.
// ---------------------------------------------------------------------------------------

/// max(E_c, 10⁻³ · max E): what the gradient limit lets channel c change by over R'
/// (a channel darker than 1/1000 of the brightest is measured against that floor).
fn allowed_change(irradiance: Vec3) -> DVec3 {
    irradiance
        .max(Vec3::splat(1e-3 * irradiance.max_element()))
        .as_dvec3()
}

/// The largest change of a channel by the translational term over R', relative to what
/// spacing steps 2–4 allow: ‖∇t E_c‖ · R' / max(E_c, 10⁻³ max E), over an ellipse with the
/// gradient's component along the minor axis weighted by the ratio ρ. At most 1.
fn gradient_ratio(r: &Record) -> f64 {
    let allowed = allowed_change(r.irradiance);
    let mut ratio = 0.0_f64;
    for (c, g) in r.translational_gradient.iter().enumerate() {
        let g = g.as_dvec3();
        let norm = match r.anisotropy {
            None => g.length(),
            Some(a) => {
                let u = g.dot(a.minor_axis.as_dvec3());
                ((g.length_squared() - u * u).max(0.0) + (f64::from(a.ratio) * u).powi(2)).sqrt()
            }
        };
        let change = norm * f64::from(r.radius);
        if change > 0.0 {
            ratio = ratio.max(change / allowed[c]);
        }
    }
    ratio
}

/// A valid record (finite, non-negative, R' the clamp of R) within the gradient invariant.
fn check_record(r: &Record) {
    r.validate().unwrap_or_else(|e| panic!("{e}: {r:?}"));
    let ratio = gradient_ratio(r);
    assert!(
        ratio <= 1.0 + 1e-5,
        "the gradient changes E by {ratio} × E over R': {r:?}"
    );
}

/// sin θmax: the largest |nᵢ × n| at which `weighting` gives a record any weight.
fn max_normal_sine(weighting: &Weighting, accuracy: f32) -> f64 {
    let angle = match weighting {
        // ε = ‖p − pᵢ‖/R' + √(1 − cos θ) < a ⇒ cos θ > 1 − a².
        Weighting::Ward(_) => f64::from((1.0 - accuracy * accuracy).max(0.0)).acos(),
        Weighting::TabellionLamorlette(w) => f64::from(w.max_normal_angle()),
        Weighting::HatProduct(w) => f64::from(w.max_normal_angle()),
    };
    angle.sin()
}

/// An interpolation E(p) at accuracy a is a weighted mean of its records' extrapolations
/// Eᵢ + (nᵢ × n)·∇r Eᵢ + (p − pᵢ)·∇t Eᵢ, so each channel is at most the largest of
///
/// Eᵢ,c + a · max(Eᵢ,c, 10⁻³ max Eᵢ) + sin θmax · ‖∇r Eᵢ,c‖
///
/// over the records that contribute at p: the translational term is bounded by
/// ‖p − pᵢ‖ < a R' and the record invariant, the rotational one by |nᵢ × n| ≤ sin θmax.
fn extrapolation_bound(cache: &IrradianceCache, point: &QueryPoint, accuracy: f32) -> DVec3 {
    let weighting = cache.config().weighting;
    let sine = max_normal_sine(&weighting, accuracy);
    let a = f64::from(accuracy);
    // The contributing records: a positive, finite weight at the point.
    let records = cache.records();
    let contributions: Vec<_> = records
        .iter()
        .filter(|r| {
            let w = weighting.weight(r, point, accuracy);
            w > 0.0 && w.is_finite()
        })
        .collect();
    assert!(!contributions.is_empty(), "an answered lookup has records");
    contributions.iter().fold(DVec3::ZERO, |bound, r| {
        let rotational = DVec3::from_array(r.rotational_gradient.map(|g| g.as_dvec3().length()));
        let translational = a * allowed_change(r.irradiance);
        bound.max(r.irradiance.as_dvec3() + translational + sine * rotational)
    })
}

/// A finite, non-negative interpolation within [`extrapolation_bound`].
/// Looks up `query` moved to `position` and, if any record covers it, checks the result with
/// [`check_bounded`].
fn check_lookup_at(cache: &IrradianceCache, query: &QueryPoint, position: Vec3, accuracy: f32) {
    let near = QueryPoint { position, ..*query };
    if let Some(i) = cache.lookup_with_accuracy(&near, accuracy).unwrap() {
        check_bounded(cache, &near, accuracy, i.irradiance);
    }
}

fn check_bounded(cache: &IrradianceCache, point: &QueryPoint, accuracy: f32, e: Vec3) {
    assert!(e.is_finite() && e.min_element() >= 0.0, "{e} at {point:?}");
    let bound = extrapolation_bound(cache, point, accuracy);
    assert!(
        e.as_dvec3().cmple(bound * (1.0 + 1e-5)).all(),
        "extrapolated {e} above the bound {bound} at {point:?}"
    );
}

/// Every record checked, and the statistics consistent.
fn check_cache(cache: &IrradianceCache) {
    for r in cache.records() {
        check_record(&r);
    }
    let stats = cache.stats();
    assert_eq!(stats.lookups, stats.hits + stats.misses, "{stats:?}");
    assert!(stats.hit_rate().is_finite() && (0.0..=1.0).contains(&stats.hit_rate()));
    assert_eq!(stats.rejected_estimates, 0, "{stats:?}");
}

fn check_image(name: &str, image: &Image) {
    assert_eq!(image.non_finite_count(), 0, "{name} has NaN/inf pixels");
    assert!(
        image.pixels.iter().all(|p| p.min_element() >= 0.0),
        "{name} has negative pixels"
    );
}

// ---------------------------------------------------------------------------------------
// Sampling and rendering.
// ---------------------------------------------------------------------------------------

/// Stratified hemisphere sampling (the library's [`HemisphereGrid`]) whose jitter is seeded by
/// the query's pixel. [`StratifiedSampler`] seeds it with the bits of the position, which a
/// scaled scene changes: scaled renders would then differ by record noise, not by rounding.
struct PixelSeeded<C> {
    caster: C,
    grid: HemisphereGrid,
    /// Occlusion-aware gradient and Hessian, for [`ErrorControl::Hessian`].
    hessian: bool,
}

impl<C> PixelSeeded<C> {
    fn new(caster: C, cells: (u32, u32), control: ErrorControl) -> Self {
        Self {
            caster,
            grid: HemisphereGrid::new(cells.0, cells.1).unwrap(),
            hessian: control == ErrorControl::Hessian,
        }
    }
}

impl<C: RayCaster> HemisphereSampler for PixelSeeded<C> {
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate {
        let [x, y] = point.pixel.expect("queries carry their pixel");
        let seed = mix64((u64::from(y) << 32) | u64::from(x));
        self.grid.jitter(point, &mut Pcg32::new(seed, 0x5eed));
        for (i, cell) in self.grid.cells_mut().iter_mut().enumerate() {
            let result = self.caster.trace(&SampleRay {
                origin: point.position,
                direction: cell.direction,
                normal: point.normal,
                geometric_normal: point.normal,
                diffuse_only: true,
                seed: mix64(seed ^ i as u64),
                depth: 1,
            });
            cell.radiance = result.radiance;
            cell.distance = result.distance;
        }
        let mut estimate = self
            .grid
            .estimate(StratifiedParams::default().grazing_angle);
        if self.hessian {
            let derivatives = occlusion_derivatives(&self.grid);
            estimate.translational_gradient = derivatives.translational_gradient;
            estimate.hessian = Some(derivatives.hessian);
        }
        estimate
    }
}

/// What [`render_ic`] produced.
struct IcRender {
    image: Image,
    indirect: Image,
    cache: IrradianceCache,
    /// The image pass's interpolated lookups: query and answer.
    hits: Vec<(QueryPoint, Vec3)>,
}

/// Small hemispheres: these tests check numerics, not convergence.
fn settings(control: ErrorControl) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.spp = 1;
    s.cache.polar_cells = 8;
    s.cache.azimuthal_cells = 25;
    s.cache.config.spacing.error_control = control;
    s.light_samples = 16;
    s
}

/// The tracer's `ic` integrator in two passes, as its `render` runs it (best-candidate
/// first pass at the pixel centres in waves, lookup-only image pass at a · 1.5), but with
/// [`PixelSeeded`] records so that a scaled scene gets the same jitter.
fn render_ic(scene: &Scene, camera: &Camera, settings: &RenderSettings) -> IcRender {
    let integrator = Integrator::new(scene, settings.max_depth, settings.rr_depth);
    let cache = build_cache(scene, settings);
    let c = &settings.cache;
    let sampler = || {
        let caster = RecordCaster {
            integrator,
            light_samples: c.record_light_samples,
            secondary: None,
        };
        PixelSeeded::new(
            caster,
            (c.polar_cells, c.azimuthal_cells),
            c.config.spacing.error_control,
        )
    };
    let primary = |[x, y]: [u32; 2]| {
        let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let ray = Ray::new(camera.pose.eye, camera.direction(centre), 0.0);
        let hit = scene.intersect(&ray);
        let query = hit.filter(|h| scene.material(h).has_diffuse()).map(|h| {
            let cos = h.shading_normal.dot(ray.direction);
            let size = camera.projected_pixel_size(ray.direction, h.t, cos);
            QueryPoint::new(h.position, h.shading_normal)
                .with_pixel_size(size)
                .with_pixel([x, y])
        });
        (ray, hit, query)
    };
    let (w, h) = (camera.width, camera.height);
    cache.set_mode(CacheMode::Fill);
    for wave in pixel_order(PixelOrder::BestCandidate, w, h, settings.seed).chunks(256) {
        let points: Vec<QueryPoint> = wave.iter().filter_map(|&p| primary(p).2).collect();
        for outcome in cache.fill_wave(&points, sampler) {
            outcome.expect("first-pass query");
        }
    }
    cache.set_mode(CacheMode::InterpolateAndSample);
    let accuracy = cache.lookup_accuracy(CacheMode::InterpolateAndSample);
    let shaded: Vec<_> = (0..w * h)
        .into_par_iter()
        .map_init(sampler, |sampler, i| {
            let (ray, hit, query) = primary([i % w, i / w]);
            let mut rng = Pcg32::new(mix64(settings.seed ^ u64::from(i)), 3);
            let Some(hit) = hit else {
                return (integrator.path(ray, 1, &mut rng), None);
            };
            let outcome = query.map(|q| {
                let o = cache
                    .get_or_insert_with(&q, sampler)
                    .expect("image-pass query");
                (q, o)
            });
            let e = outcome.map(|(_, o)| o.irradiance());
            let radiance = integrator.irradiance_cached(
                &ray,
                &hit,
                e,
                settings.light_samples,
                settings.glossy_samples,
                &mut rng,
            );
            let hit = outcome.and_then(|(q, o)| o.is_hit().then_some((q, o.irradiance())));
            (radiance, hit)
        })
        .collect();
    let mut image = Image::new(w, h);
    let mut indirect = Image::new(w, h);
    let mut hits = Vec::new();
    for (i, (radiance, hit)) in shaded.into_iter().enumerate() {
        image.pixels[i] = radiance.total();
        indirect.pixels[i] = radiance.indirect;
        hits.extend(hit);
    }
    for (q, e) in &hits {
        check_bounded(&cache, q, accuracy, *e);
    }
    check_cache(&cache);
    check_image("image", &image);
    check_image("indirect", &indirect);
    IcRender {
        image,
        indirect,
        cache,
        hits,
    }
}

fn build(data: SceneData) -> Scene {
    Scene::build(data, LightSelection::Power)
}

fn camera(scene: &Scene, size: u32) -> Camera {
    Camera::new(scene.camera.expect("the scene has a camera"), size, size)
}

/// The scene with every length multiplied by `s`: vertices, camera position and target, motion.
fn scaled(mut data: SceneData, s: f32) -> SceneData {
    for t in &mut data.triangles {
        for v in &mut t.vertices {
            *v *= s;
        }
    }
    if let Some(c) = &mut data.camera {
        c.eye *= s;
        c.target *= s;
    }
    if let Some(m) = &mut data.motion {
        m.translation *= s;
    }
    data
}

/// The `corner` scene in millimetres, like the Cornell box: scaled by 10⁻⁴ it is still 0.4
/// units wide. (The tracer's BVH cannot scale below that: obvhs 0.4 culls every node whose
/// exit distance is under 10⁻⁴ units — `cwbvh::node::EPSILON` — so a 0.4 mm room loses
/// most of its hits. See docs/robustness.md.)
fn corner_mm() -> SceneData {
    scaled(corner(), 1000.0)
}

/// `data` scaled by `s` and built, with the bounds of `original` scaled by `s`.
///
/// Workaround for a tracer bug: `Scene::build` pads the bounds by max(10⁻³ S, 10⁻³), an
/// absolute floor, so the 0.056-unit Cornell box at 10⁻⁴ gets a scene size 3.4% too large —
/// and with it Rmax (capped at S), the world limits, ray offsets and the Hessian radii
/// (∝ √S), none of which is a rounding effect. The padding it should have is the
/// original's, scaled.
fn build_scaled(data: &SceneData, s: f32, original: &Scene) -> Scene {
    let mut scene = build(scaled(data.clone(), s));
    scene.bounds = Aabb::new(original.bounds.min * s, original.bounds.max * s);
    scene.offset = Offset::for_scene_size(scene.bounds.longest_edge());
    scene
}

fn cornell_data() -> SceneData {
    cornell().expect("cornell-box.obj loads")
}

// ---------------------------------------------------------------------------------------
// Scale.
// ---------------------------------------------------------------------------------------

/// # The bounds
/// The same pixels, the same jitter and the same random streams: a scaled render differs from
/// the original only where float rounding (~6·10⁻⁸ of every coordinate) flips a discrete
/// decision — a ray grazing an edge, a record at the border of a footprint, a first-pass
/// query just covered or not. Measured at 24² px, 8 × 25 rays (rel. RMSE of the image /
/// the indirect image):
///
/// * ×10⁵: ≤ 2.1·10⁻⁴ / 9.4·10⁻⁴ (Cornell), ≤ 2·10⁻⁶ (corner): rounding only. Bound
///   10⁻³ / 4·10⁻³.
/// * ×10⁻⁴: ≤ 1.2·10⁻³ / 5.5·10⁻³, and 9.5·10⁻³ / 1.6·10⁻² for the corner with the Hessian,
///   whose first pass makes one record more (125 against 124): a flipped decision costs
///   one record's noise (~10% at 200 rays) over its footprint, ~10⁻² of the image at this
///   size. Here the tracer's BVH adds to rounding: it loses hits nearer than 10⁻⁴ units,
///   0.2% of the 0.056-unit Cornell box (see [`corner_mm`]). Bound 2·10⁻² / 4·10⁻².
///
/// A unit-dependent constant (an absolute Rmin, ray offset or in-front tolerance) moves every
/// record near it and costs 10⁻¹ or more: the metre-sized corner scene at 10⁻⁴, where the
/// BVH loses most hits, measures 2.5·10⁻¹ / 4.3·10⁻¹.
#[test]
fn scaled_scenes_render_like_the_original() {
    const SIZE: u32 = 24;
    for (name, data) in [("cornell", cornell_data()), ("corner", corner_mm())] {
        let original = build(data.clone());
        for control in CONTROLS {
            let s = settings(control);
            let reference = render_ic(&original, &camera(&original, SIZE), &s);
            assert!(reference.cache.len() > 50 && !reference.hits.is_empty());
            for (factor, bound_image, bound_indirect) in [(1e-4, 2e-2, 4e-2), (1e5, 1e-3, 4e-3)] {
                let scene = build_scaled(&data, factor, &original);
                let out = render_ic(&scene, &camera(&scene, SIZE), &s);
                let image = out.image.relative_rmse(&reference.image);
                let indirect = out.indirect.relative_rmse(&reference.indirect);
                println!(
                    "{name} ×{factor:e} {control:?}: {} records (unscaled {}), rel. RMSE \
                     image {image:.1e}, indirect {indirect:.1e}",
                    out.cache.len(),
                    reference.cache.len()
                );
                assert!(
                    image < bound_image && indirect < bound_indirect,
                    "{name} ×{factor:e} {control:?}: {image:e} / {indirect:e}"
                );
                let (n, n0) = (out.cache.len() as f64, reference.cache.len() as f64);
                assert!((n / n0 - 1.0).abs() < 0.03, "{n} records against {n0}");
            }
        }
    }
}

/// The tracer's own renderer at the same scales: everything finite, records valid. (Its
/// records are jittered by position bits, so it agrees with the original only to record
/// noise; see [`PixelSeeded`].)
#[test]
fn the_tracer_renders_scaled_scenes_finitely() {
    for factor in [1e-4, 1e5] {
        let scene = build(scaled(cornell_data(), factor));
        for control in CONTROLS {
            let out = render(&scene, &camera(&scene, 16), &settings(control));
            check_image("image", &out.image);
            check_image("indirect", &out.indirect);
            assert!(out.records.len() > 20);
            out.records.iter().for_each(check_record);
            assert_eq!(out.cache_errors, 0);
        }
    }
}

/// The analytic scene of the library-level tests: the corner of the floor z = 0 and the
/// walls x = 0 and y = 0, seen from x, y, z ≥ 0, with every length in units of `scale`.
/// Open, the walls are `height` tall and a sky lies beyond them; closed, the planes x, y,
/// z = 4 make it a box. The wall x = 0 carries a smooth pattern.
#[derive(Clone, Copy, Debug)]
struct AnalyticCorner {
    scale: f32,
    closed: bool,
    height: f32,
    wall: f32,
    floor: f32,
    sky: f32,
}

impl AnalyticCorner {
    const SIZE: f32 = 4.0;

    fn open(scale: f32) -> Self {
        Self {
            scale,
            closed: false,
            height: 2.0,
            wall: 1.0,
            floor: 0.3,
            sky: 0.5,
        }
    }

    fn closed(scale: f32) -> Self {
        Self {
            closed: true,
            ..Self::open(scale)
        }
    }

    /// Radiance on the plane `axis` = 0 (`far` false) or = SIZE at `p` (in units of scale).
    fn radiance(&self, axis: usize, far: bool, p: Vec3) -> f32 {
        match (axis, far) {
            (0, false) => self.wall * (1.2 + (3.0 * p.y).sin() * (2.0 * p.z).cos()),
            (1, false) => 0.5 * self.wall,
            (2, false) => self.floor,
            _ => 0.4 * self.wall,
        }
    }
}

impl RayCaster for AnalyticCorner {
    fn trace(&self, ray: &SampleRay) -> SampleResult {
        let (o, d) = (ray.origin, ray.direction);
        let mut best = SampleResult::escaped(Vec3::splat(self.sky));
        for axis in 0..3 {
            for far in [false, true] {
                let toward = if far { d[axis] > 0.0 } else { d[axis] < 0.0 };
                if !toward || (far && !self.closed) {
                    continue;
                }
                let plane = if far { Self::SIZE * self.scale } else { 0.0 };
                let t = ((plane - o[axis]) / d[axis]).max(0.0);
                let p = (o + d * t) / self.scale;
                let inside = (0..3)
                    .all(|k| k == axis || (p[k] >= 0.0 && (!self.closed || p[k] <= Self::SIZE)));
                let below_top = self.closed || axis == 2 || p.z <= self.height;
                if inside && below_top && t < best.distance {
                    let l = self.radiance(axis, far, p);
                    best = SampleResult::hit(t, Vec3::new(l, 0.8 * l, 0.5 * l));
                }
            }
        }
        best
    }
}

/// A cache for the analytic corner at `scale`: pixel limits, the scene in a 4-unit box.
fn analytic_cache(scale: f32, control: ErrorControl) -> IrradianceCache {
    IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(4.0 * scale)))
        .error_control(control)
        .build()
        .expect("valid configuration")
}

/// Points on the floor and on the wall x = 0 of the analytic corner, in scene units, each
/// with a distinct pixel (the seed of its jitter) and a pixel size of 0.02 units.
fn analytic_points(scale: f32) -> Vec<QueryPoint> {
    let mut points = Vec::new();
    for i in 0..12 {
        for j in 0..6 {
            let (u, v) = (0.05 + 0.3 * i as f32, 0.05 + 0.35 * j as f32);
            for (k, (p, n)) in [
                (Vec3::new(u, v, 0.0), Vec3::Z),
                (Vec3::new(0.0, u, v), Vec3::X),
            ]
            .into_iter()
            .enumerate()
            {
                points.push(
                    QueryPoint::new(p * scale, n)
                        .with_pixel_size(0.02 * scale)
                        .with_pixel([i * 6 + j, k as u32]),
                );
            }
        }
    }
    points
}

/// Fills a cache for `caster` (at its scale) and returns it with the lookups at every point
/// and halfway between neighbours.
fn analytic_run(
    caster: AnalyticCorner,
    control: ErrorControl,
) -> (IrradianceCache, Vec<Option<Vec3>>) {
    let scale = caster.scale;
    let cache = analytic_cache(scale, control);
    let mut sampler = PixelSeeded::new(caster, (8, 25), control);
    let points = analytic_points(scale);
    for p in &points {
        cache
            .get_or_insert_with(p, &mut sampler)
            .expect("valid query");
    }
    let accuracy = cache.lookup_accuracy(CacheMode::Fill);
    let probes: Vec<QueryPoint> = points
        .windows(3)
        .map(|w| QueryPoint {
            position: 0.5 * (w[0].position + w[2].position),
            ..w[0]
        })
        .chain(points.iter().copied())
        .collect();
    let answers = probes
        .iter()
        .map(|p| {
            let e = cache
                .lookup_with_accuracy(p, accuracy)
                .unwrap()
                .map(|i| i.irradiance);
            if let Some(e) = e {
                check_bounded(&cache, p, accuracy, e);
            }
            e
        })
        .collect();
    check_cache(&cache);
    (cache, answers)
}

proptest! {
    /// The example camera's projected pixel size, what Rmin and Rmax are counted in: finite
    /// and positive for any hit, and at grazing angles stretched by at most √2 beyond the
    /// footprint's width (`GRAZING_COS_FLOOR`), never shrunk below it.
    #[test]
    fn the_pixel_size_stretches_at_most_root_two(
        cos_surface in -1.0f32..1.0,
        at in (0.0f32..64.0, 0.0f32..48.0),
        distance in 1e-3f32..1e4,
    ) {
        let pose = CameraPose {
            eye: Vec3::ZERO,
            target: Vec3::Z,
            up: Vec3::Y,
            fov_degrees: 60.0,
        };
        let camera = Camera::new(pose, 64, 48);
        let direction = camera.direction(Vec2::new(at.0, at.1));
        let size = camera.projected_pixel_size(direction, distance, cos_surface);
        let width = camera.projected_pixel_size(direction, distance, 1.0);
        prop_assert!(size.is_finite() && size > 0.0, "{size}");
        prop_assert!(size >= width * (1.0 - 1e-6), "{size} < {width}");
        prop_assert!(size <= width * 2f32.sqrt() * (1.0 + 1e-6), "{size} > √2 · {width}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Through the library alone, with a ray caster that is exact at any scale: records and
    /// lookups of the closed corner scaled by 10^[−4, 5] are those of the unit scene — radii
    /// scaled, irradiance unchanged, gradients scaled inversely — to 10⁻⁴ (the analytic hits
    /// carry rounding of ~10⁻⁷; 10⁻⁴ means a computation that depends on units). Closed,
    /// because an escaped ray is not scale-free with the Hessian: see the ignored test below.
    #[test]
    fn library_results_do_not_depend_on_the_scene_scale(
        exponent in -4.0f32..5.0,
        hessian in any::<bool>(),
    ) {
        let control = if hessian { ErrorControl::Hessian } else { ErrorControl::SplitSphere };
        let scale = 10f32.powf(exponent);
        let (unit, unit_answers) = analytic_run(AnalyticCorner::closed(1.0), control);
        let (cache, answers) = analytic_run(AnalyticCorner::closed(scale), control);
        let (records, unit_records) = (cache.records(), unit.records());
        prop_assert_eq!(records.len(), unit_records.len());
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1e-30);
        for (r, u) in records.iter().zip(&unit_records) {
            prop_assert!(close(r.radius / scale, u.radius), "R' {} vs {}", r.radius / scale, u.radius);
            prop_assert!(close(r.irradiance.x, u.irradiance.x), "E {} vs {}", r.irradiance, u.irradiance);
            let (g, gu) = (r.translational_gradient[0] * scale, u.translational_gradient[0]);
            prop_assert!((g - gu).length() <= 1e-4 * gu.length().max(1e-3 * u.irradiance.x), "∇t {} vs {}", g, gu);
        }
        prop_assert_eq!(answers.len(), unit_answers.len());
        for (a, u) in answers.iter().zip(&unit_answers) {
            match (a, u) {
                (Some(a), Some(u)) => prop_assert!((*a - *u).abs().max_element() <= 1e-4 * u.max_element(), "{} vs {}", a, u),
                (None, None) => {}
                _ => prop_assert!(false, "hit at one scale only: {:?} vs {:?}", a, u),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Coincident records, grazing normals, escaping rays, corners.
// ---------------------------------------------------------------------------------------

fn weightings() -> [Weighting; 3] {
    [
        Weighting::Ward(Ward),
        Weighting::default(),
        Weighting::HatProduct(Default::default()),
    ]
}

/// 500 identical inserts (and a wave of 100 identical queries): equal radii, finite weights
/// even for Ward's 1/ε at ε = 0, and the lookup at the common point is the record's E.
#[test]
fn coincident_records_stay_finite() {
    let point = QueryPoint::new(Vec3::splat(1.0), Vec3::Z).with_pixel_size(0.01);
    let estimate = HemisphereEstimate {
        rotational_gradient: [Vec3::new(0.3, -0.2, 0.0); 3],
        translational_gradient: [Vec3::new(4.0, 1.0, 0.0); 3],
        // An anisotropic Hessian, so that Hessian control makes elliptical records.
        hessian: Some(TangentHessian {
            major_axis: Vec3::X,
            minor_axis: Vec3::Y,
            major_eigenvalue: 0.5,
            minor_eigenvalue: 4.0,
        }),
        ..HemisphereEstimate::uniform(Vec3::new(1.0, 0.5, 0.25), 0.3)
    };
    for weighting in weightings() {
        for control in CONTROLS {
            let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(2.0)))
                .weighting(weighting)
                .error_control(control)
                .build()
                .expect("valid configuration");
            for _ in 0..500 {
                cache.insert(&point, &estimate).expect("valid insert");
            }
            let records = cache.records();
            assert!(records.iter().all(|r| r.radius == records[0].radius));
            let elliptical = control == ErrorControl::Hessian;
            assert_eq!(records[0].anisotropy.is_some(), elliptical);
            let accuracy = cache.lookup_accuracy(CacheMode::InterpolateAndSample);
            let at = cache
                .lookup_with_accuracy(&point, accuracy)
                .unwrap()
                .expect("covered");
            assert_eq!(at.records_used, 500);
            assert!(at.weight_sum.is_finite() && at.weight_sum > 0.0);
            let e = records[0].irradiance;
            assert!((at.irradiance - e).abs().max_element() <= 1e-6 * e.max_element());
            // Inside the footprint, also along an ellipse's minor axis (≥ a R'/2).
            for offset in [Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)] {
                let near = QueryPoint {
                    position: point.position + offset * (0.3 * accuracy * records[0].radius),
                    ..point
                };
                let i = cache
                    .lookup_with_accuracy(&near, accuracy)
                    .unwrap()
                    .expect("inside the footprint");
                check_bounded(&cache, &near, accuracy, i.irradiance);
            }
            check_cache(&cache);
        }
    }
    // One wave of identical queries samples them all, inserts one and counts the rest.
    let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(2.0)))
        .build()
        .expect("valid configuration");
    let outcomes = cache.fill_wave(&[point; 100], || move |_: &QueryPoint| estimate);
    assert!(
        outcomes
            .iter()
            .all(|o| o.as_ref().is_ok_and(|o| o.irradiance().is_finite()))
    );
    let stats = cache.stats();
    assert_eq!((stats.inserts, stats.redundant_samples), (1, 99));
    check_cache(&cache);
}

/// Queries whose normal is (almost) perpendicular to the records': no weight past the
/// weight's normal limit, a bounded answer up to it.
#[test]
fn grazing_normals_are_refused_or_bounded() {
    let record_point = QueryPoint::new(Vec3::splat(1.0), Vec3::Z).with_pixel_size(0.01);
    let estimate = HemisphereEstimate {
        rotational_gradient: [Vec3::new(2.0, -1.0, 0.0); 3],
        ..HemisphereEstimate::uniform(Vec3::ONE, 0.3)
    };
    // Radians: around the weights' limits at a = 0.3 (TL 10° ≈ 0.175, hat 15° ≈ 0.262, Ward
    // acos(1 − a²) ≈ 0.430) and around perpendicular.
    let right = std::f32::consts::FRAC_PI_2;
    let tilts = [
        1e-7,
        0.01,
        0.1,
        0.17,
        0.18,
        0.26,
        0.27,
        0.42,
        0.44,
        1.0,
        1.5,
        right - 1e-6,
        right,
        right + 1e-6,
        1.6,
    ];
    for weighting in weightings() {
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(2.0)))
            .weighting(weighting)
            .build()
            .expect("valid configuration");
        cache
            .insert(&record_point, &estimate)
            .expect("valid insert");
        let accuracy = cache.lookup_accuracy(CacheMode::InterpolateAndSample);
        let limit = max_normal_sine(&weighting, accuracy).asin() as f32;
        for tilt in tilts {
            for azimuth in [0.0_f32, 1.0, 2.5] {
                let (s, c) = tilt.sin_cos();
                let normal = Vec3::new(s * azimuth.cos(), s * azimuth.sin(), c);
                let q = QueryPoint {
                    normal,
                    ..record_point
                };
                match cache.lookup_with_accuracy(&q, accuracy).unwrap() {
                    Some(i) => {
                        assert!(tilt < limit * 1.001, "{weighting:?}: weight at {tilt} rad");
                        check_bounded(&cache, &q, accuracy, i.irradiance);
                    }
                    None => assert!(tilt > limit * 0.999, "{weighting:?}: no weight at {tilt}"),
                }
            }
        }
    }
    // Sampling with a normal almost in the surface's plane: half the rays start on the floor
    // (distance 0), the record takes Rmin and no gradient.
    for control in CONTROLS {
        let cache = analytic_cache(1.0, control);
        let mut sampler = PixelSeeded::new(AnalyticCorner::open(1.0), (8, 25), control);
        for (i, normal) in [
            Vec3::new(1.0, 0.3, 1e-4),
            Vec3::new(1.0, 1.0, -1e-6),
            Vec3::X,
        ]
        .into_iter()
        .enumerate()
        {
            let q = QueryPoint::new(Vec3::new(1.0, 1.0, 0.0), normal)
                .with_pixel_size(0.01)
                .with_pixel([i as u32, 0]);
            let o = cache
                .get_or_insert_with(&q, &mut sampler)
                .expect("valid query");
            assert!(o.irradiance().is_finite());
        }
        check_cache(&cache);
    }
}

/// A camera at floor level looking along the floor: the floor is seen at grazing angles, its
/// queries have the camera's largest projected pixels (|cos θ| floored at
/// `GRAZING_COS_FLOOR`; arbitrary pixel sizes are `bad_input`'s).
#[test]
fn a_grazing_view_renders_finitely() {
    let mut data = cornell_data();
    data.camera = Some(CameraPose {
        eye: Vec3::new(278.0, 0.5, -100.0),
        target: Vec3::new(278.0, 0.5, 560.0),
        up: Vec3::Y,
        fov_degrees: 40.0,
    });
    let scene = build(data);
    for control in CONTROLS {
        let out = render_ic(&scene, &camera(&scene, 24), &settings(control));
        assert!(!out.hits.is_empty());
    }
}

/// Every ray escapes: E = π L_sky exactly, R = ∞ clamps to Rmax, no gradient.
#[test]
fn escaping_rays_give_rmax_records() {
    let sky = |_: &SampleRay| SampleResult::escaped(Vec3::new(1.0, 0.5, 2.0));
    for control in CONTROLS {
        let cache = analytic_cache(1.0, control);
        let hessian = control == ErrorControl::Hessian;
        let params = StratifiedParams {
            hessian,
            ..StratifiedParams::default()
        };
        let mut sampler = StratifiedSampler::new(sky, params).unwrap();
        for i in 0..20 {
            let q =
                QueryPoint::new(Vec3::new(0.2 * i as f32, 1.0, 0.0), Vec3::Z).with_pixel_size(0.05);
            let o = cache
                .get_or_insert_with(&q, &mut sampler)
                .expect("valid query");
            let expected = Vec3::new(1.0, 0.5, 2.0) * std::f32::consts::PI;
            assert!(
                (o.irradiance() - expected).abs().max_element() < 1e-4 * expected.max_element()
            );
        }
        for r in cache.records() {
            assert_eq!(r.radius, r.radius_max, "{control:?}: {r:?}");
            // Split sphere: no wall has a finite distance, so no gradient term. Hessian: the
            // escaped rays' vertices sit on a dome 100 units away, whose border (below the
            // last band) adds a gradient of order E/M/100: negligible over R'.
            let limit = if hessian { 1e-3 } else { 0.0 };
            for (c, g) in r.translational_gradient.iter().enumerate() {
                assert!(
                    g.length() * r.radius <= limit * r.irradiance[c],
                    "{control:?}: {r:?}"
                );
            }
        }
        check_cache(&cache);
    }
}

/// One ground plane under a sky: every record ray escapes. The cache holds only indirect light
/// (the sky seen directly is the primary hit's direct light), so the indirect image is black.
/// A camera looking up sees only the sky and makes no query at all.
#[test]
fn an_open_scene_renders_finitely() {
    let ground = [
        Vec3::new(-50.0, 0.0, -50.0),
        Vec3::new(50.0, 0.0, -50.0),
        Vec3::new(50.0, 0.0, 50.0),
        Vec3::new(-50.0, 0.0, 50.0),
    ];
    let triangle = |vertices| Triangle {
        vertices,
        normals: None,
        uvs: None,
        material: 0,
        moving: false,
    };
    let mut data = SceneData {
        name: "ground".into(),
        materials: vec![Material::diffuse("ground", Vec3::splat(0.5))],
        triangles: vec![
            triangle([ground[0], ground[2], ground[1]]),
            triangle([ground[0], ground[3], ground[2]]),
        ],
        sky: Some(Sky::constant(Vec3::new(0.4, 0.6, 1.0))),
        camera: Some(CameraPose {
            eye: Vec3::new(0.0, 2.0, -10.0),
            target: Vec3::new(0.0, 0.0, 10.0),
            up: Vec3::Y,
            fov_degrees: 60.0,
        }),
        ..SceneData::default()
    };
    for control in CONTROLS {
        let scene = build(data.clone());
        let out = render_ic(&scene, &camera(&scene, 24), &settings(control));
        assert!(out.indirect.pixels.iter().all(|p| *p == Vec3::ZERO));
        assert!(out.image.mean() > 0.0);
        for r in out.cache.records() {
            assert_eq!(
                (r.irradiance, r.radius),
                (Vec3::ZERO, r.radius_max),
                "{r:?}"
            );
        }
    }
    data.camera = Some(CameraPose {
        target: Vec3::new(0.0, 100.0, -10.0),
        ..data.camera.expect("set above")
    });
    let scene = build(data);
    let out = render_ic(
        &scene,
        &camera(&scene, 16),
        &settings(ErrorControl::SplitSphere),
    );
    assert!(out.cache.is_empty());
    assert!(
        out.image
            .pixels
            .iter()
            .all(|p| *p == Vec3::new(0.4, 0.6, 1.0))
    );
}

/// Queries exactly on the corner and the edges of the analytic corner: rays start on the
/// other faces, at distance 0. R = 0 ⇒ R' = Rmin and a zero gradient scale (split sphere);
/// finite and bounded with both controls.
#[test]
fn analytic_corners_and_edges_stay_finite() {
    let diagonal = Vec3::ONE.normalize();
    let points = [
        (Vec3::ZERO, Vec3::Z),
        (Vec3::ZERO, Vec3::X),
        (Vec3::ZERO, diagonal),
        (Vec3::new(1.0, 0.0, 0.0), Vec3::Z),
        (Vec3::new(1.0, 0.0, 0.0), Vec3::Y),
        (Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 1.0, 0.0)),
        (Vec3::new(1e-30, 1e-30, 0.0), Vec3::Z),
        (Vec3::new(1e-6, 2e-6, 0.0), Vec3::Z),
    ];
    for control in CONTROLS {
        let cache = analytic_cache(1.0, control);
        let mut sampler = PixelSeeded::new(AnalyticCorner::open(1.0), (8, 25), control);
        for (i, &(p, n)) in points.iter().enumerate() {
            let q = QueryPoint::new(p, n)
                .with_pixel_size(0.01)
                .with_pixel([i as u32, 0]);
            let o = cache
                .get_or_insert_with(&q, &mut sampler)
                .expect("valid query");
            assert!(o.irradiance().is_finite(), "{control:?} at {p}");
            let accuracy = cache.lookup_accuracy(CacheMode::Fill);
            for offset in [
                Vec3::ZERO,
                Vec3::new(0.002, 0.001, 0.0),
                Vec3::new(0.01, 0.0, 0.0),
            ] {
                check_lookup_at(&cache, &q, p + offset, accuracy);
            }
        }
        if control == ErrorControl::SplitSphere {
            // The first three points see the walls at distance 0 in some cell.
            for r in &cache.records()[..3] {
                assert_eq!((r.radius_unclamped, r.radius), (0.0, r.radius_min), "{r:?}");
                assert!(r.translational_gradient.iter().all(|g| *g == Vec3::ZERO));
            }
        }
        check_cache(&cache);
    }
}

/// The checks can fail: without the gradient limit and the gradient scaling, a record near
/// the analytic corner breaks the invariant and lookups overshoot the bound (measured: 1 of
/// 11 records, lookups at 1.56 × the bound; the corner study shows it on rendered images).
#[test]
fn without_the_clamp_extrapolation_leaves_the_bound() {
    let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(4.0)))
        .gradient_limit(false)
        .gradient_scaling(false)
        .build()
        .expect("valid configuration");
    let mut sampler = PixelSeeded::new(
        AnalyticCorner::closed(1.0),
        (8, 25),
        ErrorControl::SplitSphere,
    );
    let accuracy = cache.lookup_accuracy(CacheMode::InterpolateAndSample);
    let (mut broken, mut worst) = (0, 0.0_f64);
    for i in 0..40 {
        // Towards the wall x = 0, down to 1 mm from it.
        let x = 0.001 * 1.2_f32.powi(i);
        let q = QueryPoint::new(Vec3::new(x, 1.0, 0.0), Vec3::Z)
            .with_pixel_size(0.02)
            .with_pixel([i as u32, 0]);
        cache
            .get_or_insert_with(&q, &mut sampler)
            .expect("valid query");
    }
    for r in cache.records() {
        broken += usize::from(gradient_ratio(&r) > 1.0 + 1e-5);
        for direction in [Vec3::X, -Vec3::X, Vec3::Y] {
            let p = QueryPoint {
                position: r.position + direction * (0.99 * accuracy * r.radius),
                ..QueryPoint::new(r.position, r.normal)
            };
            if let Some(i) = cache.lookup_with_accuracy(&p, accuracy).unwrap() {
                let bound = extrapolation_bound(&cache, &p, accuracy);
                worst = worst.max((i.irradiance.as_dvec3() / bound).max_element());
            }
        }
    }
    println!(
        "{broken} of {} records break the invariant; lookups reach {worst:.2} × the bound",
        cache.len()
    );
    assert!(broken > 0 && worst > 1.5, "{broken} records, {worst}");
}

/// The tracer's `corner` scene queried exactly at its corners: the room's, the wedge's apex
/// and the block's base, with the normal of each adjoining face.
#[test]
fn tracer_corner_vertices_stay_finite() {
    let scene = build(corner());
    let half = 12.5_f32.to_radians();
    let apex = Vec3::new(2.3, 0.0, 3.7);
    let panel = |sign: f32| {
        Vec3::new(sign * half.sin(), 0.0, -half.cos())
            .cross(Vec3::Y)
            .normalize()
    };
    let mut points = vec![
        (Vec3::ZERO, Vec3::X),
        (Vec3::ZERO, Vec3::Y),
        (Vec3::ZERO, Vec3::Z),
        (Vec3::ZERO, Vec3::ONE.normalize()),
        (Vec3::new(4.0, 3.0, 4.0), -Vec3::ONE.normalize()),
        (Vec3::new(2.0, 0.0, 0.0), Vec3::Y),
        (apex, Vec3::Y),
        (apex + Vec3::Y * 0.8, Vec3::new(0.0, 0.0, -1.0)),
        (Vec3::new(0.8, 0.0, 3.2), Vec3::Y),
        (Vec3::new(0.8, 0.0, 3.2), Vec3::X),
        (Vec3::new(0.8, 1.0, 3.2), Vec3::Y),
    ];
    for sign in [-1.0, 1.0] {
        // The inner side of each panel faces the other one.
        let n = panel(sign);
        let inner = if n.x * sign < 0.0 { n } else { -n };
        points.push((apex, inner));
        points.push((apex + Vec3::Y * 1.6, inner));
    }
    for control in CONTROLS {
        let s = settings(control);
        let cache = build_cache(&scene, &s);
        let caster = RecordCaster {
            integrator: Integrator::new(&scene, s.max_depth, s.rr_depth),
            light_samples: 1,
            secondary: None,
        };
        let mut sampler = PixelSeeded::new(caster, (8, 25), control);
        let accuracy = cache.lookup_accuracy(CacheMode::Fill);
        for (i, &(p, n)) in points.iter().enumerate() {
            let q = QueryPoint::new(p, n)
                .with_pixel_size(0.005)
                .with_pixel([i as u32, 0]);
            let o = cache
                .get_or_insert_with(&q, &mut sampler)
                .expect("valid query");
            assert!(o.irradiance().is_finite(), "{control:?} at {p}");
            for t in [0.0, 0.002, 0.01] {
                check_lookup_at(&cache, &q, p + (Vec3::ONE - n) * t, accuracy);
            }
        }
        check_cache(&cache);
    }
}

// ---------------------------------------------------------------------------------------
// Radiance range.
// ---------------------------------------------------------------------------------------

/// Ray casters that return 10³⁰ and f32::MAX (with hits at tiny distances, so the gradient
/// sums overflow): every record finite, every lookup bounded; f32::MAX saturates.
#[test]
fn huge_radiance_from_a_caster_stays_finite() {
    for radiance in [1e30, f32::MAX] {
        for distance in [1e-3, 1e-30] {
            let caster = move |ray: &SampleRay| {
                if ray.direction.x > 0.3 {
                    SampleResult::hit(distance, Vec3::new(radiance, 0.5 * radiance, 0.0))
                } else {
                    SampleResult::hit(1.0, Vec3::splat(1.0))
                }
            };
            for control in CONTROLS {
                let cache = analytic_cache(1.0, control);
                let mut sampler = PixelSeeded::new(caster, (8, 25), control);
                let accuracy = cache.lookup_accuracy(CacheMode::Fill);
                for i in 0..40 {
                    let q = QueryPoint::new(Vec3::new(0.1 * i as f32, 1.0, 0.0), Vec3::Z)
                        .with_pixel_size(0.02)
                        .with_pixel([i, 0]);
                    let e = cache
                        .get_or_insert_with(&q, &mut sampler)
                        .expect("valid query");
                    assert!(e.irradiance().is_finite());
                    check_lookup_at(&cache, &q, q.position + Vec3::X * 0.01, accuracy);
                }
                check_cache(&cache);
            }
        }
    }
}

/// The Cornell box with an emitter of radiance 10³⁰: finite pixels, bounded lookups (checked
/// inside [`render_ic`]), and the image of radiance 1 scaled by 10³⁰ to within 3%. Not to
/// rounding: at this radiance ‖∇t E‖² overflows f32, so the records lose their translational
/// gradients (see [`records_are_linear_in_radiance`]); measured 8·10⁻³.
#[test]
fn an_emitter_of_radiance_1e30_renders_finitely() {
    let brightened = |l: f32| {
        let mut data = cornell_data();
        for m in &mut data.materials {
            if m.is_emissive() {
                m.emission = Vec3::splat(l);
            }
        }
        build(data)
    };
    let (unit, huge) = (brightened(1.0), brightened(1e30));
    for control in CONTROLS {
        let s = settings(control);
        let a = render_ic(&unit, &camera(&unit, 16), &s);
        let b = render_ic(&huge, &camera(&huge, 16), &s);
        let scaled = Image {
            pixels: a.image.pixels.iter().map(|p| *p * 1e30).collect(),
            ..a.image.clone()
        };
        let difference = b.image.relative_rmse(&scaled);
        println!(
            "{control:?}: 1e30 against 1 × 1e30: rel. RMSE {difference:.1e}, {} vs {} records",
            b.cache.len(),
            a.cache.len()
        );
        assert!(difference < 3e-2, "{control:?}: {difference}");
    }
}

// ---------------------------------------------------------------------------------------
// Black scenes.
// ---------------------------------------------------------------------------------------

/// No emission and a black sky: every record, lookup and pixel is exactly 0.
#[test]
fn a_scene_without_light_is_black() {
    let mut data = cornell_data();
    for m in &mut data.materials {
        m.emission = Vec3::ZERO;
    }
    // Without any light the tracer adds a white sky; a black one stays.
    data.sky = Some(Sky::constant(Vec3::ZERO));
    let scene = build(data);
    for control in CONTROLS {
        let out = render_ic(&scene, &camera(&scene, 16), &settings(control));
        assert!(out.cache.len() > 10 && !out.hits.is_empty());
        assert!(out.image.pixels.iter().all(|p| *p == Vec3::ZERO));
        for r in out.cache.records() {
            assert_eq!(r.irradiance, Vec3::ZERO);
            assert!(
                r.translational_gradient
                    .iter()
                    .chain(&r.rotational_gradient)
                    .all(|g| *g == Vec3::ZERO)
            );
        }
    }
}

/// Albedo 0 everywhere: no surface has a diffuse lobe, so nothing queries the cache; the image
/// is the emitter seen directly, the indirect image black.
#[test]
fn a_scene_without_albedo_makes_no_records() {
    let mut data = cornell_data();
    for m in &mut data.materials {
        m.diffuse = Vec3::ZERO;
        m.specular = Vec3::ZERO;
    }
    let scene = build(data);
    for control in CONTROLS {
        let out = render_ic(&scene, &camera(&scene, 16), &settings(control));
        assert!(out.cache.is_empty());
        assert!(out.indirect.pixels.iter().all(|p| *p == Vec3::ZERO));
        assert!(out.image.mean() > 0.0, "the emitter is visible");
    }
}

/// A black caster: E = 0 and no gradient in every record.
#[test]
fn a_black_caster_gives_black_records() {
    let black = AnalyticCorner {
        wall: 0.0,
        floor: 0.0,
        sky: 0.0,
        ..AnalyticCorner::open(1.0)
    };
    for control in CONTROLS {
        let cache = analytic_cache(1.0, control);
        let mut sampler = PixelSeeded::new(black, (8, 25), control);
        for q in analytic_points(1.0) {
            let o = cache
                .get_or_insert_with(&q, &mut sampler)
                .expect("valid query");
            assert_eq!(o.irradiance(), Vec3::ZERO);
        }
        for r in cache.records() {
            assert_eq!(r.irradiance, Vec3::ZERO);
            assert!(
                r.translational_gradient
                    .iter()
                    .chain(&r.rotational_gradient)
                    .all(|g| *g == Vec3::ZERO)
            );
        }
        check_cache(&cache);
    }
}

// ---------------------------------------------------------------------------------------
// Regression tests for bugs this suite found (see docs/robustness.md); both fixed.
// ---------------------------------------------------------------------------------------

/// Records are linear in radiance: scaling every radiance by k scales E and the gradients by
/// k and leaves R' alone. `gradient_radius_limit` and `cap_gradient_over_ellipse` square
/// ‖∇t E‖ in f32: at k = 10³⁰ the square overflows (split sphere: R = 0, R' = Rmin, the
/// gradient dropped; Hessian: the gradient dropped), at k = 10⁻²⁵ it underflows to 0 and the
/// limit is skipped, breaking ‖∇t E‖ R' ≤ E.
#[test]
fn records_are_linear_in_radiance() {
    let mut failures = Vec::new();
    for control in CONTROLS {
        let (unit, _) = analytic_run(AnalyticCorner::closed(1.0), control);
        for k in [1e30_f32, 1e-25] {
            let cache = analytic_cache(1.0, control);
            let caster = AnalyticCorner {
                wall: k,
                floor: 0.3 * k,
                sky: 0.5 * k,
                ..AnalyticCorner::closed(1.0)
            };
            let mut sampler = PixelSeeded::new(caster, (8, 25), control);
            for p in analytic_points(1.0) {
                cache
                    .get_or_insert_with(&p, &mut sampler)
                    .expect("valid query");
            }
            let records = cache.records();
            let moved = records
                .iter()
                .zip(unit.records())
                .filter(|(r, u)| (r.radius / u.radius - 1.0).abs() > 1e-4)
                .count();
            let changed = records
                .iter()
                .zip(unit.records())
                .filter(|(r, u)| {
                    let (g, gu) = (r.translational_gradient[0] / k, u.translational_gradient[0]);
                    (g - gu).length() > 1e-3 * gu.length().max(1e-3 * u.irradiance.x)
                })
                .count();
            let worst = records.iter().map(gradient_ratio).fold(0.0, f64::max);
            if moved + changed > 0 || worst > 1.0 + 1e-5 {
                failures.push(format!(
                    "{control:?}, k = {k:e}: of {} records, {moved} radii and {changed} \
                     gradients not scaled; gradient ratio up to {worst:.2}",
                    records.len()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The Hessian-based records of the *open* corner depend on its scale below 1: the
/// occlusion-aware derivatives put escaped rays' vertices at 100 · max(farthest hit, 1)
/// (`sampler::hessian::vertices`), an absolute length, so in a scene smaller than a unit the
/// sky's dome sits relatively farther and the gradients change by ~10⁻³.
#[test]
fn open_scene_hessian_records_do_not_depend_on_the_scale() {
    let (unit, _) = analytic_run(AnalyticCorner::open(1.0), ErrorControl::Hessian);
    let (small, _) = analytic_run(AnalyticCorner::open(0.01), ErrorControl::Hessian);
    for (r, u) in small.records().iter().zip(unit.records()) {
        let (g, gu) = (
            r.translational_gradient[0] * 0.01,
            u.translational_gradient[0],
        );
        assert!((g - gu).length() <= 1e-4 * gu.length(), "∇t {g} vs {gu}");
    }
}
