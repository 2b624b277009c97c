//! Error measures against a reference that is itself a Monte Carlo estimate.
//!
//! A reference of N samples per pixel carries noise of variance σ²/N per pixel. Measuring a
//! render x against it gives E[(x − ref)²] = MSE(x) + Var(ref), so the raw RMSE can never
//! fall below the reference's own noise. The reference is rendered in independent batches,
//! which give an unbiased estimate of Var(ref) per pixel; subtracting its mean recovers an
//! unbiased MSE(x). Averaged over all pixels, the estimate's own uncertainty is about
//! √(2/P) · Var(ref) for P pixel channels, far below the errors measured here.

use crate::image::Image;

/// A reference image with the per-channel variance of its mean.
pub struct Reference {
    /// The full image (mean of the batches).
    pub full: Image,
    /// Its indirect part.
    pub indirect: Image,
    /// Variance of the mean, per pixel and channel (RGB interleaved), full image.
    pub full_variance: Vec<f64>,
    /// The same for the indirect image.
    pub indirect_variance: Vec<f64>,
    /// Samples per pixel over all batches.
    pub spp: u32,
    /// Wall-clock seconds it took (when rendered, not when loaded).
    pub seconds: f64,
}

/// A deeper reference's estimates at a few pixels (see [`deep_worst_percent_share`]; how
/// they are rendered: [`super::reference::DeepReference`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DeepEstimates {
    /// Row-major pixel indices, ascending.
    pub pixels: Vec<usize>,
    /// The indirect image's mean at each of them.
    pub indirect: Vec<irradiance_cache::glam::Vec3>,
    /// Σ_c of the variance of that mean at each.
    pub variance: Vec<f64>,
}

/// Mean squared difference over every channel of every pixel.
fn mean_squared_difference(image: &Image, reference: &Image) -> f64 {
    let n = (3 * reference.width * reference.height) as f64;
    (0..reference.height)
        .flat_map(|y| (0..reference.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            (image.get(x, y) - reference.get(x, y))
                .as_dvec3()
                .length_squared()
        })
        .sum::<f64>()
        / n
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The mean squared error per pixel channel with the reference's noise removed,
/// mean (x − ref)² − mean Var(ref): unbiased, so it can come out below zero.
fn noise_subtracted_mse(image: &Image, reference: &Image, variance: &[f64]) -> f64 {
    mean_squared_difference(image, reference) - mean(variance)
}

/// Relative RMSE with the reference's noise removed:
/// √max(0, mean (x − ref)² − mean Var(ref)) / mean(ref), `variance` per pixel and channel
/// (RGB interleaved).
pub fn relative_rmse(image: &Image, reference: &Image, variance: &[f64]) -> f64 {
    let mse = noise_subtracted_mse(image, reference, variance);
    mse.max(0.0).sqrt() / reference.mean().max(1e-30)
}

/// Relative RMSE with a reference noise known as one number:
/// √max(0, mean (x − ref)² − `noise_variance`) / mean(ref), `noise_variance` the reference's
/// mean variance per pixel channel (for a reference averaged from two renders, see
/// [`noise_of_average`]).
pub fn relative_rmse_with_noise(image: &Image, reference: &Image, noise_variance: f64) -> f64 {
    let mse = mean_squared_difference(image, reference) - noise_variance;
    mse.max(0.0).sqrt() / reference.mean().max(1e-30)
}

/// The mean variance per pixel channel of the average (A + B)/2 of two independent renders
/// of the same expectation: mean (A − B)² / 4 (E[(A − B)²] = Var A + Var B).
pub fn noise_of_average(a: &Image, b: &Image) -> f64 {
    mean_squared_difference(a, b) / 4.0
}

/// The unbiased variance of the mean x̄ of `k` estimates from their sum of squares,
/// (Σx² − K·x̄²) / (K (K − 1)), floored at 0.
pub fn variance_of_mean(mean: f64, sum_squares: f64, k: f64) -> f64 {
    ((sum_squares - k * mean * mean) / (k * (k - 1.0))).max(0.0)
}

/// The reference's own relative noise: √mean Var(ref) / mean(ref).
pub fn reference_noise(reference: &Image, variance: &[f64]) -> f64 {
    mean(variance).sqrt() / reference.mean().max(1e-30)
}

/// Both relative RMSEs of a render: (indirect, full).
pub fn errors(full: &Image, indirect: &Image, reference: &Reference) -> (f64, f64) {
    (
        relative_rmse(indirect, &reference.indirect, &reference.indirect_variance),
        relative_rmse(full, &reference.full, &reference.full_variance),
    )
}

/// Bias of a render: mean(x) / mean(ref) − 1 over every channel of every pixel.
pub fn bias(image: &Image, reference: &Image) -> f64 {
    image.mean() / reference.mean().max(1e-30) - 1.0
}

/// The reference's own uncertainty on that ratio: √(Σ Var(ref)) / Σ ref, summed over every
/// pixel channel (the mean of P channels has variance Σ Var / P²).
pub fn bias_noise(reference: &Image, variance: &[f64]) -> f64 {
    let n = variance.len().max(1) as f64;
    variance.iter().sum::<f64>().sqrt() / n / reference.mean().max(1e-30)
}

/// Σ_c (x − ref)² of every pixel, in the images' pixel order.
fn squared_errors(image: &Image, reference: &Image) -> Vec<f64> {
    image
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| (*a - *b).as_dvec3().length_squared())
        .collect()
}

