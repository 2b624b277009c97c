//! The one-machine farm script, docs/farm/regions.sh, runs the 4-region workflow with the
//! tracer's `render` binary, as a farm would: four region processes, `render merge`, a
//! read-only final render. Its merged file is the library's merge of the tiles' files in any
//! order.

use std::path::{Path, PathBuf};
use std::process::Command;

use irradiance_cache::persist;
use irradiance_cache_tracer::image::Image;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/farm/regions.sh")
}

fn merged_bytes(paths: impl Iterator<Item = PathBuf>) -> Vec<u8> {
    let files = paths.map(|p| persist::read_file(&p).expect("a tile's cache reads"));
    let mut bytes = Vec::new();
    persist::merge(files)
        .expect("merges")
        .file
        .write_to(&mut bytes)
        .expect("writes");
    bytes
}

#[test]
fn regions_script_runs_the_farm_workflow() {
    let work = std::env::temp_dir().join(format!("ic-farm-script-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    let output = Command::new("bash")
        .arg(script())
        .arg(&work)
        .args(["--width", "32", "--height", "32", "--spp", "1"])
        .args(["--light-samples", "16", "--threads", "1"])
        .env("RENDER", env!("CARGO_BIN_EXE_render"))
        .env("JOBS", "2")
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "regions.sh failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(stdout.matches("region ").count(), 4, "{stdout}");

    let tiles = || (0..4).map(|i| work.join(format!("tile-{i}.irc")));
    let merged = std::fs::read(work.join("merged.irc")).expect("merged.irc written");
    assert!(merged == merged_bytes(tiles()), "render merge differs");
    assert!(
        merged == merged_bytes(tiles().rev()),
        "the merge depends on the order"
    );
    let records = persist::read_file(work.join("merged.irc"))
        .expect("merged.irc reads")
        .records
        .len();
    assert!(
        stdout.contains(&format!("loaded {records} records")),
        "{stdout}"
    );
    let image_pass = stdout
        .lines()
        .find(|l| l.starts_with("image pass:"))
        .expect("the final render's image pass");
    assert!(image_pass.contains(" 0 misses, 0 inserts,"), "{image_pass}");

    let image = Image::read_exr(&work.join("final/render.exr")).expect("final image");
    assert_eq!((image.width, image.height), (32, 32));
    assert_eq!(image.non_finite_count(), 0);
    assert!(image.mean() > 0.0);
    let _ = std::fs::remove_dir_all(&work);
}
