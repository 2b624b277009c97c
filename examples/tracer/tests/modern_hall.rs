//! The Modern Hall (`examples/scenes/modern-hall/`, CC-BY NewSee2l035) loads faithfully from
//! its Mitsuba XML: every mesh, the 13 area lights (5 disks, 8 rectangles), the 3 bitmap
//! textures decoded and looked up at the hits' uv, glossy plastic and metal, and glass that
//! reflects and refracts without creating energy.

use std::collections::HashSet;
use std::f32::consts::PI;
use std::sync::Arc;

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::sampler::Pcg32;
use irradiance_cache_tracer::camera::{Camera, CameraPose};
use irradiance_cache_tracer::dielectric::{Dielectric, fresnel_dielectric};
use irradiance_cache_tracer::integrator::Integrator;
use irradiance_cache_tracer::light::{LightSelection, Sky};
use irradiance_cache_tracer::material::Material;
use irradiance_cache_tracer::ray::Ray;
use irradiance_cache_tracer::sampling::triangle_area;
use irradiance_cache_tracer::scene::mitsuba::{
    APPROXIMATED, Conductors, DISK_SEGMENTS, dielectric_f0, load_mitsuba, unit_disk,
};
use irradiance_cache_tracer::scene::procedural::scenes_dir;
use irradiance_cache_tracer::scene::{Scene, SceneData, Triangle};
use irradiance_cache_tracer::texture::Texture;

fn modern_hall() -> (SceneData, Vec<String>) {
    let path = scenes_dir().join("modern-hall/scene.xml");
    load_mitsuba(&path, Conductors::Glossy).expect("examples/scenes/modern-hall loads")
}

/// Faces of the 19 OBJ meshes (all triangles), 5 disks as fans and 8 rectangles.
const OBJ_FACES: usize = 30_911;

#[test]
fn loads_every_mesh_and_light_with_one_approximation_note() {
    let (data, warnings) = modern_hall();
    assert_eq!(data.name, "modern-hall");
    assert_eq!(data.triangles.len(), OBJ_FACES + 5 * DISK_SEGMENTS + 8 * 2);
    assert_eq!(data.resolution, Some((1280, 720)));
    // Nothing unsupported; what is approximated is said once.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].starts_with(APPROXIMATED));
    for what in ["roughplastic", "roughconductor", "media"] {
        assert!(
            warnings[0].contains(what),
            "{what} missing in {}",
            warnings[0]
        );
    }

    let emissive: HashSet<u32> = data
        .triangles
        .iter()
        .map(|t| t.material)
        .filter(|&m| data.materials[m as usize].is_emissive())
        .collect();
    println!("Modern Hall: {} emissive shapes", emissive.len());
    assert_eq!(emissive.len(), 13);
    for &m in &emissive {
        assert!(data.materials[m as usize].emission.min_element() > 0.0);
    }

    let scene = Scene::build(data, LightSelection::Power);
    assert_eq!(scene.texture_count(), 3);
    println!(
        "Modern Hall: {} triangles after dropping degenerate ones",
        scene.triangle_count()
    );
    assert!(scene.triangle_count() > 25_000);
    assert_eq!(scene.lights.triangles().len(), 5 * DISK_SEGMENTS + 8 * 2);
    assert!(scene.features().glossy);
}

#[test]
fn disks_have_the_area_of_a_circle() {
    let unit: f32 = unit_disk().iter().map(triangle_area).sum();
    assert!((unit - PI).abs() < 1e-4 * PI, "unit disk area {unit}");
    // The spot lights: disks of radius 0.104916 (the toWorld scale).
    let (data, _) = modern_hall();
    let mut areas: std::collections::HashMap<u32, (usize, f32)> = Default::default();
    for t in &data.triangles {
        if data.materials[t.material as usize].is_emissive() {
            let e = areas.entry(t.material).or_default();
            e.0 += 1;
            e.1 += triangle_area(&t.vertices);
        }
    }
    let disks: Vec<f32> = areas
        .values()
        .filter(|(n, _)| *n == DISK_SEGMENTS)
        .map(|&(_, a)| a)
        .collect();
    assert_eq!(disks.len(), 5);
    for a in disks {
        let r = 0.104916f32;
        assert!((a - PI * r * r).abs() < 2e-3 * PI * r * r, "spot area {a}");
    }
}

fn textures(data: &SceneData) -> Vec<Arc<Texture>> {
    let mut list: Vec<Arc<Texture>> = Vec::new();
    for t in data
        .materials
        .iter()
        .filter_map(|m| m.diffuse_texture.clone())
    {
        if !list.iter().any(|l| Arc::ptr_eq(l, &t)) {
            list.push(t);
        }
    }
    list
}

