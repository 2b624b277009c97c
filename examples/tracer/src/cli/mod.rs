//! The command line of the `render` example, and the helpers every command line of the
//! tracer shares (the time-vs-error harness too): [`load_scene`], [`parse_vec3`],
//! [`camera_for`] and [`image_size`], one version of each with its rules documented.
//!
//! * [`args`]: the options ([`Args`]); [`values`]: the names of library settings on the
//!   command line;
//! * [`scene`]: the scene, camera and image size asked for;
//! * [`settings`]: the render settings asked for ([`render_settings`]);
//! * [`summary`]: the printed summary of a render; [`output`]: the images written;
//! * [`farm`]: a render farm's region (`--region`, `--tile`) and `render merge`;
//! * [`frames`]: animations (`--camera-path`, `--flythrough`, `--frame-cache`);
//! * [`run`](mod@run): the example from its command line to its files ([`main`]).

pub mod args;
pub mod farm;
pub mod frames;
pub mod output;
pub mod run;
pub mod scene;
pub mod settings;
pub mod summary;
pub mod values;

pub use args::Args;
pub use run::{main, run};
pub use scene::{CameraOverrides, DefaultSize, camera_for, image_size, load_scene, parse_vec3};
pub use settings::render_settings;
pub use summary::summarize;
