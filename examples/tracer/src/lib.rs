//! A small CPU ray tracer built on the `irradiance-cache` crate's public API: the crate behind
//! `cargo run --release --example render`, its tests, and the time-vs-error harness.
//!
//! One concept per module:
//! * [`scene`]: triangles, materials, emitters, sky and motion; [`obj`]: OBJ/MTL in and out;
//!   [`mitsuba`]: a Mitsuba 0.5 XML subset;
//!   [`procedural`]: the named test scenes;
//! * [`bvh`]: obvhs CWBVH closest-hit and occlusion queries; [`ray`]: rays, hits and
//!   self-intersection-free spawning;
//! * [`camera`]: pinhole camera and projected pixel size; [`material`]: Lambertian +
//!   normalized Phong BSDF; [`light`]: emitter sampling; [`sampling`]: warps;
//! * [`integrator`]: `path` and `ic` shading and the cache's ray caster;
//!   [`render`]: the passes; [`image`]: EXR/PNG output and debug images.

pub mod bvh;
pub mod camera;
pub mod image;
pub mod integrator;
pub mod light;
pub mod material;
pub mod measure;
pub mod mitsuba;
pub mod obj;
pub mod procedural;
pub mod ray;
pub mod render;
pub mod sampling;
pub mod scene;
