//! Procedural test scenes, each built to exercise one difficulty of irradiance caching.
//!
//! | name | what it stresses |
//! |---|---|
//! | `cornell` | the reference: the measured Cornell box (`examples/scenes/cornell-box.obj`) |
//! | `thin` | small geometry (thin posts, a cornice, table legs): short ray lengths, dense records |
//! | `cracks` | walls as separate polygons with small gaps: sun and sky leak through them |
//! | `corner` | a narrow wedge and inner corners: gradients explode and records clump |
//! | `glossy` | a glossy floor and glossy objects: diffuse-only records, glossy path tracing |
//! | `motion` | a box moving over the shutter: reprojected lookups, motion blur |
//! | `atrium` | a hall with columns and arches (> 50k triangles) lit through a roof opening |
//! | `smooth` | coarse meshes with vertex normals (sphere, torus, arch) in a sky-lit room |
//! | `veach-ajar` | Bitterli's Mitsuba scene (`examples/scenes/veach-ajar/`): a room lit through a door left ajar |
//! | `veach-ajar-glossy` | the same with its metals (floor, hinges, handle) as Phong lobes |
//! | `courtyard` | an arcaded cloister (> 50k triangles, smooth `vn` normals everywhere) under an open sky |
//! | `courtyard-smooth` | the same with every vertex normal averaged over the faces around it, hard edges too |
//!
//! Units are metres (the Cornell box keeps its millimetres), y is up.

use std::f32::consts::{PI, TAU};
use std::path::Path;

use irradiance_cache::glam::{Quat, Vec3};

use crate::camera::CameraPose;
use crate::light::{Sky, Sun};
use crate::material::Material;
use crate::scene::mitsuba::{APPROXIMATED, Conductors, load_mitsuba};
use crate::scene::obj::load_obj;
use crate::scene::{Motion, SceneData, Triangle};

/// The names accepted by [`procedural_scene`].
pub const SCENE_NAMES: [&str; 12] = [
    "cornell",
    "thin",
    "cracks",
    "corner",
    "glossy",
    "motion",
    "atrium",
    "veach-ajar",
    "veach-ajar-glossy",
    "courtyard",
    "courtyard-smooth",
    "smooth",
];

/// The directory of the scene files shipped with the examples (`examples/scenes/`).
pub fn scenes_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes"))
}

/// The scene called `name`, or `None` for an unknown name.
///
/// # Errors
/// Only the scenes read from `examples/scenes/` (`cornell`, `veach-ajar`) can fail, if
/// their files cannot be loaded.
pub fn procedural_scene(name: &str) -> Option<Result<SceneData, String>> {
    Some(match name {
        "cornell" => cornell(),
        "thin" => Ok(thin()),
        "cracks" => Ok(cracks()),
        "corner" => Ok(corner()),
        "glossy" => Ok(glossy()),
        "motion" => Ok(motion()),
        "atrium" => Ok(atrium()),
        "smooth" => Ok(smooth()),
        "veach-ajar" => veach_ajar(Conductors::Diffuse),
        "veach-ajar-glossy" => veach_ajar(Conductors::Glossy),
        "courtyard" => Ok(courtyard()),
        "courtyard-smooth" => Ok(smoothed(courtyard(), "courtyard-smooth")),
        _ => return None,
    })
}

/// The camera of the Cornell data: (278, 273, −800) looking along +z, 39.3° field of view
/// (35 mm lens, 25 mm film: 2 atan(12.5/35)).
pub const CORNELL_CAMERA: CameraPose = CameraPose {
    eye: Vec3::new(278.0, 273.0, -800.0),
    target: Vec3::new(278.0, 273.0, 0.0),
    up: Vec3::Y,
    fov_degrees: 39.3077,
};

/// The measured Cornell box, from the OBJ shipped with the examples.
pub fn cornell() -> Result<SceneData, String> {
    let path = scenes_dir().join("cornell-box.obj");
    let (mut data, warnings) = load_obj(&path)?;
    if let Some(w) = warnings.first() {
        return Err(w.clone());
    }
    data.name = "cornell".into();
    data.camera = Some(CORNELL_CAMERA);
    Ok(data)
}

