//! `studio`: a painter's studio lit by the sky through tall mullioned windows.

use std::f32::consts::FRAC_PI_2;

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, facing_quad};
use crate::camera::CameraPose;
use crate::light::Sky;
use crate::material::Material;
use crate::scene::SceneData;

/// The room's inside: x ∈ [0, 6] m, y ∈ [0, 3] m, z ∈ [0, 8] m. The windows are in the
/// x = 0 wall.
pub const STUDIO_SIZE: Vec3 = Vec3::new(6.0, 3.0, 8.0);

/// Thickness of the window wall: the depth of the reveals and of the sills, m.
pub const STUDIO_WALL_DEPTH: f32 = 0.3;

/// Width of a mullion or transom (seen from the room), m.
pub const STUDIO_MULLION_WIDTH: f32 = 0.04;

/// Depth of a mullion or transom (across the wall), m.
const MULLION_DEPTH: f32 = 0.06;

/// Sill and head heights of the windows, m.
const SILL: f32 = 0.8;
const HEAD: f32 = 2.5;

/// Panes per window: columns × rows (so 2 mullions and 3 transoms).
const PANES: (u32, u32) = (3, 4);

/// One window opening in the x = 0 wall: z from `z0` to `z1`, y from `y0` to `y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowOpening {
    pub z0: f32,
    pub z1: f32,
    pub y0: f32,
    pub y1: f32,
}

impl WindowOpening {
    /// Whether the point (y, z) of the wall's plane lies in the opening.
    pub fn contains(&self, y: f32, z: f32) -> bool {
        (self.y0..=self.y1).contains(&y) && (self.z0..=self.z1).contains(&z)
    }
}

/// The studio's three window openings, 1.3 m wide, from the sill at 0.8 m to the head at
/// 2.5 m, centred at z = 1.8, 4 and 6.2 m.
pub fn studio_windows() -> [WindowOpening; 3] {
    [1.8, 4.0, 6.2].map(|z: f32| WindowOpening {
        z0: z - 0.65,
        z1: z + 0.65,
        y0: SILL,
        y1: HEAD,
    })
}

/// A painter's studio, 6 × 3 × 8 m, lit by the sky alone (no emitters, no sun) through
/// three tall windows in one wall, each divided by 4 cm mullions and transoms into 3 × 4
/// panes (no glass), in 30 cm deep reveals with a sill board inside. A stepped cove cornice
/// runs along the ceiling, a skirting board along the floor; a table, a cabinet, a bench
/// and a plinth with a block stand on a wooden floor; outside, a ground plane. The thin
/// frames and the cornice are where the direct sky light changes within a pixel or two
/// (issue 24). Every vertex carries its face normal.
pub fn studio() -> SceneData {
    let mut b = Builder::new("studio");
    b.flat_normals = true;
    let plaster = b.material(Material::diffuse("plaster", Vec3::new(0.74, 0.71, 0.66)));
    let ceiling = b.material(Material::diffuse("ceiling", Vec3::splat(0.8)));
    let floor = b.material(Material::diffuse("floor", Vec3::new(0.45, 0.32, 0.22)));
    let paint = b.material(Material::diffuse("frame", Vec3::splat(0.82)));
    let wood = b.material(Material::diffuse("furniture", Vec3::new(0.5, 0.38, 0.27)));
    let ground = b.material(Material::diffuse("ground", Vec3::new(0.3, 0.32, 0.25)));
    let s = STUDIO_SIZE;
    // Floor, ceiling and the three plain walls, facing in.
    b.plane(Vec3::ZERO, Vec3::new(s.x, 0.0, s.z), Vec3::Y, floor);
    b.plane(Vec3::new(0.0, s.y, 0.0), s, -Vec3::Y, ceiling);
    b.plane(Vec3::new(s.x, 0.0, 0.0), s, -Vec3::X, plaster);
    b.plane(Vec3::ZERO, Vec3::new(s.x, s.y, 0.0), Vec3::Z, plaster);
    b.plane(Vec3::new(0.0, 0.0, s.z), s, -Vec3::Z, plaster);
    let windows = studio_windows();
    // The window wall's inner and outer faces, pierced by the openings.
    window_wall(&mut b, 0.0, Vec3::X, &windows, plaster);
    window_wall(&mut b, -STUDIO_WALL_DEPTH, -Vec3::X, &windows, plaster);
    for w in &windows {
        reveals(&mut b, w, plaster);
        window_frame(&mut b, w, paint);
    }
    cornice(&mut b, paint);
    skirting(&mut b, paint);
    furniture(&mut b, wood);
    // The ground outside, at the floor's level.
    b.plane(
        Vec3::new(-60.0, 0.0, -50.0),
        Vec3::new(-STUDIO_WALL_DEPTH, 0.0, 58.0),
        Vec3::Y,
        ground,
    );
    let mut data = b.finish();
    // The courtyard's sky colour, three times as bright: the room sees it through
    // openings only.
    data.sky = Some(Sky::constant(Vec3::new(3.0, 3.15, 3.45)));
    data.camera = Some(CameraPose {
        eye: Vec3::new(5.4, 1.6, 7.5),
        target: Vec3::new(0.5, 1.45, 2.6),
        up: Vec3::Y,
        fov_degrees: 58.0,
    });
    data.resolution = Some((1280, 720));
    data
}

