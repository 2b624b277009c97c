//! Float images, their output (OpenEXR, tonemapped sRGB PNG), error metrics, and the debug
//! images of the cache (record positions, first-pass records).

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use irradiance_cache::glam::Vec3;
use irradiance_cache::record::Record;

use crate::camera::Camera;

/// A linear RGB float image, row-major from the top-left corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
}

/// An 8-bit sRGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgb8 {
    pub width: u32,
    pub height: u32,
    /// R, G, B bytes, row-major.
    pub data: Vec<u8>,
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![Vec3::ZERO; (width * height) as usize],
        }
    }

    /// The pixel at (x, y).
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Sets the pixel at (x, y).
    pub fn set(&mut self, x: u32, y: u32, value: Vec3) {
        self.pixels[(y * self.width + x) as usize] = value;
    }

    /// The per-pixel mean of two images of the same size (e.g. two half-sample renders).
    pub fn average(&self, other: &Image) -> Image {
        Image {
            pixels: self
                .pixels
                .iter()
                .zip(&other.pixels)
                .map(|(a, b)| 0.5 * (*a + *b))
                .collect(),
            ..self.clone()
        }
    }

    /// Number of pixels with a NaN or infinite channel.
    pub fn non_finite_count(&self) -> usize {
        self.pixels.iter().filter(|p| !p.is_finite()).count()
    }

    /// Mean of all channels of all pixels.
    pub fn mean(&self) -> f64 {
        let sum: f64 = self
            .pixels
            .iter()
            .map(|p| f64::from(p.x) + f64::from(p.y) + f64::from(p.z))
            .sum();
        sum / (3 * self.pixels.len()).max(1) as f64
    }

    /// Root-mean-square difference over all channels of all pixels.
    pub fn rmse(&self, reference: &Image) -> f64 {
        assert_eq!(
            (self.width, self.height),
            (reference.width, reference.height)
        );
        let sum: f64 = self
            .pixels
            .iter()
            .zip(&reference.pixels)
            .map(|(a, b)| {
                let d = (*a - *b).as_dvec3();
                d.length_squared()
            })
            .sum();
        (sum / (3 * self.pixels.len()).max(1) as f64).sqrt()
    }

    /// RMSE relative to the reference's mean: ‖a − b‖_RMS / mean(b).
    pub fn relative_rmse(&self, reference: &Image) -> f64 {
        self.rmse(reference) / reference.mean().max(1e-12)
    }

    /// The image scaled by `exposure` stops, clamped to \[0, 1\], encoded with the sRGB
    /// transfer function. Non-finite pixels become magenta so they cannot hide.
    pub fn to_srgb8(&self, exposure: f32) -> Rgb8 {
        let scale = exposure.exp2();
        let mut data = Vec::with_capacity(self.pixels.len() * 3);
        for p in &self.pixels {
            let c = if p.is_finite() {
                (*p * scale).to_array().map(encode_srgb)
            } else {
                [255, 0, 255]
            };
            data.extend_from_slice(&c);
        }
        Rgb8 {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// Writes an OpenEXR file of 32-bit float RGB.
    ///
    /// # Errors
    /// The exr crate's error, as text.
    pub fn write_exr(&self, path: &Path) -> Result<(), String> {
        exr::prelude::write_rgb_file(path, self.width as usize, self.height as usize, |x, y| {
            let p = self.get(x as u32, y as u32);
            (p.x, p.y, p.z)
        })
        .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Reads the first RGB(A) layer of an OpenEXR file.
    ///
    /// # Errors
    /// The exr crate's error, as text.
    pub fn read_exr(path: &Path) -> Result<Self, String> {
        let image = exr::prelude::read_first_rgba_layer_from_file(
            path,
            |resolution, _| Image::new(resolution.width() as u32, resolution.height() as u32),
            |image: &mut Image, position, (r, g, b, _a): (f32, f32, f32, f32)| {
                image.set(position.x() as u32, position.y() as u32, Vec3::new(r, g, b));
            },
        )
        .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(image.layer_data.channel_data.pixels)
    }
}

/// The sRGB transfer function of a linear value, clamped to \[0, 1\], as a byte.
fn encode_srgb(v: f32) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

impl Rgb8 {
    /// Writes an 8-bit RGB PNG tagged as sRGB.
    ///
    /// # Errors
    /// I/O and encoder errors, as text.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = File::create(path).map_err(|e| fail(&e))?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(|e| fail(&e))?;
        writer.write_image_data(&self.data).map_err(|e| fail(&e))?;
        writer.finish().map_err(|e| fail(&e))
    }

    /// This image with `below` appended underneath (widths must match).
    pub fn stacked(mut self, below: &Rgb8) -> Self {
        assert_eq!(self.width, below.width);
        self.data.extend_from_slice(&below.data);
        self.height += below.height;
        self
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && x < i64::from(self.width) && y < i64::from(self.height) {
            let i = 3 * (y as usize * self.width as usize + x as usize);
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// A grey, darkened copy: the background of the debug overlays.
    fn dimmed(&self) -> Self {
        let mut out = self.clone();
        for px in out.data.chunks_exact_mut(3) {
            let grey =
                (u32::from(px[0]) * 54 + u32::from(px[1]) * 183 + u32::from(px[2]) * 19) / 256;
            px.fill((grey * 2 / 5) as u8);
        }
        out
    }
}

/// A perceptual blue → cyan → green → yellow → red ramp for t ∈ \[0, 1\].
pub fn ramp(t: f32) -> Vec3 {
    const STOPS: [Vec3; 5] = [
        Vec3::new(0.1, 0.2, 0.9),
        Vec3::new(0.0, 0.8, 0.9),
        Vec3::new(0.1, 0.85, 0.2),
        Vec3::new(0.95, 0.9, 0.1),
        Vec3::new(0.95, 0.15, 0.1),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    STOPS[i].lerp(STOPS[i + 1], x - i as f32)
}

fn to_bytes(c: Vec3) -> [u8; 3] {
    c.to_array()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

/// The range of record radii R' (min, max), `None` without records.
pub fn radius_range(records: &[Record]) -> Option<(f32, f32)> {
    records.iter().map(|r| r.radius).fold(None, |acc, r| {
        Some(acc.map_or((r, r), |(lo, hi): (f32, f32)| (lo.min(r), hi.max(r))))
    })
}

/// Every record's position projected into the image as a 3 × 3 dot over a dimmed copy of
/// `background`, coloured by R' on a logarithmic [`ramp`] from the smallest R' (blue) to
/// the largest (red).
pub fn records_overlay(background: &Rgb8, camera: &Camera, records: &[Record]) -> Rgb8 {
    let mut out = background.dimmed();
    let Some((lo, hi)) = radius_range(records) else {
        return out;
    };
    let span = (hi / lo).ln().max(1e-6);
    for r in records {
        let Some(p) = camera.project(r.position) else {
            continue;
        };
        let color = to_bytes(ramp((r.radius / lo).ln() / span));
        let (x, y) = (p.x.floor() as i64, p.y.floor() as i64);
        for dy in -1..=1 {
            for dx in -1..=1 {
                out.put(x + dx, y + dy, color);
            }
        }
    }
    out
}

/// The pixels in `pixels` marked in white over a dimmed copy of `background`.
pub fn pixels_overlay(background: &Rgb8, pixels: &[[u32; 2]]) -> Rgb8 {
    let mut out = background.dimmed();
    for &[x, y] in pixels {
        out.put(i64::from(x), i64::from(y), [255, 255, 255]);
    }
    out
}

/// A legend strip for [`records_overlay`]: the ramp, left (small R') to right (large R').
pub fn ramp_legend(width: u32, height: u32) -> Rgb8 {
    let mut out = Rgb8 {
        width,
        height,
        data: vec![0; (width * height * 3) as usize],
    };
    for x in 0..width {
        let c = to_bytes(ramp(x as f32 / (width.max(2) - 1) as f32));
        for y in 0..height {
            out.put(i64::from(x), i64::from(y), c);
        }
    }
    out
}
