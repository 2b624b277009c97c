//! The builder the procedural scenes share: triangles, materials and the shapes made of them.

use std::f32::consts::{PI, TAU};

use irradiance_cache::glam::{Quat, Vec3};

use crate::camera::CameraPose;
use crate::material::Material;
use crate::scene::{SceneData, Triangle};

/// Accumulates triangles and materials.
pub(super) struct Builder {
    pub(super) data: SceneData,
    /// New triangles are flagged moving.
    pub(super) moving: bool,
    /// Flat triangles get their face normal as vertex normals (so an export writes `vn`
    /// for every vertex, as modelling tools do).
    pub(super) flat_normals: bool,
}

impl Builder {
    pub(super) fn new(name: &str) -> Self {
        Self {
            data: SceneData {
                name: name.into(),
                ..SceneData::default()
            },
            moving: false,
            flat_normals: false,
        }
    }

    pub(super) fn material(&mut self, m: Material) -> u32 {
        self.data.materials.push(m);
        self.data.materials.len() as u32 - 1
    }

    pub(super) fn triangle(
        &mut self,
        vertices: [Vec3; 3],
        normals: Option<[Vec3; 3]>,
        material: u32,
    ) {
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
    pub(super) fn quad(&mut self, q: [Vec3; 4], material: u32) {
        self.triangle([q[0], q[1], q[2]], None, material);
        self.triangle([q[0], q[2], q[3]], None, material);
    }

    /// The rectangle `center` ± `u` ± `v` with its front towards `facing`.
    pub(super) fn rect(&mut self, center: Vec3, u: Vec3, v: Vec3, facing: Vec3, material: u32) {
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
    pub(super) fn plane(&mut self, a: Vec3, b: Vec3, facing: Vec3, material: u32) {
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
    pub(super) fn cuboid(&mut self, center: Vec3, half: Vec3, yaw: f32, material: u32) {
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
    pub(super) fn room(&mut self, min: Vec3, max: Vec3, floor: u32, ceiling: u32, walls: [u32; 4]) {
        let (a, b) = (min, max);
        self.plane(a, Vec3::new(b.x, a.y, b.z), Vec3::Y, floor);
        self.plane(Vec3::new(a.x, b.y, a.z), b, -Vec3::Y, ceiling);
        self.plane(a, Vec3::new(a.x, b.y, b.z), Vec3::X, walls[0]);
        self.plane(Vec3::new(b.x, a.y, a.z), b, -Vec3::X, walls[1]);
        self.plane(a, Vec3::new(b.x, b.y, a.z), Vec3::Z, walls[2]);
        self.plane(Vec3::new(a.x, a.y, b.z), b, -Vec3::Z, walls[3]);
    }

    /// A ceiling light: a `size.x` × `size.z` panel facing down at height `y`.
    pub(super) fn ceiling_light(&mut self, center: Vec3, size: Vec3, material: u32) {
        self.rect(
            center,
            Vec3::X * (0.5 * size.x),
            Vec3::Z * (0.5 * size.z),
            -Vec3::Y,
            material,
        );
    }

    /// A vertical cylinder with smooth sides and flat caps.
    pub(super) fn cylinder(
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
    pub(super) fn sphere(
        &mut self,
        center: Vec3,
        radius: f32,
        segments: u32,
        rings: u32,
        material: u32,
    ) {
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
    pub(super) fn arch(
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
    pub(super) fn torus(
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
    pub(super) fn averaged_box(&mut self, min: Vec3, max: Vec3, inward: bool, material: u32) {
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

    pub(super) fn finish(self) -> SceneData {
        self.data
    }
}

pub(super) fn white(b: &mut Builder) -> u32 {
    b.material(Material::diffuse("white", Vec3::splat(0.75)))
}

pub(super) fn lamp(b: &mut Builder, radiance: Vec3) -> u32 {
    b.material(Material::emitter("lamp", Vec3::splat(0.8), radiance))
}

/// A 4 × 3 × 4 m room seen from near its front wall.
pub(super) fn room_camera(target_y: f32) -> CameraPose {
    CameraPose {
        eye: Vec3::new(2.0, 1.5, 0.15),
        target: Vec3::new(2.0, target_y, 4.0),
        up: Vec3::Y,
        fov_degrees: 62.0,
    }
}

/// A triangle `a, b, c` wound so that its face normal points along `facing`.
/// Degenerate triangles (where a spandrel meets its arch) are left out.
pub(super) fn facing_triangle(
    b: &mut Builder,
    v: [Vec3; 3],
    n: Option<[Vec3; 3]>,
    facing: Vec3,
    m: u32,
) {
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
pub(super) fn facing_quad(b: &mut Builder, q: [Vec3; 4], facing: Vec3, m: u32) {
    facing_triangle(b, [q[0], q[1], q[2]], None, facing, m);
    facing_triangle(b, [q[0], q[2], q[3]], None, facing, m);
}
