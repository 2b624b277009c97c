//! A pinhole camera: ray generation, projection, and the projected pixel size.
//!
//! Image coordinates run from (0, 0) at the top-left corner to (width, height); pixel (x, y)
//! covers \[x, x+1) × \[y, y+1). The image plane sits at unit distance along the view
//! direction with half-height tan(fov/2), so a pixel is s = 2 tan(fov/2) / height wide.

use irradiance_cache::Aabb;
use irradiance_cache::glam::{Vec2, Vec3};

/// The floor on |cos θ| in [`Camera::projected_pixel_size`]: the pixel size grows by at most
/// √2 on surfaces seen at grazing angles. The area-equivalent size alone grows without bound
/// there (10× at cos θ = 0.01), and Rmin, counted in pixels, then lets a record at the lit
/// mouth of a crack seen edge-on cover its dark depth (Veach Ajar's gap between the door and
/// its frame); a floor of 0.5 gave the lowest error and worst-1 % share of the floors 0.01,
/// 0.1, 0.25, 0.5 and 1 there, for fewer records than no stretch at all (docs/benchmarks.md).
/// The library's, which its `pinhole_pixel_size` uses too.
pub const GRAZING_COS_FLOOR: f32 = irradiance_cache::query::GRAZING_COS_FLOOR;

/// Where a camera is and where it looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_degrees: f32,
}

impl CameraPose {
    /// A pose that frames `bounds`: looking along +z from the −z side (the convention of the
    /// Cornell box data) and slightly from above, far enough that the bounding sphere fits
    /// the vertical field of view.
    pub fn framing(bounds: &Aabb, fov_degrees: f32) -> Self {
        let center = bounds.center();
        let radius = 0.5 * bounds.extent().length();
        let direction = Vec3::new(0.0, 0.25, -1.0).normalize();
        let distance = radius / (0.5 * fov_degrees.to_radians()).sin();
        Self {
            eye: center + direction * distance,
            target: center,
            up: Vec3::Y,
            fov_degrees,
        }
    }
}

/// A pinhole camera for an image of a given size.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub pose: CameraPose,
    pub width: u32,
    pub height: u32,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// tan(fov/2).
    tan_half: f32,
    aspect: f32,
    /// Solid angle of the central pixel, s² with s = 2 tan(fov/2)/height.
    pixel_solid_angle: f32,
}

impl Camera {
    /// A camera with pose `pose` for a `width` × `height` image.
    pub fn new(pose: CameraPose, width: u32, height: u32) -> Self {
        let forward = (pose.target - pose.eye).normalize();
        let mut right = forward.cross(pose.up).normalize_or_zero();
        if right == Vec3::ZERO {
            // `up` parallel to the view direction: pick any perpendicular.
            right = forward.any_orthonormal_vector();
        }
        let up = right.cross(forward);
        let tan_half = (0.5 * pose.fov_degrees.to_radians()).tan();
        let s = 2.0 * tan_half / height as f32;
        Self {
            pose,
            width,
            height,
            forward,
            right,
            up,
            tan_half,
            aspect: width as f32 / height as f32,
            pixel_solid_angle: s * s,
        }
    }

    /// The unit direction through image point `p` (in pixels, see the module docs).
    pub fn direction(&self, p: Vec2) -> Vec3 {
        let ndc_x = 2.0 * p.x / self.width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * p.y / self.height as f32;
        (self.forward
            + self.right * (ndc_x * self.tan_half * self.aspect)
            + self.up * (ndc_y * self.tan_half))
            .normalize()
    }

    /// The image point where `p` projects, if in front of the camera.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let d = p - self.pose.eye;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let ndc_x = d.dot(self.right) / (z * self.tan_half * self.aspect);
        let ndc_y = d.dot(self.up) / (z * self.tan_half);
        Some(Vec2::new(
            (ndc_x + 1.0) * 0.5 * self.width as f32,
            (1.0 - ndc_y) * 0.5 * self.height as f32,
        ))
    }

    /// World-space size of a pixel's footprint at a hit `distance` away along `direction`
    /// on a surface whose normal makes cosine `cos_surface` with the ray.
    ///
    /// A pixel seen at angle φ off-axis subtends Ω = s² cos³φ; on the surface its footprint
    /// is an ellipse d·√Ω across and d·√Ω / |cos θ| along the slope, of area Ω d² / |cos θ|.
    /// The size reported is the side of a square of that area, d · √(Ω / |cos θ|), with
    /// |cos θ| floored at [`GRAZING_COS_FLOOR`]: at most √2 the footprint's width.
    pub fn projected_pixel_size(&self, direction: Vec3, distance: f32, cos_surface: f32) -> f32 {
        let cos_phi = direction.dot(self.forward).max(1e-3);
        let solid_angle = self.pixel_solid_angle * cos_phi * cos_phi * cos_phi;
        distance * (solid_angle / cos_surface.abs().max(GRAZING_COS_FLOOR)).sqrt()
    }
}
