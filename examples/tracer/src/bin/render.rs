//! The `render` command of the example tracer, as a binary of the tracer crate (the same
//! `main` as the workspace's `render` example): its integration tests and the farm scripts
//! (docs/farm/) run it.

use std::process::ExitCode;

fn main() -> ExitCode {
    irradiance_cache_tracer::cli::main()
}