/// Veach Ajar (Bitterli's Mitsuba 0.5 version, CC0), read from
/// `examples/scenes/veach-ajar/scene.xml` with its own camera and 16:9 film. Warnings are
/// errors: the shipped copy loads cleanly (the loader's [`APPROXIMATED`] note aside, which
/// the scene's README documents).
pub fn veach_ajar(conductors: Conductors) -> Result<SceneData, String> {
    let path = scenes_dir().join("veach-ajar/scene.xml");
    let (mut data, warnings) = load_mitsuba(&path, conductors)?;
    if let Some(w) = warnings.iter().find(|w| !w.starts_with(APPROXIMATED)) {
        return Err(w.clone());
    }
    data.name = match conductors {
        Conductors::Diffuse => "veach-ajar",
        Conductors::Glossy => "veach-ajar-glossy",
    }
    .into();
    Ok(data)
}

/// Accumulates triangles and materials.
struct Builder {
    data: SceneData,
    /// New triangles are flagged moving.
    moving: bool,
    /// Flat triangles get their face normal as vertex normals (so an export writes `vn`
    /// for every vertex, as modelling tools do).
    flat_normals: bool,
}

impl Builder {
    fn new(name: &str) -> Self {
        Self {
            data: SceneData {
                name: name.into(),
                ..SceneData::default()
            },
            moving: false,
            flat_normals: false,
        }
    }

    fn material(&mut self, m: Material) -> u32 {
        self.data.materials.push(m);
        self.data.materials.len() as u32 - 1
    }

    fn triangle(&mut self, vertices: [Vec3; 3], normals: Option<[Vec3; 3]>, material: u32) {
        let v = &vertices;
        let normals = normals.or_else(|| {
            let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
            (self.flat_normals && n != Vec3::ZERO).then_some([n; 3])
        });
        self.data.triangles.push(Triangle {
            vertices,
            normals,
            uvs: None,
            material,
            moving: self.moving,
        });
    }

    /// A planar quad a-b-c-d, counter-clockwise seen from its front.
    fn quad(&mut self, q: [Vec3; 4], material: u32) {
        self.triangle([q[0], q[1], q[2]], None, material);
        self.triangle([q[0], q[2], q[3]], None, material);
    }

    /// The rectangle `center` ± `u` ± `v` with its front towards `facing`.
    fn rect(&mut self, center: Vec3, u: Vec3, v: Vec3, facing: Vec3, material: u32) {
        let (u, v) = if u.cross(v).dot(facing) >= 0.0 {
            (u, v)
        } else {
            (v, u)
        };
        self.quad(
            [
                center - u - v,
                center + u - v,
                center + u + v,
                center - u + v,
            ],
            material,
        );
    }

    /// An axis-aligned rectangle between two corners on a plane of constant x, y or z,
    /// facing `facing` (one of ±X, ±Y, ±Z).
    fn plane(&mut self, a: Vec3, b: Vec3, facing: Vec3, material: u32) {
        let center = 0.5 * (a + b);
        let half = 0.5 * (b - a);
        let axis = facing.abs();
        let (u, v) = if axis.x > 0.5 {
            (Vec3::new(0.0, half.y, 0.0), Vec3::new(0.0, 0.0, half.z))
        } else if axis.y > 0.5 {
            (Vec3::new(half.x, 0.0, 0.0), Vec3::new(0.0, 0.0, half.z))
        } else {
            (Vec3::new(half.x, 0.0, 0.0), Vec3::new(0.0, half.y, 0.0))
        };
        self.rect(center, u, v, facing, material);
    }

