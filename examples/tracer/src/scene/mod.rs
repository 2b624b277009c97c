//! The scene: triangles, materials, emitters, the sky, and one optional moving object.
//!
//! A scene is first described as plain data ([`SceneData`], what the OBJ loader and the
//! procedural generators produce and what `--export-obj` writes), then built into a
//! [`Scene`] with its BVHs and light sampler.
//!
//! # Motion
//! Triangles flagged `moving` form one rigid object translating linearly over the shutter:
//! at time t ∈ \[0, 1) it is displaced by t · [`Motion::translation`]. It has its own BVH
//! built at t = 0; a ray at time t is intersected with it by moving the ray by the opposite
//! displacement. [`Motion`] also implements the cache's [`Reprojection`] hook: a hit on the
//! moving object at time t maps back to where that surface point is at t = 0.
//!
//! # Loading
//! Files are read by a [`SceneFormat`] ([`obj::Obj`], [`mitsuba::Mitsuba`]);
//! [`procedural`] makes the named test scenes.

pub mod mitsuba;
pub mod obj;
pub mod procedural;

use std::path::Path;

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::{Aabb, QueryPoint, Reprojection};

use crate::bvh::Bvh;
use crate::camera::CameraPose;
use crate::light::{EmissiveTriangle, LightSelection, Lights, Sky};
use crate::material::Material;
use crate::ray::{Hit, Offset, Ray};
use crate::sampling::triangle_area;

/// One triangle of a scene description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertices at time 0, counter-clockwise around the front face's normal.
    pub vertices: [Vec3; 3],
    /// Per-vertex shading normals, if smooth.
    pub normals: Option<[Vec3; 3]>,
    /// Per-vertex texture coordinates (u right, v down the image), if the mesh has them.
    pub uvs: Option<[Vec2; 3]>,
    pub material: u32,
    /// Whether it belongs to the moving object.
    pub moving: bool,
}

/// Linear motion over the shutter interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Displacement between t = 0 and t = 1.
    pub translation: Vec3,
}

impl Motion {
    /// Displacement at time `t`.
    pub fn offset(&self, t: f32) -> Vec3 {
        self.translation * t
    }
}

impl Reprojection for Motion {
    /// p(0) = p(t) − t · translation; normals are unchanged by a translation.
    fn to_reference(&self, point: &QueryPoint) -> QueryPoint {
        let t = point.time.unwrap_or(0.0);
        QueryPoint {
            position: point.position - self.offset(t),
            time: Some(0.0),
            ..*point
        }
    }
}

/// A scene file format: reads a file into [`SceneData`].
pub trait SceneFormat {
    /// The scene in the file at `path`, and the warnings of what it could not represent.
    ///
    /// # Errors
    /// A message if the file cannot be read or parsed.
    fn load(&self, path: &Path) -> Result<(SceneData, Vec<String>), String>;
}

/// The format of a scene file by its extension: Mitsuba 0.5 XML (`.xml`, conductors as
/// glossy lobes), else OBJ.
pub fn format_for(path: &Path) -> &'static dyn SceneFormat {
    if path.extension().is_some_and(|e| e == "xml") {
        &mitsuba::Mitsuba(mitsuba::Conductors::Glossy)
    } else {
        &obj::Obj
    }
}

/// A scene as plain data.
#[derive(Clone, Debug, Default)]
pub struct SceneData {
    pub name: String,
    pub materials: Vec<Material>,
    pub triangles: Vec<Triangle>,
    /// The environment; used for rays that leave the scene.
    pub sky: Option<Sky>,
    /// Motion of the triangles flagged `moving`.
    pub motion: Option<Motion>,
    /// A good camera for the scene, if it has one.
    pub camera: Option<CameraPose>,
    /// Samples per pixel the scene needs to look converged with the cache (e.g. for
    /// motion blur), if more than one.
    pub suggested_spp: Option<u32>,
    /// The image size the camera was set up for (its aspect ratio fixes the horizontal field
    /// of view), if the scene file gives one.
    pub resolution: Option<(u32, u32)>,
}

/// The moving object: its BVH at t = 0 and its motion.
pub struct MovingObject {
    pub bvh: Bvh,
    pub motion: Motion,
}

