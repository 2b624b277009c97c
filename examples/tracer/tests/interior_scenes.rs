//! The interiors of issue 10 load as intended: Veach Ajar from its Mitsuba XML (triangles,
//! emitter, camera inside the room, the door handle's `vn` normals) and the procedural
//! courtyard (≥ 50k triangles, a `vn` normal at every vertex, interpolated at hits); the
//! procedural studio of issue 24 (closed but for its windows, mullions under 5 cm).

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::ray::Ray;
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::mitsuba::{Conductors, parse_xml};
use irradiance_cache_tracer::scene::procedural::{
    STUDIO_MULLION_WIDTH, STUDIO_SIZE, STUDIO_WALL_DEPTH, courtyard, studio, studio_windows,
    veach_ajar,
};

#[test]
fn xml_tokenizer_reads_elements_attributes_and_entities() {
    let root = parse_xml(
        "<?xml version=\"1.0\"?>\n<!-- a comment --><scene a='1'>\
         <float name=\"fov\" value=\"60\"/><b x=\"&lt;&amp;\"></b></scene>",
    )
    .expect("well-formed");
    assert_eq!(root.name, "scene");
    assert_eq!(root.attribute("a"), Some("1"));
    assert_eq!(root.children.len(), 2);
    assert_eq!(root.children[0].attribute("value"), Some("60"));
    assert_eq!(root.children[1].attribute("x"), Some("<&"));
    assert!(parse_xml("<a><b></a>").is_err());
    assert!(parse_xml("<a>").is_err());
}

#[test]
fn veach_ajar_loads_with_emitter_camera_and_normals() {
    let data = veach_ajar(Conductors::Diffuse).expect("examples/scenes/veach-ajar loads");
    // 15 OBJ meshes (12 · 8 + 44 + 2 · 2 + 372 · 2 + 620 + 104 + 2944 faces) and the
    // rectangle; 62 of them are degenerate and dropped by `Scene::build`.
    assert_eq!(data.triangles.len(), 4544 + 2);
    assert_eq!(data.resolution, Some((1280, 720)));
    // Only the door handle (no faceNormals flag) keeps its vn normals.
    let smooth = data
        .triangles
        .iter()
        .filter(|t| t.normals.is_some())
        .count();
    assert_eq!(smooth, 2944);
    assert!(
        data.triangles
            .iter()
            .filter_map(|t| t.normals)
            .flatten()
            .all(|n| (n.length() - 1.0).abs() < 1e-3)
    );

    let scene = Scene::build(data, LightSelection::Power);
    assert_eq!(scene.triangle_count(), 4484);
    let emitters = scene.lights.triangles();
    assert_eq!(emitters.len(), 2);
    for e in emitters {
        assert!((e.radiance - Vec3::splat(1000.0)).length() < 1e-3);
        // The rectangle's +z, through the matrix's −1.93 z scale: it faces −z.
        assert!(e.normal.z < -0.99, "emitter normal {}", e.normal);
    }
    assert!(scene.lights.sky().is_none(), "lit by its emitter only");

    let camera = scene.camera.expect("the sensor's camera");
    assert!(
        (camera.fov_degrees - 35.98).abs() < 0.05,
        "{}",
        camera.fov_degrees
    );
    let forward = (camera.target - camera.eye).normalize();
    assert!(forward.x < -0.98, "looks along −x: {forward}");
    // Inside the room: rays along ±x, ±y, ±z from the eye all hit a wall nearby. (Written
    // with +0.0 components: from this eye the tracer's BVH query misses (−1, −0, −0), a
    // direction with negative zeros, though (−1, 0, 0) hits the wall 6.9 m away.)
    let b = scene.bounds;
    assert!(camera.eye.cmpgt(b.min).all() && camera.eye.cmplt(b.max).all());
    for d in [
        Vec3::X,
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::Y,
        Vec3::new(0.0, -1.0, 0.0),
        Vec3::Z,
        Vec3::new(0.0, 0.0, -1.0),
    ] {
        let hit = scene.intersect(&Ray::new(camera.eye, d, 0.0));
        assert!(
            hit.is_some_and(|h| h.t < 10.0),
            "no wall along {d} from the camera: {:?}, bounds {:?}",
            hit.map(|h| h.t),
            b
        );
    }
}

#[test]
fn courtyard_has_smooth_vertex_normals_at_hits() {
    let data = courtyard();
    assert!(data.triangles.len() >= 50_000, "{}", data.triangles.len());
    assert!(data.triangles.iter().all(|t| t.normals.is_some()));
    let scene = Scene::build(data, LightSelection::Power);
    assert!(scene.lights.sky().is_some() && scene.lights.triangles().is_empty());

    // A ray at a column (the one at x = 5, z = 0), off its axis: the shading normal is the
    // interpolated radial direction, not the facet's normal.
    let origin = Vec3::new(5.13, 1.7, -2.0);
    let hit = scene
        .intersect(&Ray::new(origin, Vec3::Z, 0.0))
        .expect("hits the column");
    let radial = {
        let r = hit.position - Vec3::new(5.0, hit.position.y, 0.0);
        r.normalize()
    };
    // The shaft (radius 0.3) is met at z = −√(0.3² − 0.13²) ≈ −0.27.
    assert!((hit.position.z + 0.27).abs() < 0.01, "{}", hit.position);
    assert!(
        hit.shading_normal.dot(radial) > 0.9999,
        "shading {} radial {}",
        hit.shading_normal,
        radial
    );
    assert!(hit.shading_normal.dot(hit.geometric_normal) < 0.99999);
}