    /// A box of half extents `half` around `center`, turned by `yaw` radians about y, faces
    /// outwards.
    fn cuboid(&mut self, center: Vec3, half: Vec3, yaw: f32, material: u32) {
        let r = Quat::from_rotation_y(yaw);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for sign in [-1.0, 1.0] {
                let n = axis * sign;
                let (u, v) = if axis == Vec3::X {
                    (Vec3::Y * half.y, Vec3::Z * half.z)
                } else if axis == Vec3::Y {
                    (Vec3::X * half.x, Vec3::Z * half.z)
                } else {
                    (Vec3::X * half.x, Vec3::Y * half.y)
                };
                self.rect(center + r * (n * half), r * u, r * v, r * n, material);
            }
        }
    }

    /// The inside of the box `min`–`max`: floor, ceiling and four walls facing inwards.
    /// `walls` are the materials of the −x, +x, −z and +z walls.
    fn room(&mut self, min: Vec3, max: Vec3, floor: u32, ceiling: u32, walls: [u32; 4]) {
        let (a, b) = (min, max);
        self.plane(a, Vec3::new(b.x, a.y, b.z), Vec3::Y, floor);
        self.plane(Vec3::new(a.x, b.y, a.z), b, -Vec3::Y, ceiling);
        self.plane(a, Vec3::new(a.x, b.y, b.z), Vec3::X, walls[0]);
        self.plane(Vec3::new(b.x, a.y, a.z), b, -Vec3::X, walls[1]);
        self.plane(a, Vec3::new(b.x, b.y, a.z), Vec3::Z, walls[2]);
        self.plane(Vec3::new(a.x, a.y, b.z), b, -Vec3::Z, walls[3]);
    }

    /// A ceiling light: a `size.x` × `size.z` panel facing down at height `y`.
    fn ceiling_light(&mut self, center: Vec3, size: Vec3, material: u32) {
        self.rect(
            center,
            Vec3::X * (0.5 * size.x),
            Vec3::Z * (0.5 * size.z),
            -Vec3::Y,
            material,
        );
    }

    /// A vertical cylinder with smooth sides and flat caps.
    fn cylinder(
        &mut self,
        base: Vec3,
        radius: f32,
        height: f32,
        segments: u32,
        rings: u32,
        material: u32,
    ) {
        let at = |k: u32| {
            let (s, c) = (TAU * k as f32 / segments as f32).sin_cos();
            Vec3::new(c, 0.0, s)
        };
        for k in 0..segments {
            let (n0, n1) = (at(k), at(k + 1));
            for j in 0..rings {
                let y0 = base.y + height * j as f32 / rings as f32;
                let y1 = base.y + height * (j + 1) as f32 / rings as f32;
                let p = |n: Vec3, y: f32| Vec3::new(base.x, y, base.z) + n * radius;
                let (a, b, c, d) = (p(n0, y0), p(n1, y0), p(n1, y1), p(n0, y1));
                // Outward-facing: counter-clockwise seen from outside.
                self.triangle([a, c, b], Some([n0, n1, n1]), material);
                self.triangle([a, d, c], Some([n0, n0, n1]), material);
            }
            let top = base + Vec3::Y * height;
            self.triangle([top, top + n1 * radius, top + n0 * radius], None, material);
            self.triangle(
                [base, base + n0 * radius, base + n1 * radius],
                None,
                material,
            );
        }
    }

    /// A UV sphere with smooth normals.
    fn sphere(&mut self, center: Vec3, radius: f32, segments: u32, rings: u32, material: u32) {
        let n = |j: u32, k: u32| {
            let theta = PI * j as f32 / rings as f32;
            let phi = TAU * k as f32 / segments as f32;
            Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            )
        };
        for j in 0..rings {
            for k in 0..segments {
                let (a, b, c, d) = (n(j, k), n(j + 1, k), n(j + 1, k + 1), n(j, k + 1));
                let p = |v: Vec3| center + v * radius;
                if j > 0 {
                    self.triangle([p(a), p(c), p(b)], Some([a, c, b]), material);
                }
                if j + 1 < rings {
                    self.triangle([p(a), p(d), p(c)], Some([a, d, c]), material);
                }
            }
        }
    }

    /// A semicircular arch in the plane z = `center.z`, springing at `center` ± `span`/2 in
    /// x: a rectangular section (`thickness` radially, `depth` along z) swept over a
    /// half-circle in `segments` steps, intrados smooth.
    fn arch(
        &mut self,
        center: Vec3,
        span: f32,
        thickness: f32,
        depth: f32,
        segments: u32,
        material: u32,
    ) {
        let (r0, r1) = (0.5 * span, 0.5 * span + thickness);
        let dz = Vec3::Z * (0.5 * depth);
        let dir = |k: u32| {
            let a = PI * k as f32 / segments as f32;
            Vec3::new(a.cos(), a.sin(), 0.0)
        };
        for k in 0..segments {
            let (d0, d1) = (dir(k), dir(k + 1));
            let (i0, i1) = (center + d0 * r0, center + d1 * r0);
            let (o0, o1) = (center + d0 * r1, center + d1 * r1);
            // Intrados (underside, facing the centre) and extrados (facing out).
            self.triangle([i0 - dz, i1 + dz, i1 - dz], Some([-d0, -d1, -d1]), material);
            self.triangle([i0 - dz, i0 + dz, i1 + dz], Some([-d0, -d0, -d1]), material);
            self.triangle([o0 - dz, o1 - dz, o1 + dz], Some([d0, d1, d1]), material);
            self.triangle([o0 - dz, o1 + dz, o0 + dz], Some([d0, d1, d0]), material);
            // The two flat faces.
            self.quad([i0 + dz, o0 + dz, o1 + dz, i1 + dz], material);
            self.quad([i0 - dz, i1 - dz, o1 - dz, o0 - dz], material);
        }
    }

    /// A torus around the vertical axis through `center`, tube radius `minor`, with smooth
    /// normals.
    fn torus(
        &mut self,
        center: Vec3,
        major: f32,
        minor: f32,
        segments: u32,
        sides: u32,
        material: u32,
    ) {
        let at = |k: u32, j: u32| {
            let (sp, cp) = (TAU * k as f32 / segments as f32).sin_cos();
            let (st, ct) = (TAU * j as f32 / sides as f32).sin_cos();
            let ring = Vec3::new(cp, 0.0, sp);
            let normal = ring * ct + Vec3::Y * st;
            (center + ring * major + normal * minor, normal)
        };
        for k in 0..segments {
            for j in 0..sides {
                let (a, na) = at(k, j);
                let (b, nb) = at(k + 1, j);
                let (c, nc) = at(k + 1, j + 1);
                let (d, nd) = at(k, j + 1);
                // Outward-facing: counter-clockwise seen from outside.
                self.triangle([a, c, b], Some([na, nc, nb]), material);
                self.triangle([a, d, c], Some([na, nd, nc]), material);
            }
        }
    }

    /// The box `min`–`max` with *averaged* vertex normals, as many exported models have:
    /// each corner's normal is the normalised sum of its three faces' normals, so the
    /// shading normal tilts by up to 54.7° from the face near every edge. `inward`: the
    /// inside of a room (faces and normals point in), else a solid box.
    fn averaged_box(&mut self, min: Vec3, max: Vec3, inward: bool, material: u32) {
        let sign = if inward { -1.0 } else { 1.0 };
        let center = 0.5 * (min + max);
        for axis in 0..3 {
            for side in [-1.0_f32, 1.0] {
                let mut face_normal = Vec3::ZERO;
                face_normal[axis] = side;
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let quad: Vec<Vec3> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
                    .iter()
                    .map(|&(a, b)| {
                        let mut p = Vec3::ZERO;
                        p[axis] = if side > 0.0 { max[axis] } else { min[axis] };
                        p[u] = min[u] + a * (max[u] - min[u]);
                        p[v] = min[v] + b * (max[v] - min[v]);
                        p
                    })
                    .collect();
                // A corner's averaged normal points from the centre through it (sign-wise).
                let normal = |p: Vec3| ((p - center).signum() * sign).normalize();
                let mut tri = |a: Vec3, b: Vec3, c: Vec3| {
                    let (b, c) = if (b - a).cross(c - a).dot(face_normal * sign) >= 0.0 {
                        (b, c)
                    } else {
                        (c, b)
                    };
                    self.triangle([a, b, c], Some([normal(a), normal(b), normal(c)]), material);
                };
                tri(quad[0], quad[1], quad[2]);
                tri(quad[0], quad[2], quad[3]);
            }
        }
    }

    fn finish(self) -> SceneData {
        self.data
    }
}

