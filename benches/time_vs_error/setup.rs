//! The first steps: the scene, its view, and the reference with its noise.

use crate::options::Options;
use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::cli::{DefaultSize, camera_for, image_size, load_scene};
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::measure::metrics::{
    Reference, bias_noise, dynamic_range_share, noise_worst_percent_share, power_noise_share,
    reference_noise,
};
use irradiance_cache_tracer::measure::reference;
use irradiance_cache_tracer::scene::Scene;

/// Draws averaged for [`power_noise_share`].
pub const NOISE_SHARE_DRAWS: u32 = 8;

/// The scene and the view every render of the study shares.
pub struct View {
    pub scene: Scene,
    pub camera: Camera,
}

impl View {
    /// Loads the options' scene and frames it; prints what it is.
    pub fn load(options: &Options) -> Result<Self, String> {
        let scene = Scene::build(load_scene(&options.scene)?, LightSelection::Power);
        // About 256² pixels (quick: 128²) at the film's aspect ratio, unless given.
        let side = if options.quick { 128 } else { 256 };
        let (width, height) = image_size(
            options.width,
            options.height,
            scene.resolution,
            DefaultSize::Area { side },
        );
        let camera = camera_for(&scene, &options.camera.overrides(), width, height);
        let p = camera.pose;
        println!(
            "scene '{}' ({} triangles), {width}x{height}, {} threads{}; camera eye {:?} \
             target {:?} fov {:.2}",
            scene.name,
            scene.triangle_count(),
            rayon::current_num_threads(),
            if options.quick { ", quick" } else { "" },
            p.eye.to_array(),
            p.target.to_array(),
            p.fov_degrees
        );
        Ok(Self { scene, camera })
    }

    /// The file stem of the outputs: `<scene>-<width>x<height>`, the scene's name made
    /// file-safe.
    pub fn stem(&self) -> String {
        format!(
            "{}-{}x{}",
            self.scene
                .name
                .replace(|c: char| !c.is_ascii_alphanumeric(), "-"),
            self.camera.width,
            self.camera.height
        )
    }
}

/// The converged reference (loaded or rendered, [`reference::get`]); prints its own noise
/// and what its dynamic range alone puts in the worst 1 % of the pixels.
pub fn reference(options: &Options, view: &View) -> Reference {
    let reference = reference::get(
        &options.out,
        &view.scene,
        &view.camera,
        options.reference_spp,
    );
    println!(
        "reference: {} spp; own noise {:.3}% (indirect), {:.3}% (full), subtracted below; \
         its uncertainty on the bias ±{:.3}%; its noisiest 1 % of pixels hold {:.1}% of its \
         indirect noise (a perfect render's worst-1 % share is at least that)",
        reference.spp,
        100.0 * reference_noise(&reference.indirect, &reference.indirect_variance),
        100.0 * reference_noise(&reference.full, &reference.full_variance),
        100.0 * bias_noise(&reference.indirect, &reference.indirect_variance),
        100.0 * noise_worst_percent_share(&reference.indirect_variance)
    );
    let noise_share =
        |exponent| 100.0 * power_noise_share(&reference.indirect, exponent, NOISE_SHARE_DRAWS);
    println!(
        "its dynamic range: an error of the same relative size at every pixel would put \
         {:.1}% of its square in the worst 1 % of the pixels; independent Gaussian noise of \
         size ∝ value^α would put {:.1} / {:.1} / {:.1} / {:.1}% there for α = 1 / 0.75 / 0.5 \
         / 0 (the same relative error everywhere … the same absolute error)",
        100.0 * dynamic_range_share(&reference.indirect),
        noise_share(1.0),
        noise_share(0.75),
        noise_share(0.5),
        noise_share(0.0)
    );
    reference
}
