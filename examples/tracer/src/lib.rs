//! A small CPU ray tracer built on the `irradiance-cache` crate's public API: the crate behind
//! `cargo run --release --example render`, its tests, and the time-vs-error harness.
//!
//! One folder per concept, a trait in each folder's `mod.rs` and one implementation per file:
//! * [`scene`]: triangles, materials, emitters, sky and motion, read by a
//!   [`scene::SceneFormat`] ([`scene::obj`]: OBJ/MTL in and out, [`scene::mitsuba`]: a
//!   Mitsuba 0.5 XML subset) or made by [`scene::procedural`] (the named test scenes);
//! * [`integrator`]: the radiance along a camera ray (`Li`): `path` and `ic` shading,
//!   next-event estimation with MIS, and the cache's ray caster;
//! * [`render`]: execution, apart from shading: settings, the passes, the tile loop and its
//!   pixel samples, progress;
//! * [`cli`]: what the `render` example and the harness share: the command line's scene,
//!   camera and image size, and the summary of a render;
//! * [`bvh`]: obvhs CWBVH closest-hit and occlusion queries; [`ray`]: rays, hits and
//!   self-intersection-free spawning; [`camera`]: pinhole camera and projected pixel size;
//!   [`material`]: Lambertian + normalized Phong BSDF; [`texture`]: bitmap Kd;
//!   [`dielectric`]: smooth glass; [`light`]: emitter sampling;
//!   [`sampling`]: warps; [`image`]: EXR/PNG output and debug images.

pub mod bvh;
pub mod camera;
pub mod cli;
pub mod dielectric;
pub mod image;
pub mod integrator;
pub mod light;
pub mod material;
pub mod measure;
pub mod ray;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod texture;