fn white(b: &mut Builder) -> u32 {
    b.material(Material::diffuse("white", Vec3::splat(0.75)))
}

fn lamp(b: &mut Builder, radiance: Vec3) -> u32 {
    b.material(Material::emitter("lamp", Vec3::splat(0.8), radiance))
}

/// A 4 × 3 × 4 m room seen from near its front wall.
fn room_camera(target_y: f32) -> CameraPose {
    CameraPose {
        eye: Vec3::new(2.0, 1.5, 0.15),
        target: Vec3::new(2.0, target_y, 4.0),
        up: Vec3::Y,
        fov_degrees: 62.0,
    }
}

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

/// Inner corners and a narrow (25°) wedge standing on the floor, opening towards the camera.
pub fn corner() -> SceneData {
    let mut b = Builder::new("corner");
    let w = white(&mut b);
    let red = b.material(Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)));
    let light = lamp(&mut b, Vec3::new(10.0, 9.4, 8.1));
    b.room(Vec3::ZERO, Vec3::new(4.0, 3.0, 4.0), w, w, [red, w, w, w]);
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    // The wedge: two 1.4 m panels from an apex near the back wall.
    let apex = Vec3::new(2.3, 0.0, 3.7);
    let half_angle = 12.5_f32.to_radians();
    for sign in [-1.0, 1.0] {
        let arm = Vec3::new(sign * half_angle.sin(), 0.0, -half_angle.cos()) * 1.4;
        let up = Vec3::Y * 1.6;
        b.quad([apex, apex + arm, apex + arm + up, apex + up], w);
    }
    // A block in the back corner (three more inner corners).
    b.cuboid(Vec3::new(0.4, 0.5, 3.6), Vec3::new(0.4, 0.5, 0.4), 0.0, w);
    let mut data = b.finish();
    data.camera = Some(CameraPose {
        eye: Vec3::new(2.3, 1.7, 0.2),
        target: Vec3::new(2.3, 0.5, 3.7),
        up: Vec3::Y,
        fov_degrees: 60.0,
    });
    data
}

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

