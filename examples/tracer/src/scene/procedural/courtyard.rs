//! `courtyard`: an arcaded cloister under an open sky.

use std::f32::consts::PI;

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, facing_quad, facing_triangle};
use crate::camera::CameraPose;
use crate::light::Sky;
use crate::material::Material;
use crate::scene::SceneData;

/// A wall on the vertical plane through `origin` spanned by the unit `along` and y, from
/// u = 0 to `length` and y = 0 to `height`, facing `facing`, with rectangular `doors`
/// (centre u, width, height) cut from its foot. Each door opens into a closed corridor
/// `depth` deep behind the wall (against `facing`): dark openings lit only from the front.
#[allow(clippy::too_many_arguments)]
fn wall_with_doors(
    b: &mut Builder,
    origin: Vec3,
    along: Vec3,
    length: f32,
    height: f32,
    facing: Vec3,
    doors: &[(f32, f32, f32)],
    depth: f32,
    wall: u32,
    corridor: u32,
) {
    let p = |u: f32, y: f32| origin + along * u + Vec3::Y * y;
    let mut u = 0.0;
    for &(centre, width, door_height) in doors {
        let (u0, u1) = (centre - 0.5 * width, centre + 0.5 * width);
        facing_quad(
            b,
            [p(u, 0.0), p(u0, 0.0), p(u0, height), p(u, height)],
            facing,
            wall,
        );
        facing_quad(
            b,
            [
                p(u0, door_height),
                p(u1, door_height),
                p(u1, height),
                p(u0, height),
            ],
            facing,
            wall,
        );
        // The corridor: floor, ceiling, sides and end, facing inwards.
        let back = -facing * depth;
        let q = |u: f32, y: f32, d: f32| p(u, y) + back * d;
        for (quad, n) in [
            (
                [
                    q(u0, 0.0, 0.0),
                    q(u1, 0.0, 0.0),
                    q(u1, 0.0, 1.0),
                    q(u0, 0.0, 1.0),
                ],
                Vec3::Y,
            ),
            (
                [
                    q(u0, door_height, 0.0),
                    q(u1, door_height, 0.0),
                    q(u1, door_height, 1.0),
                    q(u0, door_height, 1.0),
                ],
                -Vec3::Y,
            ),
            (
                [
                    q(u0, 0.0, 0.0),
                    q(u0, door_height, 0.0),
                    q(u0, door_height, 1.0),
                    q(u0, 0.0, 1.0),
                ],
                along,
            ),
            (
                [
                    q(u1, 0.0, 0.0),
                    q(u1, door_height, 0.0),
                    q(u1, door_height, 1.0),
                    q(u1, 0.0, 1.0),
                ],
                -along,
            ),
            (
                [
                    q(u0, 0.0, 1.0),
                    q(u1, 0.0, 1.0),
                    q(u1, door_height, 1.0),
                    q(u0, door_height, 1.0),
                ],
                facing,
            ),
        ] {
            facing_quad(b, quad, n, corridor);
        }
        u = u1;
    }
    facing_quad(
        b,
        [p(u, 0.0), p(length, 0.0), p(length, height), p(u, height)],
        facing,
        wall,
    );
}