/// A scene ready for tracing.
pub struct Scene {
    pub name: String,
    pub materials: Vec<Material>,
    pub triangles: Vec<Triangle>,
    /// Unit geometric normal of each triangle's front face.
    pub face_normals: Vec<Vec3>,
    pub static_bvh: Bvh,
    pub moving: Option<MovingObject>,
    pub lights: Lights,
    /// `lights` without the sky's dome, for `ic` hits whose records carry it.
    pub lights_without_sky_dome: Lights,
    /// Bounds of the geometry at t = 0, swept over the moving object's motion.
    pub bounds: Aabb,
    pub offset: Offset,
    pub camera: Option<CameraPose>,
    pub suggested_spp: Option<u32>,
    /// See [`SceneData::resolution`].
    pub resolution: Option<(u32, u32)>,
}

/// What a scene uses, to enable only the matching features.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneFeatures {
    /// Some visible material has a glossy lobe.
    pub glossy: bool,
    /// An object moves over the shutter.
    pub motion: bool,
    /// Emissive triangles exist.
    pub emitters: bool,
    /// A sky lights the scene.
    pub sky: bool,
}

impl Scene {
    /// Builds the BVHs and the light sampler.
    ///
    /// Degenerate triangles are dropped. A scene with neither emitters nor a sky gets a
    /// constant white sky so that it is lit. Moving triangles never emit (their emission is
    /// ignored: the light sampler only knows static emitters).
    pub fn build(data: SceneData, selection: LightSelection) -> Self {
        let SceneData {
            name,
            mut materials,
            triangles,
            sky,
            motion,
            camera,
            suggested_spp,
            resolution,
        } = data;
        if materials.is_empty() {
            materials.push(Material::default_white());
        }
        let last_material = materials.len() as u32 - 1;
        let triangles: Vec<Triangle> = triangles
            .into_iter()
            .filter(|t| {
                triangle_area(&t.vertices) > 0.0 && t.vertices.iter().all(|v| v.is_finite())
            })
            .map(|t| Triangle {
                material: t.material.min(last_material),
                moving: t.moving && motion.is_some(),
                ..t
            })
            .collect();
        let face_normals: Vec<Vec3> = triangles
            .iter()
            .map(|t| {
                let v = &t.vertices;
                (v[1] - v[0]).cross(v[2] - v[0]).normalize()
            })
            .collect();

        let mut emitters = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            let m = &materials[t.material as usize];
            if m.is_emissive() && !t.moving {
                emitters.push(EmissiveTriangle {
                    triangle: i as u32,
                    vertices: t.vertices,
                    normal: face_normals[i],
                    area: triangle_area(&t.vertices),
                    radiance: m.emission,
                });
            }
        }
        let sky = match sky {
            None if emitters.is_empty() => Some(Sky::constant(Vec3::ONE)),
            sky => sky,
        };
        let lights = Lights::new(emitters, triangles.len(), sky, selection);

        let (static_ids, moving_ids): (Vec<u32>, Vec<u32>) =
            (0..triangles.len() as u32).partition(|&i| !triangles[i as usize].moving);
        let vertices = |ids: &[u32]| -> Vec<[Vec3; 3]> {
            ids.iter()
                .map(|&i| triangles[i as usize].vertices)
                .collect()
        };
        let static_bvh = Bvh::build(&vertices(&static_ids), &static_ids);
        let moving = motion
            .filter(|_| !moving_ids.is_empty())
            .map(|motion| MovingObject {
                bvh: Bvh::build(&vertices(&moving_ids), &moving_ids),
                motion,
            });

        let mut bounds = Aabb::from_points(triangles.iter().flat_map(|t| t.vertices))
            .unwrap_or(Aabb::cube(Vec3::ZERO, 1.0));
        if let Some(m) = &moving {
            for t in triangles.iter().filter(|t| t.moving) {
                for v in t.vertices {
                    bounds = bounds.including(v + m.motion.translation);
                }
            }
        }
        // Pad flat scenes (a single plane) so every axis has extent.
        let longest = bounds.longest_edge();
        let pad = if longest > 0.0 { longest * 1e-3 } else { 1e-3 };
        let bounds = Aabb::new(bounds.min - Vec3::splat(pad), bounds.max + Vec3::splat(pad));

