//! The time-vs-error harness's suite (`--suite`): the scenes it measures at the tracer's
//! defaults, their image sizes, the sample counts, and the summary line of the defaults'
//! equal-error speedups. The rendering and the table are the harness's; what is here is the
//! pure logic, so that it is tested.

use std::path::PathBuf;

use crate::cli::scene::{DefaultSize, image_size};
use crate::scene::procedural::scenes_dir;

/// How a suite scene is sized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SuiteKind {
    /// The Cornell box: square, 512² (quick: 256²).
    Cornell,
    /// An interior: 640 pixels wide (quick: 320) at the aspect ratio of the scene's film.
    Interior,
}

/// One scene of the suite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SuiteScene {
    /// Its name in the table.
    pub label: &'static str,
    /// The procedural scene's name ([`crate::cli::load_scene`]), or `None` to load
    /// [`file`](Self::file) directly.
    pub procedural: Option<&'static str>,
    /// The scene file under `examples/scenes/` it needs, if any; a scene whose file is
    /// missing is skipped with a note.
    pub file: Option<&'static str>,
    pub kind: SuiteKind,
}

impl SuiteScene {
    /// The path of its file, if it has one.
    pub fn file_path(&self) -> Option<PathBuf> {
        self.file.map(|f| scenes_dir().join(f))
    }

    /// Its file if that is missing (the scene is skipped), else `None`.
    pub fn missing_file(&self) -> Option<PathBuf> {
        self.file_path().filter(|p| !p.is_file())
    }

    /// What [`crate::cli::load_scene`] takes: the procedural name, else the file's path.
    pub fn load_name(&self) -> String {
        match (self.procedural, self.file_path()) {
            (Some(name), _) => name.to_owned(),
            (None, Some(path)) => path.display().to_string(),
            (None, None) => self.label.to_owned(),
        }
    }

    /// The image size: `width` if given (the Cornell box `width`²), else the kind's
    /// default ([`SuiteKind`]); the height at the aspect ratio of the scene's `film`
    /// (square without one).
    pub fn size(&self, quick: bool, width: Option<u32>, film: Option<(u32, u32)>) -> (u32, u32) {
        match self.kind {
            SuiteKind::Cornell => {
                let side = width.unwrap_or(if quick { 256 } else { 512 }).max(1);
                (side, side)
            }
            SuiteKind::Interior => {
                let w = width.unwrap_or(if quick { 320 } else { 640 }).max(1);
                image_size(Some(w), None, film, DefaultSize::Width(w))
            }
        }
    }
}

/// The suite, in the order it runs: the Cornell box, Veach Ajar, the courtyard, Modern Hall
/// and the studio.
pub const SUITE: [SuiteScene; 5] = [
    SuiteScene {
        label: "cornell",
        procedural: Some("cornell"),
        file: Some("cornell-box.obj"),
        kind: SuiteKind::Cornell,
    },
    SuiteScene {
        label: "veach-ajar",
        procedural: Some("veach-ajar"),
        file: Some("veach-ajar/scene.xml"),
        kind: SuiteKind::Interior,
    },
    SuiteScene {
        label: "courtyard",
        procedural: Some("courtyard"),
        file: None,
        kind: SuiteKind::Interior,
    },
    SuiteScene {
        label: "modern-hall",
        procedural: None,
        file: Some("modern-hall/scene.xml"),
        kind: SuiteKind::Interior,
    },
    SuiteScene {
        label: "studio",
        procedural: Some("studio"),
        file: None,
        kind: SuiteKind::Interior,
    },
];

/// The sample counts of the defaults rows: the tracer's defaults with only `spp` changed.
pub const DEFAULTS_SPP: [u32; 3] = [4, 16, 64];

/// The defaults row whose image is written beside the reference for the docs.
pub const PICTURE_SPP: u32 = 16;

/// The path tracer's ladder of sample counts, fitted for the equal-error times.
pub fn path_ladder(quick: bool) -> &'static [u32] {
    if quick {
        &[4, 16, 64, 256]
    } else {
        &[4, 16, 64, 256, 1024]
    }
}

/// The reference's samples per pixel in each of its two halves, unless given.
pub const fn reference_spp_per_half(quick: bool) -> u32 {
    if quick { 512 } else { 2048 }
}

/// One defaults row's equal-error speedup over path tracing.
#[derive(Clone, Debug, PartialEq)]
pub struct DefaultsSpeedup {
    pub scene: String,
    pub spp: u32,
    pub speedup: f64,
}

/// Each scene's least speedup over its defaults rows of at least `from_spp` samples, with
/// the sample count where it falls, in the order the scenes first appear.
pub fn minimum_per_scene(rows: &[DefaultsSpeedup], from_spp: u32) -> Vec<DefaultsSpeedup> {
    let mut minima: Vec<DefaultsSpeedup> = Vec::new();
    for r in rows.iter().filter(|r| r.spp >= from_spp) {
        match minima.iter_mut().find(|m| m.scene == r.scene) {
            Some(m) if r.speedup < m.speedup => *m = r.clone(),
            Some(_) => {}
            None => minima.push(r.clone()),
        }
    }
    minima
}

/// `defaults: minimum whole-image equal-error speedup over <N> scenes: <X>x`, the least of
/// the scenes' minima (`n/a` over none).
pub fn summary_line(minima: &[DefaultsSpeedup]) -> String {
    let least = minima.iter().map(|m| m.speedup).min_by(f64::total_cmp);
    format!(
        "defaults: minimum whole-image equal-error speedup over {} scenes: {}",
        minima.len(),
        least.map_or("n/a".to_owned(), |x| format!("{x:.2}x"))
    )
}