/// The indices of the largest 1 % of `values` (at least one), largest first.
fn worst_percent(values: &[f64]) -> Vec<usize> {
    worst_n(values, values.len().div_ceil(100))
}

/// The indices of the `n` largest `values`, largest first.
fn worst_n(values: &[f64], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_unstable_by(|&a, &b| values[b].total_cmp(&values[a]));
    order.truncate(n);
    order
}

/// The share of Σ `values` that their largest 1 % hold; 0 if the sum is not positive.
fn worst_percent_of(values: &[f64]) -> f64 {
    let total: f64 = values.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    worst_percent(values)
        .iter()
        .map(|&i| values[i])
        .sum::<f64>()
        / total
}

/// Share of the squared error Σ_c (x − ref)² that the worst 1 % of the pixels carry (raw:
/// the reference's noise is not subtracted, which pulls the share towards 1 %).
pub fn worst_percent_share(image: &Image, reference: &Image) -> f64 {
    worst_percent_of(&squared_errors(image, reference))
}

/// Of the squared error in the worst 1 % of the pixels (as [`worst_percent_share`] ranks
/// them), the share in pixels where the *reference* is the local outlier: its luminance
/// departs more from the mean of its eight neighbours than the render's does. Near 1, the
/// worst pixels are the reference's own fireflies rather than the render's blotches (a
/// heuristic: a sharp edge the reference resolves and the render blurs counts too).
pub fn reference_spike_share(image: &Image, reference: &Image) -> f64 {
    let (w, h) = (reference.width as i64, reference.height as i64);
    let luminance = |img: &Image, x: i64, y: i64| {
        let c = img.get(x as u32, y as u32).as_dvec3();
        c.x + c.y + c.z
    };
    let departure = |img: &Image, x: i64, y: i64| {
        let (mut sum, mut n) = (0.0, 0.0);
        for (dx, dy) in (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))) {
            let (xx, yy) = (x + dx, y + dy);
            if (dx, dy) != (0, 0) && (0..w).contains(&xx) && (0..h).contains(&yy) {
                sum += luminance(img, xx, yy);
                n += 1.0;
            }
        }
        (luminance(img, x, y) - sum / n).abs()
    };
    let e = squared_errors(image, reference);
    let worst = worst_percent(&e);
    let total: f64 = worst.iter().map(|&i| e[i]).sum();
    if total <= 0.0 {
        return 0.0;
    }
    let spikes: f64 = worst
        .iter()
        .filter(|&&i| {
            let (x, y) = (i as i64 % w, i as i64 / w);
            departure(reference, x, y) > departure(image, x, y)
        })
        .map(|&i| e[i])
        .sum();
    // + 0.0: a float sum of nothing is −0.0.
    spikes / total + 0.0
}

/// The candidates for the worst 1 % of several renders: for each image the `fraction` of
/// the pixels with the largest squared difference to `reference` (its fireflies among them),
/// united, ascending. A pixel whose true error is among a render's worst stays near the top
/// of this ranking unless the reference's noise cancels it.
pub fn deep_candidates(images: &[&Image], reference: &Image, fraction: f64) -> Vec<usize> {
    let mut chosen = vec![false; reference.pixels.len()];
    for image in images {
        let e = squared_errors(image, reference);
        let n = (fraction * e.len() as f64).ceil() as usize;
        for i in worst_n(&e, n) {
            chosen[i] = true;
        }
    }
    (0..chosen.len()).filter(|&i| chosen[i]).collect()
}