/// The plane x = `x` over the window wall (z ∈ [0, 8], y ∈ [0, 3]) facing `facing`, with the
/// `windows` cut out: a strip below the sills, one above the heads, and the piers between.
fn window_wall(b: &mut Builder, x: f32, facing: Vec3, windows: &[WindowOpening], m: u32) {
    let s = STUDIO_SIZE;
    let at = |y: f32, z: f32| Vec3::new(x, y, z);
    b.plane(at(0.0, 0.0), at(SILL, s.z), facing, m);
    b.plane(at(HEAD, 0.0), at(s.y, s.z), facing, m);
    let mut z = 0.0;
    for w in windows {
        b.plane(at(SILL, z), at(HEAD, w.z0), facing, m);
        z = w.z1;
    }
    b.plane(at(SILL, z), at(HEAD, s.z), facing, m);
}

/// The four sides of an opening through the wall: the sill, the head and the jambs.
fn reveals(b: &mut Builder, w: &WindowOpening, m: u32) {
    let d = -STUDIO_WALL_DEPTH;
    b.plane(
        Vec3::new(d, w.y0, w.z0),
        Vec3::new(0.0, w.y0, w.z1),
        Vec3::Y,
        m,
    );
    b.plane(
        Vec3::new(d, w.y1, w.z0),
        Vec3::new(0.0, w.y1, w.z1),
        -Vec3::Y,
        m,
    );
    b.plane(
        Vec3::new(d, w.y0, w.z0),
        Vec3::new(0.0, w.y1, w.z0),
        Vec3::Z,
        m,
    );
    b.plane(
        Vec3::new(d, w.y0, w.z1),
        Vec3::new(0.0, w.y1, w.z1),
        -Vec3::Z,
        m,
    );
}

/// An axis-aligned box between two corners.
fn block(b: &mut Builder, min: Vec3, max: Vec3, m: u32) {
    b.cuboid(0.5 * (min + max), 0.5 * (max - min), 0.0, m);
}

/// The frame in the middle of the reveal (a 4 cm border, mullions and transoms dividing
/// the opening into [`PANES`]) and the sill board inside, 4 cm thick, reaching 12 cm into
/// the room and 10 cm past the jambs.
fn window_frame(b: &mut Builder, w: &WindowOpening, m: u32) {
    let (t, x0, x1) = (
        STUDIO_MULLION_WIDTH,
        -0.5 * (STUDIO_WALL_DEPTH + MULLION_DEPTH),
        -0.5 * (STUDIO_WALL_DEPTH - MULLION_DEPTH),
    );
    // The border, just inside the opening.
    block(
        b,
        Vec3::new(x0, w.y0, w.z0),
        Vec3::new(x1, w.y0 + t, w.z1),
        m,
    );
    block(
        b,
        Vec3::new(x0, w.y1 - t, w.z0),
        Vec3::new(x1, w.y1, w.z1),
        m,
    );
    block(
        b,
        Vec3::new(x0, w.y0, w.z0),
        Vec3::new(x1, w.y1, w.z0 + t),
        m,
    );
    block(
        b,
        Vec3::new(x0, w.y0, w.z1 - t),
        Vec3::new(x1, w.y1, w.z1),
        m,
    );
    // Mullions and transoms, centred on the pane boundaries.
    let (columns, rows) = PANES;
    for i in 1..columns {
        let z = w.z0 + (w.z1 - w.z0) * i as f32 / columns as f32;
        block(
            b,
            Vec3::new(x0, w.y0, z - 0.5 * t),
            Vec3::new(x1, w.y1, z + 0.5 * t),
            m,
        );
    }
    for j in 1..rows {
        let y = w.y0 + (w.y1 - w.y0) * j as f32 / rows as f32;
        block(
            b,
            Vec3::new(x0, y - 0.5 * t, w.z0),
            Vec3::new(x1, y + 0.5 * t, w.z1),
            m,
        );
    }
    block(
        b,
        Vec3::new(0.0, w.y0 - 0.04, w.z0 - 0.1),
        Vec3::new(0.12, w.y0, w.z1 + 0.1),
        m,
    );
}