        Self {
            name,
            materials,
            triangles,
            face_normals,
            static_bvh,
            moving,
            lights_without_sky_dome: lights.without_sky_dome(),
            lights,
            offset: Offset::for_scene_size(bounds.longest_edge()),
            bounds,
            camera,
            suggested_spp,
            resolution,
        }
    }

    /// Which features the scene needs.
    pub fn features(&self) -> SceneFeatures {
        let mut used = vec![false; self.materials.len()];
        for t in &self.triangles {
            used[t.material as usize] = true;
        }
        SceneFeatures {
            glossy: self
                .materials
                .iter()
                .zip(&used)
                .any(|(m, &u)| u && m.is_glossy()),
            motion: self.moving.is_some(),
            emitters: !self.lights.triangles().is_empty(),
            sky: self.lights.sky().is_some(),
        }
    }

    /// The material at a hit.
    pub fn material(&self, hit: &Hit) -> &Material {
        &self.materials[hit.material as usize]
    }

    /// Kd at a hit: the material's texture at the hit's uv, or its plain colour.
    pub fn diffuse_at(&self, hit: &Hit) -> Vec3 {
        self.material(hit).diffuse_at(hit.uv)
    }

    /// The number of distinct textures the materials use.
    pub fn texture_count(&self) -> usize {
        let mut seen: Vec<*const crate::texture::Texture> = self
            .materials
            .iter()
            .filter_map(|m| m.diffuse_texture.as_ref().map(std::sync::Arc::as_ptr))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len()
    }

    /// The closest hit along a ray, with moving geometry where it is at the ray's time.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut best = self.static_bvh.closest(ray.origin, ray.direction, ray.tmax);
        let mut displacement = Vec3::ZERO;
        if let Some(m) = &self.moving {
            let offset = m.motion.offset(ray.time);
            let tmax = best.map_or(ray.tmax, |(t, _)| t);
            if let Some(hit) = m.bvh.closest(ray.origin - offset, ray.direction, tmax) {
                best = Some(hit);
                displacement = offset;
            }
        }
        let (t, triangle) = best?;
        Some(self.hit(ray, t, triangle, displacement))
    }

    /// Whether anything blocks the ray before its `tmax`, at the ray's time.
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.static_bvh
            .occluded(ray.origin, ray.direction, ray.tmax)
            || self.moving.as_ref().is_some_and(|m| {
                m.bvh.occluded(
                    ray.origin - m.motion.offset(ray.time),
                    ray.direction,
                    ray.tmax,
                )
            })
    }

    /// Completes a hit: position, normals facing the ray, material.
    fn hit(&self, ray: &Ray, t: f32, triangle: u32, displacement: Vec3) -> Hit {
        let tri = &self.triangles[triangle as usize];
        let position = ray.origin + ray.direction * t;
        let face = self.face_normals[triangle as usize];
        let front_face = face.dot(ray.direction) < 0.0;
        let geometric_normal = if front_face { face } else { -face };
        let needs_barycentrics = tri.normals.is_some() || tri.uvs.is_some();
        let b = needs_barycentrics.then(|| barycentrics(&tri.vertices, position - displacement));
        let shading_normal = tri
            .normals
            .zip(b)
            .and_then(|(n, [b0, b1, b2])| {
                let ns = (n[0] * b0 + n[1] * b1 + n[2] * b2).normalize_or_zero();
                (ns != Vec3::ZERO).then_some(ns)
            })
            .map_or(geometric_normal, |ns| {
                if ns.dot(geometric_normal) < 0.0 {
                    -ns
                } else {
                    ns
                }
            });
        let uv = tri
            .uvs
            .zip(b)
            .map(|(uv, [b0, b1, b2])| uv[0] * b0 + uv[1] * b1 + uv[2] * b2);
        Hit {
            t,
            position,
            geometric_normal,
            shading_normal,
            front_face,
            triangle,
            material: tri.material,
            moving: tri.moving,
            uv,
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The vertices of every (len / `count`)-th triangle, in order: a sample of the geometry
    /// for fingerprints that must notice a changed mesh without hashing all of it.
    pub fn sampled_vertices(&self, count: usize) -> impl Iterator<Item = Vec3> + '_ {
        self.triangles
            .iter()
            .step_by((self.triangles.len() / count.max(1)).max(1))
            .flat_map(|t| t.vertices)
    }
}

/// Barycentric coordinates of `p` (on the triangle's plane) by sub-triangle areas.
fn barycentrics(v: &[Vec3; 3], p: Vec3) -> [f32; 3] {
    let n = (v[1] - v[0]).cross(v[2] - v[0]);
    let inv = 1.0 / n.length_squared();
    let b1 = (p - v[0]).cross(v[2] - v[0]).dot(n) * inv;
    let b2 = (v[1] - v[0]).cross(p - v[0]).dot(n) * inv;
    let b1 = b1.clamp(0.0, 1.0);
    let b2 = b2.clamp(0.0, 1.0 - b1);
    [1.0 - b1 - b2, b1, b2]
}