impl DeepEstimates {
    /// The part of it at `pixels` (a subset of its own, ascending).
    ///
    /// # Panics
    /// If `pixels` is not an ascending subset of its own.
    pub fn restricted_to(&self, pixels: &[usize]) -> Self {
        let (mut indirect, mut variance) = (Vec::new(), Vec::new());
        let mut at = 0;
        for &p in pixels {
            while self.pixels[at] != p {
                at += 1;
            }
            indirect.push(self.indirect[at]);
            variance.push(self.variance[at]);
        }
        Self {
            pixels: pixels.to_vec(),
            indirect,
            variance,
        }
    }
}

/// Σ_c (x − d)² − Σ_c Var(d) at each pixel of a deep reference: unbiased for the render's
/// squared error there.
fn deep_errors(image: &Image, deep: &DeepEstimates) -> Vec<f64> {
    deep.pixels
        .iter()
        .zip(&deep.indirect)
        .zip(&deep.variance)
        .map(|((&p, d), v)| (image.pixels[p] - *d).as_dvec3().length_squared() - v)
        .collect()
}

/// [`worst_percent_share`] with the reference's noise taken out. The total is the squared
/// error with the full reference's noise subtracted, Σ_p Σ_c [(x − ref)² − Var(ref)]
/// (unbiased, as in [`relative_rmse`]). The worst 1 % of all pixels is chosen among the
/// deep pixels by `rank`'s estimate of each pixel's squared error and summed by `measure`'s
/// (two deep references at the same pixels, or one twice). Picked and summed by the same
/// one, its noise in the picked pixels counts as error: an upper estimate. Summed by an
/// independent one, the sum is unbiased for the pixels picked, which carry at most the worst
/// 1 %'s error: a lower estimate. (The candidates were chosen with the full reference, so
/// its noise subtracted at the pixels left out would be biased low: not mixed in.)
///
/// # Panics
/// If `rank` and `measure` are at different pixels.
pub fn deep_worst_percent_share(
    image: &Image,
    reference: &Reference,
    rank: &DeepEstimates,
    measure: &DeepEstimates,
) -> f64 {
    assert_eq!(
        rank.pixels, measure.pixels,
        "deep references at different pixels"
    );
    let total = reference.indirect_variance.len() as f64
        * noise_subtracted_mse(image, &reference.indirect, &reference.indirect_variance);
    let measured = deep_errors(image, measure);
    let worst: f64 = worst_n(&deep_errors(image, rank), image.pixels.len().div_ceil(100))
        .iter()
        .map(|&k| measured[k])
        .sum();
    if total > 0.0 { worst / total } else { 0.0 }
}

/// How well two deep references at the same pixels agree: the ratio of their means, and the
/// mean over the pixels of Σ_c (a − b)² / (Var a + Var b), ≈ 1 if they differ by their
/// noise alone.
pub fn deep_agreement(a: &DeepEstimates, b: &DeepEstimates) -> (f64, f64) {
    let sum = |d: &DeepEstimates| {
        d.indirect
            .iter()
            .map(|c| f64::from(c.element_sum()))
            .sum::<f64>()
    };
    let chi2: f64 = a
        .indirect
        .iter()
        .zip(&b.indirect)
        .zip(a.variance.iter().zip(&b.variance))
        .map(|((x, y), (vx, vy))| (*x - *y).as_dvec3().length_squared() / (vx + vy).max(1e-30))
        .sum();
    (
        sum(a) / sum(b).max(1e-30),
        chi2 / a.pixels.len().max(1) as f64,
    )
}

/// The share of the reference's own noise (its variance of the mean, Σ_c Var) that its
/// noisiest 1 % of the pixels carry. For a render much more accurate than the reference the
/// squared difference is the reference's noise, so its [`worst_percent_share`] is at least
/// this (more: the realised squares scatter around the variances).
pub fn noise_worst_percent_share(variance: &[f64]) -> f64 {
    let per_pixel: Vec<f64> = variance.chunks_exact(3).map(|c| c.iter().sum()).collect();
    worst_percent_of(&per_pixel)
}

/// The worst-1 % share an error would have whose size at every pixel is the same fraction
/// of the pixel's value, |x_c − ref_c| = σ · v_c for the values v of `image`: the share of
/// Σ_c v_c² in its largest 1 %. It depends on the image's dynamic range alone; a render with
/// the same relative error everywhere (the split sphere's aim) cannot do better in the
/// metric unless its relative error is smaller where the image is bright.
pub fn dynamic_range_share(image: &Image) -> f64 {
    let squares: Vec<f64> = image
        .pixels
        .iter()
        .map(|v| v.as_dvec3().length_squared())
        .collect();
    worst_percent_of(&squares)
}

