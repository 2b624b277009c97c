//! The worst-1 % share against deep references (`--deep-spp`, `--deep-stratified`).
//!
//! Where the full reference's own noise rivals a render's error, its fireflies rule the raw
//! ranking (Veach Ajar); the pixels that could be a render's worst, the top share
//! (`--deep-candidates`, default [`crate::options::DEEP_CANDIDATES`]) of each run by the raw
//! ranking, are rendered again, by path tracing at `--deep-spp` and/or by stratified
//! hemisphere sampling ([`reference::DeepKind`]), and the share is measured with them
//! ([`metrics::deep_worst_percent_share`]). With both, the two are checked against each
//! other, and the pixels the stratified one ranks worst are also summed by the path-traced
//! one: unbiased for them, a lower estimate of the share. The share is also given with half
//! the candidates: if the two agree, the candidates did not cut the worst 1 % short.

use std::fmt::Write as _;

use crate::options::{DeepOptions, Options};
use crate::setup::View;
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::measure::metrics::{
    self, DeepEstimates, Reference, worst_percent_share,
};
use irradiance_cache_tracer::measure::reference::{self, DeepKind, DeepReference};

/// The deep check of the cache runs' indirect `renders` (settings, image), as the report's
/// section on it.
pub fn deep_check(
    options: &Options,
    view: &View,
    reference: &Reference,
    renders: &[(String, Image)],
) -> String {
    let deep_options = &options.deep;
    let images: Vec<&Image> = renders.iter().map(|(_, image)| image).collect();
    let share = deep_options.candidates;
    let candidates = candidates(deep_options, view, reference, &images, share);
    let half_pixels = metrics::deep_candidates(&images, &reference.indirect, share / 2.0);
    let deep: Vec<DeepReference> = kinds(deep_options)
        .into_iter()
        .map(|kind| reference::deep(&options.out, &view.scene, &view.camera, &candidates, kind))
        .collect();
    let mut out = noise_section(reference, &candidates, half_pixels.len(), share, &deep);
    out.push_str(&share_table(reference, renders, &deep, &half_pixels));
    out
}

/// The candidate pixels: each render's worst `share` against the reference, and the
/// window's pixels; ascending.
fn candidates(
    deep: &DeepOptions,
    view: &View,
    reference: &Reference,
    images: &[&Image],
    share: f64,
) -> Vec<usize> {
    let mut candidates = metrics::deep_candidates(images, &reference.indirect, share);
    if let Some([x0, y0, x1, y1]) = deep.window {
        let (w, h) = (view.camera.width, view.camera.height);
        candidates.extend(
            (y0..y1.min(h)).flat_map(|y| (x0..x1.min(w)).map(move |x| (y * w + x) as usize)),
        );
        candidates.sort_unstable();
        candidates.dedup();
    }
    candidates
}

/// The deep references asked for: path-traced first, then stratified.
fn kinds(deep: &DeepOptions) -> Vec<DeepKind> {
    let mut kinds = Vec::new();
    if deep.spp > 0 {
        kinds.push(DeepKind::Path { spp: deep.spp });
    }
    if let Some([polar, azimuthal]) = deep.stratified {
        kinds.push(DeepKind::Stratified { polar, azimuthal });
    }
    kinds
}

/// The candidates, the references' noise over them, and the two deep references' agreement.
fn noise_section(
    reference: &Reference,
    candidates: &[usize],
    half_candidates: usize,
    share: f64,
    deep: &[DeepReference],
) -> String {
    let mean = reference.indirect.mean().max(1e-30);
    // Relative noise over the candidates: √(Σ Var / 3n) / mean of the reference.
    let noise = |variance: &mut dyn Iterator<Item = f64>| {
        (variance.sum::<f64>() / (3.0 * candidates.len().max(1) as f64)).sqrt() / mean
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\ndeep check: {} candidate pixels (the worst {:.0} % of each cache run against the \
         reference; {half_candidates} with {:.0} %); the reference's noise there {:.2}%",
        candidates.len(),
        100.0 * share,
        50.0 * share,
        100.0
            * noise(
                &mut candidates
                    .iter()
                    .map(|&p| reference.indirect_variance[3 * p..3 * p + 3].iter().sum())
            ),
    );
    for d in deep {
        let _ = writeln!(
            out,
            "  {}: noise {:.2}%, {:.0} s for the pixels not cached",
            d.kind,
            100.0 * noise(&mut d.estimates.variance.iter().copied()),
            d.seconds
        );
    }
    if let [path, stratified] = deep {
        let (ratio, chi2) = metrics::deep_agreement(&stratified.estimates, &path.estimates);
        let _ = writeln!(
            out,
            "  stratified / path-traced mean {ratio:.4}; mean squared difference over their \
             variances {chi2:.2} (1 if they differ by their noise alone)"
        );
    }
    out
}

/// The table of each render's worst-1 % share by each deep reference, with half the
/// candidates, crossed (with both), and raw.
fn share_table(
    reference: &Reference,
    renders: &[(String, Image)],
    deep: &[DeepReference],
    half_pixels: &[usize],
) -> String {
    let mut header = String::from("\n| method | settings |");
    for d in deep {
        let _ = write!(
            header,
            " worst 1 %, {} | with half the candidates |",
            d.kind
        );
    }
    if deep.len() == 2 {
        header.push_str(" picked by the stratified, summed by the path-traced |");
    }
    header.push_str(" raw |");
    let columns = header.matches('|').count() - 1;
    let mut out = format!("{header}\n|---|---|{}\n", "---:|".repeat(columns - 2));
    let halves: Vec<DeepEstimates> = deep
        .iter()
        .map(|d| d.estimates.restricted_to(half_pixels))
        .collect();
    for (settings, image) in renders {
        let mut row = format!("| ic | {settings} |");
        for (d, h) in deep.iter().zip(&halves) {
            let share = |d| metrics::deep_worst_percent_share(image, reference, d, d);
            let _ = write!(
                row,
                " {:.1}% | {:.1}% |",
                100.0 * share(&d.estimates),
                100.0 * share(h)
            );
        }
        if let [path, stratified] = deep {
            let cross = metrics::deep_worst_percent_share(
                image,
                reference,
                &stratified.estimates,
                &path.estimates,
            );
            let _ = write!(row, " {:.1}% |", 100.0 * cross);
        }
        let raw = worst_percent_share(image, &reference.indirect);
        let _ = writeln!(out, "{row} {:.1}% |", 100.0 * raw);
    }
    out
}
