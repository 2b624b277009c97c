//! Rays, hits, and spawning rays off surfaces without self-intersection.

use irradiance_cache::glam::{Vec2, Vec3};

/// A ray at a time in the shutter interval \[0, 1).
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
    /// Farthest distance of interest (`f32::INFINITY` for closest-hit rays).
    pub tmax: f32,
    /// Shutter time: moving objects are where they are at this time.
    pub time: f32,
}

impl Ray {
    /// An unbounded ray.
    pub fn new(origin: Vec3, direction: Vec3, time: f32) -> Self {
        Self {
            origin,
            direction,
            tmax: f32::INFINITY,
            time,
        }
    }
}

/// The closest intersection of a ray with the scene.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f32,
    /// World-space position at the ray's time.
    pub position: Vec3,
    /// Unit geometric normal, flipped to face the incoming ray.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated vertex normals, or the geometric one), on the same
    /// side as `geometric_normal`.
    pub shading_normal: Vec3,
    /// Whether the ray hit the side the triangle's winding normal points to.
    pub front_face: bool,
    /// Index of the triangle in [`crate::scene::Scene::triangles`].
    pub triangle: u32,
    /// Index of the material.
    pub material: u32,
    /// Whether the triangle belongs to the moving object.
    pub moving: bool,
    /// Texture coordinates, if the triangle has them.
    pub uv: Option<Vec2>,
}

/// Offsets for spawning rays off surfaces: far enough that rounding errors of the
/// intersection cannot bring the ray back onto the surface it leaves, and small against any
/// feature of the scene.
///
/// ε(p) = ε_scene + ‖p‖∞ · 2⁻²⁰: a fixed fraction (10⁻⁵) of the scene size, plus about 8 ulp
/// of the position's largest coordinate (Möller–Trumbore's error grows with the coordinates).
#[derive(Clone, Copy, Debug)]
pub struct Offset {
    pub scene_epsilon: f32,
}

impl Offset {
    /// Offsets for a scene whose bounds have longest edge `scene_size`.
    pub fn for_scene_size(scene_size: f32) -> Self {
        Self {
            scene_epsilon: 1e-5 * scene_size,
        }
    }

    /// ε(p).
    pub fn epsilon(&self, p: Vec3) -> f32 {
        self.scene_epsilon + p.abs().max_element() * (1.0 / 1_048_576.0)
    }

    /// `p` moved off its surface (geometric normal `n`, either orientation) to the side
    /// `direction` leaves on.
    pub fn origin(&self, p: Vec3, n: Vec3, direction: Vec3) -> Vec3 {
        let side = if n.dot(direction) >= 0.0 { n } else { -n };
        p + side * self.epsilon(p)
    }

    /// A ray from a surface point towards `direction`.
    pub fn spawn(&self, hit: &Hit, direction: Vec3, time: f32) -> Ray {
        Ray::new(
            self.origin(hit.position, hit.geometric_normal, direction),
            direction,
            time,
        )
    }

    /// A shadow ray from a surface point to a point `target` on another surface, stopping
    /// short of it by the target's ε.
    pub fn spawn_to(&self, hit: &Hit, target: Vec3, time: f32) -> Option<Ray> {
        let to = target - hit.position;
        let distance = to.length();
        if distance <= 0.0 || !distance.is_finite() {
            return None;
        }
        let direction = to / distance;
        let origin = self.origin(hit.position, hit.geometric_normal, direction);
        let tmax = (target - origin).length() - 2.0 * self.epsilon(target);
        (tmax > 0.0).then_some(Ray {
            origin,
            direction,
            tmax,
            time,
        })
    }
}
