//! `cracks`: walls with gaps.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, lamp, white};
use crate::camera::CameraPose;
use crate::light::{Sky, Sun};
use crate::material::Material;
use crate::scene::SceneData;

/// A room whose floor, walls and ceiling are separate polygons with 2 cm gaps, standing on
/// a large ground in the sun: sunlight and skylight leak in through the cracks.
pub fn cracks() -> SceneData {
    let mut b = Builder::new("cracks");
    let w = white(&mut b);
    let floor = b.material(Material::diffuse("floor", Vec3::new(0.6, 0.5, 0.4)));
    let light = lamp(&mut b, Vec3::new(6.0, 5.6, 5.0));
    let (size, height, gap) = (4.0, 2.8, 0.02);
    // Ground, continuous inside and out.
    b.plane(
        Vec3::new(-30.0, 0.0, -30.0),
        Vec3::new(34.0, 0.0, 34.0),
        Vec3::Y,
        floor,
    );
    // Walls stop `gap` short of the ground, the ceiling and each other.
    let (lo, hi) = (gap, height - gap);
    let (a, z) = (gap, size - gap);
    b.plane(Vec3::new(0.0, lo, a), Vec3::new(0.0, hi, z), Vec3::X, w);
    b.plane(Vec3::new(size, lo, a), Vec3::new(size, hi, z), -Vec3::X, w);
    b.plane(Vec3::new(a, lo, 0.0), Vec3::new(z, hi, 0.0), Vec3::Z, w);
    b.plane(Vec3::new(a, lo, size), Vec3::new(z, hi, size), -Vec3::Z, w);
    // A ceiling slab overhanging the walls.
    b.plane(
        Vec3::new(-0.3, height, -0.3),
        Vec3::new(size + 0.3, height, size + 0.3),
        -Vec3::Y,
        w,
    );
    b.ceiling_light(
        Vec3::new(2.0, height - 0.001, 2.0),
        Vec3::new(0.8, 0.0, 0.8),
        light,
    );
    b.cuboid(Vec3::new(2.6, 0.4, 2.6), Vec3::new(0.4, 0.4, 0.4), 0.5, w);
    let mut data = b.finish();
    data.sky = Some(Sky {
        radiance: Vec3::new(0.45, 0.6, 0.9),
        sun: Some(Sun::with_irradiance(
            Vec3::new(1.0, 0.55, -0.35),
            Vec3::new(9.0, 8.0, 6.5),
            0.5,
        )),
    });
    data.camera = Some(CameraPose {
        eye: Vec3::new(0.5, 1.4, 0.5),
        target: Vec3::new(3.6, 0.6, 3.0),
        up: Vec3::Y,
        fov_degrees: 70.0,
    });
    data
}
