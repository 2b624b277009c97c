//! One measured render ([`Row`]), and the columns that print it as the table and the CSV.

use irradiance_cache_tracer::measure::metrics::{
    Reference, bias, blurred_relative_rmse, errors, reference_spike_share, worst_percent_share,
};
use irradiance_cache_tracer::render::RenderOutput;

/// The method name of a cache run whose records carry the sky (scenes with a sky only).
pub const SKY_RUN: &str = "ic+sky";

/// Radius of the box blur of the low-frequency error, pixels (a 9 × 9 window).
const BLUR_RADIUS: u32 = 4;

/// One measured render: a line of the table and of the CSV.
#[derive(Clone, Debug)]
pub struct Row {
    pub method: &'static str,
    pub settings: String,
    pub seconds: f64,
    pub records: usize,
    /// Relative RMSE of the indirect image.
    pub indirect: f64,
    /// Relative RMSE of the full image.
    pub full: f64,
    /// mean(indirect) / mean(reference) − 1.
    pub bias: f64,
    /// Share of the indirect squared error in the worst 1 % of the pixels.
    pub worst: f64,
    /// Of that, the share in pixels where the reference is the local outlier.
    pub reference_spikes: f64,
    /// Relative RMSE of the blurred indirect difference.
    pub blurred: f64,
}

impl Row {
    /// Measures `output` against `reference` (see [`irradiance_cache_tracer::measure::metrics`]).
    pub fn measure(
        method: &'static str,
        settings: String,
        output: &RenderOutput,
        reference: &Reference,
    ) -> Self {
        let (indirect, full) = errors(&output.image, &output.indirect, reference);
        if let Some(st) = output.first_pass_stats.filter(|st| st.contrast_misses > 0) {
            eprintln!(
                "  {settings}: contrast rule in the first pass: {} misses",
                st.contrast_misses
            );
        }
        let r = &reference.indirect;
        Self {
            method,
            settings,
            seconds: output.timings.total().as_secs_f64(),
            records: output.records.len(),
            indirect,
            full,
            bias: bias(&output.indirect, r),
            worst: worst_percent_share(&output.indirect, r),
            reference_spikes: reference_spike_share(&output.indirect, r),
            blurred: blurred_relative_rmse(
                &output.indirect,
                r,
                &reference.indirect_variance,
                BLUR_RADIUS,
            ),
        }
    }

    /// The same row without its indirect columns (a [`SKY_RUN`], whose cache term holds
    /// direct sky light too).
    pub fn without_indirect(self) -> Self {
        Self {
            indirect: f64::NAN,
            bias: f64::NAN,
            worst: f64::NAN,
            reference_spikes: f64::NAN,
            blurred: f64::NAN,
            ..self
        }
    }

    /// Prints the row as a progress line.
    pub fn print(&self) {
        println!(
            "  {:5} {:28} {:8.2} s {:7} records  indirect {:>8}  full {:7.3}%  bias {:>6}  \
             worst 1% {:>6} (ref. spikes {:>4})  blurred {:>7}",
            self.method,
            self.settings,
            self.seconds,
            self.records,
            percent(self.indirect, 3, false),
            100.0 * self.full,
            percent(self.bias, 2, true),
            percent(self.worst, 1, false),
            percent(self.reference_spikes, 0, false),
            percent(self.blurred, 3, false)
        );
    }
}

/// One column of the table and of the CSV.
pub struct Column<R> {
    /// Header in the table.
    pub title: &'static str,
    /// Header in the CSV.
    pub key: &'static str,
    /// Right-aligned in the table (a number).
    pub numeric: bool,
    /// The cell in the table.
    pub table: fn(&R) -> String,
    /// The cell in the CSV.
    pub csv: fn(&R) -> String,
}

