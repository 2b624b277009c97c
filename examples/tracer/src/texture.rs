//! Bitmap textures: linear RGB texels looked up bilinearly with repeating uv.
//!
//! * Decoding: the `image` crate (JPEG and PNG). 8-bit images are sRGB-encoded, as Mitsuba 0.5
//!   assumes for 8-bit bitmaps by default, and are converted to linear values with the sRGB
//!   transfer function (IEC 61966-2-1): c ≤ 0.04045 ? c/12.92 : ((c + 0.055)/1.055)^2.4.
//! * Coordinates: u runs left to right, v from the image's top row down (Mitsuba's bitmap
//!   convention; the OBJ loader flips `vt`'s v, as Mitsuba's `flipTexCoords` does by default).
//! * Lookup: bilinear between the four nearest texel centres, wrapping around the edges
//!   (Mitsuba's default `wrapMode` `repeat`).

use std::fmt;
use std::path::Path;

use irradiance_cache::glam::{Vec2, Vec3};

/// An RGB image of linear reflectances.
#[derive(Clone, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    /// Row-major from the top row, linear RGB.
    texels: Vec<Vec3>,
}

impl fmt::Debug for Texture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Texture({}×{})", self.width, self.height)
    }
}

/// The sRGB transfer function's inverse: an encoded value in \[0, 1\] to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// Decodes an image file (JPEG or PNG), its 8-bit values taken as sRGB.
    ///
    /// # Errors
    /// A message if the file cannot be read or decoded, or has no pixels.
    pub fn load(path: &Path) -> Result<Self, String> {
        let image = ::image::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let rgb = image.to_rgb8();
        Self::from_srgb8(rgb.width(), rgb.height(), rgb.as_raw())
            .ok_or_else(|| format!("{}: empty image", path.display()))
    }

    /// A texture from 8-bit sRGB `rgb` triples, row-major from the top row; `None` if the
    /// size is zero or does not match the data.
    pub fn from_srgb8(width: u32, height: u32, rgb: &[u8]) -> Option<Self> {
        let count = width as usize * height as usize;
        if count == 0 || rgb.len() != 3 * count {
            return None;
        }
        let table: Vec<f32> = (0..=255u8)
            .map(|v| srgb_to_linear(f32::from(v) / 255.0))
            .collect();
        let texels = rgb
            .chunks_exact(3)
            .map(|p| {
                Vec3::new(
                    table[p[0] as usize],
                    table[p[1] as usize],
                    table[p[2] as usize],
                )
            })
            .collect();
        Some(Self {
            width,
            height,
            texels,
        })
    }

    /// Width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The mean texel: the plain colour that stands for the texture where a surface has no uv.
    pub fn mean(&self) -> Vec3 {
        self.texels.iter().copied().sum::<Vec3>() / self.texels.len() as f32
    }

    fn texel(&self, x: i64, y: i64) -> Vec3 {
        let x = x.rem_euclid(i64::from(self.width)) as usize;
        let y = y.rem_euclid(i64::from(self.height)) as usize;
        self.texels[y * self.width as usize + x]
    }

    /// The bilinearly filtered value at `uv`, repeating outside \[0, 1)²; the mean for a
    /// non-finite uv.
    pub fn lookup(&self, uv: Vec2) -> Vec3 {
        if !uv.is_finite() {
            return self.mean();
        }
        // Texel centres sit at half-integers; wrap first so huge uv keep their precision.
        let x = uv.x.rem_euclid(1.0) * self.width as f32 - 0.5;
        let y = uv.y.rem_euclid(1.0) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
        let bottom = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_midpoint() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // sRGB 0.5 is about 21.4 % linear.
        assert!((srgb_to_linear(0.5) - 0.214).abs() < 1e-3);
    }

    #[test]
    fn bilinear_lookup_wraps() {
        // 2×1: black | white.
        let t = Texture::from_srgb8(2, 1, &[0, 0, 0, 255, 255, 255]).unwrap();
        assert_eq!(t.lookup(Vec2::new(0.25, 0.5)), Vec3::ZERO);
        assert!(
            (t.lookup(Vec2::new(0.75, 0.5)) - Vec3::ONE)
                .abs()
                .max_element()
                < 1e-6
        );
        // Halfway between the centres, and across the wrap at u = 0.
        assert!((t.lookup(Vec2::new(0.5, 0.5)).x - 0.5).abs() < 1e-6);
        assert!((t.lookup(Vec2::new(0.0, 0.5)).x - 0.5).abs() < 1e-6);
        assert_eq!(
            t.lookup(Vec2::new(1.25, -3.5)),
            t.lookup(Vec2::new(0.25, 0.5))
        );
        assert_eq!(t.lookup(Vec2::new(f32::NAN, 0.0)), t.mean());
    }

    #[test]
    fn rejects_mismatched_sizes() {
        assert!(Texture::from_srgb8(0, 1, &[]).is_none());
        assert!(Texture::from_srgb8(2, 2, &[0; 9]).is_none());
    }
}
