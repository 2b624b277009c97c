//! `glossy`: glossy floor and objects.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, lamp, room_camera, white};
use crate::material::Material;
use crate::scene::SceneData;

/// A glossy floor, a glossy sphere and a glossy box in a red/green room.
pub fn glossy() -> SceneData {
    let mut b = Builder::new("glossy");
    let w = white(&mut b);
    let red = b.material(Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)));
    let green = b.material(Material::diffuse("green", Vec3::new(0.14, 0.45, 0.091)));
    let floor = b.material(Material::glossy(
        "polished_floor",
        Vec3::new(0.3, 0.3, 0.33),
        Vec3::splat(0.35),
        150.0,
    ));
    let ball = b.material(Material::glossy(
        "blue_plastic",
        Vec3::new(0.1, 0.2, 0.5),
        Vec3::splat(0.4),
        60.0,
    ));
    let metal = b.material(Material::glossy(
        "brass",
        Vec3::new(0.05, 0.04, 0.02),
        Vec3::new(0.75, 0.6, 0.3),
        400.0,
    ));
    let light = lamp(&mut b, Vec3::new(16.0, 15.0, 13.0));
    b.room(
        Vec3::ZERO,
        Vec3::new(4.0, 3.0, 4.0),
        floor,
        w,
        [red, green, w, w],
    );
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    b.sphere(Vec3::new(1.2, 0.6, 2.6), 0.6, 64, 32, ball);
    b.cuboid(
        Vec3::new(2.8, 0.5, 2.9),
        Vec3::new(0.45, 0.5, 0.45),
        0.4,
        metal,
    );
    b.cuboid(
        Vec3::new(2.6, 0.25, 1.6),
        Vec3::new(0.25, 0.25, 0.25),
        -0.3,
        w,
    );
    let mut data = b.finish();
    data.camera = Some(room_camera(0.8));
    data
}
