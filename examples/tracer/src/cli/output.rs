//! What the `render` example writes: the images, and their errors against a reference.

use std::path::PathBuf;

use super::Args;
use crate::camera::Camera;
use crate::image::{Image, pixels_overlay, ramp_legend, records_overlay};
use crate::measure::metrics::{noise_of_average, relative_rmse_with_noise};
use crate::render::{IntegratorKind, RenderOutput};

/// Writes the images of `output` to `--out` (and, with `--reference`, compares them), and
/// appends what it wrote to `report`.
///
/// # Errors
/// A message if a file cannot be written or a reference cannot be read or does not match.
pub fn write_outputs(
    args: &Args,
    camera: &Camera,
    output: &RenderOutput,
    report: &mut String,
) -> Result<(), String> {
    let dir = &args.out;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let final_png = output.image.to_srgb8(args.exposure);
    output.image.write_exr(&dir.join("render.exr"))?;
    final_png.write_png(&dir.join("render.png"))?;
    output.indirect.write_exr(&dir.join("indirect.exr"))?;
    output
        .indirect
        .to_srgb8(args.exposure)
        .write_png(&dir.join("indirect.png"))?;
    let mut written = vec!["render.exr", "render.png", "indirect.exr", "indirect.png"];
    if args.integrator == IntegratorKind::IrradianceCache {
        records_overlay(&final_png, camera, &output.records)
            .stacked(&ramp_legend(camera.width, 6))
            .write_png(&dir.join("records.png"))?;
        pixels_overlay(&final_png, &output.record_pixels).write_png(&dir.join("first-pass.png"))?;
        written.extend(["records.png", "first-pass.png"]);
    }
    let line = format!("wrote {} in {}\n", written.join(", "), dir.display());
    print!("{line}");
    report.push_str(&line);

    if !args.reference.is_empty() {
        let line = compare_with_reference(&args.reference, output)?;
        print!("{line}");
        report.push_str(&line);
    }
    Ok(())
}

/// The relative RMSE of the full and indirect images and their mean ratios against one
/// reference render, or against the average of two with their noise subtracted:
/// error² = RMSE(image, (A+B)/2)² − (RMSE(A, B)/2)².
///
/// # Errors
/// A message if a reference cannot be read, its size differs, or there are more than two.
pub fn compare_with_reference(dirs: &[PathBuf], output: &RenderOutput) -> Result<String, String> {
    let load = |dir: &PathBuf| -> Result<(Image, Image), String> {
        let full = Image::read_exr(&dir.join("render.exr"))?;
        let indirect = Image::read_exr(&dir.join("indirect.exr"))?;
        if (full.width, full.height) != (output.image.width, output.image.height) {
            return Err(format!(
                "reference {} is {}×{}, this render {}×{}",
                dir.display(),
                full.width,
                full.height,
                output.image.width,
                output.image.height
            ));
        }
        Ok((full, indirect))
    };
    // The noise variance per pixel channel of each reference (full, indirect).
    let (full, indirect, noise) = match dirs {
        [one] => {
            let (full, indirect) = load(one)?;
            (full, indirect, (0.0, 0.0))
        }
        [a, b] => {
            let ((fa, ia), (fb, ib)) = (load(a)?, load(b)?);
            let noise = (noise_of_average(&fa, &fb), noise_of_average(&ia, &ib));
            (fa.average(&fb), ia.average(&ib), noise)
        }
        _ => return Err("--reference takes one or two directories".into()),
    };
    Ok(format!(
        "vs reference {}: relative RMSE full {:.4}, indirect {:.4}{}; mean / reference: full \
         {:.4}, indirect {:.4}\n",
        dirs.iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
            .join(" + "),
        relative_rmse_with_noise(&output.image, &full, noise.0),
        relative_rmse_with_noise(&output.indirect, &indirect, noise.1),
        if dirs.len() == 2 {
            " (reference noise subtracted)"
        } else {
            ""
        },
        output.image.mean() / full.mean(),
        output.indirect.mean() / indirect.mean(),
    ))
}