/// The expected worst-1 % share of independent Gaussian errors at every pixel and channel
/// whose size grows as a power of the value: x_c − ref_c = σ · v_c^`exponent` · z (z standard
/// normal; σ cancels), for the values v of `image`. Exponent 1: the same relative error
/// everywhere ([`dynamic_range_share`] plus the scatter of the squares, which puts the
/// largest realised ones on top); 0: the same absolute error everywhere (the share of the
/// largest 1 % of χ²₃ draws, 4.5 %). The mean of `draws` deterministic draws.
pub fn power_noise_share(image: &Image, exponent: f64, draws: u32) -> f64 {
    let mut rng = irradiance_cache::sampler::Pcg32::new(0x5eed, 7);
    let mut normal = || {
        // Box–Muller; 1 − u keeps the logarithm finite.
        let u = 1.0 - f64::from(rng.next_f32());
        let phi = std::f64::consts::TAU * f64::from(rng.next_f32());
        (-2.0 * u.ln()).sqrt() * phi.cos()
    };
    let draws = draws.max(1);
    let mut sum = 0.0;
    for _ in 0..draws {
        let squares: Vec<f64> = image
            .pixels
            .iter()
            .map(|v| {
                let v = v.as_dvec3();
                [v.x, v.y, v.z]
                    .iter()
                    .map(|c| (c.max(0.0).powf(exponent) * normal()).powi(2))
                    .sum()
            })
            .collect();
        sum += worst_percent_of(&squares);
    }
    sum / f64::from(draws)
}

/// Box-filters a per-pixel, per-channel field (RGB interleaved) of radius `r` (a
/// (2r+1)² window, clipped at the borders), scaling each window's sum by `scale(n)` for n
/// pixels in it.
fn box_filter(
    values: &[f64],
    width: u32,
    height: u32,
    r: i64,
    scale: impl Fn(f64) -> f64,
) -> Vec<f64> {
    let (w, h) = (i64::from(width), i64::from(height));
    let mut out = vec![0.0; values.len()];
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0; 3];
            let mut n = 0.0;
            for yy in (y - r).max(0)..=(y + r).min(h - 1) {
                for xx in (x - r).max(0)..=(x + r).min(w - 1) {
                    let i = 3 * (yy * w + xx) as usize;
                    for (c, s) in sum.iter_mut().enumerate() {
                        *s += values[i + c];
                    }
                    n += 1.0;
                }
            }
            let i = 3 * (y * w + x) as usize;
            for (c, s) in sum.iter().enumerate() {
                out[i + c] = s * scale(n);
            }
        }
    }
    out
}

/// The low-frequency error: the signed difference x − ref box-blurred over (2r+1)² pixels,
/// then its relative RMSE with the reference's noise removed. A window's mean difference
/// carries the reference's noise Σ Var(ref) / n² (independent pixels), whose mean is
/// subtracted as in [`relative_rmse`]. Blotches and bias survive the blur; per-pixel noise
/// falls by ≈ 2r+1.
pub fn blurred_relative_rmse(image: &Image, reference: &Image, variance: &[f64], r: u32) -> f64 {
    let difference: Vec<f64> = image
        .pixels
        .iter()
        .zip(&reference.pixels)
        .flat_map(|(a, b)| (*a - *b).as_dvec3().to_array())
        .collect();
    let (w, h, r) = (reference.width, reference.height, i64::from(r));
    let blurred = box_filter(&difference, w, h, r, |n| 1.0 / n);
    let noise = box_filter(variance, w, h, r, |n| 1.0 / (n * n));
    let mse = mean(&blurred.iter().map(|d| d * d).collect::<Vec<_>>()) - mean(&noise);
    mse.max(0.0).sqrt() / reference.mean().max(1e-30)
}

