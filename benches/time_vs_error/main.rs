//! Run time against error: brute-force path tracing and the irradiance cache, each timed on
//! the same threads and measured against a converged path-traced reference.
//!
//! ```text
//! cargo bench --bench time_vs_error                        # Cornell box, 256², the full study
//! cargo bench --bench time_vs_error -- --quick             # 128², fewer points: ~2 minutes
//! cargo bench --bench time_vs_error -- --scene atrium      # any scene the example tracer loads
//! cargo bench --bench time_vs_error -- --scene my.obj --width 320 --height 240
//! cargo bench --bench time_vs_error -- --scene veach-ajar --quick  # 176×99, ≈ 5–10 minutes
//! cargo bench --bench time_vs_error -- --scene my.obj --eye 1,1.7,6 --target 20,4,6 --fov 60
//! cargo bench --bench time_vs_error -- --quick --variant nograd,noclamp   # a study variant
//! cargo bench --bench time_vs_error -- --help              # every option
//! cargo bench --bench time_vs_error -- --suite             # every suite scene, the defaults
//! cargo bench --bench time_vs_error -- --suite --quick     # the same, 320 wide (Cornell 256²)
//! ```
//!
//! The steps ([`run`]): the options ([`options`]), the scene and the reference
//! ([`setup`]), the path-tracing runs and the cache runs ([`study`]), the ablations and
//! the Hessian study ([`ablations`]), the deep check ([`deep`]), the table and the report
//! ([`row`], [`report`]); the suite ([`suite`], [`suite_table`]).
//!
//! Prints a table (method, settings, wall s, records, relative RMSE of the indirect and of
//! the full image; for the indirect image also the bias mean(x)/mean(ref) − 1, the share of
//! the squared error in the worst 1 % of the pixels — and how much of that sits where the
//! reference, not the render, is the local outlier — and the relative RMSE after a 9 × 9 box
//! blur of the signed difference, see [`irradiance_cache_tracer::measure::metrics`]), ablations at equal record count, the
//! record counts of the first-pass orders, the Hessian against the split sphere at equal
//! records, writes the table as CSV and a log-log plot under `target/time_vs_error/`, and
//! prints `equal-error speedup vs path tracing: <X>x`: the time path tracing needs (from a
//! c/√t fit of its points) to reach the indirect error of the most accurate cache run,
//! divided by that run's time; then `whole-image equal-error speedup vs path tracing: <X>x`,
//! the same for the full image and the cache run with the lowest full-image error. In a
//! scene with a sky every cache run is repeated with the sky in the records (`ic+sky`, the
//! tracer's default there): its indirect columns stay empty, since its cache term holds the
//! direct sky light too, and the whole-image line takes the best run of either kind. Both fits
//! are checked against log-log interpolation between the measured path points (printed
//! beside them). The run ends with `<scene> bias: <X>%` (the cache run whose bias is largest
//! in magnitude) and `<scene> equal-error speedup vs path tracing: <X>x` (the indirect one).
//!
//! In quick mode the reference has 1024 spp and path tracing runs at 4, 16 and 64 spp; for
//! the interiors `veach-ajar` and `courtyard`, whose path-tracing noise is heavy-tailed,
//! 4096 spp and 16, 64, 256 spp. The image is 256² (quick: 128²), or as many pixels at the
//! aspect ratio of the scene's film (Veach Ajar, 16:9: 352×198, quick 176×99).
//! `--eye x,y,z --target x,y,z --up x,y,z --fov f` override the scene's camera (fov
//! vertical, degrees).
//!
//! Errors are relative RMSE (RMSE / mean of the reference) with the reference's own noise
//! subtracted ([`irradiance_cache_tracer::measure::metrics`]).
//!
//! More options: `--width W --height H`, `--reference-spp N`, `--runs a:M:N:rls[:a2[:ls[:t]]],…`
//! (the cache runs: accuracy, hemisphere cells, light samples per record ray, accuracy of a
//! secondary cache for record rays, light samples per pixel at the primary hit, the contrast
//! rule's threshold), `--multiplier m` (second pass), `--seed N` (of the cache runs),
//! `--study a:M:N:rls[:a2]`
//! (the setting the ablations and the Hessian comparison start from), `--no-ablations`,
//! `--no-hessian`; for scenes whose reference noise rivals the cache's error (Veach Ajar),
//! `--deep-spp N` renders the candidates for each cache run's worst 1 % of pixels again by
//! path tracing at N spp, `--deep-stratified M,N` by stratified hemisphere sampling (purely
//! diffuse scenes), `--deep-candidates F` takes each run's worst share F of the pixels as
//! candidates (default 0.04), `--deep-window x0,y0,x1,y1` adds every pixel of a window, and the
//! worst-1 % share is measured with them ([`deep`]; cached per pixel under
//! `target/time_vs_error/`).
//!
//! **The suite** (`--suite`, [`suite`]) measures what a user gets: every scene of
//! [`irradiance_cache_tracer::measure::suite::SUITE`] (the Cornell box, Veach Ajar, the
//! courtyard, Modern Hall — skipped with a note while `examples/scenes/modern-hall/scene.xml`
//! does not exist — and the procedural `studio`, a room lit by the sky through mullioned
//! windows under a cornice), each at 640 pixels wide at its film's aspect ratio (the Cornell
//! box 512²; `--quick`: 320 wide, 256²; `--width W` overrides every scene's width, the
//! Cornell box W²; `--suite-scenes a,b` runs some of them). Its references are anti-aliased:
//! path tracing jittered over the pixel as the tracer jitters a render (the same camera
//! rays, so the same pixel filter), in two halves of different seeds whose difference is the
//! noise subtracted, `--reference-spp` per half (default 2048, quick 512), cached under
//! `target/time_vs_error/` with the jitter in their key (the pixel-centre references keep
//! theirs). Each scene's rows: first the defaults, `RenderSettings::new(IrradianceCache)`
//! with only the sample count changed (4, 16, 64 spp, jittered as the tracer's default
//! above 1 spp), then path tracing, jittered, at 4, 16, 64, 256 (full: and 1024) spp. Per
//! row: wall seconds on the harness's threads (every run on the same pool, as in the study),
//! records and records per pixel, the image pass's inserts and their share of the records,
//! the relative RMSE of the whole image and of the indirect image (– where the records carry
//! the sky, whose indirect image then holds direct sky light), mean / reference − 1 of the
//! whole image, the 9 × 9-blurred relative RMSE of the whole image and of the indirect one,
//! and for the defaults rows the equal-error speedup over path tracing on the whole image
//! (from the c/√t fit of the path ladder, checked against log-log interpolation). One table
//! (also `target/time_vs_error/suite/suite.csv`), each scene's least speedup over its defaults
//! rows, and the line `defaults: minimum whole-image equal-error speedup over <N> scenes:
//! <X>x`, the least over the scenes. Each scene's 16-spp defaults image and its reference go
//! to `target/time_vs_error/suite/` as PNGs. A reference at full size takes hours; the CI
//! runs only the one-scene `--quick` study.
//!
//! For studies, `--variant a,b,…` switches heuristics in every cache run, in order
//! ([`variant::Variant`]): `nograd`, `norot`, `notrans`, `nolimit`, `world`, `noclamp`,
//! `mult1`, `hat`, `ward`, `hessian`; `cap150`: R' from 1.5 to 150 px, the regime of
//! Schwarzhaupt et al.; `rminX`: Rmin of X pixels; `fixedls`: the same light samples at
//! every pixel; `contrast`, `contrast=T`: the contrast rule at t = 0.5 or T; `bright`,
//! `bright=E`: brightness spacing from the records' mean irradiance or with E_ref = E,
//! `bmin=S` after it: its least scale S; `none`: nothing. `--dump` writes the best run's and
//! the reference's indirect and full images as raw `f32` next to the CSV.

