//! `thin`: small geometry.

use irradiance_cache::glam::{Quat, Vec3};

use super::builder::{Builder, lamp, room_camera, white};
use crate::material::Material;
use crate::scene::SceneData;

/// Small geometry: thin posts, a cornice, a table on thin legs.
pub fn thin() -> SceneData {
    let mut b = Builder::new("thin");
    let w = white(&mut b);
    let blue = b.material(Material::diffuse("blue", Vec3::new(0.2, 0.3, 0.6)));
    let wood = b.material(Material::diffuse("wood", Vec3::new(0.55, 0.38, 0.24)));
    let light = lamp(&mut b, Vec3::new(16.0, 15.0, 13.0));
    b.room(Vec3::ZERO, Vec3::new(4.0, 3.0, 4.0), w, w, [blue, w, w, w]);
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    // Seven posts, 2.5 cm square, 2.2 m tall.
    for i in 0..7 {
        let x = 0.8 + 0.4 * i as f32;
        b.cuboid(
            Vec3::new(x, 1.1, 2.6),
            Vec3::new(0.0125, 1.1, 0.0125),
            0.3 * i as f32,
            wood,
        );
    }
    // A cornice around three walls: 6 cm tall, 12 cm deep, 30 cm below the ceiling.
    b.cuboid(
        Vec3::new(2.0, 2.7, 3.94),
        Vec3::new(2.0, 0.03, 0.06),
        0.0,
        w,
    );
    b.cuboid(
        Vec3::new(0.06, 2.7, 2.0),
        Vec3::new(0.06, 0.03, 2.0),
        0.0,
        w,
    );
    b.cuboid(
        Vec3::new(3.94, 2.7, 2.0),
        Vec3::new(0.06, 0.03, 2.0),
        0.0,
        w,
    );
    // A table: a 3 cm top on 3 cm legs.
    let top = Vec3::new(1.1, 0.75, 3.3);
    b.cuboid(top, Vec3::new(0.6, 0.015, 0.35), 0.2, wood);
    let r = Quat::from_rotation_y(0.2);
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let leg = top + r * Vec3::new(0.55 * sx, 0.0, 0.3 * sz);
        b.cuboid(
            Vec3::new(leg.x, 0.3675, leg.z),
            Vec3::new(0.015, 0.3675, 0.015),
            0.2,
            wood,
        );
    }
    let mut data = b.finish();
    data.camera = Some(room_camera(1.2));
    data
}