/// The time at which path tracing reaches `error`, by log-log interpolation between its
/// measured (time, error) points: log t linear in log e between the two points that bracket
/// `error`, or along the nearest two beyond them (then `extrapolated` is true).
pub fn interpolated_time(points: &[(f64, f64)], error: f64) -> Option<(f64, bool)> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(t, e)| *t > 0.0 && *e > 0.0)
        .map(|(t, e)| (e.ln(), t.ln()))
        .collect();
    if p.len() < 2 || error <= 0.0 {
        return None;
    }
    // Descending error.
    p.sort_by(|a, b| b.0.total_cmp(&a.0));
    let x = error.ln();
    let extrapolated = x > p[0].0 || x < p[p.len() - 1].0;
    let k = p
        .windows(2)
        .position(|w| x <= w[0].0 && x >= w[1].0)
        .unwrap_or(if x > p[0].0 { 0 } else { p.len() - 2 });
    let ((x0, y0), (x1, y1)) = (p[k], p[k + 1]);
    if (x1 - x0).abs() < 1e-12 {
        return None;
    }
    Some(((y0 + (x - x0) * (y1 - y0) / (x1 - x0)).exp(), extrapolated))
}

/// Accumulates batch images into a mean and the variance of that mean.
pub struct BatchStatistics {
    sum: Vec<f64>,
    sum_squares: Vec<f64>,
    batches: u32,
}

impl BatchStatistics {
    /// No batches yet, for images of `pixels` pixels.
    pub fn new(pixels: usize) -> Self {
        Self {
            sum: vec![0.0; 3 * pixels],
            sum_squares: vec![0.0; 3 * pixels],
            batches: 0,
        }
    }

    /// Adds one batch's image (of the size given to [`new`](Self::new)).
    ///
    /// # Panics
    /// If the image has more pixels than that.
    pub fn add(&mut self, image: &Image) {
        let mut i = 0;
        for y in 0..image.height {
            for x in 0..image.width {
                for c in image.get(x, y).as_dvec3().to_array() {
                    self.sum[i] += c;
                    self.sum_squares[i] += c * c;
                    i += 1;
                }
            }
        }
        self.batches += 1;
    }

    /// The mean image and, per channel, the unbiased variance of the mean:
    /// (Σx² − K·x̄²) / (K (K − 1)).
    pub fn finish(&self, width: u32, height: u32) -> (Image, Vec<f64>) {
        let k = f64::from(self.batches.max(2));
        let mut image = Image::new(width, height);
        let mut variance = Vec::with_capacity(self.sum.len());
        for (i, (s, s2)) in self.sum.iter().zip(&self.sum_squares).enumerate() {
            let m = s / f64::from(self.batches.max(1));
            variance.push(variance_of_mean(m, *s2, k));
            if i % 3 == 2 {
                let p = i / 3;
                let (x, y) = ((p as u32) % width, (p as u32) / width);
                let m0 = self.sum[i - 2] / f64::from(self.batches.max(1));
                let m1 = self.sum[i - 1] / f64::from(self.batches.max(1));
                image.set(
                    x,
                    y,
                    irradiance_cache::glam::Vec3::new(m0 as f32, m1 as f32, m as f32),
                );
            }
        }
        (image, variance)
    }
}

/// Least-squares fit of e = c/√t through path-tracing points (slope fixed at −½ in log
/// space): log c = mean(log e + ½ log t).
pub fn fit_inverse_sqrt(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<f64> = points
        .iter()
        .filter(|(t, e)| *t > 0.0 && *e > 0.0)
        .map(|(t, e)| e.ln() + 0.5 * t.ln())
        .collect();
    mean(&logs).exp()
}

/// Path tracing's time over a render's at equal error: (c / `error`)² / `seconds`, with c
/// from [`fit_inverse_sqrt`] (e = c/√t). Infinite for an error of 0 (below the reference's
/// noise).
pub fn equal_error_speedup(c: f64, error: f64, seconds: f64) -> f64 {
    if error <= 0.0 {
        return f64::INFINITY;
    }
    (c / error).powi(2) / seconds.max(1e-30)
}

/// A false-colour image of the signed relative error (x − ref)/mean(ref) of a render:
/// red where it is too bright, blue where too dark, ±10% at full intensity.
pub fn error_image(image: &Image, reference: &Image) -> Image {
    let mean = reference.mean().max(1e-30) as f32;
    let mut out = Image::new(reference.width, reference.height);
    for y in 0..reference.height {
        for x in 0..reference.width {
            let d = (image.get(x, y) - reference.get(x, y)).element_sum() / (3.0 * mean);
            let t = (d / 0.1).clamp(-1.0, 1.0);
            let c = if t >= 0.0 {
                irradiance_cache::glam::Vec3::new(1.0, 1.0 - t, 1.0 - t)
            } else {
                irradiance_cache::glam::Vec3::new(1.0 + t, 1.0 + t, 1.0)
            };
            out.set(x, y, c);
        }
    }
    out
}