#[test]
fn three_textures_decode_at_their_sizes() {
    let (data, _) = modern_hall();
    let mut sizes: Vec<(u32, u32)> = textures(&data).iter().map(|t| t.size()).collect();
    sizes.sort_unstable();
    // Wallpaper.jpg, Tiles.jpg, wood5.jpg.
    assert_eq!(sizes, vec![(512, 512), (894, 894), (1600, 1200)]);
    for t in textures(&data) {
        let mean = t.mean();
        assert!(
            mean.min_element() > 0.0 && mean.max_element() < 1.0,
            "{mean}"
        );
    }
}

#[test]
fn textured_kd_varies_over_the_tiled_floor_at_hits() {
    let (data, _) = modern_hall();
    let floor = data
        .materials
        .iter()
        .position(|m| m.name == "FloorTiles")
        .expect("the floor material") as u32;
    assert!(data.materials[floor as usize].is_glossy());
    let scene = Scene::build(data, LightSelection::Power);
    let camera = Camera::new(scene.camera.expect("the XML camera"), 64, 36);
    // The lower third of the image looks at the floor.
    let mut kd = Vec::new();
    for y in 26..36 {
        for x in 0..64 {
            let d = camera.direction(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let Some(hit) = scene.intersect(&Ray::new(camera.pose.eye, d, 0.0)) else {
                continue;
            };
            if hit.material == floor {
                assert!(hit.uv.is_some(), "the floor mesh has vt coordinates");
                kd.push(scene.diffuse_at(&hit));
            }
        }
    }
    assert!(kd.len() > 100, "{} floor hits", kd.len());
    let lum: Vec<f32> = kd
        .iter()
        .map(|c| c.dot(Vec3::new(0.2126, 0.7152, 0.0722)))
        .collect();
    let (lo, hi) = lum
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    assert!(hi - lo > 0.05, "floor Kd luminance spans only {lo}..{hi}");
    // Kd + Ks ≤ 1 at every hit.
    let ks = scene.materials[floor as usize].specular;
    assert!(kd.iter().all(|c| (*c + ks).max_element() <= 1.0 + 1e-6));
}

#[test]
fn glass_fresnel_energy_and_total_internal_reflection() {
    assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
    assert!((dielectric_f0(1.5) - 0.04).abs() < 1e-6);
    let glass = Dielectric::new(1.5, 1.0);
    let n = Vec3::Z;
    let steps = 10_000;
    for angle in [0.0f32, 30.0, 60.0, 85.0] {
        let a = angle.to_radians();
        let wo = Vec3::new(a.sin(), 0.0, a.cos());
        let f = fresnel_dielectric(a.cos(), 1.0, 1.5);
        let samples: Vec<_> = (0..steps)
            .map(|i| glass.sample(wo, n, true, (i as f32 + 0.5) / steps as f32))
            .collect();
        let reflected = samples.iter().filter(|s| s.reflected).count() as f32 / steps as f32;
        // Each branch has weight 1, chosen with probability F and 1 − F: they sum to 1.
        assert!(
            (reflected - f).abs() <= 1.0 / steps as f32,
            "{angle}°: {reflected} vs {f}"
        );
        for s in &samples {
            assert!((s.direction.length() - 1.0).abs() < 1e-5);
            assert_eq!(
                s.reflected,
                s.direction.z > 0.0,
                "side of {:?}",
                s.direction
            );
        }
    }
    // From inside, past the critical angle asin(1/1.5) = 41.8°: everything reflects.
    let a = 45f32.to_radians();
    let wo = Vec3::new(a.sin(), 0.0, a.cos());
    assert_eq!(fresnel_dielectric(a.cos(), 1.5, 1.0), 1.0);
    for u in [0.0, 0.5, 0.999] {
        let s = glass.sample(wo, n, false, u);
        assert!(s.reflected);
        assert!((s.direction - Vec3::new(-a.sin(), 0.0, a.cos())).length() < 1e-5);
    }
    // Just inside the critical angle some light leaves.
    let a = 40f32.to_radians();
    assert!(fresnel_dielectric(a.cos(), 1.5, 1.0) < 1.0);
}

/// A glass cube of edge 2 around the origin (outward winding).
fn glass_cube() -> SceneData {
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let corners = [
        c(-1., -1., -1.),
        c(1., -1., -1.),
        c(1., 1., -1.),
        c(-1., 1., -1.),
        c(-1., -1., 1.),
        c(1., -1., 1.),
        c(1., 1., 1.),
        c(-1., 1., 1.),
    ];
    let quads = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [3, 7, 6, 2],
        [0, 4, 7, 3],
        [1, 2, 6, 5],
    ];
    let triangle = |v: [usize; 3]| Triangle {
        vertices: v.map(|i| corners[i]),
        normals: None,
        uvs: None,
        material: 0,
        moving: false,
    };
    SceneData {
        name: "glass-furnace".into(),
        materials: vec![Material::glass("glass", 1.5, 1.0)],
        triangles: quads
            .iter()
            .flat_map(|q| [triangle([q[0], q[1], q[2]]), triangle([q[0], q[2], q[3]])])
            .collect(),
        sky: Some(Sky::constant(Vec3::ONE)),
        ..SceneData::default()
    }
}