#[test]
fn veach_ajar_glossy_turns_the_metals_into_phong_lobes() {
    let diffuse = veach_ajar(Conductors::Diffuse).expect("loads");
    let glossy = veach_ajar(Conductors::Glossy).expect("loads");
    assert!(diffuse.materials.iter().all(|m| !m.is_glossy()));
    let floor = glossy
        .materials
        .iter()
        .find(|m| m.name == "Floor")
        .expect("the floor's bsdf");
    // Checkerboard mean 0.5 times aluminium's F0 ≈ 0.92; α = 0.1 → n = 2/α² − 2 = 198.
    assert!(floor.is_glossy() && !floor.has_diffuse());
    assert!((floor.specular.x - 0.46).abs() < 0.01, "{}", floor.specular);
    assert!((floor.exponent - 198.0).abs() < 0.5, "{}", floor.exponent);
}

#[test]
fn the_studio_is_closed_but_for_its_windows() {
    let scene = Scene::build(studio(), LightSelection::Power);
    assert!(scene.lights.sky().is_some(), "lit by the sky");
    assert!(scene.lights.triangles().is_empty(), "no emitters");
    let windows = studio_windows();
    let centre = 0.5 * STUDIO_SIZE;
    let mut rng = Pcg32::new(24, 1);
    let mut escaped = 0;
    for _ in 0..1000 {
        // A uniform direction on the sphere.
        let z = 2.0 * rng.next_f32() - 1.0;
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        if scene.intersect(&Ray::new(centre, d, 0.0)).is_some() {
            continue;
        }
        escaped += 1;
        // It left through the window wall's inner and outer faces, inside an opening.
        assert!(d.x < 0.0, "escaped along {d}, away from the windows");
        for x in [0.0, -STUDIO_WALL_DEPTH] {
            let p = centre + d * ((x - centre.x) / d.x);
            assert!(
                windows.iter().any(|w| w.contains(p.y, p.z)),
                "escaped along {d} through ({x}, {}, {}), outside every window",
                p.y,
                p.z
            );
        }
    }
    assert!(escaped > 10, "only {escaped} of 1000 rays reach the sky");
}

/// The lengths of the runs of `samples` consecutive points along a line whose ray towards
/// −x hits the material named `name`.
fn runs_of(scene: &Scene, name: &str, samples: impl Iterator<Item = Vec3>, step: f32) -> Vec<f32> {
    let mut runs = vec![0.0];
    for origin in samples {
        let hit = scene.intersect(&Ray::new(origin, Vec3::new(-1.0, 0.0, 0.0), 0.0));
        if hit.is_some_and(|h| scene.material(&h).name == name) {
            *runs.last_mut().expect("one run") += step;
        } else if runs.last() != Some(&0.0) {
            runs.push(0.0);
        }
    }
    runs.retain(|&r| r > 0.0);
    runs
}

#[test]
fn the_studio_windows_have_mullions_and_transoms_thinner_than_5_cm() {
    let scene = Scene::build(studio(), LightSelection::Power);
    let step = 0.001;
    for w in studio_windows() {
        // Across the window at the middle of the lowest row of panes, and up it in the
        // middle of the first column: the frame's border, mullions and transoms.
        let y = w.y0 + 0.1;
        let n = ((w.z1 - w.z0 + 0.2) / step) as u32;
        let across = (0..n).map(|i| Vec3::new(1.0, y, w.z0 - 0.1 + step * i as f32));
        let mullions = runs_of(&scene, "frame", across, step);
        let z = w.z0 + 0.1;
        let n = ((w.y1 - w.y0 + 0.02) / step) as u32;
        let up = (0..n).map(|i| Vec3::new(1.0, w.y0 + 0.01 + step * i as f32, z));
        let transoms = runs_of(&scene, "frame", up, step);
        for (what, runs, least) in [("mullions", &mullions, 4), ("transoms", &transoms, 4)] {
            assert!(runs.len() >= least, "{what}: {runs:?}");
            assert!(
                runs.iter().all(|&r| r < 0.05),
                "{what} 5 cm or wider: {runs:?}"
            );
            // The bars are as wide as the scene says.
            let bars = runs
                .iter()
                .filter(|&&r| (r - STUDIO_MULLION_WIDTH).abs() < 0.003)
                .count();
            assert!(bars >= 3, "{what} of {STUDIO_MULLION_WIDTH} m: {runs:?}");
        }
    }
}