/// The cornice's profile, (distance from the wall, distance below the ceiling) in metres,
/// from the wall to the ceiling: a fillet, a quarter-round cove of 12 cm, a fillet.
fn cornice_profile() -> Vec<(f32, f32)> {
    let mut p = vec![(0.0, 0.2), (0.03, 0.2), (0.03, 0.16)];
    let (centre, r, steps) = ((0.16, 0.16), 0.13, 8);
    // The cove: concave towards the room, from below (0.03, 0.16) to (0.16, 0.03).
    for k in 1..steps {
        let a = FRAC_PI_2 * k as f32 / steps as f32;
        p.push((centre.0 - r * a.cos(), centre.1 - r * a.sin()));
    }
    p.extend([(0.16, 0.03), (0.2, 0.03), (0.2, 0.0)]);
    p
}

/// The cornice along all four walls: [`cornice_profile`] swept along each, the runs
/// crossing at the corners.
fn cornice(b: &mut Builder, m: u32) {
    let s = STUDIO_SIZE;
    let profile = cornice_profile();
    // (a point on the wall at the ceiling, the direction along it, the wall's inward normal,
    // its length).
    let walls = [
        (Vec3::new(0.0, s.y, 0.0), Vec3::Z, Vec3::X, s.z),
        (Vec3::new(s.x, s.y, 0.0), Vec3::Z, -Vec3::X, s.z),
        (Vec3::new(0.0, s.y, 0.0), Vec3::X, Vec3::Z, s.x),
        (Vec3::new(0.0, s.y, s.z), Vec3::X, -Vec3::Z, s.x),
    ];
    for (origin, along, inward, length) in walls {
        let point = |(d, h): (f32, f32), u: f32| origin + inward * d - Vec3::Y * h + along * u;
        for pair in profile.windows(2) {
            let (p, q) = (pair[0], pair[1]);
            // Each strip faces the room: the profile segment's normal turned away from the
            // corner, (−Δh, Δd) in the (inward, down) plane.
            let facing = inward * (p.1 - q.1) - Vec3::Y * (q.0 - p.0);
            facing_quad(
                b,
                [
                    point(p, 0.0),
                    point(p, length),
                    point(q, length),
                    point(q, 0.0),
                ],
                facing,
                m,
            );
        }
    }
}

/// A skirting board, 12 cm high and 2 cm deep, along the three plain walls and the window
/// wall.
fn skirting(b: &mut Builder, m: u32) {
    let s = STUDIO_SIZE;
    let (h, d) = (0.12, 0.02);
    block(b, Vec3::ZERO, Vec3::new(d, h, s.z), m);
    block(b, Vec3::new(s.x - d, 0.0, 0.0), Vec3::new(s.x, h, s.z), m);
    block(b, Vec3::ZERO, Vec3::new(s.x, h, d), m);
    block(b, Vec3::new(0.0, 0.0, s.z - d), Vec3::new(s.x, h, s.z), m);
}

/// A table on four legs near the windows, a tall cabinet against the back wall, a low
/// bench, and a plinth with a block on it.
fn furniture(b: &mut Builder, m: u32) {
    let (t0, t1) = (Vec3::new(1.2, 0.72, 2.8), Vec3::new(2.1, 0.76, 4.6));
    block(b, t0, t1, m);
    let (x1, z1) = (t1.x - 0.05, t1.z - 0.05);
    for (x, z) in [(t0.x, t0.z), (x1, t0.z), (t0.x, z1), (x1, z1)] {
        block(
            b,
            Vec3::new(x, 0.0, z),
            Vec3::new(x + 0.05, 0.72, z + 0.05),
            m,
        );
    }
    block(b, Vec3::new(5.4, 0.0, 1.0), Vec3::new(5.95, 2.0, 2.4), m);
    block(b, Vec3::new(3.0, 0.0, 6.6), Vec3::new(4.6, 0.45, 7.0), m);
    block(b, Vec3::new(3.4, 0.0, 3.2), Vec3::new(3.9, 0.9, 3.7), m);
    b.cuboid(Vec3::new(3.65, 1.05, 3.45), Vec3::splat(0.15), 0.4, m);
}