#[test]
fn glass_in_a_white_furnace_creates_no_energy() {
    let scene = Scene::build(glass_cube(), LightSelection::Power);
    // No Russian roulette and a deep limit: every path ends in the sky with weight exactly 1,
    // or is cut (0): never more than 1.
    let mut rng = Pcg32::new(7, 1);
    let eye = Vec3::new(0.3, 0.2, 5.0);
    let n = 4000;
    // The mean radiance of n rays from the eye over the cube, each checked by `check`.
    let mut mean = |integrator: &Integrator, check: &dyn Fn(Vec3)| {
        let mut sum = 0.0f64;
        for i in 0..n {
            let target = Vec3::new(
                (i % 20) as f32 * 0.09 - 0.9,
                (i / 200) as f32 * 0.09 - 0.9,
                0.0,
            );
            let ray = Ray::new(eye, (target - eye).normalize(), 0.0);
            let l = integrator.path(ray, 1, &mut rng).total();
            check(l);
            sum += f64::from(l.x);
        }
        sum / f64::from(n)
    };
    let bounded = |l: Vec3| assert!(l.is_finite() && l.max_element() <= 1.0 + 1e-5, "{l}");
    let mean_no_roulette = mean(&Integrator::new(&scene, 64, 1000), &bounded);
    assert!(
        mean_no_roulette > 0.99,
        "glass lost energy: {mean_no_roulette}"
    );
    // With Russian roulette the mean is kept (unbiased), within its noise.
    let mean = mean(&Integrator::new(&scene, 64, 3), &|_| {});
    assert!((mean - 1.0).abs() < 0.03, "roulette mean {mean}");
}

#[test]
fn a_tiny_render_is_finite_and_lit_and_ic_goes_through_glass() {
    let (data, _) = modern_hall();
    let glass = data
        .materials
        .iter()
        .position(|m| m.is_dielectric())
        .expect("the glass panel") as u32;
    let glass_centre = data
        .triangles
        .iter()
        .find(|t| t.material == glass)
        .map(|t| t.vertices.iter().sum::<Vec3>() / 3.0)
        .expect("glass triangles");
    let scene = Scene::build(data, LightSelection::Power);
    let pose: CameraPose = scene.camera.expect("camera");
    let camera = Camera::new(pose, 16, 9);
    let integrator = Integrator::new(&scene, 8, 3);
    let mut rng = Pcg32::new(3, 3);
    let mut total = Vec3::ZERO;
    for y in 0..9 {
        for x in 0..16 {
            for _ in 0..4 {
                let d = camera.direction(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                let l = integrator
                    .path(Ray::new(pose.eye, d, 0.0), 1, &mut rng)
                    .total();
                assert!(l.is_finite() && l.min_element() >= 0.0, "{l}");
                total += l;
            }
        }
    }
    assert!(total.min_element() > 0.0, "the hall is lit: {total}");

    // `ic` at a glass hit continues the path (no cache query), finite and non-negative.
    let d = (glass_centre - pose.eye).normalize();
    let ray = Ray::new(pose.eye, d, 0.0);
    let mut hit = scene.intersect(&ray).expect("something is hit");
    let mut ray = ray;
    // Step through whatever stands in front of the glass.
    while hit.material != glass {
        ray = scene.offset.spawn(&hit, d, 0.0);
        hit = scene.intersect(&ray).expect("the glass lies ahead");
    }
    let l = integrator
        .irradiance_cached(&ray, &hit, None, 4, 8, &mut rng)
        .total();
    assert!(l.is_finite() && l.min_element() >= 0.0, "{l}");
}

/// `--scene modern-hall` is the shipped file as a path loads it.
#[test]
fn the_named_scene_is_the_shipped_file() {
    let named = irradiance_cache_tracer::scene::procedural::procedural_scene("modern-hall")
        .expect("a known name")
        .expect("loads");
    let (file, _) = modern_hall();
    assert_eq!(named.name, file.name);
    assert_eq!(named.triangles.len(), file.triangles.len());
    assert!(named.camera.is_some());
}
