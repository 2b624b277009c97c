//! The scene, camera and image size a command line asks for: one version of each, for the
//! `render` example and the time-vs-error harness.

use std::path::Path;

use irradiance_cache::glam::Vec3;

use crate::camera::{Camera, CameraPose};
use crate::scene::procedural::{SCENE_NAMES, procedural_scene};
use crate::scene::{Scene, SceneData, format_for};

/// The scene called `name`: a procedural scene's name ([`SCENE_NAMES`]), else the path of an
/// OBJ file or (ending in `.xml`) of a Mitsuba 0.5 scene, read in the
/// format [`format_for`] picks.
///
/// The loaders' warnings (a missing MTL, an unsupported BSDF or shape) go to stderr as
/// `warning: …`: such a scene still renders, but not as its file describes it.
///
/// # Errors
/// An unknown name that is not a file, or the loader's error.
pub fn load_scene(name: &str) -> Result<SceneData, String> {
    if let Some(scene) = procedural_scene(name) {
        return scene;
    }
    let path = Path::new(name);
    if !path.is_file() {
        return Err(format!(
            "unknown scene '{name}': neither one of {} nor an OBJ or Mitsuba XML file",
            SCENE_NAMES.join(", ")
        ));
    }
    let (data, warnings) = format_for(path).load(path)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(data)
}

/// A point or vector on the command line: `x,y,z`, three finite numbers.
///
/// # Errors
/// A component that is not a number, not finite, or not three of them.
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>().map_err(|e| format!("'{c}': {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected x,y,z, got '{s}'")),
    }
}

/// The camera options of a command line; `None` keeps the scene's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraOverrides {
    /// Camera position.
    pub eye: Option<Vec3>,
    /// The point the camera looks at.
    pub target: Option<Vec3>,
    /// The up vector.
    pub up: Option<Vec3>,
    /// Vertical field of view, degrees.
    pub fov: Option<f32>,
}

/// The scene's camera with the command line's overrides, at `width` × `height` pixels.
///
/// Without a camera in the scene, one framing its bounds ([`CameraPose::framing`]); the field
/// of view is the override's, else the scene camera's, else 50°.
pub fn camera_for(scene: &Scene, overrides: &CameraOverrides, width: u32, height: u32) -> Camera {
    let fov = overrides
        .fov
        .or(scene.camera.map(|c| c.fov_degrees))
        .unwrap_or(50.0);
    let base = scene
        .camera
        .unwrap_or_else(|| CameraPose::framing(&scene.bounds, fov));
    let pose = CameraPose {
        eye: overrides.eye.unwrap_or(base.eye),
        target: overrides.target.unwrap_or(base.target),
        up: overrides.up.unwrap_or(base.up),
        fov_degrees: fov,
    };
    Camera::new(pose, width, height)
}

/// How [`image_size`] fills in a side the command line leaves out. Both keep the aspect
/// ratio of the scene's film (square without one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefaultSize {
    /// The `render` example: this many pixels wide unless a side is given; a missing side
    /// follows from the other at the film's aspect ratio (rounded, at least 1).
    Width(u32),
    /// The time-vs-error harness: about `side`² pixels, the width
    /// `side` · √(w/h) rounded to a multiple of 16 unless given; the height follows from the
    /// width (rounded, at least 1) unless given.
    Area {
        /// The edge of the square of the same area.
        side: u32,
    },
}

/// The image size from the command line's `width` and `height` and the scene's film
/// `resolution`, with missing sides filled in by `default`'s rule.
pub fn image_size(
    width: Option<u32>,
    height: Option<u32>,
    resolution: Option<(u32, u32)>,
    default: DefaultSize,
) -> (u32, u32) {
    let film = resolution.filter(|&(w, h)| w > 0 && h > 0);
    match default {
        DefaultSize::Width(side) => {
            let aspect = film.map_or(1.0, |(w, h)| f64::from(h) / f64::from(w));
            let from_width = |w: u32| ((f64::from(w) * aspect).round() as u32).max(1);
            match (width, height) {
                (Some(w), Some(h)) => (w, h),
                (Some(w), None) => (w, from_width(w)),
                (None, Some(h)) => (((f64::from(h) / aspect).round() as u32).max(1), h),
                (None, None) => (side, from_width(side)),
            }
        }
        DefaultSize::Area { side } => {
            let aspect = film.map_or(1.0, |(w, h)| f64::from(w) / f64::from(h));
            let side = f64::from(side);
            let w = width
                .unwrap_or(((side * aspect.sqrt() / 16.0).round() * 16.0) as u32)
                .max(1);
            let h = height.unwrap_or(((f64::from(w) / aspect).round() as u32).max(1));
            (w, h)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_render_example_is_256_wide_at_the_film_aspect() {
        let film = Some((1280, 720));
        let size = |w, h| image_size(w, h, film, DefaultSize::Width(256));
        assert_eq!(size(None, None), (256, 144));
        assert_eq!(size(Some(320), None), (320, 180));
        assert_eq!(size(None, Some(90)), (160, 90));
        assert_eq!(size(Some(7), Some(9)), (7, 9));
        assert_eq!(
            image_size(None, None, None, DefaultSize::Width(256)),
            (256, 256)
        );
    }

    #[test]
    fn the_harness_keeps_the_area_with_a_width_of_sixteens() {
        let film = Some((1280, 720));
        let size = |w, h| image_size(w, h, film, DefaultSize::Area { side: 128 });
        // 128 · √(16/9) = 170.7 → 176 wide, 176 · 9/16 = 99 high.
        assert_eq!(size(None, None), (176, 99));
        assert_eq!(size(Some(160), None), (160, 90));
        assert_eq!(size(None, Some(50)), (176, 50));
        let square = image_size(None, None, None, DefaultSize::Area { side: 256 });
        assert_eq!(square, (256, 256));
    }

    #[test]
    fn vectors_are_three_finite_numbers() {
        assert_eq!(parse_vec3("1, -2,3.5"), Ok(Vec3::new(1.0, -2.0, 3.5)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,x").is_err());
        assert!(parse_vec3("1,2,inf").is_err());
    }
}
