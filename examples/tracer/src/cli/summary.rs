//! The lines the `render` example prints and keeps in `stats.txt`.

use std::fmt::Write as _;
use std::time::Duration;

use irradiance_cache::CacheStats;

use crate::camera::Camera;
use crate::image::radius_range;
use crate::render::{IntegratorKind, RenderOutput, RenderSettings};
use crate::scene::{Scene, SceneFeatures};

fn on_off(b: bool) -> &'static str {
    if b { "on" } else { "off" }
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// The scene line: its size, its textures, sky and motion, and the time it took to load and
/// build.
pub fn scene_line(scene: &Scene, features: &SceneFeatures, setup: Duration) -> String {
    let textures = match scene.texture_count() {
        0 => String::new(),
        n => format!(", {n} textures"),
    };
    format!(
        "scene '{}': {} triangles, {} materials{}, {} emissive triangles{}{}; loaded and built in {:.2} s\n",
        scene.name,
        scene.triangle_count(),
        scene.materials.len(),
        textures,
        scene.lights.triangles().len(),
        if features.sky { ", sky" } else { "" },
        if features.motion {
            ", moving object"
        } else {
            ""
        },
        setup.as_secs_f64()
    )
}

/// The camera line: the pose, the image size, the samples per pixel and the threads.
pub fn camera_line(camera: &Camera, settings: &RenderSettings) -> String {
    let p = camera.pose;
    format!(
        "camera: eye {:?} target {:?} up {:?} fov {:.1}°; {}×{}, {} spp, {} threads\n",
        p.eye.to_array(),
        p.target.to_array(),
        p.up.to_array(),
        p.fov_degrees,
        camera.width,
        camera.height,
        settings.spp,
        rayon::current_num_threads()
    )
}

/// What a render did: with the cache, the features it turned on and the cache's settings;
/// the time of each pass; the cache statistics of each pass; the records; and a warning for
/// non-finite pixels.
pub fn summarize(
    settings: &RenderSettings,
    output: &RenderOutput,
    scene: &SceneFeatures,
) -> String {
    let mut s = String::new();
    let ic = settings.integrator == IntegratorKind::IrradianceCache;
    if ic {
        s += &features_line(settings, output, scene);
        s += &cache_line(settings);
    }
    s += &time_line(output);
    if let Some(st) = &output.first_pass_stats {
        s += &stats_line("first pass", st);
    }
    if let Some(st) = &output.image_pass_stats {
        let name = if settings.cache.passes == 1 {
            "one pass"
        } else {
            "image pass"
        };
        s += &stats_line(name, st);
    }
    if let Some(st) = &output.secondary_stats {
        let _ = writeln!(
            s,
            "secondary cache: {} records, {} lookups by record rays, {} hits ({:.1}%; misses \
             continue as paths)",
            output.secondary_records,
            st.lookups,
            st.hits,
            100.0 * st.hit_rate()
        );
    }
    if ic {
        s += &records_lines(output);
    }
    let bad = output.image.non_finite_count();
    if bad > 0 {
        let _ = writeln!(s, "WARNING: {bad} non-finite pixels");
    }
    s
}

/// The features the render turned on, and what in the scene asked for them.
fn features_line(
    settings: &RenderSettings,
    output: &RenderOutput,
    scene: &SceneFeatures,
) -> String {
    let f = &output.features;
    format!(
        "features: diffuse-only records {} (glossy materials: {}), sky in the cache {} \
         (sky: {}), reprojection {} (motion: {}), last-query reuse {} (spp {})\n",
        on_off(f.diffuse_only_records),
        yes_no(scene.glossy),
        on_off(f.sky_in_cache),
        yes_no(scene.sky),
        on_off(f.reprojection),
        yes_no(scene.motion),
        on_off(f.query_reuse),
        settings.spp
    )
}

/// The cache's settings: the library's configuration, then the tracer's.
fn cache_line(settings: &RenderSettings) -> String {
    let c = &settings.cache;
    let config = &c.config;
    format!(
        "cache: a = {}, second-pass × {}, contrast threshold {:?}, brightness spacing {:?}, \
         {:?}, \
         gradients rot {} trans {}, {:?} error control, {:?}, limits {:?}, \
         neighbor clamping {}, gradient limit {}, {}×{} cells, \
         {} light samples per record ray, {} pass(es), first pass {:?}, second pass {:?}, \
         waves of {}\n",
        config.accuracy,
        config.second_pass_multiplier,
        config.contrast_threshold,
        config.spacing.brightness,
        config.weighting,
        on_off(config.gradients.rotational),
        on_off(config.gradients.translational),
        config.spacing.error_control,
        config.spacing.distance,
        config.spacing.limits,
        on_off(config.spacing.neighbor_clamping),
        on_off(config.spacing.gradient_limit),
        c.polar_cells,
        c.azimuthal_cells,
        c.record_light_samples,
        c.passes,
        c.first_pass_order,
        c.second_pass,
        c.effective_wave_size()
    )
}

/// The wall-clock time of each pass.
fn time_line(output: &RenderOutput) -> String {
    let t = &output.timings;
    format!(
        "time: overture {:.2} s, first pass {:.2} s, image pass {:.2} s, total {:.2} s\n",
        t.overture.as_secs_f64(),
        t.first_pass.as_secs_f64(),
        t.image_pass.as_secs_f64(),
        t.total().as_secs_f64()
    )
}

/// The cache statistics of one pass.
fn stats_line(name: &str, st: &CacheStats) -> String {
    format!(
        "{name}: {} lookups, {} hits ({:.1}%), {} misses, {} inserts, {} sampled only, \
         {} redundant samples, {} neighbor clamps, {} reclamps, {} rejected, {} sanitised, \
         {} contact resamples, {} contrast misses\n",
        st.lookups,
        st.hits,
        100.0 * st.hit_rate(),
        st.misses,
        st.inserts,
        st.sampled_not_inserted,
        st.redundant_samples,
        st.neighbor_clamps,
        st.reclamps,
        st.rejected_estimates,
        st.sanitised_estimates,
        st.contact_resamples,
        st.contrast_misses
    )
}

/// The records and their radii, last-query reuse, and failed cache calls.
fn records_lines(output: &RenderOutput) -> String {
    let records = output.records.len();
    let mut s = format!(
        "records: {records} ({:.3} per pixel; {} inserted by the image pass, {:.1}%){}\n",
        output.records_per_pixel(),
        output.image_pass_inserts(),
        100.0 * output.image_pass_inserts() as f64 / records.max(1) as f64,
        radius_range(&output.records).map_or(String::new(), |(lo, hi)| format!(
            ", R' from {lo:.4} (blue) to {hi:.4} (red)"
        ))
    );
    if output.features.query_reuse {
        let (reused, computed) = output.reuse;
        let _ = writeln!(
            s,
            "last-query reuse: {reused} reused, {computed} computed ({:.1}% reused)",
            100.0 * reused as f64 / (reused + computed).max(1) as f64
        );
    }
    if output.cache_errors > 0 {
        let _ = writeln!(s, "cache errors: {}", output.cache_errors);
    }
    s
}