/// A 0.6 m box sliding 0.3 m along x over the shutter in a lit room.
pub fn motion() -> SceneData {
    let mut b = Builder::new("motion");
    let w = white(&mut b);
    let red = b.material(Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)));
    let green = b.material(Material::diffuse("green", Vec3::new(0.14, 0.45, 0.091)));
    let orange = b.material(Material::diffuse("orange", Vec3::new(0.8, 0.4, 0.1)));
    let light = lamp(&mut b, Vec3::new(16.0, 15.0, 13.0));
    b.room(
        Vec3::ZERO,
        Vec3::new(4.0, 3.0, 4.0),
        w,
        w,
        [red, green, w, w],
    );
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    b.cuboid(Vec3::new(2.9, 0.6, 3.1), Vec3::new(0.4, 0.6, 0.4), 0.3, w);
    b.moving = true;
    b.cuboid(
        Vec3::new(1.2, 0.3, 2.0),
        Vec3::new(0.3, 0.3, 0.3),
        0.2,
        orange,
    );
    let mut data = b.finish();
    data.motion = Some(Motion {
        translation: Vec3::new(0.3, 0.0, 0.0),
    });
    data.camera = Some(room_camera(0.8));
    data.suggested_spp = Some(32);
    data
}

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

/// Coarse meshes with vertex normals in a room lit by the sky through a roof opening: a
/// 12 × 6 sphere, a 16 × 8 torus and an 8-segment arch, whose shading normals differ from
/// the face normals by up to ≈ 15–25°, and a room and a pedestal whose normals are averaged
/// across their edges (up to 54.7°, as in many exported models). The scene on which `ic` and
/// `path` must estimate the same integral with shading normals
/// (`examples/tracer/tests/render_smooth_normals.rs`).
pub fn smooth() -> SceneData {
    let mut b = Builder::new("smooth");
    let w = white(&mut b);
    let clay = b.material(Material::diffuse("clay", Vec3::new(0.7, 0.45, 0.3)));
    let (size, height) = (4.0, 3.0);
    // Floor and walls with averaged normals at every concave edge (the room's own ceiling
    // face is dropped); the flat ceiling leaves an opening [1, 3] × [1, 3].
    b.averaged_box(Vec3::ZERO, Vec3::new(size, height, size), true, w);
    b.data
        .triangles
        .retain(|t| t.vertices.iter().any(|v| v.y < height));
    let (o0, o1) = (1.0, 3.0);
    for (a, c) in [
        (Vec3::new(0.0, height, 0.0), Vec3::new(size, height, o0)),
        (Vec3::new(0.0, height, o1), Vec3::new(size, height, size)),
        (Vec3::new(0.0, height, o0), Vec3::new(o0, height, o1)),
        (Vec3::new(o1, height, o0), Vec3::new(size, height, o1)),
    ] {
        b.plane(a, c, -Vec3::Y, w);
    }
    b.sphere(Vec3::new(1.2, 0.6, 2.6), 0.6, 12, 6, clay);
    b.torus(Vec3::new(2.9, 0.25, 2.4), 0.55, 0.25, 16, 8, w);
    b.arch(Vec3::new(2.0, 0.0, 3.4), 1.6, 0.25, 0.4, 8, clay);
    b.averaged_box(Vec3::new(2.7, 0.0, 0.9), Vec3::new(3.5, 0.8, 1.5), false, w);
    let mut data = b.finish();
    data.sky = Some(Sky {
        radiance: Vec3::new(2.0, 2.3, 2.8),
        sun: None,
    });
    data.camera = Some(CameraPose {
        eye: Vec3::new(2.0, 1.6, 0.2),
        target: Vec3::new(2.0, 0.6, 2.8),
        up: Vec3::Y,
        fov_degrees: 65.0,
    });
    data
}
/// A triangle `a, b, c` wound so that its face normal points along `facing`.
/// Degenerate triangles (where a spandrel meets its arch) are left out.
fn facing_triangle(b: &mut Builder, v: [Vec3; 3], n: Option<[Vec3; 3]>, facing: Vec3, m: u32) {
    let cross = (v[1] - v[0]).cross(v[2] - v[0]);
    if cross.length_squared() <= 1e-12 {
        return;
    }
    if cross.dot(facing) >= 0.0 {
        b.triangle(v, n, m);
    } else {
        b.triangle([v[0], v[2], v[1]], n.map(|n| [n[0], n[2], n[1]]), m);
    }
}

