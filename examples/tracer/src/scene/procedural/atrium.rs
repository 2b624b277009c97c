//! `atrium`: a hall with columns and arches.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, lamp};
use crate::camera::CameraPose;
use crate::material::Material;
use crate::scene::SceneData;

/// A 24 × 10 × 12 m hall with two rows of eight columns carrying arches, lit by a skylight
/// panel above an opening in the roof and two warm lamps on the end walls.
pub fn atrium() -> SceneData {
    let mut b = Builder::new("atrium");
    let stone = b.material(Material::diffuse("stone", Vec3::new(0.62, 0.58, 0.52)));
    let wall = b.material(Material::diffuse("plaster", Vec3::new(0.72, 0.68, 0.6)));
    let floor = b.material(Material::diffuse("floor", Vec3::new(0.45, 0.42, 0.38)));
    let sky = b.material(Material::emitter(
        "skylight",
        Vec3::splat(0.0),
        Vec3::new(4.5, 5.0, 6.0),
    ));
    let warm = lamp(&mut b, Vec3::new(12.0, 9.0, 5.5));
    let (length, height, width) = (24.0, 10.0, 12.0);
    // Floor and walls; the ceiling leaves an opening [2, 22] × [4.5, 7.5].
    b.plane(Vec3::ZERO, Vec3::new(length, 0.0, width), Vec3::Y, floor);
    b.plane(Vec3::ZERO, Vec3::new(0.0, height, width), Vec3::X, wall);
    b.plane(
        Vec3::new(length, 0.0, 0.0),
        Vec3::new(length, height, width),
        -Vec3::X,
        wall,
    );
    b.plane(Vec3::ZERO, Vec3::new(length, height, 0.0), Vec3::Z, wall);
    b.plane(
        Vec3::new(0.0, 0.0, width),
        Vec3::new(length, height, width),
        -Vec3::Z,
        wall,
    );
    let (ox0, ox1, oz0, oz1) = (2.0, 22.0, 4.5, 7.5);
    for (a, c) in [
        (Vec3::new(0.0, height, 0.0), Vec3::new(length, height, oz0)),
        (
            Vec3::new(0.0, height, oz1),
            Vec3::new(length, height, width),
        ),
        (Vec3::new(0.0, height, oz0), Vec3::new(ox0, height, oz1)),
        (Vec3::new(ox1, height, oz0), Vec3::new(length, height, oz1)),
    ] {
        b.plane(a, c, -Vec3::Y, wall);
    }
    // The opening's reveals (a 0.5 m deep well) and the skylight above them.
    let top = height + 0.5;
    b.plane(
        Vec3::new(ox0, height, oz0),
        Vec3::new(ox1, top, oz0),
        Vec3::Z,
        wall,
    );
    b.plane(
        Vec3::new(ox0, height, oz1),
        Vec3::new(ox1, top, oz1),
        -Vec3::Z,
        wall,
    );
    b.plane(
        Vec3::new(ox0, height, oz0),
        Vec3::new(ox0, top, oz1),
        Vec3::X,
        wall,
    );
    b.plane(
        Vec3::new(ox1, height, oz0),
        Vec3::new(ox1, top, oz1),
        -Vec3::X,
        wall,
    );
    b.plane(
        Vec3::new(ox0, top, oz0),
        Vec3::new(ox1, top, oz1),
        -Vec3::Y,
        sky,
    );
    // Lamps on the end walls.
    for (x, facing) in [(0.01, Vec3::X), (length - 0.01, -Vec3::X)] {
        b.rect(
            Vec3::new(x, 3.0, 0.5 * width),
            Vec3::Z * 1.2,
            Vec3::Y * 0.6,
            facing,
            warm,
        );
    }
    atrium_colonnades(&mut b, stone);
    let mut data = b.finish();
    data.camera = Some(CameraPose {
        eye: Vec3::new(0.8, 1.7, 6.0),
        target: Vec3::new(20.0, 4.0, 6.0),
        up: Vec3::Y,
        fov_degrees: 65.0,
    });
    data
}

/// The atrium's two rows of eight columns with bases and capitals, arches between them and
/// a beam on the arches.
fn atrium_colonnades(b: &mut Builder, stone: u32) {
    let (column_height, radius, spacing, first) = (6.0, 0.35, 2.7, 2.55);
    for z in [3.0, 9.0] {
        for i in 0..8 {
            let x = first + spacing * i as f32;
            b.cylinder(
                Vec3::new(x, 0.3, z),
                radius,
                column_height - 0.6,
                96,
                32,
                stone,
            );
            b.cuboid(Vec3::new(x, 0.15, z), Vec3::new(0.5, 0.15, 0.5), 0.0, stone);
            b.cuboid(
                Vec3::new(x, column_height - 0.15, z),
                Vec3::new(0.5, 0.15, 0.5),
                0.0,
                stone,
            );
            if i < 7 {
                b.arch(
                    Vec3::new(x + 0.5 * spacing, column_height, z),
                    spacing - 2.0 * radius,
                    0.35,
                    0.6,
                    48,
                    stone,
                );
            }
        }
        let beam_y = column_height + 0.5 * spacing - radius + 0.35;
        b.cuboid(
            Vec3::new(first + 3.5 * spacing, beam_y + 0.3, z),
            Vec3::new(3.5 * spacing + 0.5, 0.3, 0.35),
            0.0,
            stone,
        );
    }
}
