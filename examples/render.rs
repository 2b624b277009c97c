//! An example renderer: a CPU ray tracer with an irradiance cache.
//!
//! ```text
//! cargo run --release --example render                      # Cornell box, ic, 256×256 → out/
//! # A path-traced reference through the pixel centres (the footprint of a 1-spp ic
//! # render), then the relative RMSE of ic against it:
//! cargo run --release --example render -- --integrator path --spp 2048 --jitter off --out out-ref
//! cargo run --release --example render -- --reference out-ref
//! cargo run --release --example render -- --scene glossy --passes 1 --weight ward
//! cargo run --release --example render -- --scene atrium --export-obj atrium.obj
//! cargo run --release --example render -- --scene veach-ajar --width 320   # 320×180
//! cargo run --release --example render -- --scene my-scene.xml             # Mitsuba 0.5 XML
//! # A render farm's regions, merged, then the whole image (docs/farm.md, docs/farm/):
//! cargo run --release --example render -- --tile 0/4 --cache-out tile-0.irc  # … 1/4 … 3/4
//! cargo run --release --example render -- merge --out merged.irc tile-0.irc tile-1.irc …
//! cargo run --release --example render -- --cache-in merged.irc --cache-readonly
//! # A fly-through sharing one cache between frames (or --camera-path FILE):
//! cargo run --release --example render -- --flythrough 30 --frame-cache incremental
//! ```
//!
//! Writes `render.exr`/`.png` (final image), `indirect.exr`/`.png` (indirect light only)
//! and, with the cache, `records.png` (records over the image, coloured by R') and
//! `first-pass.png` (pixels whose query created a record), plus `stats.txt`.
//!
//! The renderer is the crate `irradiance-cache-tracer` (`examples/tracer/`); its command
//! line is [`irradiance_cache_tracer::cli::Args`].

use std::process::ExitCode;

fn main() -> ExitCode {
    irradiance_cache_tracer::cli::main()
}