/// A quad `a, b, c, d` (in order around it) facing `facing`, flat.
fn facing_quad(b: &mut Builder, q: [Vec3; 4], facing: Vec3, m: u32) {
    facing_triangle(b, [q[0], q[1], q[2]], None, facing, m);
    facing_triangle(b, [q[0], q[2], q[3]], None, facing, m);
}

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

/// `data` with every vertex normal replaced by the angle-weighted mean of the face normals of
/// all triangles that share the vertex's position (Thürmer & Wüthrich 1998): what a modelling
/// tool's "shade smooth" exports, hard edges included, so the shading normal leans up to 45°
/// off the geometric one along box edges, wall feet and column caps.
pub fn smoothed(mut data: SceneData, name: &str) -> SceneData {
    use std::collections::HashMap;
    // Positions closer than 10 µm are one vertex.
    let key = |p: Vec3| {
        let q = (p * 1e5).round();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut sums: HashMap<(i64, i64, i64), Vec3> = HashMap::new();
    for t in &data.triangles {
        let v = &t.vertices;
        let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
        for i in 0..3 {
            let (a, b) = (v[(i + 1) % 3] - v[i], v[(i + 2) % 3] - v[i]);
            let angle = a.angle_between(b);
            if angle.is_finite() {
                *sums.entry(key(v[i])).or_default() += n * angle;
            }
        }
    }
    for t in &mut data.triangles {
        let normals = t.vertices.map(|v| {
            sums.get(&key(v))
                .map_or(Vec3::ZERO, |n| n.normalize_or_zero())
        });
        t.normals = normals.iter().all(|n| *n != Vec3::ZERO).then_some(normals);
    }
    data.name = name.into();
    data
}
