//! The suite's rows ([`SuiteRow`]): the harness's [`Row`] of a render with what the suite
//! adds (the whole image's bias and blurred error, records per pixel, the image pass's
//! inserts, the equal-error speedup), and its table and CSV.

use crate::row::{self, Column, Row, percent};
use irradiance_cache_tracer::measure::metrics::{Reference, bias, blurred_relative_rmse};
use irradiance_cache_tracer::render::RenderOutput;

/// Radius of the box blur of the whole image's error, pixels (a 9 × 9 window, as the
/// harness's indirect one).
const BLUR_RADIUS: u32 = 4;

/// One measured render of the suite.
#[derive(Clone, Debug)]
pub struct SuiteRow {
    pub scene: String,
    pub spp: u32,
    /// The harness's row (its indirect columns NaN where the render's indirect image holds
    /// the sky's direct light too, [`RenderOutput::features`]`.sky_in_cache`).
    pub row: Row,
    /// mean(image) / mean(reference) − 1, whole image.
    pub whole_bias: f64,
    /// Relative RMSE of the whole image's 9 × 9-blurred difference, noise subtracted.
    pub whole_blurred: f64,
    pub pixels: u32,
    /// Records the image pass inserted (cache runs).
    pub image_pass_inserts: Option<u64>,
    /// Path tracing's time over this run's at its whole-image error (cache runs, once the
    /// path ladder is fitted).
    pub speedup: Option<f64>,
}

impl SuiteRow {
    /// Measures `output` of `spp` samples against `reference`.
    pub fn measure(
        scene: &str,
        method: &'static str,
        spp: u32,
        settings: String,
        output: &RenderOutput,
        reference: &Reference,
    ) -> Self {
        let mut row = Row::measure(method, settings, output, reference);
        if output.features.sky_in_cache {
            row = row.without_indirect();
        }
        Self {
            scene: scene.to_owned(),
            spp,
            row,
            whole_bias: bias(&output.image, &reference.full),
            whole_blurred: blurred_relative_rmse(
                &output.image,
                &reference.full,
                &reference.full_variance,
                BLUR_RADIUS,
            ),
            pixels: output.image.width * output.image.height,
            image_pass_inserts: output.image_pass_stats.map(|s| s.inserts),
            speedup: None,
        }
    }

    /// Records per pixel.
    pub fn records_per_pixel(&self) -> f64 {
        self.row.records as f64 / f64::from(self.pixels.max(1))
    }

    /// The image pass's inserts as a share of all records.
    pub fn image_pass_share(&self) -> Option<f64> {
        self.image_pass_inserts
            .map(|n| n as f64 / self.row.records.max(1) as f64)
    }

    /// Prints the row as a progress line.
    pub fn print(&self) {
        let cells: Vec<String> = COLUMNS.iter().skip(1).map(|c| (c.table)(self)).collect();
        println!("  {}: {}", self.scene, cells.join("  "));
    }
}

/// `f(x)`, or a dash for a missing value.
fn or_dash<T>(x: Option<T>, f: impl Fn(T) -> String) -> String {
    x.map_or("–".to_owned(), f)
}

/// The columns, in order.
const COLUMNS: [Column<SuiteRow>; 13] = [
    Column {
        title: "scene",
        key: "scene",
        numeric: false,
        table: |r| r.scene.clone(),
        csv: |r| r.scene.clone(),
    },
    Column {
        title: "method",
        key: "method",
        numeric: false,
        table: |r| r.row.method.to_owned(),
        csv: |r| r.row.method.to_owned(),
    },
    Column {
        title: "settings",
        key: "settings",
        numeric: false,
        table: |r| r.row.settings.clone(),
        csv: |r| r.row.settings.clone(),
    },
    Column {
        title: "wall s",
        key: "wall_s",
        numeric: true,
        table: |r| format!("{:.2}", r.row.seconds),
        csv: |r| format!("{:.4}", r.row.seconds),
    },
    Column {
        title: "records",
        key: "records",
        numeric: true,
        table: |r| r.row.records.to_string(),
        csv: |r| r.row.records.to_string(),
    },
    Column {
        title: "records / px",
        key: "records_per_pixel",
        numeric: true,
        table: |r| format!("{:.3}", r.records_per_pixel()),
        csv: |r| format!("{:.6}", r.records_per_pixel()),
    },
    Column {
        title: "image-pass inserts",
        key: "image_pass_inserts",
        numeric: true,
        table: |r| {
            or_dash(r.image_pass_inserts.zip(r.image_pass_share()), |(n, s)| {
                format!("{n} ({})", percent(s, 1, false))
            })
        },
        csv: |r| or_dash(r.image_pass_inserts, |n| n.to_string()),
    },
    Column {
        title: "rel. RMSE full",
        key: "rel_rmse_full",
        numeric: true,
        table: |r| percent(r.row.full, 3, false),
        csv: |r| format!("{:.6}", r.row.full),
    },
    Column {
        title: "rel. RMSE indirect",
        key: "rel_rmse_indirect",
        numeric: true,
        table: |r| percent(r.row.indirect, 3, false),
        csv: |r| format!("{:.6}", r.row.indirect),
    },
    Column {
        title: "mean / ref − 1",
        key: "bias_full",
        numeric: true,
        table: |r| percent(r.whole_bias, 2, true),
        csv: |r| format!("{:.6}", r.whole_bias),
    },
    Column {
        title: "blurred 9×9 full",
        key: "blurred_rel_rmse_full",
        numeric: true,
        table: |r| percent(r.whole_blurred, 3, false),
        csv: |r| format!("{:.6}", r.whole_blurred),
    },
    Column {
        title: "blurred 9×9 indirect",
        key: "blurred_rel_rmse_indirect",
        numeric: true,
        table: |r| percent(r.row.blurred, 3, false),
        csv: |r| format!("{:.6}", r.row.blurred),
    },
    Column {
        title: "speedup (full)",
        key: "equal_error_speedup_full",
        numeric: true,
        table: |r| or_dash(r.speedup, |s| format!("{s:.2}x")),
        csv: |r| or_dash(r.speedup, |s| format!("{s:.4}")),
    },
];

/// The rows as a Markdown table, headed by a blank line.
pub fn table(rows: &[SuiteRow]) -> String {
    row::markdown(&COLUMNS, rows)
}

/// The rows as CSV, with a header line.
pub fn csv(rows: &[SuiteRow]) -> String {
    row::csv_of(&COLUMNS, rows)
}