/// The columns, in order.
const COLUMNS: [Column<Row>; 10] = [
    Column {
        title: "method",
        key: "method",
        numeric: false,
        table: |r| r.method.to_owned(),
        csv: |r| r.method.to_owned(),
    },
    Column {
        title: "settings",
        key: "settings",
        numeric: false,
        table: |r| r.settings.clone(),
        csv: |r| r.settings.clone(),
    },
    Column {
        title: "wall s",
        key: "wall_s",
        numeric: true,
        table: |r| format!("{:.2}", r.seconds),
        csv: |r| format!("{:.4}", r.seconds),
    },
    Column {
        title: "records",
        key: "records",
        numeric: true,
        table: |r| r.records.to_string(),
        csv: |r| r.records.to_string(),
    },
    Column {
        title: "rel. RMSE indirect",
        key: "rel_rmse_indirect",
        numeric: true,
        table: |r| percent(r.indirect, 3, false),
        csv: |r| fraction(r.indirect),
    },
    Column {
        title: "rel. RMSE full",
        key: "rel_rmse_full",
        numeric: true,
        table: |r| percent(r.full, 3, false),
        csv: |r| fraction(r.full),
    },
    Column {
        title: "bias indirect",
        key: "bias_indirect",
        numeric: true,
        table: |r| percent(r.bias, 2, true),
        csv: |r| fraction(r.bias),
    },
    Column {
        title: "worst 1 % share",
        key: "worst1_share_indirect",
        numeric: true,
        table: |r| percent(r.worst, 1, false),
        csv: |r| fraction(r.worst),
    },
    Column {
        title: "of it, reference spikes",
        key: "worst1_reference_spikes",
        numeric: true,
        table: |r| percent(r.reference_spikes, 0, false),
        csv: |r| fraction(r.reference_spikes),
    },
    Column {
        title: "blurred indirect",
        key: "blurred_rel_rmse_indirect",
        numeric: true,
        table: |r| percent(r.blurred, 3, false),
        csv: |r| fraction(r.blurred),
    },
];

/// The rows as a Markdown table, headed by a blank line.
pub fn table(rows: &[Row]) -> String {
    markdown(&COLUMNS, rows)
}

/// The rows as CSV, with a header line.
pub fn csv(rows: &[Row]) -> String {
    csv_of(&COLUMNS, rows)
}

/// `rows` as a Markdown table of `columns`, headed by a blank line.
pub fn markdown<R>(columns: &[Column<R>], rows: &[R]) -> String {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    let mut out = String::from("\n");
    out.push_str(&line(columns.iter().map(|c| c.title.to_owned()).collect()));
    let rule: String = columns
        .iter()
        .map(|c| if c.numeric { "---:|" } else { "---|" })
        .collect();
    out.push_str(&format!("|{rule}\n"));
    for r in rows {
        out.push_str(&line(columns.iter().map(|c| (c.table)(r)).collect()));
    }
    out
}

/// `rows` as CSV of `columns`, with a header line.
pub fn csv_of<R>(columns: &[Column<R>], rows: &[R]) -> String {
    let line = |cells: Vec<String>| cells.join(",") + "\n";
    let mut out = line(columns.iter().map(|c| c.key.to_owned()).collect());
    for r in rows {
        out.push_str(&line(columns.iter().map(|c| (c.csv)(r)).collect()));
    }
    out
}

/// `x` as a percentage with `decimals` (and a sign if `signed`); "–" for a figure a run does
/// not have (NaN: the indirect columns of a [`SKY_RUN`]).
pub fn percent(x: f64, decimals: usize, signed: bool) -> String {
    match (x.is_nan(), signed) {
        (true, _) => "–".to_owned(),
        (false, true) => format!("{:+.decimals$}%", 100.0 * x),
        (false, false) => format!("{:.decimals$}%", 100.0 * x),
    }
}

/// A fraction in the CSV: six decimals, `NaN` for a figure a run does not have.
fn fraction(x: f64) -> String {
    format!("{x:.6}")
}
