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
//! | `modern-hall` | NewSee2l035's Modern Hall (`examples/scenes/modern-hall/`, CC-BY): 13 area lights, textures, glossy floor, metal, glass |
//! | `courtyard` | an arcaded cloister (> 50k triangles, smooth `vn` normals everywhere) under an open sky |
//! | `courtyard-smooth` | the same with every vertex normal averaged over the faces around it, hard edges too |
//! | `studio` | a painter's studio lit by the sky through mullioned windows in deep reveals, under a cove cornice |
//!
//! Units are metres (the Cornell box keeps its millimetres), y is up.

use std::path::Path;

use irradiance_cache::glam::Vec3;

use crate::camera::CameraPose;
use crate::scene::SceneData;
use crate::scene::mitsuba::{APPROXIMATED, Conductors, load_mitsuba};
use crate::scene::obj::load_obj;

mod atrium;
mod builder;
mod corner;
mod courtyard;
mod cracks;
mod glossy;
mod motion;
mod smooth;
mod studio;
mod thin;

pub use atrium::atrium;
pub use corner::corner;
pub use courtyard::courtyard;
pub use cracks::cracks;
pub use glossy::glossy;
pub use motion::motion;
pub use smooth::smooth;
pub use studio::{
    STUDIO_MULLION_WIDTH, STUDIO_SIZE, STUDIO_WALL_DEPTH, WindowOpening, studio, studio_windows,
};
pub use thin::thin;

/// The names accepted by [`procedural_scene`].
pub const SCENE_NAMES: [&str; 14] = [
    "cornell",
    "thin",
    "cracks",
    "corner",
    "glossy",
    "motion",
    "atrium",
    "veach-ajar",
    "veach-ajar-glossy",
    "modern-hall",
    "courtyard",
    "courtyard-smooth",
    "smooth",
    "studio",
];

/// The directory of the scene files shipped with the examples (`examples/scenes/`).
pub fn scenes_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes"))
}

/// The scene called `name`, or `None` for an unknown name.
///
/// # Errors
/// Only the scenes read from `examples/scenes/` (`cornell`, `veach-ajar`, `modern-hall`)
/// can fail, if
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
        "studio" => Ok(studio()),
        "veach-ajar" => veach_ajar(Conductors::Diffuse),
        "veach-ajar-glossy" => veach_ajar(Conductors::Glossy),
        "modern-hall" => modern_hall(),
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

/// The Modern Hall (NewSee2l035, CC-BY 3.0; Bitterli's Mitsuba 0.5 version), read from
/// `examples/scenes/modern-hall/scene.xml` with its metals as Phong lobes, as a path to the
/// file loads it. Warnings are errors but the loader's [`APPROXIMATED`] note, which the
/// scene's README documents.
pub fn modern_hall() -> Result<SceneData, String> {
    let path = scenes_dir().join("modern-hall/scene.xml");
    let (data, warnings) = load_mitsuba(&path, Conductors::Glossy)?;
    refuse_unexpected_warnings(&warnings)?;
    Ok(data)
}

/// The first of a shipped scene's loader warnings that is not the [`APPROXIMATED`] note, as
/// an error: the shipped copies load cleanly.
fn refuse_unexpected_warnings(warnings: &[String]) -> Result<(), String> {
    match warnings.iter().find(|w| !w.starts_with(APPROXIMATED)) {
        Some(w) => Err(w.clone()),
        None => Ok(()),
    }
}

/// Veach Ajar (Bitterli's Mitsuba 0.5 version, CC0), read from
/// `examples/scenes/veach-ajar/scene.xml` with its own camera and 16:9 film. Warnings are
/// errors: the shipped copy loads cleanly (the loader's [`APPROXIMATED`] note aside, which
/// the scene's README documents).
pub fn veach_ajar(conductors: Conductors) -> Result<SceneData, String> {
    let path = scenes_dir().join("veach-ajar/scene.xml");
    let (mut data, warnings) = load_mitsuba(&path, conductors)?;
    refuse_unexpected_warnings(&warnings)?;
    data.name = match conductors {
        Conductors::Diffuse => "veach-ajar",
        Conductors::Glossy => "veach-ajar-glossy",
    }
    .into();
    Ok(data)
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
