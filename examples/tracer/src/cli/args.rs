//! The `render` example's command line.
// clap shows these doc comments as the `--help` text, where `[default: …]` is plain text.
#![allow(rustdoc::broken_intra_doc_links)]

use std::path::PathBuf;

use clap::Parser;
use irradiance_cache::glam::Vec3;

use super::scene::{CameraOverrides, parse_vec3};
use super::values::{
    DistanceArg, ErrorControlArg, FirstPassArg, FrameCacheArg, GradientsArg, SpacingArg, Switch,
    WeightArg,
};
use crate::light::LightSelection;
use crate::render::{IntegratorKind, SecondPass};

/// Renders a scene with an irradiance cache (or a path tracer for reference).
#[derive(Debug, Parser)]
#[command(name = "render", version)]
pub struct Args {
    /// A named scene (cornell, thin, cracks, corner, glossy, motion, atrium, smooth,
    /// veach-ajar, veach-ajar-glossy, modern-hall, courtyard, courtyard-smooth, studio), or a
    /// path to an OBJ file or a Mitsuba 0.5 XML scene.
    #[arg(long, default_value = "cornell")]
    pub scene: String,
    /// Write the scene as OBJ + MTL to this path and exit.
    #[arg(long, value_name = "PATH")]
    pub export_obj: Option<PathBuf>,
    /// Image width [default: 256].
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height [default: 256, or the width at the aspect ratio of the scene's film].
    #[arg(long)]
    pub height: Option<u32>,
    /// Samples per pixel, jittered over the pixel when more than one [default: 16 for ic (or
    /// the scene's suggestion), 64 for path].
    #[arg(long)]
    pub spp: Option<u32>,
    #[arg(long, value_enum, default_value_t = IntegratorKind::IrradianceCache)]
    pub integrator: IntegratorKind,
    /// Jitter camera samples over the pixel; off sends them all through the pixel centre,
    /// as a 1-spp render does [default: on when spp > 1].
    #[arg(long, value_enum)]
    pub jitter: Option<Switch>,
    /// Maximum number of reflections along a path.
    #[arg(long, default_value_t = 16)]
    pub max_depth: u32,
    /// Light (NEE) samples per pixel at the primary hit [default: 256 for ic, 1 per sample
    /// for path].
    #[arg(long)]
    pub light_samples: Option<u32>,
    /// ic: from 128 light samples up, a pilot of a quarter of them sets how many more a
    /// pixel takes (penumbrae more, lit walls fewer); off: the same count everywhere.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub adaptive_light_samples: Switch,
    /// Glossy paths per pixel at the primary hit, ic only [default: 256].
    #[arg(long)]
    pub glossy_samples: Option<u32>,
    /// Shade the hits of record rays diffuse only (drops their glossy and specular light:
    /// biased where it matters) [default: off].
    #[arg(long, value_enum)]
    pub diffuse_only_records: Option<Switch>,
    /// Records carry the sky's dome: the primary hit's diffuse lobe then samples only the
    /// emitters and the sun [default: on when the scene has a sky].
    #[arg(long, value_enum)]
    pub sky_in_cache: Option<Switch>,
    /// How next-event estimation picks an emissive triangle.
    #[arg(long, value_enum, default_value_t = LightSelection::Receiver)]
    pub light_selection: LightSelection,
    /// Camera position x,y,z [default: the scene's camera, or framed from its bounds].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Camera up vector, x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view, degrees.
    #[arg(long)]
    pub fov: Option<f32>,

    /// Cache accuracy a [default: the library's, 0.2].
    #[arg(long)]
    pub accuracy: Option<f32>,
    /// Weight function [default: tl].
    #[arg(long, value_enum)]
    pub weight: Option<WeightArg>,
    /// Space of the spacing limits [default: pixels].
    #[arg(long, value_enum)]
    pub spacing: Option<SpacingArg>,
    /// Rmin: fraction of the scene size (world) or projected pixels (pixels; the footprint
    /// a·Rmin is a times that) [default: 0.005 / 7.5; 3 pixels when the records carry the
    /// sky].
    #[arg(long)]
    pub rmin: Option<f32>,
    /// Rmax: fraction of the scene size (world) or projected pixels (pixels)
    /// [default: 0.32 / 50].
    #[arg(long)]
    pub rmax: Option<f32>,
    #[arg(long, value_enum)]
    pub neighbor_clamping: Option<Switch>,
    /// The gradient limit R ≤ E/‖∇t E‖.
    #[arg(long, value_enum)]
    pub gradient_limit: Option<Switch>,
    /// Gradients used by extrapolation [default: both].
    #[arg(long, value_enum)]
    pub gradients: Option<GradientsArg>,
    /// Ray length that sets R [default: mean].
    #[arg(long, value_enum)]
    pub distance: Option<DistanceArg>,
    /// Error control that sizes records [default: split].
    #[arg(long, value_enum)]
    pub error_control: Option<ErrorControlArg>,
    /// Light samples at the hit of each hemisphere ray of a record [default: 1].
    #[arg(long)]
    pub record_light_samples: Option<u32>,
    /// Shade record rays' hits with a secondary cache instead of continuing them as paths
    /// (Radiance's ambient bounces) [default: off].
    #[arg(long, value_enum)]
    pub secondary: Option<Switch>,
    /// Accuracy a of the secondary cache [default: 0.3].
    #[arg(long)]
    pub secondary_accuracy: Option<f32>,
    /// Pixel order of the first pass.
    #[arg(long, value_enum, default_value_t = FirstPassArg::Best)]
    pub first_pass: FirstPassArg,
    /// First-pass queries also at the quarter-pixel points of edge pixels, whose corner
    /// rays see different surfaces [default: on].
    #[arg(long, value_enum)]
    pub first_pass_edges: Option<Switch>,
    /// 2: a first pass fills the cache, then the image; 1: one scanline pass.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=2))]
    pub passes: u32,
    /// What the second pass does with misses.
    #[arg(long, value_enum, default_value_t = SecondPass::Insert)]
    pub second_pass: SecondPass,
    /// Multiplier on a in the second pass [default: 2.5, against the library's 1.5].
    #[arg(long)]
    pub second_pass_multiplier: Option<f32>,
    /// The contrast rule's threshold t: a pixel whose records disagree by more than 1 + t
    /// gets its own record (try 0.5, for low-noise records) [default: off]; 0 turns it off.
    #[arg(long)]
    pub contrast: Option<f32>,
    /// Brightness spacing: first-pass records closer where the irradiance is above a
    /// reference, `mean` (the records' mean irradiance), a number (a fixed reference
    /// irradiance) or `off` [default: off].
    #[arg(long)]
    pub brightness_spacing: Option<String>,
    /// Polar cells M of the hemisphere sampler [default: 16].
    #[arg(long)]
    pub polar: Option<u32>,
    /// Azimuthal cells N of the hemisphere sampler [default: 50].
    #[arg(long)]
    pub azimuthal: Option<u32>,
    /// Pixels per wave of fill_wave [default: 256 for the best-candidate first pass, 32 for
    /// the scanline and hierarchical orders (whose consecutive pixels are neighbours, so a
    /// wave samples misses its own earlier records then cover), 1 in one-pass mode].
    #[arg(long)]
    pub wave_size: Option<usize>,

    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Camera samples at edge pixels (outlines of emitters and objects), as a multiple of
    /// --spp, when the samples are jittered; 1 turns it off [default: 16 for ic, 4 for path].
    #[arg(long)]
    pub edge_spp: Option<u32>,
    /// At least this many camera samples at edge pixels, when jittered [default: 256 for
    /// ic, 0 for path].
    #[arg(long)]
    pub edge_min_spp: Option<u32>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Exposure of the PNGs, in stops.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    /// A directory with a reference render (render.exr, indirect.exr) to compare against;
    /// two directories (comma-separated) of independent renders are averaged and their own
    /// noise, RMSE(A, B)/2, is subtracted from the errors.
    #[arg(long, value_name = "DIR[,DIR]", value_delimiter = ',')]
    pub reference: Vec<PathBuf>,
    /// Start from the records of this cache file (ic only; a missing file starts empty, a
    /// file made with other parameters is refused).
    #[arg(long, value_name = "FILE")]
    pub cache_in: Option<PathBuf>,
    /// Save the cache to this file after rendering (atomically; may equal --cache-in, so a
    /// fly-through extends one cache frame by frame).
    #[arg(long, value_name = "FILE")]
    pub cache_out: Option<PathBuf>,
    /// Use the --cache-in records as they are: no first pass, nothing inserted.
    #[arg(long)]
    pub cache_readonly: bool,
    /// Render farm: only the first pass over this rectangle, X0,Y0,X1,Y1 in pixels (X1, Y1
    /// exclusive), grown by --region-margin; no image; the cache is saved with --cache-out.
    /// Merge the regions' files with `render merge`, then render the whole image from the
    /// result (docs/farm.md).
    #[arg(long, value_name = "X0,Y0,X1,Y1", conflicts_with = "tile")]
    pub region: Option<String>,
    /// As --region, tile I of N: rows of ⌈√N⌉ tiles numbered row by row from 0, the last
    /// row holding the rest.
    #[arg(long, value_name = "I/N")]
    pub tile: Option<String>,
    /// Pixels the first pass of --region/--tile reaches beyond its rectangle, so that the
    /// records near the border serve the neighbours [default: ⌈a·Rmax⌉ with pixel limits,
    /// 10].
    #[arg(long)]
    pub region_margin: Option<u32>,
    /// Animation: one frame per line of this file, `ex ey ez tx ty tz` (eye, target; up and
    /// fov as for one image); frames go to `--out` as frame-NNNN.exr/.png and
    /// indirect-NNNN.exr.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["flythrough", "region", "tile"])]
    pub camera_path: Option<PathBuf>,
    /// Animation: a fly-through of N frames from the scene's camera (the eye moves 40 % of
    /// the way to the target while the view swings sideways and back).
    #[arg(long, value_name = "N", conflicts_with_all = ["region", "tile"])]
    pub flythrough: Option<u32>,
    /// How the frames of an animation share the cache: incremental (frame k starts from
    /// frame k − 1's cache, and from --cache-in for the first), independent, or prepass (a
    /// first pass every --prepass-every frames, merged, then every frame read-only).
    #[arg(long, value_enum, default_value_t = FrameCacheArg::Incremental)]
    pub frame_cache: FrameCacheArg,
    /// The stride n of --frame-cache prepass.
    #[arg(long, default_value_t = 5)]
    pub prepass_every: u32,
}

impl Args {
    /// The camera options: `--eye`, `--target`, `--up`, `--fov`.
    pub fn camera_overrides(&self) -> CameraOverrides {
        CameraOverrides {
            eye: self.eye,
            target: self.target,
            up: self.up,
            fov: self.fov,
        }
    }
}