/// One arcade: `bays` semicircular arches of `spacing` between column centres, from
/// `start` along the unit `along`, springing at `spring` height, with the spandrel wall
/// above them up to `top` and a solid wall from `top` to `parapet`; `depth` thick. Columns
/// (smooth cylinders on square bases, under square capitals) stand at every bay end.
#[allow(clippy::too_many_arguments)]
fn arcade(
    b: &mut Builder,
    start: Vec3,
    along: Vec3,
    bays: u32,
    spacing: f32,
    spring: f32,
    top: f32,
    parapet: f32,
    depth: f32,
    column_radius: f32,
    material: u32,
) {
    let across = along.cross(Vec3::Y).normalize();
    let segments = 48;
    let (r0, r1) = (0.5 * spacing - column_radius, 0.5 * spacing);
    arcade_columns(
        b,
        start,
        along,
        spacing,
        bays,
        spring,
        column_radius,
        material,
    );
    let half = across * (0.5 * depth);
    for i in 0..bays {
        let centre = start + along * (spacing * (i as f32 + 0.5)) + Vec3::Y * spring;
        let dir = |k: u32| {
            let a = PI * k as f32 / segments as f32;
            along * a.cos() + Vec3::Y * a.sin()
        };
        // Where the ray from the centre along `d` leaves the bay rectangle, and on which edge
        // (0: the far side, 1: the top, 2: the near side).
        let boundary = |d: Vec3| -> (Vec3, u32) {
            let (cu, cy) = (d.dot(along), d.y);
            let side = if cu.abs() > 1e-6 {
                r1 / cu.abs()
            } else {
                f32::MAX
            };
            let up = if cy > 1e-6 {
                (top - spring) / cy
            } else {
                f32::MAX
            };
            let edge = if up < side {
                1
            } else if cu > 0.0 {
                0
            } else {
                2
            };
            (centre + d * side.min(up), edge)
        };
        for k in 0..segments {
            let (d0, d1) = (dir(k), dir(k + 1));
            let (i0, i1) = (centre + d0 * r0, centre + d1 * r0);
            let (o0, o1) = (centre + d0 * r1, centre + d1 * r1);
            // The intrados, smooth, facing the arch's centre.
            let soffit = [i0 - half, i1 - half, i1 + half, i0 + half];
            let ns = [-d0, -d1, -d1, -d0];
            facing_triangle(
                b,
                [soffit[0], soffit[1], soffit[2]],
                Some([ns[0], ns[1], ns[2]]),
                -(d0 + d1),
                material,
            );
            facing_triangle(
                b,
                [soffit[0], soffit[2], soffit[3]],
                Some([ns[0], ns[2], ns[3]]),
                -(d0 + d1),
                material,
            );
            // Both faces: the arch ring and the spandrel above it.
            let ((b0, e0), (b1, e1)) = (boundary(d0), boundary(d1));
            for side in [-1.0, 1.0] {
                let (s, n) = (half * side, across * side);
                facing_quad(b, [i0 + s, o0 + s, o1 + s, i1 + s], n, material);
                facing_quad(b, [o0 + s, b0 + s, b1 + s, o1 + s], n, material);
                if e0 != e1 {
                    let corner = centre
                        + along * (if e0 == 0 { r1 } else { -r1 })
                        + Vec3::Y * (top - spring);
                    facing_triangle(b, [b0 + s, corner + s, b1 + s], None, n, material);
                }
            }
        }
    }
    // The wall above: from `top` to `parapet`, the whole length and its top.
    let length = spacing * bays as f32;
    let wall_centre = start + along * (0.5 * length) + Vec3::Y * (0.5 * (top + parapet));
    let half_size = (along * (0.5 * length + 0.45)).abs()
        + (across * (0.5 * depth)).abs()
        + Vec3::Y * (0.5 * (parapet - top));
    b.cuboid(wall_centre, half_size, 0.0, material);
}

/// The columns of an [`arcade`], at `start` + i · `spacing` · `along` for i = 0..=`bays`:
/// smooth cylinders up to `spring` on square bases, under square capitals.
#[allow(clippy::too_many_arguments)]
fn arcade_columns(
    b: &mut Builder,
    start: Vec3,
    along: Vec3,
    spacing: f32,
    bays: u32,
    spring: f32,
    column_radius: f32,
    material: u32,
) {
    for i in 0..=bays {
        let c = start + along * (spacing * i as f32);
        b.cylinder(
            c + Vec3::Y * 0.3,
            column_radius,
            spring - 0.6,
            48,
            16,
            material,
        );
        b.cuboid(
            c + Vec3::Y * 0.15,
            Vec3::new(0.45, 0.15, 0.45),
            0.0,
            material,
        );
        b.cuboid(
            c + Vec3::Y * (spring - 0.15),
            Vec3::new(0.42, 0.15, 0.42),
            0.0,
            material,
        );
    }
}