mod ablations;
mod deep;
mod options;
mod plot;
mod report;
mod row;
mod settings;
mod setup;
mod study;
mod suite;
mod suite_table;
mod variant;

use options::Options;
use setup::View;

fn main() {
    if let Err(e) = run(&Options::parse()) {
        eprintln!("time_vs_error: {e}");
        std::process::exit(1);
    }
}

/// The study, step by step: the scene and the reference, the path-tracing runs, the cache
/// runs, the ablations and the Hessian study from the baseline, the table, the deep check,
/// and the report.
fn run(options: &Options) -> Result<(), String> {
    if let Some(suite_options) = &options.suite {
        return suite::run(options, suite_options);
    }
    let view = View::load(options)?;
    let reference = setup::reference(options, &view);
    let mut rows = study::path_runs(options, &view, &reference);
    let mut cache = study::cache_runs(options, &view, &reference);
    rows.append(&mut cache.rows);

    let baseline = options.study.settings(&options.variants);
    let mut sections = String::new();
    if options.ablations {
        let (ablation_rows, report) = ablations::ablations(&view, &reference, baseline);
        rows.extend(ablation_rows);
        sections.push_str(&report);
        sections.push_str(&ablations::first_pass_orders(&view, &reference, baseline));
    }
    let hessian_line = if options.hessian {
        let (hessian_rows, line) =
            ablations::hessian_against_split_sphere(&view, &reference, baseline);
        rows.extend(hessian_rows);
        line
    } else {
        "hessian/split-sphere rmse ratio at equal records: not measured (--no-hessian)".into()
    };

    let table = row::table(&rows);
    sections.push_str(&study::relative_floors(&cache.relative_floors));
    if options.deep.any() {
        let deep = deep::deep_check(options, &view, &reference, &cache.indirect_images);
        sections.push_str(&deep);
    }
    print!("{table}{sections}");
    report::write(options, &view, &reference, &rows, &cache, &hessian_line)
}
