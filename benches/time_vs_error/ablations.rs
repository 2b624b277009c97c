//! The studies from one baseline setting: the heuristics switched one at a time at equal
//! record count, the first-pass orders at equal a, and the Hessian against the split sphere.

use std::fmt::Write as _;

use irradiance_cache::config::Weighting;
use irradiance_cache::config::{DistanceMeasure, ErrorControl, HatProduct, SpacingLimits, Ward};
use irradiance_cache::passes::PixelOrder;
use irradiance_cache::record::GradientTerms;

use crate::row::Row;
use crate::settings::{at_record_count, describe};
use crate::setup::View;
use irradiance_cache_tracer::measure::metrics::Reference;
use irradiance_cache_tracer::render::{RenderSettings, render};

/// A heuristic switched off or changed from the baseline: its name and the change.
type Ablation = (&'static str, fn(&mut RenderSettings));

/// The ablations, in the order of the table.
const ABLATIONS: [Ablation; 10] = [
    ("neighbor clamping off", |s| {
        s.cache.config.spacing.neighbor_clamping = false
    }),
    ("gradients off", |s| {
        s.cache.config.gradients = GradientTerms::NONE
    }),
    ("gradient limit off", |s| {
        s.cache.config.spacing.gradient_limit = false
    }),
    ("weight: Ward", |s| {
        s.cache.config.weighting = Weighting::Ward(Ward)
    }),
    ("weight: hat product", |s| {
        s.cache.config.weighting = Weighting::HatProduct(HatProduct::default())
    }),
    ("world-space spacing", |s| {
        s.cache.config.spacing.limits = SpacingLimits::WORLD_DEFAULT
    }),
    ("minimum distance", |s| {
        s.cache.config.spacing.distance = DistanceMeasure::Minimum
    }),
    ("second pass × 1.0", |s| {
        s.cache.config.second_pass_multiplier = 1.0
    }),
    ("second pass × 1.8", |s| {
        s.cache.config.second_pass_multiplier = 1.8
    }),
    ("one pass (scanline)", |s| s.cache.passes = 1),
];

/// The heuristics of the class switched one at a time from `base`, at its record count.
/// Returns their rows (named `<ablation>: <settings>`) and the report's section on them.
pub fn ablations(view: &View, reference: &Reference, base: RenderSettings) -> (Vec<Row>, String) {
    let base_out = render(&view.scene, &view.camera, &base);
    let target = base_out.records.len();
    let mut rows = vec![(
        "defaults",
        Row::measure("ablation", describe(&base), &base_out, reference),
    )];
    for (name, change) in ABLATIONS {
        let mut settings = base;
        change(&mut settings);
        let (settings, out) = at_record_count(&view.scene, &view.camera, settings, target);
        let row = Row::measure("ablation", describe(&settings), &out, reference);
        println!(
            "  ablation {name:24} {:6} records {:7.3}%",
            row.records,
            100.0 * row.indirect
        );
        rows.push((name, row));
    }
    let mut report = format!(
        "\nAblations at equal record count (target {target}; a adjusted per row):\n\n\
         | variant | a | records | wall s | rel. RMSE indirect | rel. RMSE full |\n\
         |---|---:|---:|---:|---:|---:|\n"
    );
    for (name, r) in &rows {
        let a = r.settings.split_whitespace().next().unwrap_or("");
        let _ = writeln!(
            report,
            "| {name} | {} | {} | {:.2} | {:.3}% | {:.3}% |",
            a.trim_start_matches("a="),
            r.records,
            r.seconds,
            100.0 * r.indirect,
            100.0 * r.full
        );
    }
    let rows = rows
        .into_iter()
        .map(|(name, r)| Row {
            settings: format!("{name}: {}", r.settings),
            ..r
        })
        .collect();
    (rows, report)
}

/// The record counts of the three first-pass orders at equal a (waves of 256), as the
/// report's section on them.
pub fn first_pass_orders(view: &View, reference: &Reference, base: RenderSettings) -> String {
    let mut report = format!(
        "\nFirst-pass orders at equal a = {} (waves of 256):\n\n\
         | order | records | samples taken | wall s | rel. RMSE indirect |\n\
         |---|---:|---:|---:|---:|\n",
        base.cache.config.accuracy
    );
    for (name, order) in [
        ("scanline", PixelOrder::Scanline),
        ("hierarchical", PixelOrder::Hierarchical),
        ("best candidate", PixelOrder::BestCandidate),
    ] {
        let mut settings = base;
        settings.cache.first_pass_order = order;
        settings.cache.wave_size = Some(256);
        let out = render(&view.scene, &view.camera, &settings);
        let samples = out.first_pass_stats.map_or(0, |s| s.misses);
        let r = Row::measure("order", name.into(), &out, reference);
        let _ = writeln!(
            report,
            "| {name} | {} | {samples} | {:.2} | {:.3}% |",
            r.records,
            r.seconds,
            100.0 * r.indirect
        );
    }
    report
}

/// Hessian-based error control against the split sphere at equal record counts, both with
/// the `split` settings otherwise. Returns their rows and the harness line.
pub fn hessian_against_split_sphere(
    view: &View,
    reference: &Reference,
    split: RenderSettings,
) -> (Vec<Row>, String) {
    let (scene, camera) = (&view.scene, &view.camera);
    let split_out = render(scene, camera, &split);
    let split_row = Row::measure("split-sphere", describe(&split), &split_out, reference);
    let mut hessian = split;
    hessian.cache.config.spacing.error_control = ErrorControl::Hessian;
    let (hessian, hessian_out) = at_record_count(scene, camera, hessian, split_out.records.len());
    let hessian_row = Row::measure("hessian", describe(&hessian), &hessian_out, reference);
    split_row.print();
    hessian_row.print();
    let ratio = hessian_row.indirect / split_row.indirect.max(1e-12);
    (
        vec![split_row, hessian_row],
        format!("hessian/split-sphere rmse ratio at equal records: {ratio:.3}"),
    )
}