/// An arcaded cloister under an open sky: a 20 × 12 m court, open above, with arcades of
/// smooth columns and semicircular arches on all four sides, 3.5 m deep walkways behind
/// them under a flat roof, and outer walls pierced by doorways into dark corridors (6–10 m
/// deep, lit only through their doors). Every vertex carries a `vn` normal: smooth on the
/// columns and the arches' soffits, the face normal elsewhere. Sky only (no emitters, no
/// sun): every light path enters through the open court. About 60k triangles.
pub fn courtyard() -> SceneData {
    let mut b = Builder::new("courtyard");
    b.flat_normals = true;
    let stone = b.material(Material::diffuse("stone", Vec3::new(0.62, 0.58, 0.52)));
    let plaster = b.material(Material::diffuse("plaster", Vec3::new(0.7, 0.66, 0.58)));
    let floor = b.material(Material::diffuse("paving", Vec3::new(0.42, 0.4, 0.36)));
    let dark = b.material(Material::diffuse("corridor", Vec3::new(0.5, 0.47, 0.42)));
    let (court_x, court_z, walk) = (20.0, 12.0, 3.5);
    let (spring, top, roof, parapet) = (3.5, 5.6, 6.0, 7.0);
    let (x0, x1, z0, z1) = (-walk, court_x + walk, -walk, court_z + walk);
    // Paving under court and walkways; the walkways' roof (two-sided: its top is lit by the
    // sky, its underside by the court).
    b.plane(
        Vec3::new(x0, 0.0, z0),
        Vec3::new(x1, 0.0, z1),
        Vec3::Y,
        floor,
    );
    for (a, c) in [
        (Vec3::new(x0, roof, z0), Vec3::new(x1, roof, -0.3)),
        (Vec3::new(x0, roof, court_z + 0.3), Vec3::new(x1, roof, z1)),
        (
            Vec3::new(x0, roof, -0.3),
            Vec3::new(-0.3, roof, court_z + 0.3),
        ),
        (
            Vec3::new(court_x + 0.3, roof, -0.3),
            Vec3::new(x1, roof, court_z + 0.3),
        ),
    ] {
        b.plane(a, c, -Vec3::Y, plaster);
    }
    // Arcades: 8 bays of 2.5 m on the long sides, 5 of 2.4 m on the short ones.
    for z in [0.0, court_z] {
        arcade(
            &mut b,
            Vec3::new(0.0, 0.0, z),
            Vec3::X,
            8,
            2.5,
            spring,
            top,
            parapet,
            0.6,
            0.3,
            stone,
        );
    }
    for x in [0.0, court_x] {
        arcade(
            &mut b,
            Vec3::new(x, 0.0, 0.0),
            Vec3::Z,
            5,
            2.4,
            spring,
            top,
            parapet,
            0.6,
            0.3,
            stone,
        );
    }
    courtyard_outer_walls(&mut b, [x0, x1, z0, z1], parapet, plaster, dark);
    let mut data = b.finish();
    data.sky = Some(Sky::constant(Vec3::new(1.0, 1.05, 1.15)));
    // In the south walkway, looking down it towards the far corner.
    data.camera = Some(CameraPose {
        eye: Vec3::new(-2.6, 1.6, -1.8),
        target: Vec3::new(22.0, 2.0, 1.5),
        up: Vec3::Y,
        fov_degrees: 60.0,
    });
    data
}

/// The courtyard's outer walls around \[x0, x1\] × \[z0, z1\], `h` high, with doorways into
/// dark corridors.
fn courtyard_outer_walls(
    b: &mut Builder,
    [x0, x1, z0, z1]: [f32; 4],
    h: f32,
    plaster: u32,
    dark: u32,
) {
    let side_doors = [(6.5, 1.2, 2.6), (13.5, 1.2, 2.6), (20.5, 1.2, 2.6)];
    wall_with_doors(
        b,
        Vec3::new(x0, 0.0, z0),
        Vec3::X,
        x1 - x0,
        h,
        Vec3::Z,
        &side_doors,
        6.0,
        plaster,
        dark,
    );
    wall_with_doors(
        b,
        Vec3::new(x0, 0.0, z1),
        Vec3::X,
        x1 - x0,
        h,
        -Vec3::Z,
        &side_doors,
        6.0,
        plaster,
        dark,
    );
    wall_with_doors(
        b,
        Vec3::new(x0, 0.0, z0),
        Vec3::Z,
        z1 - z0,
        h,
        Vec3::X,
        &[(9.5, 1.6, 3.0)],
        8.0,
        plaster,
        dark,
    );
    wall_with_doors(
        b,
        Vec3::new(x1, 0.0, z0),
        Vec3::Z,
        z1 - z0,
        h,
        -Vec3::X,
        &[(9.5, 2.0, 4.0)],
        10.0,
        plaster,
        dark,
    );
}
